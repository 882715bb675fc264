#!/usr/bin/env bash
# Opt-in test of the SLURM profile on a real one-node cluster on localhost (issue 11; README "Running on a cluster").
#
#   sudo-less root machine (CI, a dev VM):  bash tests/cluster/run_local_slurm.sh
#   from .ci/run:                           STALLSCOPE_SLURM=1 bash .ci/run
#
# 1. installs Debian's slurm-wlm and munge with apt-get if missing; writes a one-node /etc/slurm/slurm.conf for
#    localhost (2 CPUs or fewer, the machine's memory); starts munged, slurmctld and slurmd;
# 2. installs the `cluster` extra's packages (pyproject.toml: snakemake-executor-plugin-slurm) into .venv;
# 3. runs the `ci` workflow in a scratch copy of the checkout through the plugin
#    (snakemake --profile workflow/profiles/slurm ...), then the same workflow locally (snakemake -j2) in a second
#    scratch copy, and compares the products (tests/cluster/compare_products.py): exit 1 on any difference.
#
# No accounting: this cluster has no slurmdbd, so `sacct` answers "Slurm accounting storage is disabled" (exit 1).
# The plugin's default status query is sacct whenever the sacct binary exists; with it every status query fails
# silently and the workflow waits forever (tried: a 2 s job COMPLETED in slurmctld, snakemake still waiting
# minutes later). The plugin's own alternative is used: --slurm-status-command squeue, which sees finished jobs
# for MinJobAge (300 s here, above the plugin's 3 x init-seconds threshold).
# /etc/slurm/slurm.conf (not SLURM_CONF=...): the plugin's job step drops every SLURM_* variable except the
# job's identity before its nested `srun`, so a config at another path is not found inside the job.
#
# Environment: STALLSCOPE_SLURM_WORK=DIR (scratch, default a new /tmp dir), STALLSCOPE_SLURM_FROM=REV (copy the
# committed tree of REV, e.g. HEAD, with `git archive` instead of the tracked files of the working tree),
# STALLSCOPE_SLURM_LOCAL=DIR (compare with a finished local run in DIR instead of running one: only if DIR/COMMIT
# names a commit whose tree differs from the tested one in tests, docs, benchmarks and workflow/profiles only, i.e.
# nothing that makes a product, and finished (reports/index.html) when the SLURM run ends; else the local run is
# made), STALLSCOPE_SLURM_KEEP=1
# (leave the daemons running), STALLSCOPE_SLURM_CAMPAIGN (default ci), STALLSCOPE_SLURM_TARGETS (snakemake targets,
# default: the whole workflow; e.g. one product, to debug the cluster set-up quickly).
set -euo pipefail

ROOT="$(cd "$(dirname "$0")/../.." && pwd)"
BIN="$ROOT/.venv/bin"
PY="$BIN/python"
CAMPAIGN="${STALLSCOPE_SLURM_CAMPAIGN:-ci}"
WORK="${STALLSCOPE_SLURM_WORK:-$(mktemp -d /tmp/stallscope-slurm.XXXXXX)}"
CONF=/etc/slurm/slurm.conf
MARK="# written by stallscope tests/cluster/run_local_slurm.sh (one-node test cluster)"
STATE="$WORK/slurm-state"
say() { printf '[run_local_slurm %s] %s\n' "$(date -u +%H:%M:%S)" "$*"; }
die() { printf 'run_local_slurm: error: %s\n' "$*" >&2; exit 2; }

[ -x "$PY" ] || die "$PY missing: run 'make test' (or the README's install step) first"
[ "$(id -u)" = 0 ] || die "needs root (apt-get, munged, slurmctld, slurmd); this machine's CI runs as root"
mkdir -p "$WORK" "$STATE"
say "scratch: $WORK"

# --- 1. packages ---
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v sbatch >/dev/null \
   || ! command -v munged >/dev/null; then
  say "installing slurm-wlm and munge (apt-get)"
  apt-get update -q >"$WORK/apt.log" 2>&1
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge >>"$WORK/apt.log" 2>&1 \
    || { tail -20 "$WORK/apt.log" >&2; die "apt-get install slurm-wlm munge failed (log: $WORK/apt.log)"; }
fi
say "$(sbatch --version), $(munged --version 2>&1 | awk '{print $1; exit}')"

