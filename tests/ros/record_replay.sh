#!/bin/sh
# `vsep run --record-bag` then `vsep replay` (ctest ros.record_replay): the replayed map must
# be the mission's, byte for byte (map.vsepmap and map.ply), for a mission with the attention
# model and for one with the scene's saliency labels (which the bag carries on
# /vsep/saliency_labels); recording must not change the mission (the same trajectory and map
# without --record-bag); a --plan-at path must be collision-free in the scene; a failed
# recording leaves no bag, and a bag inside --out is refused.
#   record_replay.sh VSEP SOURCE_DIR WORK_DIR
set -eu
vsep=$1 src=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
cd "$work"
fail() { echo "FAIL: $*"; exit 1; }

for variant in model labels; do
  scene=$src/data/scenes/arena.yaml set=""
  if [ $variant = labels ]; then scene=$src/data/scenes/e_medium.yaml set="--set saliency.source=scene_labels"; fi
  echo "== $variant: $(basename "$scene"), 60 s"
  # shellcheck disable=SC2086
  "$vsep" run --scene "$scene" --duration 60 --seed 3 --quiet --out run_$variant $set \
    --record-bag $variant.bag > run_$variant.log 2>&1 || { cat run_$variant.log; fail "vsep run"; }
  grep "recorded the mission" run_$variant.log
  "$vsep" replay $variant.bag --out replay_$variant --plan-at 20 --plan-at 45 --quiet \
    > replay_$variant.log 2>&1 || { cat replay_$variant.log; fail "vsep replay"; }
  grep -E "^replayed|^map:" replay_$variant.log
  cmp run_$variant/map.vsepmap replay_$variant/map.vsepmap || fail "$variant: the replayed map differs"
  cmp run_$variant/map.ply replay_$variant/map.ply || fail "$variant: the replayed PLY differs"
  echo "   map.vsepmap and map.ply identical"
  "$vsep" scene "$scene" --check-path replay_$variant/plans.csv || fail "$variant: a planned path collides"
  # Recording does not change the mission.
  # shellcheck disable=SC2086
  "$vsep" run --scene "$scene" --duration 60 --seed 3 --quiet --out plain_$variant $set > /dev/null 2>&1
  cmp run_$variant/trajectory.csv plain_$variant/trajectory.csv || fail "$variant: recording changed the mission"
  cmp run_$variant/map.vsepmap plain_$variant/map.vsepmap || fail "$variant: recording changed the map"
done
grep -q '"saliency_messages": [1-9]' replay_labels/replay.json || fail "the labels bag's saliency topic was not used"
grep -q '"saliency_messages": 0' replay_model/replay.json || fail "the model bag has saliency images"
grep -q "(0 salient" replay_labels.log && fail "the labels mission labelled nothing salient: not a test of them"

echo "== a recording that cannot be written leaves nothing"
if "$vsep" run --scene "$src/data/scenes/e_x.yaml" --duration 5 --quiet --out run_x \
  --record-bag no/such/dir/x.bag > bad.log 2>&1; then fail "a bag in a missing directory"; fi
grep -q "is not a directory" bad.log || { cat bad.log; fail "no clear error"; }
test ! -e run_x || fail "the mission ran anyway"
test -z "$(ls | grep vsep-partial)" || fail "a partial file stayed"
if "$vsep" run --scene "$src/data/scenes/e_x.yaml" --duration 5 --quiet --out run_model \
  --record-bag run_model/x.bag > bad2.log 2>&1; then fail "a bag inside --out"; fi
grep -q "is inside --out" bad2.log || { cat bad2.log; fail "no clear error for a bag inside --out"; }
test -e run_model/map.vsepmap || fail "the refused run touched the earlier mission"
echo "PASS"
