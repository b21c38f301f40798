# An open flat field, ground only, walked at 2 m/s: LiDAR constrains height, roll and pitch
# but not x, y or yaw, so without GNSS the horizontal position drifts. Open sky.
scenario:
  world: open
  duration_s: 120
  seed: 4
  latitude_deg: 31.0300
  longitude_deg: 121.4500
  height_m: 5.0
  start_utc: "2024-06-24T11:00:00Z"
  gnss_time_offset_s: 0.12
  clock_drift_ppm: 2.0
trajectory:
  style: handheld
  speed_min_mps: 1.8
  speed_max_mps: 2.2
  height_m: 1.3
  static_start_s: 3.0
  corner_blend_m: 8.0
lidar:
  pattern: livox_avia
  max_range_m: 200
gnss:
  rate_hz: 10
extrinsics:
  # the Avia pitched 20 deg down so the ground fills more of its view
  imu_T_lidar: [[0.9396926, 0, 0.3420201, 0.04165], [0, 1, 0, 0.02326], [-0.3420201, 0, 0.9396926, -0.0284], [0, 0, 0, 1]]
  imu_T_camera: [[0, 0, 1, 0.06], [-1, 0, 0, -0.03], [0, -1, 0, 0.02], [0, 0, 0, 1]]
  lever_arm: [0.10, 0.05, 0.35]
