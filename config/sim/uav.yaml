# A fixed-wing UAV at 20 m/s, 75 m above gentle terrain with sparse buildings and trees,
# flying a racetrack of 1.6 km legs with banked turns under open sky, like the paper's UAV
# sequences. The Avia looks forward-down at 60 degrees, the camera straight down.
scenario:
  world: uav
  duration_s: 300
  seed: 3
  latitude_deg: 30.5280
  longitude_deg: 114.3560
  height_m: 30.0
  start_utc: "2024-06-24T10:00:00Z"
  gnss_time_offset_s: 0.12
  clock_drift_ppm: 2.0
trajectory:
  style: fixed_wing
  speed_min_mps: 19.0
  speed_max_mps: 21.0
  height_m: 75.0
  follow_z: false
  static_start_s: 0.0
  accel_time_s: 8.0
  corner_blend_m: 120.0
lidar:
  pattern: livox_avia
  max_range_m: 300
camera:
  max_range_m: 400
gnss:
  rate_hz: 10
extrinsics:
  # LiDAR x axis pitched 60 deg down: Ry(+60 deg) in a forward-left-up body frame
  imu_T_lidar: [[0.5, 0, 0.8660254, 0.05], [0, 1, 0, 0.0], [-0.8660254, 0, 0.5, -0.05], [0, 0, 0, 1]]
  imu_T_camera: [[0, -1, 0, 0.0], [-1, 0, 0, 0.0], [0, 0, -1, -0.08], [0, 0, 0, 1]]
  lever_arm: [0.0, 0.0, 0.25]
