#!/usr/bin/env python3
"""Writes a ROS1 bag of sensor_msgs with Debian's python3-rosbag and python3-sensor-msgs, as
other tools would: Imu, PointCloud2 (Velodyne layout: float32 x y z intensity, uint16 ring,
float32 time), Image (rgb8 with padded rows) and CompressedImage (PNG, encoded here with zlib).
The values are the ones python_bag_test.cpp expects back.

Usage: write_python_sensor_bag.py OUT.bag
"""

import struct
import sys
import zlib

import genpy
import rosbag
from sensor_msgs.msg import CompressedImage, Image, Imu, PointCloud2, PointField


def png_rgb(width, height, rows):
    """A PNG of 8-bit RGB rows (each a bytes of width*3)."""
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    raw = b"".join(b"\x00" + r for r in rows)  # filter type 0 per row
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def main(argv):
    out = argv[1]
    stamp = genpy.Time(1719217200, 250000000)
    with rosbag.Bag(out, "w") as bag:
        for k in range(3):
            imu = Imu()
            imu.header.stamp = stamp + genpy.Duration(0, 5000000 * k)
            imu.angular_velocity.x, imu.angular_velocity.y, imu.angular_velocity.z = 0.01 * (k + 1), 0.02, -0.03
            imu.linear_acceleration.x, imu.linear_acceleration.y, imu.linear_acceleration.z = 0.1, -0.2, 9.81
            imu.orientation.w = 1.0
            bag.write("/imu", imu, imu.header.stamp)

        cloud = PointCloud2()
        cloud.header.stamp = stamp
        cloud.header.frame_id = "velodyne"
        cloud.height, cloud.width = 1, 3
        layout = [("x", 0, PointField.FLOAT32), ("y", 4, PointField.FLOAT32), ("z", 8, PointField.FLOAT32),
                  ("intensity", 12, PointField.FLOAT32), ("ring", 16, PointField.UINT16),
                  ("time", 18, PointField.FLOAT32)]
        cloud.fields = [PointField(name=n, offset=o, datatype=t, count=1) for n, o, t in layout]
        cloud.is_bigendian = False
        cloud.point_step = 22
        cloud.row_step = cloud.point_step * cloud.width
        points = [(1.5, 0.5, -0.125, 10.0, 0, 0.0), (-2.25, 0.5, -0.125, 20.0, 1, 0.05),
                  (3.0, 0.5, -0.125, 30.0, 15, 0.0999)]
        cloud.data = b"".join(struct.pack("<ffffHf", *p) for p in points)
        cloud.is_dense = True
        bag.write("/velodyne_points", cloud, stamp)

        image = Image()
        image.header.stamp = stamp + genpy.Duration(0, 10000000)
        image.height, image.width = 2, 2
        image.encoding = "rgb8"
        image.step = 8  # 6 bytes of pixels + 2 of padding per row
        image.data = bytes([1, 2, 3, 4, 5, 6, 0xEE, 0xEE, 7, 8, 9, 10, 11, 12, 0xEE, 0xEE])
        bag.write("/camera/image_raw", image, image.header.stamp)

        compressed = CompressedImage()
        compressed.header.stamp = stamp + genpy.Duration(0, 20000000)
        compressed.format = "rgb8; png compressed bgr8"
        compressed.data = png_rgb(3, 2, [bytes([255, 0, 0, 0, 255, 0, 0, 0, 255]), bytes([10, 20, 30] * 3)])
        bag.write("/camera/image_raw/compressed", compressed, compressed.header.stamp)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
