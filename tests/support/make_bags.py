#!/usr/bin/python3
"""ROS 1 bags written by ROS's own Python rosbag (Debian's python3-rosbag), for the importer's
tests: a tilting laser looking at a wall as a PR2 records it (continuous up-and-down tilt,
AMCL poses), and bags that are wrong in one way each.

Usage: make_bags.py KIND OUT.bag
  wall               LaserScan lines at a wall 3 m ahead (x = 3 in the base frame), the tilt
                     going up then down (two sweeps) at each of two scan poses; /amcl_pose;
                     one raw bgr8 image of 4 x 3 pixels per scan pose with its CameraInfo
  wrong_size_image   the wall, its image 4 x 3 but its CameraInfo 640 x 480
  cloud_without_x    a PointCloud2 whose fields are a, y, z
  no_tf              a PointCloud2 and no /tf at all
  no_mount_frame     tf without the laser mount frame
  string_on_cloud    a std_msgs/String on the cloud topic
  bad_quaternion     a tf transform whose quaternion has length 2
"""
import math
import struct
import sys

import rosbag
import rospy
from geometry_msgs.msg import PoseWithCovarianceStamped, TransformStamped
from sensor_msgs.msg import CameraInfo, Image, LaserScan, PointCloud2, PointField
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage

T0 = 1300000000.0
MOUNT = (0.1, 0.0, 1.2)
WALL_X = 3.0


def transform(t, parent, child, xyz, quaternion):
    m = TransformStamped()
    m.header.stamp = rospy.Time.from_sec(t)
    m.header.frame_id = parent
    m.child_frame_id = child
    m.transform.translation.x, m.transform.translation.y, m.transform.translation.z = xyz
    (m.transform.rotation.x, m.transform.rotation.y, m.transform.rotation.z, m.transform.rotation.w) = quaternion
    return TFMessage(transforms=[m])


