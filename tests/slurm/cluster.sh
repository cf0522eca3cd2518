# A one-node Slurm cluster for the tests, sourced by slurm_test.sh: cluster_start DIR starts
# munged, slurmctld and slurmd as root from tests/slurm/slurm.conf.in with state and spool under
# DIR and waits for the node to be idle; cluster_stop stops the three daemons by their PIDs.
# After cluster_start, SLURM_CONF points the Slurm commands (sbatch, squeue, ...) at it.

cluster_dir=""
cluster_pids=()

cluster_log_tail() {
    local f
    for f in "$cluster_dir"/slurmctld.log "$cluster_dir"/slurmd.log "$cluster_dir"/munge/munged.log; do
        [[ -f "$f" ]] && { echo "--- $f (last 20 lines)"; tail -n 20 "$f"; }
    done
}

# A free TCP port on the loopback (the kernel's choice), so two test runs do not collide.
cluster_free_port() {
    python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'
}

cluster_start() {
    cluster_dir="$1"
    local conf_in
    conf_in="$(dirname "${BASH_SOURCE[0]}")/slurm.conf.in"
    if [[ "$(id -u)" -ne 0 ]]; then
        echo "cluster.sh: the test cluster's daemons must start as root" >&2
        return 1
    fi
    local exe
    for exe in munged slurmctld slurmd sbatch squeue sinfo scontrol scancel; do
        if ! command -v "$exe" >/dev/null 2>&1; then
            echo "cluster.sh: $exe not found: install slurm-wlm and munge (scripts/setup.sh)" >&2
            return 1
        fi
    done
    mkdir -p "$cluster_dir"/{munge,ctld,spool}
    chmod 700 "$cluster_dir/munge"
    # A fresh munge key for this cluster only (munged wants it private to its user).
    head -c 1024 /dev/urandom >"$cluster_dir/munge/munge.key"
    chmod 600 "$cluster_dir/munge/munge.key"
    munged --force --key-file="$cluster_dir/munge/munge.key" \
        --socket="$cluster_dir/munge/munge.socket" --pid-file="$cluster_dir/munge/munged.pid" \
        --log-file="$cluster_dir/munge/munged.log" --seed-file="$cluster_dir/munge/munged.seed" ||
        { cluster_log_tail; return 1; }
    cluster_pids+=("$(cat "$cluster_dir/munge/munged.pid")")

    local host cpus mem_mb
    host="$(hostname -s)"
    cpus="$(nproc)"
    mem_mb=$(( $(awk '/^MemTotal:/ { print $2 }' /proc/meminfo) / 1024 / 2 ))
    sed -e "s|@HOST@|$host|g" -e "s|@DIR@|$cluster_dir|g" -e "s|@CPUS@|$cpus|g" \
        -e "s|@MEM_MB@|$mem_mb|g" -e "s|@CTLD_PORT@|$(cluster_free_port)|g" \
        -e "s|@SLURMD_PORT@|$(cluster_free_port)|g" "$conf_in" >"$cluster_dir/slurm.conf"
    export SLURM_CONF="$cluster_dir/slurm.conf"

    # -i: ignore any state of an earlier cluster (there is none: the directory is new).
    slurmctld -i -f "$SLURM_CONF" || { cluster_log_tail; return 1; }
    slurmd -f "$SLURM_CONF" || { cluster_log_tail; return 1; }
    local i
    for i in $(seq 1 50); do
        [[ -s "$cluster_dir/slurmctld.pid" && -s "$cluster_dir/slurmd.pid" ]] && break
        sleep 0.2
    done
    [[ -s "$cluster_dir/slurmctld.pid" ]] && cluster_pids+=("$(cat "$cluster_dir/slurmctld.pid")")
    [[ -s "$cluster_dir/slurmd.pid" ]] && cluster_pids+=("$(cat "$cluster_dir/slurmd.pid")")

    for i in $(seq 1 150); do
        if [[ "$(sinfo -h -N -o '%t' 2>/dev/null | head -n 1)" == "idle" ]]; then
            return 0
        fi
        sleep 0.2
    done
    echo "cluster.sh: the node did not become idle within 30 s (sinfo: $(sinfo -h -N 2>&1))" >&2
    cluster_log_tail
    return 1
}

# Stops the daemons this cluster_start started, by PID, newest first; waits for them to exit.
cluster_stop() {
    local i pid
    for ((i = ${#cluster_pids[@]} - 1; i >= 0; i--)); do
        pid="${cluster_pids[i]}"
        kill -TERM "$pid" 2>/dev/null || true
    done
    for pid in "${cluster_pids[@]}"; do
        for i in $(seq 1 50); do
            kill -0 "$pid" 2>/dev/null || break
            sleep 0.1
        done
        kill -0 "$pid" 2>/dev/null && kill -KILL "$pid" 2>/dev/null
    done
    cluster_pids=()
}