# --- 2. munge ---
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
  [ -s /etc/munge/munge.key ] || { mungekey --create >/dev/null 2>&1 || /usr/sbin/create-munge-key -f >/dev/null; }
  chown munge:munge /etc/munge/munge.key && chmod 400 /etc/munge/munge.key
  mkdir -p /run/munge /var/log/munge /var/lib/munge && chown munge:munge /run/munge /var/log/munge /var/lib/munge
  runuser -u munge -- /usr/sbin/munged
  for _ in $(seq 20); do munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break; sleep 0.5; done
  munge -n | unmunge >/dev/null || die "munged did not start"
  STARTED_MUNGE=1
fi

# --- 3. slurm.conf and daemons ---
if [ -e "$CONF" ] && ! grep -qxF "$MARK" "$CONF"; then
  die "$CONF exists and is not this script's: not touching a real cluster's configuration"
fi
HOST="$(hostname -s)"
NCPU=$(( $(nproc) < 2 ? $(nproc) : 2 ))
MEM_MB="$(slurmd -C | sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p')"
[ -n "$MEM_MB" ] || die "slurmd -C reported no RealMemory"
# stop daemons of a previous run of this script (its config is ours: checked above)
if [ -e "$CONF" ]; then scontrol shutdown >/dev/null 2>&1 || true; sleep 2; fi
mkdir -p /etc/slurm "$STATE/ctld" "$STATE/spool" "$STATE/log"
cat >"$CONF" <<EOF
$MARK
ClusterName=stallscope-test
SlurmctldHost=$HOST(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$STATE/ctld
SlurmdSpoolDir=$STATE/spool
SlurmctldPidFile=$STATE/slurmctld.pid
SlurmdPidFile=$STATE/slurmd.pid
SlurmctldLogFile=$STATE/log/slurmctld.log
SlurmdLogFile=$STATE/log/slurmd.log
# no cgroups in a container: track processes by their parent, no task binding
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SlurmdParameters=config_overrides
JobAcctGatherType=jobacct_gather/none
# no slurmdbd: sacct has nothing to read (see the header of tests/cluster/run_local_slurm.sh)
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
# finished jobs stay visible to squeue this long (s): the plugin's squeue status query relies on it
MinJobAge=300
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$NCPU RealMemory=$MEM_MB State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
/usr/sbin/slurmctld
/usr/sbin/slurmd
stop_daemons() {
  if [ "${STALLSCOPE_SLURM_KEEP:-0}" != 1 ]; then
    scontrol shutdown >/dev/null 2>&1 || true
    if [ "${STARTED_MUNGE:-0}" = 1 ] && [ -s /run/munge/munged.pid ]; then kill "$(cat /run/munge/munged.pid)" 2>/dev/null || true; fi
  fi
}
trap stop_daemons EXIT
for _ in $(seq 60); do
  state="$(sinfo -h -n "$HOST" -o %t 2>/dev/null || true)"
  [ "$state" = idle ] && break
  case "$state" in down*|drain*) scontrol update nodename="$HOST" state=resume >/dev/null 2>&1 || true;; esac
  sleep 1
done
[ "$state" = idle ] || { tail -20 "$STATE/log/slurmd.log" "$STATE/log/slurmctld.log" >&2; die "node $HOST is '$state', not idle"; }
say "cluster up: $(sinfo -h -o '%P %D node(s) %c CPUs %m MB %t')"
say "sacct on this cluster: $(sacct -X -n 2>&1 | head -1) (exit $(sacct -X -n >/dev/null 2>&1; echo $?))"

# --- 4. the plugin (the `cluster` extra of pyproject.toml) ---
mapfile -t EXTRA < <("$PY" - "$ROOT/pyproject.toml" <<'EOF'
import sys, tomllib
print("\n".join(tomllib.load(open(sys.argv[1], "rb"))["project"]["optional-dependencies"]["cluster"]))
EOF
)
"$PY" -m pip install -q "${EXTRA[@]}" 2>&1 | grep -v '^WARNING: Location' || true
say "plugin: $("$PY" -m pip show snakemake-executor-plugin-slurm 2>/dev/null | sed -n 's/^Version: //p')"

