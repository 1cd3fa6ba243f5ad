#!/usr/bin/env bash
# Every `vsep` subcommand that no other test runs, through the command line: its exit code, what
# it prints and what it writes; and bad arguments, which must exit non-zero with a message that
# names the problem and write nothing (issue 28). ctest cli.commands.
# Usage: cli_commands.sh VSEP_BINARY SOURCE_DIR WORK_DIR
set -euo pipefail
vsep=$1 src=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
cd "$work"
data=$src/data
checks=0

fail() { echo "FAIL: $*" >&2; exit 1; }
ok() { checks=$((checks + 1)); }
# expect_text FILE ERE: FILE has a line matching the extended regular expression.
expect_text() { grep -Eq -- "$2" "$1" || { cat "$1" >&2; fail "$1 has no line matching: $2"; }; ok; }
# png_size FILE: "WIDTHxHEIGHT BITDEPTH" from the PNG header.
png_size() {
  python3 -c 'import struct, sys
d = open(sys.argv[1], "rb").read(26)
assert d[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
w, h = struct.unpack(">II", d[16:24])
print(f"{w}x{h} {d[24]}")' "$1"
}
expect_png() { [ "$(png_size "$1")" = "$2" ] || fail "$1 is $(png_size "$1"), not $2"; ok; }
# refused NAME ERE CMD...: CMD, run in an empty directory of its own, exits non-zero, its
# stderr matches ERE, and the directory stays empty (nothing written, not even half).
refused() {
  local name=$1 pattern=$2 rc=0
  shift 2
  mkdir "r_$name"
  (cd "r_$name" && "$@" > "../$name.out" 2> "../$name.err") || rc=$?
  [ "$rc" -ne 0 ] || fail "$name: exited 0"
  [ "$rc" -lt 128 ] || { cat "$name.err" >&2; fail "$name: killed by a signal (exit $rc), not refused"; }
  # vsep's own refusal ("vsep: error: ...", "vsep: unknown command") or CLI11's ("... Run with
  # --help for more information."), not a sanitizer report.
  grep -Eq -- '^vsep: |Run with --help' "$name.err" || { cat "$name.err" >&2; fail "$name: no refusal message"; }
  ! grep -q 'Sanitizer' "$name.err" || { cat "$name.err" >&2; fail "$name: a sanitizer report"; }
  grep -Eq -- "$pattern" "$name.err" || { cat "$name.err" >&2; fail "$name: stderr does not say: $pattern"; }
  [ -z "$(ls -A "r_$name")" ] || fail "$name: wrote $(ls -A "r_$name")"
  ok
}

# vsep integrate: the demo scans into a map; its counts are those vsep map reads back.
"$vsep" integrate "$data/scans/room" --out room.vsepmap --threads 2 > integrate.txt
expect_text integrate.txt '^vsep integrate .*: 8 scans of 376x240, r = 0.2 m'
expect_text integrate.txt '\[8/8\] depth_007.png'
expect_text integrate.txt 'voxels in V\^E +18000: free 11668, occupied 863 '
expect_text integrate.txt '^wrote room.vsepmap'
"$vsep" integrate "$data/scans/room" --out room1.vsepmap --threads 1 > /dev/null
cmp -s room.vsepmap room1.vsepmap || fail "integrate on 1 and 2 threads wrote different maps"
ok
"$vsep" map room.vsepmap > map.txt
expect_text map.txt 'free +11668 '
expect_text map.txt 'occupied-normal +863 '

# vsep render: the camera's view, at a quarter of 1280 x 720 by default.
"$vsep" render "$data/scenes/e_x.yaml" -o ex --ids > render.txt
expect_text render.txt '^scene e_x: pose x 1 y 1 z 1 yaw 30 deg, 320 x 180 px'
expect_text render.txt 'painting\* [0-9]+'
expect_png ex_rgb.png "320x180 8"
expect_png ex_depth.png "320x180 16"
expect_png ex_ids.png "320x180 16"
"$vsep" render "$data/scenes/e_x.yaml" -o exf --pose 3,2.5,1.2,90 --scale 0.5 > render2.txt
expect_text render2.txt 'pose x 3 y 2.5 z 1.2 yaw 90 deg, 640 x 360 px'
expect_png exf_rgb.png "640x360 8"

# vsep scene: the summary and the top-down image.
"$vsep" scene "$data/scenes/e_x.yaml" -o ex_top.png > scene.txt
expect_text scene.txt '8 objects \(1 salient\)'
expect_text scene.txt '^ +7 \* painting +quad'
expect_text scene.txt 'start \[1.00, 1.00, 1.00\] yaw 30 deg, collision box free'
[ -s ex_top.png ] || fail "scene wrote no ex_top.png"
ok

# vsep saliency: fast and reference paths on the rendered view keep the same share.
"$vsep" saliency ex_rgb.png -o s_fast.png > sal_fast.txt
"$vsep" saliency ex_rgb.png -o s_ref.png --reference > sal_ref.txt
expect_text sal_fast.txt 'fast path at scale 0.25'
expect_text sal_ref.txt 'reference path at scale 0.25'
kept_fast=$(grep -Eo '[0-9.]+ % kept' sal_fast.txt | cut -d' ' -f1)
kept_ref=$(grep -Eo '[0-9.]+ % kept' sal_ref.txt | cut -d' ' -f1)
# The paths agree to a kept-pixel IoU of about 0.95: the shares within half a point.
python3 -c "import sys; sys.exit(abs($kept_fast - $kept_ref) > 0.5)" ||
  fail "kept share: fast $kept_fast %, reference $kept_ref %"
ok
expect_png s_fast.png "320x180 8"
"$vsep" saliency ex_rgb.png -o s_overlay.png --overlay > /dev/null
expect_png s_overlay.png "320x180 8"

# vsep compare --backend list: each line of missions.txt runs as it stands in sh, whatever the
# paths hold (here a space and a quote, in the scene's path and in --out).
odd="$work/odd dir's"
mkdir -p "$odd"
cp "$data/scenes/e_x.yaml" "$odd/e x.yaml"
"$vsep" compare --scenes "$odd/e x.yaml" --planners nbvp --seeds 1 --set mission.endurance_s=5 \
  --backend list --out "$odd/cmp" > list.txt
[ "$(wc -l < "$odd/cmp/missions.txt")" -eq 1 ] || fail "missions.txt: not one line"
ok
sh -c "$(head -n 1 "$odd/cmp/missions.txt")" > /dev/null 2> list_run.err || { cat list_run.err >&2; fail "the mission line does not run in sh"; }
python3 - "$odd" << 'EOF' || fail "the mission of the odd paths"
import json, sys
m = json.load(open(sys.argv[1] + "/cmp/e_x/nbvp_seed1/metrics.json"))
assert m["scene_file"] == sys.argv[1] + "/e x.yaml", m["scene_file"]
assert m["mission_time_s"] <= 5.0 + 1e-6, m["mission_time_s"]
EOF
ok
"$vsep" compare --collect "$odd/cmp" > collect.txt
expect_text collect.txt '^\| e_x \| nbvp \|'

# --help and --version answer and exit 0.
"$vsep" --help > help.txt
expect_text help.txt 'compare'
"$vsep" --version > version.txt
expect_text version.txt '^vsep [0-9]'
for sub in run compare integrate render scene saliency map labels; do
  "$vsep" "$sub" --help > "help_$sub.txt" || fail "vsep $sub --help exited non-zero"
  expect_text "help_$sub.txt" '^Usage: '
done

# Bad arguments: non-zero, a message naming the problem, nothing written.
refused no_subcommand 'subcommand' "$vsep"
refused unknown_subcommand 'fly' "$vsep" fly
refused integrate_missing 'no_such_dataset' "$vsep" integrate "$work/no_such_dataset" --out bad.vsepmap
refused integrate_threads 'threads' "$vsep" integrate "$data/scans/room" --out bad.vsepmap --threads 0
refused render_pose 'pose' "$vsep" render "$data/scenes/e_x.yaml" -o bad --pose 1,2
refused render_scene 'no_such.yaml' "$vsep" render "$work/no_such.yaml" -o bad
refused scene_missing 'no_such.yaml' "$vsep" scene "$work/no_such.yaml" -o bad.png
refused saliency_input 'no_such.png' "$vsep" saliency "$work/no_such.png" -o bad.png
echo junk > junk.png
refused saliency_junk 'junk.png' "$vsep" saliency "$work/junk.png" -o bad.png
refused saliency_scale 'scale' "$vsep" saliency "$work/ex_rgb.png" -o bad.png --scale 0
refused run_planner 'planner' "$vsep" run --scene "$data/scenes/e_x.yaml" --planner rrt --out bad_run
refused run_config 'no_such.yaml' "$vsep" run --scene "$data/scenes/e_x.yaml" --config "$work/no_such.yaml" --out bad_run
refused run_set 'no_such_key' "$vsep" run --scene "$data/scenes/e_x.yaml" --set planner.no_such_key=1 --out bad_run
refused run_duration 'duration' "$vsep" run --scene "$data/scenes/e_x.yaml" --duration -5 --out bad_run
refused compare_nothing 'scenes' "$vsep" compare --out bad_compare
refused compare_collect_missing 'compare.json' "$vsep" compare --collect "$work/no_such_dir"
odd_sum=$(find "$odd/cmp" -type f -exec md5sum {} + | sort | md5sum)
refused compare_collect_args 'compare.json' "$vsep" compare --collect "$odd/cmp" --seeds 3
refused compare_slurm_opt_local 'backend slurm' "$vsep" compare --scenes "$data/scenes/e_x.yaml" --slurm-opt=--time=1 --out c
refused compare_slurm_opt_managed 'sets --array' "$vsep" compare --scenes "$data/scenes/e_x.yaml" --backend slurm --slurm-opt=--array=0-3 --out c
refused compare_other_args 'other arguments' "$vsep" compare --scenes "$odd/e x.yaml" --planners nbvp --seeds 2 --backend list --out "$odd/cmp"
[ "$(find "$odd/cmp" -type f -exec md5sum {} + | sort | md5sum)" = "$odd_sum" ] ||
  fail "a refused compare changed $odd/cmp"
ok
refused map_missing 'no_such.vsepmap' "$vsep" map "$work/no_such.vsepmap"
refused labels_missing 'no_such_run' "$vsep" labels "$work/no_such_run"
echo "PASS: $checks checks"
