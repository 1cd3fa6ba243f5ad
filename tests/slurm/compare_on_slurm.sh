#!/usr/bin/env bash
# vsep compare on a real one-node Slurm cluster (issue 27), started here on 127.0.0.1 and
# stopped on exit:
#   1. munged with a fresh key, slurmctld and slurmd (proctrack/linuxproc, no cgroups, no
#      accounting) on free ports, as root;
#   2. `vsep compare --backend slurm` on 2 scenes x 2 planners x 2 seeds while one array task
#      is killed on purpose: compare reports it (Slurm task and log) and exits 1;
#   3. `--collect --resubmit-failed --no-wait` submits only the missing missions (the killed one
#      and the VSEP mission paired with it) and leaves the finished ones untouched; once the
#      queue is empty, `--collect` from another working directory completes the summary;
#   4. summary.json equals the local `vsep compare` of the same arguments except wall-clock
#      fields (planning_ms, perception_ms, sim_over_wall, wall_time_s).
# Usage: compare_on_slurm.sh VSEP_BINARY SOURCE_DIR WORK_DIR
set -euo pipefail
vsep=$1 src=$2 work=$3

[ "$(id -u)" -eq 0 ] || { echo "FAIL: starts slurmd and munged as root (CI runs as root)" >&2; exit 1; }
for p in munged slurmctld slurmd sbatch squeue scancel scontrol sinfo; do
  command -v "$p" > /dev/null || { echo "FAIL: $p not found (scripts/install-deps.sh --slurm)" >&2; exit 1; }
done

rm -rf "$work"
mkdir -p "$work"/{munge,state,spool,log}
work=$(cd "$work" && pwd)
cd "$work"
chmod 711 "$work" "$work/munge"

# Free TCP ports on 127.0.0.1 for slurmctld and slurmd.
read -r ctld_port slurmd_port < <(python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*[x.getsockname()[1] for x in s])')

compare_pid=""
cleanup() {
  set +e
  [ -n "$compare_pid" ] && kill "$compare_pid" 2> /dev/null
  if [ -f slurm.conf ]; then
    export SLURM_CONF=$work/slurm.conf
    scancel --me > /dev/null 2>&1
    for _ in $(seq 50); do [ -z "$(squeue -h 2> /dev/null)" ] && break; sleep 0.2; done
    scontrol shutdown > /dev/null 2>&1
  fi
  for f in slurmctld.pid slurmd.pid; do
    [ -f "$f" ] || continue
    pid=$(cat "$f")
    for _ in $(seq 50); do kill -0 "$pid" 2> /dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2> /dev/null
  done
  pkill -9 -f "slurmstepd.*$work" 2> /dev/null
  [ -S munge/socket ] && munged --stop --socket="$work/munge/socket" > /dev/null 2>&1
  [ -f munge/munged.pid ] && kill -9 "$(cat munge/munged.pid)" 2> /dev/null
  [ -n "$watchdog" ] && pkill -P "$watchdog" 2> /dev/null && kill "$watchdog" 2> /dev/null
  echo "slurm cluster stopped"
}
trap cleanup EXIT
trap 'echo "FAIL: interrupted, or more than 10 minutes" >&2; exit 1' TERM INT
# Well before ctest's TIMEOUT (which would kill this script without its trap): end the test,
# with the cleanup, after 10 minutes. No stdout or stderr, so that ctest does not wait for it.
watchdog=""
( sleep 600; kill -TERM $$; sleep 1; pkill -TERM -P $$ ) > /dev/null 2>&1 &
watchdog=$!

dd if=/dev/urandom of=munge/munge.key bs=1024 count=1 status=none
chmod 400 munge/munge.key
munged --force --key-file="$work/munge/munge.key" --socket="$work/munge/socket" \
  --pid-file="$work/munge/munged.pid" --seed-file="$work/munge/seed" --log-file="$work/munge/log"

