# Estimator preset for ground vehicles (merge into your livgo.yaml, or pass the keys with
# --set).
#
# The run is smoothed backwards once it is georeferenced (Rauch-Tung-Striebel over every LiDAR
# frame and GNSS epoch, esikf/rts_smoother.hpp; livgo map only, memory about 430 MB per hour at
# 10 Hz LiDAR + 10 Hz GNSS). With the fusion's 1 s code correlation the forward filter's height
# follows the GNSS's slow vertical errors on a street where the LiDAR's is flat; the backward
# pass gives every pose the whole run's GNSS. Simulated urban drive (300 s), ENU / ATE m:
# seed 1 0.361 / 0.219 -> 0.328 / 0.141, seed 2 0.555 / 0.374 -> 0.310 / 0.169 (LIO alone:
# 0.112, 0.239); with the bootstrap span's scale error since (README "GNSS fusion", step 4)
# 0.311 / 0.112 and 0.274 / 0.074. With the old 30 s correlation it had measured worse (0.64 /
# 0.108 -> 0.675 / 0.129). Not for flights: the simulated UAV went 0.324 / 0.195 -> 0.330 /
# 0.292.
smoother:
  enable: true

# The fusion's Doppler rows off (the Doppler still times the GNSS against the odometry and
# feeds the GNSS-only filter of the bootstrap and the alignment). On the simulated drive they
# cost accuracy, in the shape and the absolute alike, ENU / ATE m with -> without: seed 1
# 0.287 / 0.124 -> 0.219 / 0.073 (LIO alone 0.112); the session before 0.311 / 0.112 ->
# 0.280 / 0.081, seed 2 0.274 / 0.074 -> 0.255 / 0.069. A car's odometry holds its velocity on
# a street, so the rows add little. What they add wrong is not found: not the Doppler
# velocities' steady 1.5-3.8 mm/s north (the iono-free rows, gnss.doppler_iono_free, remove it:
# 0.266 / 0.102 with them, still behind), nor the conditioning on the first fix or E_R_G's yaw
# (README "GNSS fusion"). Not for the other platforms as they stand: the handheld campus walk
# went 0.325 / 0.034 -> 0.338 / 0.092 without them (open 0.156 / 0.103 -> 0.142 / 0.100, UAV
# 0.324 / 0.195 -> 0.320 / 0.176).
gnss:
  use_doppler: false
