#!/usr/bin/env bash
# A real Slurm test of `helisim benchmark --scheduler slurm`: installs Slurm and munge from
# Debian's packages if they are missing, starts a single-node cluster on this machine (munged,
# slurmctld, slurmd), runs the channel-2 benchmark at the coarse preset as a Slurm job array and
# locally, checks that both give the same numbers, and shuts the daemons down.
#
#   bash tests/slurm/run.sh [path/to/helisim]     (default: target/release/helisim)
#
# Needs root (it starts daemons and may install packages). About a minute on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/../.."
HELISIM=$(readlink -f "${1:-target/release/helisim}")
WORK=$(mktemp -d /tmp/helisim-slurm.XXXXXX)
echo "slurm test in $WORK"

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v sbatch >/dev/null || ! command -v munged >/dev/null; then
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -q >/dev/null
    apt-get install -y -q slurmctld slurmd slurm-client munge >/dev/null
fi

# munge: a key of its own, its socket in the work folder.
mkdir -p "$WORK/munge"
dd if=/dev/urandom bs=1 count=1024 of="$WORK/munge/munge.key" status=none
chmod 400 "$WORK/munge/munge.key"
MUNGE_SOCKET="$WORK/munge/munge.socket"
munged --force --key-file="$WORK/munge/munge.key" --socket="$MUNGE_SOCKET" \
    --pid-file="$WORK/munge/munged.pid" --log-file="$WORK/munge/munged.log" --seed-file="$WORK/munge/seed"

NODE=$(hostname -s)
CPUS=$(nproc)
MEM_MB=$(awk '/MemTotal/ {print int($2 / 1024 * 0.8)}' /proc/meminfo)
mkdir -p "$WORK/state" "$WORK/spool"
cat > "$WORK/slurm.conf" <<CONF
ClusterName=helisim-test
SlurmctldHost=$NODE(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$MUNGE_SOCKET
CredType=cred/munge
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool
SlurmctldPidFile=$WORK/slurmctld.pid
SlurmdPidFile=$WORK/slurmd.pid
SlurmctldLogFile=$WORK/slurmctld.log
SlurmdLogFile=$WORK/slurmd.log
SlurmctldPort=6917
SlurmdPort=6918
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
NodeName=$NODE NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEM_MB State=UNKNOWN
PartitionName=debug Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$WORK/slurm.conf"

cleanup() {
    scancel --quiet --user=root 2>/dev/null || true
    for pid in "$WORK/slurmd.pid" "$WORK/slurmctld.pid" "$WORK/munge/munged.pid"; do
        [ -f "$pid" ] && kill "$(cat "$pid")" 2>/dev/null || true
    done
}
trap cleanup EXIT

slurmctld -c
slurmd
for _ in $(seq 60); do
    if sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then break; fi
    sleep 1
done
sinfo
if ! sinfo -h -o %T | grep -qE '^(idle|mixed|allocated)'; then
    echo "the single-node cluster did not come up"; tail -20 "$WORK/slurmctld.log" "$WORK/slurmd.log"; exit 1
fi

"$HELISIM" benchmark --sets channel2-center --preset coarse --scheduler slurm --no-rft --out "$WORK/slurm"
"$HELISIM" benchmark --sets channel2-center --preset coarse --no-rft --out "$WORK/local"

python3 - "$WORK/slurm" "$WORK/local" <<'PY'
import csv, sys
a = {r["case"]: r for r in csv.DictReader(open(sys.argv[1] + "/summary.csv"))}
b = {r["case"]: r for r in csv.DictReader(open(sys.argv[2] + "/summary.csv"))}
assert sorted(a) == sorted(b) and len(a) == 5, (sorted(a), sorted(b))
for case in a:
    for q in ["U_star", "Omega_star", "Q_star"]:
        x, y = float(a[case][q]), float(b[case][q])
        assert abs(x - y) <= 1e-9 * abs(y), (case, q, x, y)
    assert a[case]["fingerprint"] == b[case]["fingerprint"], case
rows = lambda d: list(csv.DictReader(open(d + "/comparison.csv")))
ca, cb = rows(sys.argv[1]), rows(sys.argv[2])
assert len(ca) == len(cb) > 0, (len(ca), len(cb))
for x, y in zip(ca, cb):
    assert [x[k] for k in ("set", "case", "quantity", "reference")] == [y[k] for k in ("set", "case", "quantity", "reference")]
    assert abs(float(x["rel_diff_pct"]) - float(y["rel_diff_pct"])) < 1e-6, (x, y)
print("slurm and local runs agree on", len(a), "cases and", len(ca), "comparisons")
PY
echo "slurm test passed"
