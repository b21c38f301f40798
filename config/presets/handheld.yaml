# Estimator preset for handheld rigs that walk indoors and out (merge into your livgo.yaml, or
# pass the keys with --set). Walking through a building, the GNSS is gone and a plain corridor
# holds the LiDAR in every direction but its own axis, so the pose dead-reckons along it and
# lays its map down where it thinks it is; the first fixes outside have to move both.
gnss:
  # Position directions with less LiDAR information than this (m^-2; the degeneracy
  # threshold) give the map offset the position's error every frame, so a fix after the
  # corridor moves the pose and the map it laid together.
  map_offset_follow_information: 2000
  # Once georeferenced, pose directions with less LiDAR information than this are left to the
  # IMU, the GNSS and the smoother (the LIO alone keeps lidar_update.min_information, 2500 below):
  # a corridor's axis at 1000-2000 m^-2 had the filter sure, to centimetres, of a pose 2-3 m
  # off, and the fixes after the corridor were gated. Campus seeds 1 / 2 / 3 (ENU / ATE m),
  # with the other two settings here: 0.89 / 0.136, 1.72 / 0.092, 2.06 / 0.74 without this;
  # 0.92 / 0.050, 1.72 / 0.075, 1.50 / 0.165 at 5000 (2000: ATE 0.038, 0.117, 0.361).
  lidar_min_information: 5000
# In the LIO (before the georeference), position directions with less LiDAR information than
# this are dropped (the default is 1000 m^-2), and along them the update is a Schmidt update:
# it leaves the position, the velocity and the accelerometer bias along the dropped direction
# as the IMU carries them (esikf/iterated_update.hpp, WeakMotionFreeze). In a plain corridor
# the walls' corrections otherwise reach the axis velocity through the prior's
# cross-covariances and add to the dead reckoning (README "The corridor against its entry
# state"). Simulated campus walk, LIO ATE median (range) in m: seeds 1-18 1.11 (0.25-3.05)
# against 1.30 (0.11-3.79); seeds 19-27, simulated after the choice, 0.60 (0.16-3.82) against
# 1.31 (0.13-5.27). Fused (dual rejection), median ENU / ATE m: seeds 1-18 0.40 / 0.071
# against 0.40 / 0.077; seeds 19-27 0.28 / 0.086 against 0.29 / 0.111.
lidar_update:
  min_information: 2500
  freeze_weak_motion: with_accel_bias
  # Until the rig has turned by 20 degrees about gravity, the LiDAR update leaves the
  # horizontal accelerometer bias to its prior (Schmidt states). A static start knows only the
  # sum of that bias and the gravity tilt, and so does a walk along one heading; without the
  # hold the young map's correlated errors made the filter sure of a bias still 20-30 mm/s^2
  # off, and the first turn split its correction wrongly (the north error before the
  # corridor). LIO ATE median (range) in m over campus seeds 1-27, with the settings here:
  # 0.54 (0.16-1.52) against 0.72 (0.27-3.20), better on 18 of 27; 5 / 10 / 45 degrees:
  # 0.40 / 0.52 / 0.60 (5 and 10 release within 0.6 s of 20 on this walk, so their spread is
  # the seeds' chaos). On seeds 28-36, simulated after the choice, no gain: 0.70 (0.15-4.57)
  # against 0.73 (0.17-3.21). Fused (dual rejection, seeds 1-18), median ENU / ATE 0.41 / 0.082
  # against 0.40 / 0.079 m.
  hold_accel_bias_until_turn_deg: 20
  # Once the recent frames' smoothed position information has fallen below the floor, the floor
  # is twice as high until it reaches 2 x 2500 again. In the corridor single frames at
  # 2700-3400 m^-2 among frames at 1000-1600 passed the plain floor and kicked the axis velocity
  # by 1-3 cm/s each (seed 4: three of them, 0.05 m/s within 3 s). Campus LIO over seeds 1-36:
  # median 0.49 m, mean 0.62, worst 1.48 against 0.61 / 0.77 / 4.57 without it (better on 19 of
  # 36; seeds 28-36: 0.67 against 0.70, worst 1.18 against 4.57); the corridor adds a median
  # 0.54 m (rms 0.82) to its entry's dead reckoning, against 0.68 (rms 1.52). At a factor of 3
  # the raised floor (7500) dropped the frames that would have pulled back a velocity error
  # taken at the first turn, and seed 23 diverged (81 m).
  weak_floor_hysteresis: 2
# A laid point inherits at most 5 cm of its pose's position sigma (the default inherits all of
# it, as FAST-LIVO2 does). After the corridor's dead reckoning that sigma is metres, and the map
# laid there gave almost no information once structure came back (seed 1 at the exit: lambda_min
# 100-2000 m^-2 for 5 s, 8000-50000 with the cap). LIO ATE median (range) in m, with the two
# settings above: seeds 1-18 0.76 (0.27-2.43) against 1.11; seeds 19-27 0.55 (0.28-3.20)
# against 0.60; better on 14 of 27. Seeds 1-18 at 0 / 2 / 10 / 20 cm: 1.23, 0.81, 0.89, 1.03.
voxel_map:
  laid_position_sigma_max_m: 0.05
# LIO (GNSS off): once the LiDAR has held no position along some direction for 15 s (a
# corridor, a tunnel: longer than the walk's 8-11 s under trees or past a single facade, after
# which the older map is seen again and holds the pose), the map laid along that direction
# follows the pose (a map-offset state), so the velocity the LiDAR sees again after the
# stretch corrects the stretch's drift; the smoother below then carries the correction back
# over the stretch. Simulated campus walk, LIO ATE over seeds 1-36 with the settings above:
# median 0.245 m (mean 0.355, worst 1.73), under 0.3 m on 20 of 36, against 0.494 (0.624,
# 1.48) and 6 of 36 without it; better on 26 of 36. The filter alone (trajectory_filter.tum)
# gains nothing (median 0.468): its first scans after the corridor overshoot the velocity.
lio_map_offset:
  enable: true
# The outputs after the georeference are the run smoothed backwards (Rauch-Tung-Striebel):
# the correction the fixes after a corridor bring reaches the poses inside it. Simulated
# campus walk (40 s corridor), with the tie above (before the floor): ATE 0.43 -> 0.14 m
# (seed 1), 0.54 -> 0.09 m (seed 2); ENU 0.73 -> 0.89 m and 1.79 -> 1.72 m (the final E_T_G's
# height moves with the trajectory). Open field: 0.40 / 0.150 -> 0.39 / 0.151 m.
smoother:
  enable: true
