# Estimator preset for fixed-wing flights 50-150 m above ground (merge into your livgo.yaml,
# or pass the keys with --set). From the ground at that range a 0.5 m voxel holds a point or
# two per scan, so planes take many scans (and poses) to form; 1 m voxels form them from one.
# Over gentle terrain the scan's horizontal information is mostly plane-fit noise: pose
# directions with less than 5000 m^-2 follow the IMU instead (README "LIO accuracy").
voxel_map:
  voxel_size: 1.0
lidar_update:
  min_information: 5000
