#!/bin/sh
# The vsep_ros node for real (ctest ros.node): a ROS master on 127.0.0.1 started here, a
# simulated flight recorded by `vsep run --record-bag`, played into the node with
# `rosbag play`; the node must publish, within a bounded time, a path (and its trajectory,
# saliency images and the map) that is collision-free in the scene's ground truth
# (`vsep scene --check-path`). Everything started here is stopped here.
#   node_test.sh VSEP VSEP_ROS SOURCE_DIR WORK_DIR
set -eu
vsep=$1 vsep_ros=$2 src=$3 work=$4
scene=$src/data/scenes/arena.yaml
rm -rf "$work"
mkdir -p "$work"
cd "$work"
export ROS_HOME="$work/ros_home" ROS_LOG_DIR="$work/ros_log" ROS_IP=127.0.0.1 ROS_HOSTNAME=127.0.0.1
port=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI="http://127.0.0.1:$port"
pids=""
cleanup() {
  for p in $pids; do kill "$p" 2>/dev/null || true; done
  for p in $pids; do wait "$p" 2>/dev/null || true; done
}
trap cleanup EXIT INT TERM

echo "== a 40 s flight in $scene, recorded"
"$vsep" run --scene "$scene" --duration 40 --quiet --out run --record-bag flight.bag > run.log 2>&1
bounds=$(/usr/bin/python3 -c '
import json, rosbag
with rosbag.Bag("flight.bag") as b:
    for _, m, _ in b.read_messages(topics=["/vsep/mission"]):
        j = json.loads(m.data); print(",".join("%.17g" % v for v in j["bounds"]["min"] + j["bounds"]["max"])); break')
echo "   bounds $bounds"

echo "== roscore on 127.0.0.1:$port"
roscore -p "$port" > roscore.log 2>&1 &
pids="$pids $!"
i=0
until rostopic list > /dev/null 2>&1; do
  i=$((i + 1))
  if [ $i -gt 60 ]; then echo "FAIL: no master after 30 s"; cat roscore.log; exit 1; fi
  sleep 0.5
done

echo "== vsep_ros"
"$vsep_ros" --bounds "$bounds" --config run/config.yaml --replan-period 2 --threads 2 > node.log 2>&1 &
node=$!
pids="$pids $node"
/usr/bin/python3 "$src/tests/ros/node_listener.py" path.csv 90 > listener.log 2>&1 &
listener=$!
pids="$pids $listener"
sleep 2  # the subscriptions connect
echo "== rosbag play (4x)"
rosbag play -q -r 4 flight.bag --topics /camera/depth/image_raw /camera/color/image_raw \
  /camera/depth/camera_info /tf /tf_static > play.log 2>&1 || { echo "FAIL: rosbag play"; cat play.log; exit 1; }
if ! wait "$listener"; then
  echo "FAIL: the node did not publish in time"; cat listener.log; echo "-- node.log"; cat node.log; exit 1
fi
cat listener.log | tail -3
grep -q "plan at" node.log || { echo "FAIL: no plan in node.log"; cat node.log; exit 1; }
kill -0 "$node" || { echo "FAIL: the node died"; cat node.log; exit 1; }
echo "== the path against the scene"
"$vsep" scene "$scene" --check-path path.csv
echo "PASS"
