# Estimator preset for fixed-wing flights 50-150 m above ground (merge into your livgo.yaml,
# or pass the keys with --set). From the ground at that range a 0.5 m voxel holds a point or
# two per scan, so planes take many scans (and poses) to form; 1 m voxels form them from one.
# Over gentle terrain the scan's horizontal information is plane-fit noise that looks strong
# (thousands of m^-2 from slopes seen 75 m away) and is biased: pose directions with less than
# 100000 m^-2 follow the IMU (and GNSS) instead. At 5000 the simulated 300 s flight's fusion
# drifted 10-120 m away from 25 accepted pseudoranges per epoch; LIO alone on the 60 s flight:
# ATE 3.10 m at 5000, 1.87 m at 100000 (README "LIO accuracy").
voxel_map:
  voxel_size: 1.0
lidar_update:
  min_information: 100000
