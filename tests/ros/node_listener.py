#!/usr/bin/python3
"""Listens to the vsep_ros node for the node test: waits for a path on /vsep/path with at
least two waypoints, a /vsep/trajectory with as many points, a /vsep/saliency image and a
/vsep/map with occupied voxels, then writes the path as OUT.csv (x,y,z) and exits 0; exits 1
after TIMEOUT seconds without them (saying which are missing).

  node_listener.py OUT.csv TIMEOUT
"""
import sys
import time

import rospy
from nav_msgs.msg import Path
from sensor_msgs.msg import Image
from std_msgs.msg import String
from trajectory_msgs.msg import MultiDOFJointTrajectory
from visualization_msgs.msg import MarkerArray

got = {}


def main():
    out, timeout = sys.argv[1], float(sys.argv[2])
    rospy.init_node("vsep_node_test", anonymous=True, disable_signals=True)

    def path(m):
        if len(m.poses) >= 2 and "path" not in got:
            got["path"] = [(p.pose.position.x, p.pose.position.y, p.pose.position.z)
                           for p in m.poses]

    def trajectory(m):
        if len(m.points) >= 2:
            got["trajectory"] = len(m.points)

    def saliency(m):
        if m.encoding == "mono8" and m.width > 0:
            got["saliency"] = (m.width, m.height)

    def vmap(m):
        n = sum(len(k.points) for k in m.markers)
        if n > 0:
            got["map"] = n

    def status(m):
        print("status: " + m.data, flush=True)

    rospy.Subscriber("/vsep/path", Path, path)
    rospy.Subscriber("/vsep/trajectory", MultiDOFJointTrajectory, trajectory)
    rospy.Subscriber("/vsep/saliency", Image, saliency)
    rospy.Subscriber("/vsep/map", MarkerArray, vmap)
    rospy.Subscriber("/vsep/status", String, status)
    print("listening", flush=True)
    t0 = time.time()
    need = ["path", "trajectory", "saliency", "map"]
    while time.time() - t0 < timeout:
        if all(k in got for k in need):
            with open(out, "w") as f:
                f.write("x,y,z\n")
                for p in got["path"]:
                    f.write("%.6f,%.6f,%.6f\n" % p)
            print("received: path of %d waypoints, trajectory of %d points, saliency %dx%d, "
                  "map of %d voxels after %.1f s" % (len(got["path"]), got["trajectory"],
                  got["saliency"][0], got["saliency"][1], got["map"], time.time() - t0),
                  flush=True)
            return 0
        time.sleep(0.1)
    print("timed out after %.0f s; missing: %s" % (timeout, [k for k in need if k not in got]),
          flush=True)
    return 1


if __name__ == "__main__":
    sys.exit(main())
