#!/bin/sh
# `vsep replay` of bags written by python3-rosbag, not by vsep (ctest ros.scan_bag):
#  - the frames of data/scans/e_x_flight (16UC1 depth in mm, rgb8 colour 5 ms after it, the
#    camera posed by /tf) replay into the map `vsep integrate` builds from the same frames:
#    the same occupancy in every voxel;
#  - other encodings and a TF chain (bgr8, rgba8, 32FC1 big-endian, 16UC1 big-endian, world ->
#    base_link -> camera, lz4 and bz2 chunks, images without a frame id) give the same map byte
#    for byte, saliency labels included;
#  - broken bags (depth encoding, no camera info, no transforms, colour of another size,
#    cut short) fail with an error naming the topic (and stamp), and write nothing.
#   scan_bag.sh VSEP SOURCE_DIR WORK_DIR
set -eu
vsep=$1 src=$2 work=$3
data=$src/data/scans/e_x_flight
writer=$src/tests/ros/write_scan_bag.py
rm -rf "$work"
mkdir -p "$work"
cd "$work"
fail() { echo "FAIL: $*"; exit 1; }
replay() {  # bag out
  "$vsep" replay "$1" --out "$2" --bounds 0,0,0,6,5,2.5 --set map.resolution_m=0.2 \
    --set camera.sensor_range_m=5 --quiet > "$2.log" 2>&1
}

/usr/bin/python3 "$writer" "$data" base.bag --colour-delay 0.005
replay base.bag base || { cat base.log; fail "replay"; }
grep -E "^replayed|^map:" base.log
"$vsep" integrate "$data" --out integrate.vsepmap > integrate.log
"$vsep" map base/map.vsepmap --diff integrate.vsepmap --occupancy | tail -1
"$vsep" map base/map.vsepmap --diff integrate.vsepmap --occupancy > /dev/null ||
  fail "the replay's occupancy differs from vsep integrate's"

for v in "--colour bgr8 --depth 32FC1 --big-endian" "--big-endian --chain" "--depth 32FC1 --chain" \
  "--colour rgba8 --compression lz4 --no-image-frame" "--compression bz2"; do
  # shellcheck disable=SC2086
  /usr/bin/python3 "$writer" "$data" v.bag $v > /dev/null
  rm -rf v v.log
  replay v.bag v || { cat v.log; fail "replay ($v)"; }
  cmp base/map.vsepmap v/map.vsepmap || fail "($v) differs from the base bag's map"
  echo "   $v: the same map, byte for byte"
done

check_error() {  # bag, expected text
  rm -rf bad bad.log
  if replay "$1" bad; then fail "$1 was accepted"; fi
  grep -q "$2" bad.log || { cat bad.log; fail "$1: the error does not say '$2'"; }
  test ! -e bad || fail "$1: an output directory was written"
  test -z "$(ls | grep vsep-partial)" || fail "$1: a partial directory stayed"
  echo "   $1: $(tail -1 bad.log | cut -c1-150)"
}
for f in depth-encoding no-info no-tf colour-size; do
  /usr/bin/python3 "$writer" "$data" $f.bag --break $f > /dev/null
done
check_error depth-encoding.bag "/camera/depth/image_raw at stamp 1048.250000000 s: depth encoding 'rgb8'"
check_error no-info.bag "no sensor_msgs/CameraInfo messages on /camera/depth/camera_info"
check_error no-tf.bag "no pose of 'camera_optical_frame' in 'world'"
check_error colour-size.bag "/camera/color/image_raw at stamp .*160x90"
head -c 200000 base.bag > cut.bag
check_error cut.bag "rosbag reindex"
echo "PASS"