# --- 5. two scratch copies, the same workflow through SLURM and locally ---
copy_checkout() {  # $1 = destination: the tracked files (a clean checkout), tools/checkout_copy.py
  mkdir -p "$1"
  if [ -n "${STALLSCOPE_SLURM_FROM:-}" ]; then
    git -C "$ROOT" archive "$STALLSCOPE_SLURM_FROM" | tar -x -C "$1"
    git -C "$ROOT" rev-parse --short "$STALLSCOPE_SLURM_FROM" >"$1/COMMIT"
  else
    "$PY" "$ROOT/tools/checkout_copy.py" "$1"  # tracked links stay links (analysis/resources/)
    git -C "$ROOT" rev-parse --short HEAD >"$1/COMMIT"
  fi
}
# a finished local run that made the same products as the tested tree would (see STALLSCOPE_SLURM_LOCAL above)
reusable_local() {
  local dir="$1" old new
  [ -s "$dir/COMMIT" ] && [ -f "$dir/reports/index.html" ] && [ -n "${STALLSCOPE_SLURM_FROM:-}" ] || return 1
  old="$(cat "$dir/COMMIT")"; new="$(git -C "$ROOT" rev-parse "$STALLSCOPE_SLURM_FROM")"
  git -C "$ROOT" diff --quiet "$old" "$new" -- . ':(exclude)tests' ':(exclude)docs' ':(exclude)benchmarks' \
    ':(exclude)workflow/profiles' ':(exclude)*.md'
}
export PATH="$BIN:$PATH" OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1
CFG="campaign={kind: simulated, name: $CAMPAIGN}"
read -r -a TARGETS <<<"${STALLSCOPE_SLURM_TARGETS:-}"
rm -rf "$WORK/slurm"
copy_checkout "$WORK/slurm"

say "workflow '$CAMPAIGN' through SLURM (log: $WORK/slurm.log)"
t0=$(date +%s)
rc=0
(cd "$WORK/slurm" && snakemake "${TARGETS[@]}" --profile workflow/profiles/slurm --config "$CFG" \
   --slurm-status-command squeue --slurm-init-seconds-before-status-checks 5 --seconds-between-status-checks 5 \
   --slurm-keep-successful-logs) >"$WORK/slurm.log" 2>&1 || rc=$?
t_slurm=$(( $(date +%s) - t0 ))
n_sub=$(grep -c 'has been submitted with SLURM jobid' "$WORK/slurm.log" || true)
say "SLURM run: exit $rc, ${t_slurm} s, $n_sub SLURM jobs submitted"
[ "$rc" = 0 ] || { grep -B2 -A12 'Error in rule' "$WORK/slurm.log" | head -60 >&2 || tail -5 "$WORK/slurm.log" >&2
                   die "the workflow failed through SLURM (log: $WORK/slurm.log)"; }

LOCAL="$WORK/local"
if [ -n "${STALLSCOPE_SLURM_LOCAL:-}" ] && reusable_local "$STALLSCOPE_SLURM_LOCAL"; then
  LOCAL="$STALLSCOPE_SLURM_LOCAL"
  say "reusing the local run in $LOCAL (commit $(cat "$LOCAL/COMMIT"): same product-making tree as $(cat "$WORK/slurm/COMMIT"))"
else
  [ -z "${STALLSCOPE_SLURM_LOCAL:-}" ] || say "not reusing $STALLSCOPE_SLURM_LOCAL (not a finished run of an equivalent tree)"
  rm -rf "$LOCAL"
  copy_checkout "$LOCAL"
fi
if [ "$LOCAL" = "$WORK/local" ]; then
  say "workflow '$CAMPAIGN' locally, snakemake -j2 (log: $WORK/local.log)"
  t0=$(date +%s)
  (cd "$LOCAL" && snakemake "${TARGETS[@]}" -j2 --config "$CFG") >"$WORK/local.log" 2>&1 \
    || { tail -30 "$WORK/local.log" >&2; die "the local run failed"; }
  t_local="$(( $(date +%s) - t0 )) s"
  say "local run: ${t_local}"
else
  t_local="(reused)"
fi

# --- 6. same products? ---
rc=0
"$PY" "$ROOT/tests/cluster/compare_products.py" "$WORK/slurm" "$LOCAL" --json "$WORK/compare.json" || rc=$?
say "SLURM ${t_slurm} s ($n_sub jobs) vs local ${t_local}; comparison exit $rc (details: $WORK/compare.json)"
exit $rc
