# A car on a 2.6 km loop: a street canyon of 30-60 m towers (NLOS and multipath), an avenue
# under trees (C/N0 drops) and open crossings. 32-line spinning LiDAR written as
# sensor_msgs/PointCloud2 with a per-point time field.
scenario:
  world: urban
  duration_s: 300
  seed: 2
  latitude_deg: 22.3020
  longitude_deg: 114.1790
  height_m: 8.0
  start_utc: "2024-06-24T09:00:00Z"
  gnss_time_offset_s: 0.12
  clock_drift_ppm: 2.0
trajectory:
  style: vehicle
  speed_min_mps: 8.0
  speed_max_mps: 12.0
  height_m: 1.9
  static_start_s: 3.0
  accel_time_s: 6.0
  corner_blend_m: 12.0
lidar:
  pattern: spinning
  max_range_m: 120
gnss:
  rate_hz: 10
extrinsics:
  imu_T_lidar: [[1, 0, 0, 0.0], [0, 1, 0, 0.0], [0, 0, 1, 0.25], [0, 0, 0, 1]]
  imu_T_camera: [[0, 0, 1, 0.8], [-1, 0, 0, 0.0], [0, -1, 0, -0.1], [0, 0, 0, 1]]
  lever_arm: [-0.5, 0.0, 0.45]
