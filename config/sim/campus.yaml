# Handheld walk around a campus: buildings round an open square, a path under trees, and a
# 60 m indoor corridor (about 130-170 s into the walk) where GNSS is lost, the walls are
# textureless and LiDAR is degenerate along the corridor. Livox Avia + camera + u-blox F9P,
# like the paper's handheld indoor-outdoor sequences. Copy this file and edit it; every key
# is optional (`livgo simulate --scenario campus --print-config` shows them all).
scenario:
  world: campus
  duration_s: 180
  seed: 1
  latitude_deg: 31.0256
  longitude_deg: 121.4420
  height_m: 12.0
  start_utc: "2024-06-24T08:20:00Z"
  gnss_time_offset_s: 0.12     # GNSS clock minus recorder clock: what DTW must recover
  clock_drift_ppm: 2.0
  # [start_s, end_s, level]: a passing shade, then a low-light stretch (dusk indoors)
  illumination: [45, 60, 0.5, 70, 95, 0.12]
trajectory:
  style: handheld
  speed_min_mps: 1.2
  speed_max_mps: 1.8
  height_m: 1.3
  static_start_s: 3.0
  corner_blend_m: 4.0
lidar:
  pattern: livox_avia
  max_range_m: 200
camera:
  rate_hz: 10
gnss:
  rate_hz: 10
extrinsics:
  imu_T_lidar: [[1, 0, 0, 0.04165], [0, 1, 0, 0.02326], [0, 0, 1, -0.0284], [0, 0, 0, 1]]
  imu_T_camera: [[0, 0, 1, 0.06], [-1, 0, 0, -0.03], [0, -1, 0, 0.02], [0, 0, 0, 1]]
  lever_arm: [0.10, 0.05, 0.35]
