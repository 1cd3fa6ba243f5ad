#!/bin/sh
# vsep campaign end to end (ctest label campaign; README "Reliability"):
#   1. a small campaign (2 generated scenes x 2 planners x 1 seed, one mission of each planner
#      flown again on another thread count) finds no violation and writes its summary;
#   2. the same command again resumes: every verdict is reused, nothing is flown;
#   3. a directory of another campaign is refused;
#   4. a hang is a finding: with --timeout 1 every mission is killed, reported, exit code 1;
#   5. a collision is a finding: a planner that keeps a 0.1 m box clear, checked with a box of
#      2 x 2 x 0.25 m (the robot flies closer than 1 m to walls), is reported with the place of
#      the collision.
# Usage: campaign_test.sh VSEP DATA_DIR WORK
set -eu
vsep=$1 data=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
cfg="--config $data/configs/sim.yaml --config $data/configs/campaign.yaml"
fail() { echo "campaign_test: $*" >&2; exit 1; }

# 1.
small="$vsep campaign --scenes 2 --first-scene 101 --seeds 1 $cfg --repeat-every 2 --jobs 2 --out $work/small"
$small > "$work/small.txt" 2>&1 || { cat "$work/small.txt"; fail "the small campaign found a violation"; }
cat "$work/small.txt"
grep -q "^4 missions, 0 with a violation" "$work/small.txt" || fail "no clean result line"
grep -q "| determinism | 0 / 1 (0.0 %) | 0 / 1 (0.0 %) |" "$work/small/summary.md" ||
  fail "the determinism row is not 0 / 1 for both planners"
test "$(ls "$work"/small/verdicts/*/*.json | wc -l)" -eq 4 || fail "not 4 verdicts"
test -s "$work/small/missions/gen_101/vsep_seed1/paths.csv" || fail "no paths.csv"
test "$(ls "$work"/small/cache/observable-*.bin | wc -l)" -eq 2 || fail "not one observable file per scene"

# 2.
$small > "$work/resume.txt" 2>&1 || { cat "$work/resume.txt"; fail "the resumed campaign failed"; }
grep -q "resuming: 4 of 4 missions have their verdict" "$work/resume.txt" || fail "did not resume"
if grep -q "\[1/4\]" "$work/resume.txt"; then fail "the resumed campaign flew a mission again"; fi

# 3.
if $vsep campaign --scenes 3 --seeds 1 $cfg --out "$work/small" > "$work/other.txt" 2>&1; then
  fail "another campaign's directory was accepted"
fi
grep -q "records another campaign's arguments" "$work/other.txt" || fail "no refusal message"

# 4.
if $vsep campaign --scenes 1 --first-scene 101 --seeds 1 --planners vsep $cfg --timeout 1 \
  --repeat-every 0 --out "$work/hang" > "$work/hang.txt" 2>&1; then
  fail "a killed mission did not fail the campaign"
fi
grep -q "VIOLATION hang (no result after 1 s of wall time (killed))" "$work/hang.txt" ||
  { cat "$work/hang.txt"; fail "the hang is not reported"; }
grep -q "| hang | 1 / 1 (100.0 %) |" "$work/hang/summary.md" || fail "summary.md has no hang"

# 5.
if $vsep campaign --scenes 1 --first-scene 101 --seeds 1 --planners nbvp $cfg \
  --set "planner.collision_box_m=[0.1, 0.1, 0.1]" --set mission.endurance_s=120 \
  --check-box 2,2,0.25 --repeat-every 0 --out "$work/box" > "$work/box.txt" 2>&1; then
  cat "$work/box.txt"
  fail "a 2 m box flown within 1 m of walls was not caught"
fi
grep -Eq "VIOLATION collision \((plan [0-9]+, waypoint [0-9]+|frame [0-9]+): the (robot's )?collision box at \[" \
  "$work/box.txt" || { cat "$work/box.txt"; fail "the collision is not reported"; }
echo "campaign_test: all five checks passed"
