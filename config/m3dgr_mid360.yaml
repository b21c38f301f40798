# M3DGR (SJTU-ViSYS/M3DGR), Livox Mid-360 as the LiDAR-inertial pair (its built-in IMU), with
# the same RealSense camera and u-blox F9P as m3dgr_avia.yaml. The reader takes whichever Livox
# CustomMsg (livox_ros_driver or livox_ros_driver2) the bag holds on the LiDAR topic.
#   imu_T_lidar   baseline_systems/Fast_LIO2_M3DGR/.../config/mid360.yaml (extrinsic_T/R)
#   blind_m       0.5 m, as that configuration
# M3DGR's baselines give the camera extrinsic only against the Avia IMU: imu_T_camera here is
# identity and must be calibrated (or chained through the Avia) before the camera is fused.
# Camera intrinsics as in m3dgr_avia.yaml.
rig:
  topics:
    imu: /livox/mid360/imu
    lidar: /livox/mid360/lidar
    lidar_type: livox
    camera: /camera/color/image_raw/compressed
    gnss_meas: /ublox_driver/range_meas
    gnss_ephem: /ublox_driver/ephem
    gnss_glo_ephem: /ublox_driver/glo_ephem
    gnss_iono: /ublox_driver/iono_params
    gnss_fix: /ublox_driver/receiver_lla
  time:
    bag_to_gps_s: 18
    gnss_header_clock: gps  # ublox_driver stamps receiver_lla and iono_params in GPS time
  imu:
    gyro_noise: 0.00024
    accel_noise: 0.002
    gyro_bias_walk: 1e-05
    accel_bias_walk: 0.0002
    accel_unit: auto
  lidar:
    imu_T_lidar:
      - [1, 0, 0, -0.011]
      - [0, 1, 0, -0.02329]
      - [0, 0, 1, 0.04412]
      - [0, 0, 0, 1]
    blind_m: 0.5
  camera:
    imu_T_camera:
      - [1, 0, 0, 0]
      - [0, 1, 0, 0]
      - [0, 0, 1, 0]
      - [0, 0, 0, 1]
    width: 640
    height: 480
    fx: 607.79772949218
    fy: 607.83526613281
    cx: 328.79772949218
    cy: 245.53321838378
    distortion: [0, 0, 0, 0]
  gnss:
    lever_arm_guess: [0, 0, 0]
# Estimator (LIO); the Mid-360 takes the Avia values (FAST-LIVO2 ships no Mid-360 file). VoxelMap and noise as FAST-LIVO2's Avia configuration (lio: voxel_size 0.5,
# max_layer 2, max_points_num 50, layer_init_num 5, min_eigen_value 0.0025 as planar threshold,
# dept_err 0.02 m, beam_err 0.05 deg; imu acc_cov 0.5, gyr_cov 0.3 per sample at 200 Hz, which
# as densities are ~25x and ~160x the datasheet values above). Not yet checked on M3DGR itself
# (no M3DGR sequence in ../shared/data): keep or change them once a real run says so.
propagation:
  gyro_noise_scale: 160
  accel_noise_scale: 25
voxel_map:
  voxel_size: 0.5
  max_layer: 2
  layer_min_points: [5, 5, 5, 5, 5]
  planar_threshold: 0.0025
  # FAST-LIVO2 uses one threshold for every octree layer; kept until a real M3DGR run says
  # otherwise (scaled by 0.25 per layer, the 0.125 m leaves would ask 1.25 cm of thickness
  # against 2 cm of range noise).
  planar_threshold_layer_scale: 1.0
  max_points_per_voxel: 50
lidar_update:
  range_sigma_m: 0.02
  bearing_sigma_rad: 0.00087
lidar:
  downsample_voxel_m: 0.4
  max_range_m: 150
gnss:
  enable: false
visual:
  enable: false
