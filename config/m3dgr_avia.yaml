# M3DGR (SJTU-ViSYS/M3DGR, the FAST-LIVGO paper's benchmark), Livox Avia as the LiDAR-inertial
# pair: ROS1 bags with livox_ros_driver/CustomMsg, the Avia's built-in IMU, the RealSense color
# camera (JPEG, compressed) and a u-blox F9P through ublox_driver (gnss_comm messages).
# Extrinsics and intrinsics as M3DGR's own baseline configurations give them:
#   imu_T_lidar   baseline_systems/Fast_LIO2_M3DGR/.../config/avia.yaml (extrinsic_T/R)
#   imu_T_camera  baseline_systems/Coco_LIC_M3DGR/.../config/m3dgr/avia_camera.yaml (camera to
#                 IMU), with the intrinsics of the same file (no distortion given)
#   blind_m       4 m, as M3DGR's FAST-LIO configuration uses for the Avia (the operator)
# The GNSS lever arm is left to the alignment (M3DGR publishes no antenna offset).
rig:
  topics:
    imu: /livox/avia/imu
    lidar: /livox/avia/lidar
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
      - [1, 0, 0, 0.04165]
      - [0, 1, 0, 0.02326]
      - [0, 0, 1, -0.0284]
      - [0, 0, 0, 1]
    blind_m: 4
  camera:
    imu_T_camera:
      - [0.0210767, -0.0038717, 0.9997703, -0.16154852509498596]
      - [-0.9993969, 0.0275209, 0.0211754, 0.0119510218501091]
      - [-0.0275965, -0.9996137, -0.0032894, 0.09044823050498962]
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
# Estimator (LIO). VoxelMap and noise as FAST-LIVO2's Avia configuration (lio: voxel_size 0.5,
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
