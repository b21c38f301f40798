#!/usr/bin/env python3
"""Writes a ROS1 bag with Debian's python3-rosbag, as other tools would: Livox CustomMsg,
gnss_comm GnssMeasMsg and StampedFloat64Array, with message classes generated at run time by
genpy from the original .msg texts (tests/rosmsg/md5_check.py holds them). The values are the
ones python_bag_test.cpp expects back.

Usage: write_python_bag.py OUT.bag
"""

import os
import sys

import genpy
import genpy.dynamic
import rosbag

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "rosmsg"))
import md5_check  # noqa: E402


def message_class(name):
    classes = genpy.dynamic.generate_dynamic(name, md5_check.full_text(name))
    return classes[name]


def main(argv):
    out = argv[1]
    CustomMsg = message_class("livox_ros_driver/CustomMsg")
    CustomPoint = message_class("livox_ros_driver/CustomPoint")
    GnssMeasMsg = message_class("gnss_comm/GnssMeasMsg")
    GnssObsMsg = message_class("gnss_comm/GnssObsMsg")
    GnssTimeMsg = message_class("gnss_comm/GnssTimeMsg")
    Stamped = message_class("gnss_comm/StampedFloat64Array")

    stamp = genpy.Time(1719217200, 250000000)
    with rosbag.Bag(out, "w") as bag:
        scan = CustomMsg()
        scan.header.seq = 7
        scan.header.stamp = stamp
        scan.header.frame_id = "livox_frame"
        scan.timebase = stamp.to_nsec()
        scan.lidar_id = 0
        for offset, x, refl, tag, line in [(0, 1.5, 10, 0x10, 0), (1000, -2.25, 20, 0, 1),
                                           (99999999, 3.0, 30, 0, 5)]:
            p = CustomPoint()
            p.offset_time = offset
            p.x, p.y, p.z = x, 0.5, -0.125
            p.reflectivity, p.tag, p.line = refl, tag, line
            scan.points.append(p)
        scan.point_num = len(scan.points)
        bag.write("/livox/avia/lidar", scan, stamp)

        meas = GnssMeasMsg()
        obs = GnssObsMsg()
        obs.time = GnssTimeMsg(week=2320, tow=116418.25)
        obs.sat = 5
        obs.freqs = [1575.42e6]
        obs.CN0 = [45.0]
        obs.LLI = [1]
        obs.code = [1]
        obs.psr = [21234567.125]
        obs.psr_std = [0.32]
        obs.cp = [111589123.5]
        obs.cp_std = [0.004]
        obs.dopp = [-1234.5]
        obs.dopp_std = [0.016]
        obs.status = [0x07]
        meas.meas.append(obs)
        bag.write("/ublox_driver/range_meas", meas, stamp + genpy.Duration(0, 30000000))

        iono = Stamped()
        iono.header.stamp = stamp
        iono.data = [1.1e-8, 2.2e-8, -5.9e-8, -1.2e-7, 1.0e5, 1.2e5, -6.5e4, -3.9e5]
        bag.write("/ublox_driver/iono_params", iono, stamp)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