cat > slurm.conf << EOF
ClusterName=vsepci
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$work/munge/socket
CredType=cred/munge
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SwitchType=switch/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
NodeName=vsepnode NodeAddr=127.0.0.1 NodeHostname=$(hostname) CPUs=$(nproc) State=UNKNOWN
PartitionName=ci Nodes=vsepnode Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$work/slurm.conf
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF" -N vsepnode
for i in $(seq 100); do
  [ "$(sinfo -h -o %T 2> /dev/null)" = idle ] && break
  [ "$i" -eq 100 ] && { echo "FAIL: the node did not come up" >&2; tail -n 20 log/*.log >&2; exit 1; }
  sleep 0.3
done
echo "slurm cluster up: $(sinfo -h -o '%P %D %T %c CPUs') on 127.0.0.1:$ctld_port"

args=(--scenes "$src/data/scenes/e_x.yaml" "$src/data/scenes/e_low.yaml" --planners vsep nbvp
      --seeds 2 --config "$src/data/configs/sim.yaml" --set mission.endurance_s=60)

echo "== local"
"$vsep" compare "${args[@]}" --jobs 2 --out local > local.txt 2>&1 || { cat local.txt; exit 1; }
# The pairing rule on every scene and seed: VSEP's endurance (its config.yaml) is 4/3 of the
# mission time of the NBVP mission of the same scene and seed.
python3 - << 'EOF'
import json, re
for scene in ("e_x", "e_low"):
    for seed in (1, 2):
        nbvp = json.load(open(f"local/{scene}/nbvp_seed{seed}/metrics.json"))["mission_time_s"]
        cfg = open(f"local/{scene}/vsep_seed{seed}/config.yaml").read()
        endurance = float(re.search(r"^\s*endurance_s:\s*([0-9.eE+-]+)", cfg, re.M).group(1))
        assert abs(endurance - 4.0 / 3.0 * nbvp) <= 1e-6 * endurance, (scene, seed, endurance, nbvp)
print("pairing: every VSEP endurance is 4/3 of its NBVP mission time")
EOF

echo "== on Slurm, one array task killed while it runs"
set +e
"$vsep" compare "${args[@]}" --backend slurm --out cluster > cluster.txt 2>&1 &
compare_pid=$!
set -e
# The first phase-1 task (e_x nbvp seed 1), as soon as it runs.
victim=""
for _ in $(seq 600); do
  victim=$(squeue -h -r -t RUNNING -n vsep-compare-p1 -o %i | grep '_0$' | head -n 1 || true)
  [ -n "$victim" ] && break
  sleep 0.1
done
[ -n "$victim" ] || { echo "FAIL: no array task ever ran" >&2; cat cluster.txt; exit 1; }
scancel "$victim"
echo "killed task $victim"
rc=0
wait "$compare_pid" || rc=$?
compare_pid=""
cat cluster.txt
[ "$rc" -eq 1 ] || { echo "FAIL: compare with a killed task exited $rc, not 1" >&2; exit 1; }
grep -q "FAILED: e_x nbvp seed 1 (task $victim)" cluster.txt
grep -q "FAILED: e_x vsep seed 1" cluster.txt  # its pair: no NBVP mission time
grep -q "| e_x nbvp seed 1 | $victim | slurm/logs/$victim.log | no outputs: .*CANCELLED" cluster/summary.md
test -s "cluster/slurm/logs/$victim.log"
test ! -e cluster/e_x/nbvp_seed1 && test ! -e cluster/e_x/vsep_seed1
python3 - << 'EOF'
import json
s = json.load(open("cluster/summary.json"))
failed = [r for r in s["runs"] if "error" in r]
assert [(r["scene"], r["planner"], r["seed"]) for r in failed] == [("e_x", "vsep", 1), ("e_x", "nbvp", 1)], failed
assert all("slurm_task" in r and "log" in r for r in failed), failed
EOF

echo "== --collect --resubmit-failed --no-wait, then --collect from another directory"
stamp=$(stat -c %Y.%i cluster/e_low/vsep_seed2/metrics.json)
"$vsep" compare --collect cluster --resubmit-failed --no-wait > resubmit.txt 2>&1 || { cat resubmit.txt; exit 1; }
cat resubmit.txt
grep -q "8 missions, 6 complete (not run again), 0 still queued, 2 to submit" resubmit.txt
grep -q "when the jobs are done: vsep compare --collect cluster" resubmit.txt
for _ in $(seq 600); do [ -z "$(squeue -h)" ] && break; sleep 0.2; done
[ -z "$(squeue -h)" ] || { echo "FAIL: the resubmitted tasks did not finish" >&2; exit 1; }
(cd / && "$vsep" compare --collect "$work/cluster") > collect.txt 2>&1 || { cat collect.txt; exit 1; }
[ "$(stat -c %Y.%i cluster/e_low/vsep_seed2/metrics.json)" = "$stamp" ]
test -s cluster/fig4.png && test -s cluster/explored_over_time.png

echo "== summary.json: Slurm against local"
python3 - << 'EOF'
import json
runs = json.load(open("cluster/summary.json"))["runs"]
assert len(runs) == 8 and all("error" not in r for r in runs), runs
EOF
python3 "$src/tests/tools/same_summary.py" local/summary.json cluster/summary.json
echo "PASS"
