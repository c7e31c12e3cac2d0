#!/usr/bin/env bash
# The smoke DAG through a real SLURM cluster: `make test-slurm`.
#
#  1. installs Debian's slurm-wlm and munge if they are missing (needs root and apt);
#  2. starts a one-node cluster on localhost: munged, slurmctld and slurmd, each a
#     foreground process of this script.  Their state, spool, logs and munge socket
#     live in a scratch directory; slurm.conf must be /etc/slurm/slurm.conf (an
#     existing one is backed up and put back), because the plugin's job step drops
#     SLURM_CONF from the environment of the srun it runs inside each job;
#  3. copies the working tree (tracked and untracked-but-not-ignored files) twice into
#     the scratch directory, so the repository's results/ is never touched;
#  4. runs the same DAG in both copies: once with the local executor
#     (--cores 2), once with --profile workflow/profiles/slurm (every job an sbatch job);
#  5. compares results/stats/*/*.csv and results/tables/*.parquet of the two runs cell
#     by cell (exact equality) and checks that both wrote paper/build/report.html;
#  6. stops the daemons it started, by process id, and removes the scratch directory
#     (kept when a step fails, for its logs), whatever happens (trap on EXIT).
#
# What runs (LSQ_SLURM_SCOPE):
#   reduced (default)  a copy of config/config.yaml cut to the experiments bandit (2
#                      problems x 3 conditions) and swing (2 conditions): 19 jobs, every
#                      rule of the DAG, about 4 min in all.  The claims stay, judged
#                      from whichever of their experiments remain, in both runs alike.
#   full               the whole smoke DAG (89 jobs), about 15 min: one Snakemake
#                      start-up per job and SLURM polling add ~5 s a job.
# Other knobs: LSQ_SLURM_KEEP=1 keeps the scratch directory; LSQ_VENV overrides .venv.
# Exits non-zero on any failure.  Measured durations: docs/slurm.md.
set -euo pipefail
{ # the whole script is read before it runs: editing it meanwhile cannot derail a run

REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)
VENV=${LSQ_VENV:-$REPO/.venv}
SCOPE=${LSQ_SLURM_SCOPE:-reduced}
KEEP=${LSQ_SLURM_KEEP:-0}
PARTITION=debug # the profile's default slurm_partition
CTLD_PORT=${LSQ_SLURMCTLD_PORT:-16817}
SLURMD_PORT=${LSQ_SLURMD_PORT:-16818}

log() { printf '[test-slurm %(%H:%M:%S)T] %s\n' -1 "$*" >&2; }
die() {
    log "FAIL: $*"
    exit 1
}

T_START=$SECONDS
T_PHASE=$SECONDS
TIMINGS=()
phase_done() { # phase_done NAME: record the seconds since the previous phase ended
    TIMINGS+=("$(printf '%-40s %5d s' "$1" $((SECONDS - T_PHASE)))")
    log "done: $1 ($((SECONDS - T_PHASE)) s)"
    T_PHASE=$SECONDS
}

[[ $(id -u) -eq 0 ]] || die "run as root: it installs packages and starts slurmd"
[[ -x $VENV/bin/snakemake ]] || die "no $VENV/bin/snakemake; run 'make env' first"
case $SCOPE in reduced | full) ;; *) die "LSQ_SLURM_SCOPE must be reduced or full" ;; esac

SCRATCH=$(mktemp -d /tmp/lsq-test-slurm.XXXXXX)
chmod 755 "$SCRATCH"
PIDS=()        # daemons started here, in start order
CREATED_KEY="" # the munge key, when this script created it
CONF=/etc/slurm/slurm.conf
CONF_BACKUP=$SCRATCH/slurm.conf.orig
CONF_WRITTEN=0    # 1 once $CONF is this script's
CONF_DIR_MADE=0   # 1 when /etc/slurm did not exist
POLICY_CREATED=0  # 1 while this script's /usr/sbin/policy-rc.d holds services back
RUN_PID=""        # the snakemake run in progress
OK=0

