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
# The LiDAR map's height stays where the georeference put it (gnss.map_offset_walk_vertical_m
# 0; horizontal at the default): with the default vertical walk the simulated 300 s flight's
# height followed the fused GNSS rows down by up to 4 m in the first 80 s (1.41 m vertical RMSE,
# ATE 1.23 m, against 0.36 / 0.46 m held), a pull the GNSS-only filter does not show (+0.1 m).
gnss:
  map_offset_walk_vertical_m: 0.0
  # (The 1 s code correlation this preset used to set, measured here first: ENU 0.61 -> 0.51 m,
  # ATE 0.44 -> 0.28 m on the simulated flight, is the fusion's default now.)
  # The time offset stays where the bootstrap's velocity fit put it (0.1205 s on the simulated
  # flight, truth 0.12): re-fitted over the last 60 s, a window that holds one turn of a
  # racetrack, it followed that turn's systematic misfit 30 ms away (0.150-0.157 s after the
  # third turn on seeds 1 and 2; stats.json gnss.time_offset_refinements), and at 20 m/s that
  # is 0.6 m along track. Seed 1: ENU 0.53 -> 0.43 m, ATE 0.31 -> 0.12 m; seed 2 1.75 / 0.83 ->
  # 1.56 / 0.58 m (horizontal 0.80 -> 0.33 m). Ground vehicles keep it on (the urban drive's
  # bootstrap reads 0.127 s, the refinement 0.118).
  refine_time_offset: false