def yaw_quaternion(yaw):
    return (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


def pitch_quaternion(pitch):
    return (0.0, math.sin(pitch / 2), 0.0, math.cos(pitch / 2))


def cloud(t, fields=("x", "y", "z")):
    m = PointCloud2()
    m.header.stamp = rospy.Time.from_sec(t)
    m.header.frame_id = "base_link"
    m.height, m.width = 1, 2
    m.fields = [PointField(name=n, offset=4 * i, datatype=PointField.FLOAT32, count=1) for i, n in enumerate(fields)]
    m.point_step, m.row_step = 12, 24
    m.data = struct.pack("<6f", 1, 0, 0, 0, 1, 0)
    m.is_dense = True
    return m


def static_frames(bag, with_mount=True):
    if with_mount:
        bag.write("/tf_static", transform(T0, "base_link", "laser_tilt_mount_link", MOUNT, (0, 0, 0, 1)), rospy.Time.from_sec(T0))


def image(bag, t, info_size=(4, 3)):
    picture = Image()
    picture.header.stamp = rospy.Time.from_sec(t)
    picture.header.frame_id = "high_def_optical_frame"
    picture.height, picture.width, picture.encoding, picture.step = 3, 4, "bgr8", 12
    # Pixel (u, v) is blue u * 10, green v * 20, red 200: bgr8 order in the message.
    picture.data = bytes(c for v in range(3) for u in range(4) for c in (u * 10, v * 20, 200))
    bag.write("/prosilica/image_rect_color", picture, picture.header.stamp)
    info = CameraInfo()
    info.header = picture.header
    info.width, info.height = info_size
    info.K = [2.0, 0, 1.5, 0, 2.0, 1.0, 0, 0, 1]
    info.P = [2.0, 0, 1.5, 0, 0, 2.0, 1.0, 0, 0, 0, 1, 0]
    bag.write("/prosilica/camera_info", info, info.header.stamp)


def wall(bag, info_size=(4, 3)):
    static_frames(bag)
    bag.write("/tf_static", transform(T0, "base_link", "high_def_optical_frame", (0, 0, 1.3), (-0.5, 0.5, -0.5, 0.5)), rospy.Time.from_sec(T0))
    beams, angle_min, increment = 181, -math.pi / 2, math.pi / 180
    poses = [(0.0, 0.0, 0.0), (0.5, 0.2, 0.1)]  # x, y, yaw of the base in odom; the wall moves with it
    for s, (x, y, yaw) in enumerate(poses):
        start = T0 + 100 * s
        for t in (start, start + 20):
            bag.write("/tf", transform(t, "odom_combined", "base_link", (x, y, 0), yaw_quaternion(yaw)), rospy.Time.from_sec(t))
        amcl = PoseWithCovarianceStamped()
        amcl.header.stamp = rospy.Time.from_sec(start - 1)
        amcl.header.frame_id = "map"
        amcl.pose.pose.position.x, amcl.pose.pose.position.y = 10 + x, 20 + y
        q = yaw_quaternion(yaw + 0.5)
        (amcl.pose.pose.orientation.x, amcl.pose.pose.orientation.y, amcl.pose.pose.orientation.z, amcl.pose.pose.orientation.w) = q
        bag.write("/amcl_pose", amcl, amcl.header.stamp)
        # Tilt from -30 up to +30 degrees in 13 lines, then back down: two sweeps, no pause.
        tilts = [math.radians(-30 + 5 * i) for i in range(13)] + [math.radians(25 - 5 * i) for i in range(12)]
        for i, tilt in enumerate(tilts):
            t = start + 1 + 0.05 * i
            bag.write("/tf", transform(t, "laser_tilt_mount_link", "laser_tilt_link", (0, 0, 0), pitch_quaternion(-tilt)), rospy.Time.from_sec(t))
            line = LaserScan()
            line.header.stamp = rospy.Time.from_sec(t)
            line.header.frame_id = "laser_tilt_link"
            line.angle_min, line.angle_increment = angle_min, increment
            line.angle_max = angle_min + increment * (beams - 1)
            line.range_min, line.range_max = 0.1, 30.0
            ranges = []
            for b in range(beams):
                a = angle_min + increment * b
                # The beam in the base frame: the planar fan pitched up by tilt about y.
                dx = math.cos(tilt) * math.cos(a)
                ranges.append((WALL_X - MOUNT[0]) / dx if dx > 0.2 else float("nan"))
            line.ranges = ranges
            bag.write("/tilt_scan", line, line.header.stamp)
        image(bag, start + 5, info_size)


def main():
    kind, out = sys.argv[1], sys.argv[2]
    # wall_lz4, wall_bz2: the same bag with its chunks compressed (the hostile tests corrupt them)
    compression = kind[5:] if kind in ("wall_lz4", "wall_bz2") else "none"
    with rosbag.Bag(out, "w", compression=compression) as bag:
        if kind in ("wall", "wall_lz4", "wall_bz2"):
            wall(bag)
        elif kind == "wrong_size_image":
            wall(bag, info_size=(640, 480))
        elif kind in ("cloud_without_x", "no_tf", "no_mount_frame", "string_on_cloud", "bad_quaternion"):
            static_frames(bag, with_mount=kind != "no_mount_frame")
            if kind != "no_tf":
                q = (0, 0, 0, 2) if kind == "bad_quaternion" else (0, 0, 0, 1)
                bag.write("/tf", transform(T0, "odom_combined", "base_link", (0, 0, 0), q), rospy.Time.from_sec(T0))
            if kind == "string_on_cloud":
                bag.write("/tilt_scanner_cloud", String(data="not a cloud"), rospy.Time.from_sec(T0))
            else:
                fields = ("a", "y", "z") if kind == "cloud_without_x" else ("x", "y", "z")
                bag.write("/tilt_scanner_cloud", cloud(T0, fields), rospy.Time.from_sec(T0))
        else:
            sys.exit("unknown kind " + kind)


if __name__ == "__main__":
    main()
