# Estimator preset for handheld rigs that walk indoors and out (merge into your livgo.yaml, or
# pass the keys with --set). Walking through a building, the GNSS is gone and a plain corridor
# holds the LiDAR in every direction but its own axis, so the pose dead-reckons along it and
# lays its map down where it thinks it is; the first fixes outside have to move both.
gnss:
  # Position directions with less LiDAR information than this (m^-2; the degeneracy
  # threshold) give the map offset the position's error every frame, so a fix after the
  # corridor moves the pose and the map it laid together.
  map_offset_follow_information: 2000
# The outputs after the georeference are the run smoothed backwards (Rauch-Tung-Striebel):
# the correction the fixes after a corridor bring reaches the poses inside it. Simulated
# campus walk (40 s corridor), with the line above: ATE 0.43 -> 0.14 m (seed 1), 0.54 -> 0.09 m
# (seed 2); ENU 0.73 -> 0.89 m and 1.79 -> 1.72 m (the final E_T_G's height moves with the
# trajectory). Open field: 0.40 / 0.150 -> 0.39 / 0.151 m.
smoother:
  enable: true
