# SPDX-License-Identifier: GPL-3.0-or-later
# slurm_cluster.bash — a private one-node Slurm cluster on this machine,
# for tests (sourced, not a test itself).  cluster_start DIR brings up, all
# under DIR: a munge key and munged on its own socket, a slurm.conf naming
# this host as controller and compute node with the machine's cores, and
# slurmctld and slurmd on free ports; it exports SLURM_CONF, so that sbatch,
# squeue, scontrol and scancel talk to this cluster only, and waits until
# sinfo shows the node idle.  cluster_stop cancels its jobs and stops exactly
# the daemons cluster_start started (by the pids it recorded), leaving none
# behind; call it from an EXIT trap.  On failure cluster_start prints why
# (and the daemons' last log lines) and returns 1.
#
# Slurm runs as root here (slurmd must; slurmctld with SlurmUser=root), with
# no accounting database, no cgroups (proctrack/linuxproc) and no system
# file: a real Slurm install on the machine is neither used nor disturbed.
# The configuration is docs/slurm-one-node.conf, the one the docs give.

cluster_daemons=()       # the pids of the daemons started, last first
cluster_dir=
cluster_munge_dir=       # munged's socket and key (see cluster_munge)
cluster_ctld=            # slurmctld's pid, once it answers

# cluster_why MESSAGE: the reason the cluster did not start, with the logs.
cluster_why() {
  echo "slurm cluster: $1"
  local log
  for log in "$cluster_dir"/log/*; do
    [ -s "$log" ] && { echo "--- last lines of $log:"; tail -n 8 "$log"; }
  done
  return 1
}

# cluster_wait SECONDS COMMAND...: poll COMMAND every 0.2 s until it
# succeeds; fail after SECONDS.
cluster_wait() {
  local until=$((SECONDS + $1)); shift
  until "$@" 2>/dev/null; do
    [ $SECONDS -ge $until ] && return 1
    sleep 0.2
  done
}

cluster_alive() { kill -0 "$1" 2>/dev/null; }

# cluster_munge: a fresh key and munged on a socket of its own, in a folder
# of /tmp: munged wants every folder above its socket open to all (it
# checks), which the caller's scratch folder need not be, and the key
# readable by its owner alone.
cluster_munge() {
  cluster_munge_dir=$(mktemp -d /tmp/demon-munge.XXXXXX) || return 1
  local m=$cluster_munge_dir
  chmod 755 "$m" || return 1
  dd if=/dev/urandom of="$m/munge.key" bs=1024 count=1 2>/dev/null && chmod 400 "$m/munge.key" || return 1
  munged --foreground --socket="$m/munge.socket" --key-file="$m/munge.key" \
         --log-file="$cluster_dir/log/munged.log" --pid-file="$m/munged.pid" \
         --seed-file="$m/munged.seed" </dev/null >>"$cluster_dir/log/munged.out" 2>&1 &
  local pid=$!
  cluster_daemons=($pid "${cluster_daemons[@]}")
  cluster_wait 10 eval "test -S '$m/munge.socket' || ! kill -0 $pid" && test -S "$m/munge.socket" ||
    { cluster_why "munged did not start"; return 1; }
}

# cluster_config PORT: docs/slurm-one-node.conf (the file the docs give to
# copy) filled in: slurmctld on PORT, slurmd on PORT+1, everything under
# the cluster's folder, munged's socket, the machine's cores and its memory
# less 1 GB (at least 1 GB).  config_overrides: the node is what the file
# says, whatever slurmd finds.
cluster_config() {
  local d=$cluster_dir host memory
  host=$(hostname -s)
  memory=$(awk '/MemTotal/ { m = int($2 / 1024) - 1024; print (m < 1024 ? 1024 : m) }' /proc/meminfo)
  : >"$d/plugstack.conf"
  sed -e "s/@HOST@/$host/g" -e "s/@CPUS@/$(nproc)/" -e "s/@MEMORY_MB@/$memory/" \
      -e "s/@PORT@/$1/" -e "s/@SLURMD_PORT@/$(($1 + 1))/" \
      -e "s|@DIR@|$d|g" -e "s|@MUNGE_SOCKET@|$cluster_munge_dir/munge.socket|" \
      "$(dirname "${BASH_SOURCE[0]}")/../../docs/slurm-one-node.conf" >"$d/slurm.conf" || return 1
  if grep -v '^#' "$d/slurm.conf" | grep -q @; then
    cluster_why "slurm-one-node.conf: a name left unfilled: $(grep -v '^#' "$d/slurm.conf" | grep -m1 @)"
    return 1
  fi
  cluster_node=$host
}

cluster_ctld_up() { scontrol ping 2>/dev/null | grep -q "is UP"; }
cluster_node_idle() { [ "$(sinfo -h -N -p main -n "$cluster_node" -o %t 2>/dev/null)" = idle ]; }

# cluster_slurm: slurmctld and slurmd, on ports tried until a free pair is
# found (another cluster, a test run beside this one, may hold some).
cluster_slurm() {
  local try port ctld slurmd
  for try in 1 2 3 4 5; do
    port=$((20000 + RANDOM % 20000 * 2))
    cluster_config "$port" || return 1
    rm -rf "$cluster_dir/state" "$cluster_dir/spool"
    mkdir -p "$cluster_dir/state" "$cluster_dir/spool"
    slurmctld -D -i -f "$SLURM_CONF" </dev/null >>"$cluster_dir/log/slurmctld.out" 2>&1 &
    ctld=$!
    cluster_wait 15 eval "cluster_ctld_up || ! kill -0 $ctld"
    if ! cluster_ctld_up; then
      cluster_alive $ctld && { cluster_daemons=($ctld "${cluster_daemons[@]}"); cluster_why "slurmctld does not answer"; return 1; }
      continue                        # it exited: most likely its port was taken
    fi
    cluster_daemons=($ctld "${cluster_daemons[@]}")
    cluster_ctld=$ctld
    slurmd -D -f "$SLURM_CONF" -N "$cluster_node" </dev/null >>"$cluster_dir/log/slurmd.out" 2>&1 &
    slurmd=$!
    cluster_daemons=($slurmd "${cluster_daemons[@]}")
    cluster_wait 20 eval "cluster_node_idle || ! kill -0 $slurmd" && cluster_node_idle && return 0
    cluster_alive $slurmd && { cluster_why "the node is not idle: $(sinfo -h -N -o '%t %E' 2>&1)"; return 1; }
    cluster_kill $slurmd                # it exited (its port taken?): again
    cluster_kill $ctld
    cluster_daemons=("${cluster_daemons[@]:2}")
    cluster_ctld=
  done
  cluster_why "slurmctld and slurmd did not start on any of 5 port pairs"
}

# cluster_start DIR: the cluster, or its reason for failing (status 1).
cluster_start() {
  cluster_dir=$1
  local p
  for p in munged slurmctld slurmd sbatch squeue sinfo scontrol scancel; do
    command -v "$p" >/dev/null ||
      { echo "slurm cluster: '$p' is not on PATH (Debian: apt-get install slurmctld slurmd slurm-client munge)"; return 1; }
  done
  [ "$(id -u)" -eq 0 ] || { echo "slurm cluster: slurmd must run as root (this is $(id -un))"; return 1; }
  mkdir -p "$cluster_dir/log" || return 1
  export SLURM_CONF=$cluster_dir/slurm.conf
  cluster_munge && cluster_slurm
}

# cluster_kill PID: TERM a daemon started here, wait (10 s) for it, then KILL.
cluster_kill() {
  kill -TERM "$1" 2>/dev/null
  cluster_wait 10 eval "! kill -0 $1" || kill -KILL "$1" 2>/dev/null
  wait "$1" 2>/dev/null
}

# cluster_stop_daemons: every daemon started, the last started first.
cluster_stop_daemons() {
  local pid
  for pid in "${cluster_daemons[@]}"; do cluster_kill "$pid"; done
  cluster_daemons=()
  cluster_ctld=
}

# cluster_stop: cancel every job of this cluster, wait for them and their
# steps to end, stop the daemons.
cluster_stop() {
  if [ -n "$cluster_ctld" ] && cluster_ctld_up; then
    scancel --user="$(id -un)" 2>/dev/null
    cluster_wait 20 eval '[ -z "$(squeue -h -o %i 2>/dev/null)" ]' ||
      echo "slurm cluster: jobs still listed at teardown: $(squeue -h 2>&1 | tr '\n' ';')"
    # each job step's slurmstepd holds a socket NODE_JOB.STEP in the spool
    # folder until it has ended
    cluster_wait 10 eval '! compgen -G "$cluster_dir/spool/${cluster_node}_*" >/dev/null' ||
      echo "slurm cluster: job steps still running at teardown: $(cd "$cluster_dir/spool" && echo "${cluster_node}"_*)"
  fi
  cluster_stop_daemons
  [ -n "$cluster_munge_dir" ] && rm -rf "$cluster_munge_dir"
  cluster_munge_dir=
}
