#!/usr/bin/env bash
# `landscape dataset --slurm` on a real single-node Slurm cluster that this test starts in its
# own folder (munged, slurmctld and slurmd on localhost, a configuration written here, free
# ports), and stops again whatever happens. A small pour_cup dataset goes in as three shards;
# one array task is cancelled (scancel) while it runs; the finish job must resubmit its shard,
# the resubmitted task must resume it (items "done earlier"), and the merged dataset must be
# byte-identical to a local run of the same command. `dataset status` is checked on the way.
# Usage: slurm_test.sh LANDSCAPE_BINARY OUTPUT_DIR. Exit 77 (skipped) where Slurm or munge is
# not installed, or the daemons cannot start here (the reason is printed).
set -u
bin="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"; out="$2"
for tool in munged slurmctld slurmd sbatch squeue scancel sinfo; do
  if ! command -v "$tool" > /dev/null; then
    echo "SKIPPED: no $tool on PATH (scripts/setup.sh installs Debian's slurm-wlm and munge)"
    exit 77
  fi
done
rm -rf "$out"; mkdir -p "$out"/{munge,state,spool,logs,work}
out="$(cd "$out" && pwd)"
source "$(dirname "$0")/check_lib.sh"

# --- the cluster ---------------------------------------------------------------------------
cleanup() {
  scancel --quiet --user="$(id -un)" 2> /dev/null
  for pid in "$out/slurmd.pid" "$out/slurmctld.pid" "$out/munge/pid"; do
    [ -s "$pid" ] && kill "$(cat "$pid")" 2> /dev/null
  done
  sleep 1
}
trap cleanup EXIT
dd if=/dev/urandom of="$out/munge/key" bs=1024 count=1 2> /dev/null
chmod 700 "$out/munge"; chmod 600 "$out/munge/key"
if ! munged --force --key-file="$out/munge/key" --socket="$out/munge/socket" \
     --pid-file="$out/munge/pid" --log-file="$out/munge/log" --seed-file="$out/munge/seed"; then
  echo "SKIPPED: munged cannot start here: $(tail -1 "$out/munge/log" 2> /dev/null)"
  exit 77
fi
read -r port1 port2 < <(/usr/bin/python3 -c '
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(("127.0.0.1", 0))
print(*(x.getsockname()[1] for x in s))')
host=$(hostname -s)
cat > "$out/slurm.conf" <<EOF
ClusterName=iltest
SlurmctldHost=$host(127.0.0.1)
SlurmUser=$(id -un)
SlurmdUser=$(id -un)
SlurmctldPort=$port1
SlurmdPort=$port2
AuthType=auth/munge
AuthInfo=socket=$out/munge/socket
CredType=cred/munge
StateSaveLocation=$out/state
SlurmdSpoolDir=$out/spool
SlurmctldPidFile=$out/slurmctld.pid
SlurmdPidFile=$out/slurmd.pid
SlurmctldLogFile=$out/logs/slurmctld.log
SlurmdLogFile=$out/logs/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MpiDefault=none
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$out/slurm.conf"
if ! slurmctld -f "$SLURM_CONF" || ! slurmd -f "$SLURM_CONF"; then
  echo "SKIPPED: the Slurm daemons cannot start here: $(tail -2 "$out"/logs/*.log 2> /dev/null)"
  exit 77
fi
for _ in $(seq 60); do
  sinfo -h -o %t 2> /dev/null | grep -q idle && break
  sleep 0.5
done
if ! sinfo -h -o %t | grep -q idle; then
  echo "SKIPPED: the node never came up: $(tail -3 "$out/logs/slurmd.log")"
  exit 77
fi

# --- the dataset ---------------------------------------------------------------------------
args=(dataset --scene pour_cup)
for s in 1 2 3 4 5 6; do args+=(--objects "builtin:cup?seed=$s"); done
cd "$out/work"
"$bin" "${args[@]}" -o "$out/local" -q > /dev/null 2> "$out/local.err"
check "local run" test $? -eq 0

"$bin" "${args[@]}" -o "$out/ds" --slurm 3 --cpus-per-task 1 > "$out/submit.txt" 2>&1
check "submission exits 0 ($(cat "$out/submit.txt"))" grep -q "as array job [0-9]*" "$out/submit.txt"
array=$(sed -n 's/.*as array job \([0-9]*\).*/\1/p' "$out/submit.txt")
[ -n "$array" ] || { finish; exit 1; }
check "task.sh and finish.sh written" test -x "$out/ds/slurm/task.sh" -a -x "$out/ds/slurm/finish.sh"

# Cancel the first task that has finished an item of its two, while it runs.
killed=""
for _ in $(seq 3000); do  # up to 5 minutes: an item takes 2 s here, 30 s under ASan
  for i in 0 1 2; do
    lines=$(grep -c '"status"' "$out/ds/slurm/shards/shard_$i/index.jsonl" 2> /dev/null)
    if [ "${lines:-0}" -eq 1 ] && squeue -h -j "${array}_$i" -t R 2> /dev/null | grep -q .; then
      scancel "${array}_$i"; killed=$i; break 2
    fi
  done
  sleep 0.1
done
check "a running task was cancelled after its first item" test -n "$killed"
"$bin" dataset status "$out/ds" > "$out/status_mid.txt" 2>&1
check "status lists the three shards" test "$(grep -c '^  shard [0-2]/3' "$out/status_mid.txt")" -eq 3

for _ in $(seq 1200); do  # up to 10 minutes
  [ -e "$out/ds/dataset.json" ] && ! squeue -h | grep -q . && break
  sleep 0.5
done
check "the dataset is merged" test -e "$out/ds/dataset.json"
check "one resubmission" grep -q '"resubmits": 1' "$out/ds/slurm/plan.json"
resumed=$(grep -l "1 done earlier" "$out"/ds/slurm/logs/task_*_"$killed".log 2> /dev/null | head -1)
check "the resubmitted task resumed shard $killed (1 item done earlier)" test -n "$resumed"
check "index.jsonl identical to the local run" cmp -s "$out/local/index.jsonl" "$out/ds/index.jsonl"
check "items identical to the local run" diff -r -q "$out/local/items" "$out/ds/items"
"$bin" dataset status "$out/ds" > "$out/status_end.txt" 2>&1
check "status at the end: 6 done, 0 remaining" grep -q "^6 items in 3 shards: 6 done, 0 failed, 0 remaining" "$out/status_end.txt"
check "status names the merge" grep -q "merged into" "$out/status_end.txt"

finish
