#!/usr/bin/python3
"""Writes the frames of a vsep scan dataset (data/scans/*) as a ROS 1 bag with python3-rosbag,
in the conventions `vsep replay` reads (README, "Use it on your robot"): the test of
`vsep replay` against `vsep integrate` on the same frames, with a writer that is not vsep's.

  write_scan_bag.py DATASET OUT.bag [--colour rgb8|bgr8|mono8|rgba8] [--depth 16UC1|32FC1]
                    [--big-endian] [--colour-delay S] [--chain] [--compression none|bz2|lz4]
                    [--no-image-frame] [--break WHAT]

--colour-delay stamps the colour images S seconds after their depth images (pairing within
the replay's tolerance). --chain poses the camera through world -> base_link (/tf) ->
camera_optical_frame (/tf_static, identity) instead of world -> camera_optical_frame.
--break writes a faulty bag for the error tests: depth-encoding (rgb8 on the depth topic),
no-info (no camera info), no-tf (no transforms), colour-size (colour half the size).
"""
import argparse
import os
import sys

import numpy as np
import rosbag
import rospy
import yaml
from geometry_msgs.msg import TransformStamped
from PIL import Image as PilImage
from sensor_msgs.msg import CameraInfo, Image
from tf2_msgs.msg import TFMessage


def quaternion(R):
    """(x, y, z, w) of a rotation matrix (Shepperd's method, the largest pivot)."""
    t = R[0, 0] + R[1, 1] + R[2, 2]
    if t > max(R[0, 0], R[1, 1], R[2, 2]):
        s = 2.0 * np.sqrt(1.0 + t)
        return ((R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, s / 4)
    i = int(np.argmax([R[0, 0], R[1, 1], R[2, 2]]))
    j, k = (i + 1) % 3, (i + 2) % 3
    s = 2.0 * np.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
    q = [0.0, 0.0, 0.0]
    q[i] = s / 4
    q[j] = (R[j, i] + R[i, j]) / s
    q[k] = (R[k, i] + R[i, k]) / s
    return (q[0], q[1], q[2], (R[k, j] - R[j, k]) / s)


def image(stamp, frame, arr, encoding, big_endian=False):
    m = Image()
    m.header.stamp = stamp
    m.header.frame_id = frame
    m.height, m.width = arr.shape[0], arr.shape[1]
    m.encoding = encoding
    m.is_bigendian = 1 if big_endian else 0
    data = arr.astype(arr.dtype.newbyteorder(">" if big_endian else "<")).tobytes()
    m.step = len(data) // m.height
    m.data = data
    return m


def transform(stamp, parent, child, t, q):
    ts = TransformStamped()
    ts.header.stamp = stamp
    ts.header.frame_id = parent
    ts.child_frame_id = child
    ts.transform.translation.x, ts.transform.translation.y, ts.transform.translation.z = t
    (ts.transform.rotation.x, ts.transform.rotation.y, ts.transform.rotation.z,
     ts.transform.rotation.w) = q
    return ts


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dataset")
    ap.add_argument("out")
    ap.add_argument("--colour", default="rgb8", choices=["rgb8", "bgr8", "mono8", "rgba8"])
    ap.add_argument("--depth", default="16UC1", choices=["16UC1", "32FC1"])
    ap.add_argument("--big-endian", action="store_true")
    ap.add_argument("--colour-delay", type=float, default=0.0)
    ap.add_argument("--chain", action="store_true")
    ap.add_argument("--compression", default="none", choices=["none", "bz2", "lz4"])
    ap.add_argument("--no-image-frame", action="store_true",
                    help="leave the images' header.frame_id empty (the camera info has it)")
    ap.add_argument("--break", dest="fault", default="",
                    choices=["", "depth-encoding", "no-info", "no-tf", "colour-size"])
    a = ap.parse_args()
    with open(os.path.join(a.dataset, "scans.yaml")) as f:
        d = yaml.safe_load(f)
    K = d["intrinsics"]
    scale = float(d.get("depth_scale_m", 0.001))
    cam = "camera_optical_frame"
    offset = 1000.0  # ROS 1 stamps are > 0; any epoch works
    img_frame = "" if a.no_image_frame else cam
    with rosbag.Bag(a.out, "w", compression=a.compression) as bag:
        if a.chain and a.fault != "no-tf":
            st = rospy.Time.from_sec(offset)
            bag.write("/tf_static", TFMessage([transform(st, "base_link", cam, (0, 0, 0),
                                                         (0, 0, 0, 1))]), st)
        for s in d["scans"]:
            t = rospy.Time.from_sec(offset + float(s["stamp_s"]))
            tc = rospy.Time.from_sec(offset + float(s["stamp_s"]) + a.colour_delay)
            T = np.array(s["T_W_C"], dtype=float)
            if a.fault != "no-tf":
                child = "base_link" if a.chain else cam
                bag.write("/tf", TFMessage([transform(t, "world", child, T[:3, 3],
                                                      quaternion(T[:3, :3]))]), t)
            mm = np.array(PilImage.open(os.path.join(a.dataset, s["depth"]))).astype(np.uint16)
            if a.fault == "depth-encoding":
                depth = image(t, cam, np.zeros(mm.shape + (3,), np.uint8), "rgb8")
            elif a.depth == "16UC1":
                depth = image(t, img_frame, mm, "16UC1", a.big_endian)
            else:  # what vsep integrate makes of the PNG: float32(mm * scale)
                metres = (mm.astype(np.float32) * np.float32(scale)).astype(np.float32)
                depth = image(t, img_frame, metres, "32FC1", a.big_endian)
            bag.write("/camera/depth/image_raw", depth, t)
            rgb = np.array(PilImage.open(os.path.join(a.dataset, s["colour"])).convert("RGB"))
            if a.fault == "colour-size":
                rgb = rgb[::2, ::2].copy()
            if a.colour == "rgba8":
                rgba = np.concatenate([rgb, np.full(rgb.shape[:2] + (1,), 255, np.uint8)], axis=2)
                col = image(tc, img_frame, rgba, "rgba8")
            elif a.colour == "bgr8":
                col = image(tc, img_frame, rgb[:, :, ::-1].copy(), "bgr8")
            elif a.colour == "mono8":
                col = image(tc, img_frame, rgb[:, :, 1].copy(), "mono8")
            else:
                col = image(tc, img_frame, rgb, "rgb8")
            bag.write("/camera/color/image_raw", col, tc)
            if a.fault != "no-info":
                ci = CameraInfo()
                ci.header.stamp = t
                ci.header.frame_id = cam
                ci.width, ci.height = int(K["width"]), int(K["height"])
                ci.distortion_model = "plumb_bob"
                ci.D = [0.0] * 5
                ci.K = [K["fx"], 0, K["cx"], 0, K["fy"], K["cy"], 0, 0, 1]
                ci.R = [1, 0, 0, 0, 1, 0, 0, 0, 1]
                ci.P = [K["fx"], 0, K["cx"], 0, 0, K["fy"], K["cy"], 0, 0, 0, 1, 0]
                bag.write("/camera/depth/camera_info", ci, t)
    print("wrote %s: %d frames" % (a.out, len(d["scans"])))


if __name__ == "__main__":
    sys.exit(main())