cleanup() {
    local rc=$?
    set +e
    if [[ -n $RUN_PID ]] && kill -0 "$RUN_PID" 2>/dev/null; then
        kill -TERM "$RUN_PID" && log "stopped the snakemake run (pid $RUN_PID)"
        wait "$RUN_PID" 2>/dev/null
    fi
    ((POLICY_CREATED)) && rm -f /usr/sbin/policy-rc.d
    if ((${#PIDS[@]})); then
        # Cancel whatever is left in the queue, then stop the daemons, newest first.
        ((CONF_WRITTEN)) && timeout 20 scancel --quiet --user=root 2>/dev/null
        local i pid
        for ((i = ${#PIDS[@]} - 1; i >= 0; i--)); do
            pid=${PIDS[i]}
            kill -TERM "$pid" 2>/dev/null && log "stopped pid $pid"
            for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
            kill -0 "$pid" 2>/dev/null && kill -KILL "$pid" 2>/dev/null
            wait "$pid" 2>/dev/null
        done
    fi
    [[ -n $CREATED_KEY ]] && rm -f "$CREATED_KEY" && log "removed $CREATED_KEY (created by this run)"
    if ((CONF_WRITTEN)); then
        if [[ -f $CONF_BACKUP ]]; then
            cp -p "$CONF_BACKUP" "$CONF" && log "restored the original $CONF"
        else
            rm -f "$CONF"
            ((CONF_DIR_MADE)) && rmdir /etc/slurm 2>/dev/null
        fi
    fi
    if ((OK)) && [[ $KEEP != 1 ]]; then
        rm -rf "$SCRATCH"
    else
        log "scratch directory kept: $SCRATCH (slurm/ has the daemons' logs)"
    fi
    if ((${#TIMINGS[@]})); then
        printf '\ntest-slurm timings (scope %s, %s CPUs):\n' "$SCOPE" "$(nproc)" >&2
        printf '  %s\n' "${TIMINGS[@]}" >&2
        printf '  %-40s %5d s\n' "total" $((SECONDS - T_START)) >&2
    fi
    ((rc == 0)) && log "PASS" || log "FAIL (exit $rc)"
    exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# --- 1. packages ---------------------------------------------------------------------
missing=()
for cmd in slurmctld slurmd sbatch squeue sinfo scontrol munged munge unmunge; do
    command -v "$cmd" >/dev/null || missing+=("$cmd")
done
if ((${#missing[@]})); then
    log "installing slurm-wlm and munge (missing: ${missing[*]})"
    # Debian would start the services on install; the daemons here are this script's.
    if [[ ! -e /usr/sbin/policy-rc.d ]]; then
        printf '#!/bin/sh\nexit 101\n' >/usr/sbin/policy-rc.d
        chmod 755 /usr/sbin/policy-rc.d
        POLICY_CREATED=1
    fi
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends slurm-wlm munge >"$SCRATCH/apt.log" 2>&1 ||
        { tail -20 "$SCRATCH/apt.log" >&2; die "apt-get install slurm-wlm munge"; }
    ((POLICY_CREATED)) && rm -f /usr/sbin/policy-rc.d && POLICY_CREATED=0
    phase_done "install slurm-wlm, munge"
else
    log "slurm-wlm and munge already installed"
fi
log "$(slurmctld -V)"

# --- 2. a one-node cluster -----------------------------------------------------------
HOST=$(hostname -s)
CPUS=$(nproc)
MEM_MB=$(awk '/^MemTotal:/ {printf "%d", $2 / 1024 * 0.8}' /proc/meminfo)
((MEM_MB >= 4000)) || die "RealMemory $MEM_MB MB < 4000 MB, the profile's mem_mb for a trial"
for daemon in slurmctld slurmd; do
    if pgrep -x "$daemon" >/dev/null; then
        die "$daemon already runs on this machine; this test starts its own cluster"
    fi
done
for port in "$CTLD_PORT" "$SLURMD_PORT"; do
    if (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null; then
        die "port $port is in use (set LSQ_SLURMCTLD_PORT / LSQ_SLURMD_PORT)"
    fi
done

# munge: the system key (created if missing), a private munged and socket.
KEY=/etc/munge/munge.key
if [[ ! -s $KEY ]]; then
    install -d -o munge -g munge -m 700 /etc/munge
    dd if=/dev/urandom of="$KEY" bs=1 count=1024 status=none
    chown munge:munge "$KEY"
    chmod 400 "$KEY"
    CREATED_KEY=$KEY
    log "created $KEY"
fi
MUNGE_DIR=$SCRATCH/munge
install -d -o munge -g munge -m 755 "$MUNGE_DIR"
SOCKET=$MUNGE_DIR/munge.socket
setpriv --reuid=munge --regid=munge --init-groups \
    munged --foreground --socket="$SOCKET" --key-file="$KEY" \
    --pid-file="$MUNGE_DIR/munged.pid" --log-file="$MUNGE_DIR/munged.log" \
    --seed-file="$MUNGE_DIR/munged.seed" 2>"$MUNGE_DIR/munged.out" &
PIDS+=($!)
log "munged pid $!"
for _ in $(seq 50); do [[ -S $SOCKET ]] && break; sleep 0.2; done
munge -n -S "$SOCKET" | unmunge -S "$SOCKET" >/dev/null || die "munge credential round trip"

# slurm.conf as docs/slurm.md, "A one-node cluster"; everything else under $SCRATCH/slurm.
SD=$SCRATCH/slurm
mkdir -p "$SD/state" "$SD/spool"
[[ -d /etc/slurm ]] || { mkdir -p /etc/slurm && CONF_DIR_MADE=1; }
if [[ -e $CONF ]]; then
    cp -p "$CONF" "$CONF_BACKUP"
    log "backed up $CONF to $CONF_BACKUP"
fi
export SLURM_CONF=$CONF
CONF_WRITTEN=1
cat >"$SLURM_CONF" <<EOF
# One-node test cluster of lsq's workflow/profiles/slurm/test-slurm.sh, written $(date -Is);
# the script restores or removes this file when it ends.
ClusterName=lsqtest
SlurmctldHost=$HOST(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$SOCKET
StateSaveLocation=$SD/state
SlurmdSpoolDir=$SD/spool
SlurmctldPidFile=$SD/slurmctld.pid
SlurmdPidFile=$SD/slurmd.pid
SlurmctldLogFile=$SD/slurmctld.log
SlurmdLogFile=$SD/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
# Keep finished jobs visible to squeue for 10 minutes: without accounting, squeue is
# how Snakemake learns that a job ended (slurm-status-command: squeue in the profile).
MinJobAge=600
ReturnToService=2
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEM_MB State=UNKNOWN
PartitionName=$PARTITION Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF

slurmctld -D -i -f "$SLURM_CONF" >"$SD/slurmctld.out" 2>&1 &
PIDS+=($!)
log "slurmctld pid $!"
slurmd -D -f "$SLURM_CONF" >"$SD/slurmd.out" 2>&1 &
PIDS+=($!)
log "slurmd pid $!"
state=""
for _ in $(seq 120); do
    for pid in "${PIDS[@]}"; do
        kill -0 "$pid" 2>/dev/null || {
            tail -5 "$SD"/*.log "$SD"/*.out >&2
            die "daemon $pid exited"
        }
    done
    state=$(sinfo -h -N -n "$HOST" -o '%t' 2>/dev/null || true)
    [[ $state == idle ]] && break
    sleep 0.5
done
[[ $state == idle ]] || {
    tail -20 "$SD"/*.log >&2
    die "node $HOST not idle after 60 s (state '$state')"
}
log "$(sinfo -N -o '%N %P %t %c %m' | tr '\n' ';')"
[[ $(srun -N1 -n1 -t 1 hostname) == "$(hostname)" ]] || die "srun hostname"
phase_done "start munged, slurmctld, slurmd"

# --- 3. two scratch copies of the working tree -----------------------------------------
copy_tree() { # tracked files (as in the working tree) and untracked, non-ignored ones
    mkdir -p "$1"
    git -C "$REPO" ls-files -z --cached --others --exclude-standard |
        (cd "$REPO" && tar --null -T - --ignore-failed-read -cf - 2>/dev/null) |
        tar -xf - -C "$1"
    rm -rf "$1/results/"{trials,tables,stats,figures,logs,benchmarks,run,trajectories} \
        "$1/paper/build" "$1/.snakemake"
}
LOCAL=$SCRATCH/local
CLUSTER=$SCRATCH/slurm-run
copy_tree "$LOCAL"
if [[ $SCOPE == reduced ]]; then
    "$VENV/bin/python" - "$LOCAL/config/config.yaml" "$REPO" <<'EOF'
import sys
import yaml

sys.path.insert(0, sys.argv[2])
from tests.conftest import keep_experiments  # cuts tuned conditions and claims to match

path = sys.argv[1]
config = yaml.safe_load(open(path))
bandit = config["experiments"]["bandit"]
bandit["problems"] = {p: bandit["problems"][p] for p in ["p0.6-0.4", "p0.9-0.8"]}
keep = {"bandit": ["ls", "ucb1_tuned", "thompson"], "swing": ["q_egreedy", "ls_q"]}
keep_experiments(config, list(keep), keep)
with open(path, "w") as handle:
    handle.write("# Reduced by workflow/profiles/slurm/test-slurm.sh (LSQ_SLURM_SCOPE=reduced)\n")
    yaml.safe_dump(config, handle, sort_keys=False)
EOF
fi
mkdir -p "$CLUSTER"
(cd "$LOCAL" && tar -cf - .) | tar -xf - -C "$CLUSTER"
phase_done "copy the working tree ($SCOPE config)"

# The jobs run the interpreter that runs Snakemake (.venv's), whatever PATH holds.
SMK=("$VENV/bin/snakemake" --config scale=smoke)
JOBS=$(cd "$LOCAL" && "${SMK[@]}" --cores 2 -n --quiet rules 2>/dev/null |
    awk '$1 == "total" {print $2; exit}')
log "DAG: ${JOBS:-?} jobs"
phase_done "dry run (plan the DAG)"

# --- 4. the local run, then the SLURM run ------------------------------------------------
log "local run: snakemake --cores 2 --config scale=smoke"
(cd "$LOCAL" && exec "${SMK[@]}" --cores 2) >"$SCRATCH/local.log" 2>&1 &
RUN_PID=$!
wait "$RUN_PID" ||
    { tail -30 "$SCRATCH/local.log" >&2; die "local run (log: $SCRATCH/local.log)"; }
phase_done "local run (--cores 2, ${JOBS:-?} jobs)"

# Test-cluster settings on top of the profile: no account to bill (no accounting), and
# a 5 s first poll instead of the plugin's 40 s (the profile keeps 40 s for real clusters).
log "SLURM run: snakemake --profile workflow/profiles/slurm --config scale=smoke"
(cd "$CLUSTER" && exec "${SMK[@]}" --profile workflow/profiles/slurm \
    --slurm-no-account --slurm-init-seconds-before-status-checks 5) \
    >"$SCRATCH/slurm.log" 2>&1 &
RUN_PID=$!
wait "$RUN_PID" ||
    {
        tail -40 "$SCRATCH/slurm.log" >&2
        die "SLURM run (log: $SCRATCH/slurm.log)"
    }
grep -q "SLURM run ID" "$SCRATCH/slurm.log" || die "the run did not use the SLURM executor"
SUBMITTED=$(grep -c "has been submitted with SLURM jobid" "$SCRATCH/slurm.log" || true)
phase_done "SLURM run (profile, ${SUBMITTED} sbatch jobs)"
((SUBMITTED > 0)) || die "no job went through sbatch"

# --- 5. same numbers --------------------------------------------------------------------
"$VENV/bin/python" - "$LOCAL" "$CLUSTER" <<'EOF'
import sys
from pathlib import Path

import pandas as pd

local, cluster = map(Path, sys.argv[1:])
patterns = ["results/stats/*/*.csv", "results/tables/*.parquet"]
files = sorted(p.relative_to(local) for pattern in patterns for p in local.glob(pattern))
others = sorted(p.relative_to(cluster) for pattern in patterns for p in cluster.glob(pattern))
failures = []
if not files:
    failures.append("the local run wrote no statistics or tables")
if files != others:
    failures.append(f"different files: local only {sorted(set(files) - set(others))}, "
                    f"SLURM only {sorted(set(others) - set(files))}")
for rel in files:
    if not (cluster / rel).is_file():
        continue
    read = pd.read_csv if rel.suffix == ".csv" else pd.read_parquet
    a, b = read(local / rel), read(cluster / rel)
    try:
        pd.testing.assert_frame_equal(a, b, check_exact=True)
    except AssertionError as error:
        failures.append(f"{rel}: {str(error).splitlines()[0]} ...")
        continue
    # assert_frame_equal treats NaN == NaN; cell by cell, everything else must be ==.
    same = (a == b) | (a.isna() & b.isna())
    if not same.all().all():
        failures.append(f"{rel}: {int((~same).sum().sum())} cells differ")
    print(f"  equal: {rel} ({a.shape[0]} rows x {a.shape[1]} columns)")
for run in (local, cluster):
    report = run / "paper/build/report.html"
    if not report.is_file() or report.stat().st_size < 10_000:
        failures.append(f"no report: {report}")
if failures:
    sys.exit("results differ:\n  " + "\n  ".join(failures))
print(f"  {len(files)} files equal cell by cell; both reports written")
EOF
phase_done "compare results"
OK=1
exit 0
}
