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
# 0.311 / 0.112 and 0.274 / 0.074. With the old 30 s correlation it had measured worse (0.64 / 0.108 -> 0.675 /
# 0.129). Not for flights: the simulated UAV went 0.324 / 0.195 -> 0.330 / 0.292.
smoother:
  enable: true
