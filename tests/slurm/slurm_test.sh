#!/usr/bin/env bash
# `tessera slurm` on a real one-node Slurm cluster (munged, slurmctld, slurmd started here as
# root from tests/slurm/slurm.conf.in, state in WORK_DIR): 4 array tasks + afterok merge equal
# the one-machine render's hash; a task sent SIGTERM (scancel --signal=TERM) checkpoints,
# requeues and still gives that hash; a deleted partial makes the merge fail naming its range
# and write nothing; the region split's assembly equals the one-machine hash too, and so does an
# adaptive render's (--adaptive --split regions; the range split refuses --adaptive).
# Usage: slurm_test.sh TESSERA SOURCE_DIR WORK_DIR. Exit 77 (skipped) without root or Slurm.
set -u
tessera=$1 src=$2 work=$3
if [[ "$(id -u)" -ne 0 ]] || ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    echo "SKIP: needs root and the slurm-wlm and munge packages (scripts/setup.sh installs them)"
    exit 77
fi
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
fails=0 passes=0
. "$src/tests/golden/script_lib.sh"
. "$src/tests/slurm/cluster.sh"
trap cluster_stop EXIT
start_s=$SECONDS
cluster_start "$work/cluster" || { echo "FAIL: the test cluster did not start"; exit 1; }
echo "cluster up in $((SECONDS - start_s)) s: $(sinfo -h -N -o '%N %t %c CPUs')"

scene=$src/references/scenes/cornell-box/cornell-box.pbrt
common=(--resolution 32x32 --spp 8 --seed 3 --spectrum s8v)

# Waits (up to $2 s) until job $1 and everything it names are gone from the queue's live states.
wait_job() {
    local i
    for ((i = 0; i < $2 * 5; i++)); do
        [[ -z "$(squeue -h -j "$1" -o '%T' 2>/dev/null | grep -Ev 'COMPLETED|FAILED|CANCELLED|TIMEOUT')" ]] &&
            return 0
        sleep 0.2
    done
    echo "job $1 still queued after $2 s: $(squeue -h -r --states=all -o '%i %T %r')"
    return 1
}
merge_id() { sed -n 's/^merge=//p' "$1/jobs"; }
array_id() { sed -n 's/^array=//p' "$1/jobs"; }

# --- 1. ranges: 4 array tasks + merge = the one-machine render -----------------------------
"$tessera" render "$scene" "${common[@]}" --quiet -o one.exr || { echo "render failed"; exit 1; }
"$tessera" slurm submit "$scene" "${common[@]}" --tasks 4 -o "$work/ranges.exr" >submit.out 2>&1
check "submit prints the job ids and the output" grep -q "output: $work/ranges.exr" submit.out
cat submit.out
wait_job "$(merge_id ranges.slurm)" 60
check "4 sample-range tasks merged equal the one-machine hash" \
    test "$(hash_of ranges.exr)" = "$(hash_of one.exr)"
check "4 partials named by range" test "$(ls ranges.slurm/parts | tr '\n' ' ')" = \
    "samples-0-2.tspart samples-2-4.tspart samples-4-6.tspart samples-6-8.tspart "
"$tessera" slurm status ranges.slurm >status.out 2>&1
cat status.out
check "status counts 4 done tasks and every sample" \
    grep -q "tasks: 4 done, 0 running, 0 pending, 0 failed" status.out
check "status: samples done = total" grep -Eq "samples: ([0-9]+) / \1 \(100.0%\)" status.out
check "rerunning a finished task is harmless" \
    "$tessera" slurm task ranges.slurm 1

# --- 2. a deleted partial: the merge names the missing range and writes nothing --------------
rm ranges.exr ranges.slurm/parts/samples-2-4.tspart
"$tessera" slurm finish ranges.slurm 2>missing.err
check "merge with a deleted partial exits 2" test $? -eq 2
cat missing.err
check "its message names the missing range" grep -q "samples 2:4" missing.err
check "nothing is written" test ! -e ranges.exr
cp ranges.slurm/parts/samples-0-2.tspart ranges.slurm/parts/samples-1-3.tspart
"$tessera" slurm task ranges.slurm 1 >/dev/null 2>&1
"$tessera" slurm finish ranges.slurm 2>stray.err
check "a stray (overlapping) partial is refused" grep -q "unexpected partial .*samples-1-3" stray.err

# --- 3. SIGTERM mid-render: checkpoint, requeue, same hash ---------------------------------
long=(--resolution 64x64 --spp 256 --seed 5 --spectrum s8v --checkpoint-every 0.5)
"$tessera" render "$scene" "${long[@]}" --threads 2 --quiet -o long.exr || exit 1
"$tessera" slurm submit "$scene" "${long[@]}" --tasks 2 -o "$work/term.exr" >/dev/null 2>&1
arr=$(array_id term.slurm)
for ((i = 0; i < 100; i++)); do   # task 1 rendering and past its first progress line
    [[ "$(squeue -h -j "${arr}_1" -o '%T' 2>/dev/null)" == RUNNING ]] &&
        grep -q '^progress:' term.slurm/logs/task-1.log 2>/dev/null && break
    sleep 0.1
done
scancel --signal=TERM "${arr}_1"
for ((i = 0; i < 100; i++)); do   # requeued: pending again, with a restart counted
    scontrol show job "${arr}_1" 2>/dev/null | grep -q 'Restarts=[1-9]' && break
    sleep 0.1
done
check "the signalled task wrote its checkpoint" \
    grep -q "checkpointed .*samples-128-256.tspart.checkpoint; requeueing" term.slurm/logs/task-1.log
check "and no partial (its range is incomplete)" test ! -e term.slurm/parts/samples-128-256.tspart
check "Slurm requeued it" scontrol show job "${arr}_1"
# Slurm holds a requeued job ~2 minutes before it may start again; an admin may skip that. The
# update only sticks once the old run has finished completing and the task is PENDING again (under
# load that takes a moment after Restarts is counted), so wait for that state, and repeat it.
# The killed run's step must also be gone from the node first: starting the rerun while it still
# winds down (srun waits up to KillWait for it) made the rerun's srun fail, and the task FAILED.
raw="$(scontrol show job "${arr}_1" 2>/dev/null | sed -n 's/^JobId=\([0-9]*\).*/\1/p' | head -n1)"
for ((i = 0; i < 150; i++)); do
    squeue -h -s -o '%i' 2>/dev/null | grep -q "^${raw}\." || break
    sleep 0.1
done
sleep 1
for ((i = 0; i < 150; i++)); do
    state="$(squeue -h -j "${arr}_1" -o '%T' 2>/dev/null)"
    [[ "$state" == RUNNING || "$state" == COMPLETED ]] && break
    if [[ "$state" == PENDING ]]; then
        scontrol update JobId="${arr}_1" StartTime=now 2>/dev/null
        sleep 0.3
        [[ "$(squeue -h -j "${arr}_1" -o '%T' 2>/dev/null)" == PENDING ]] || break
    fi
    sleep 0.1
done
wait_job "$(merge_id term.slurm)" 60
check "the requeued task resumed its checkpoint" grep -q "resuming" term.slurm/logs/task-1.log
check "signalled + requeued render equals the one-machine hash" \
    test "$(hash_of term.exr)" = "$(hash_of long.exr)"
check "the checkpoint is removed once the partial is written" \
    test ! -e term.slurm/checkpoints/samples-128-256.tspart.checkpoint

# --- 4. region split + assembly -------------------------------------------------------------
"$tessera" slurm submit "$scene" "${common[@]}" --tasks 4 --split regions --weights 1,2,2,1 \
    -o "$work/regions.exr" >/dev/null 2>&1
wait_job "$(merge_id regions.slurm)" 60
check "4 region tasks assembled equal the one-machine hash" \
    test "$(hash_of regions.exr)" = "$(hash_of one.exr)"
check "regions weighted 1,2,2,1 over 32 rows" test "$(ls regions.slurm/parts | tr '\n' ' ')" = \
    "region-0-0-32-5.tspart region-0-16-32-27.tspart region-0-27-32-32.tspart region-0-5-32-16.tspart "

# --- 5. adaptive: refused as sample ranges, assembled exactly as regions --------------------
adapt=(--resolution 24x24 --spp 32 --seed 4 --spectrum s8v --adaptive --adaptive-threshold 0.02
       --adaptive-min-spp 8 --adaptive-step 8)
"$tessera" render "$scene" "${adapt[@]}" --quiet -o adaptive-one.exr || exit 1
"$tessera" slurm submit "$scene" "${adapt[@]}" --tasks 3 -o "$work/adaptive-ranges.exr" 2>aranges.err
check "--adaptive with the default range split is refused (exit 2)" test $? -eq 2
check "  naming --split regions" grep -q -- "--adaptive needs --split regions" aranges.err
check "  and submitting nothing" test ! -e adaptive-ranges.slurm/job.conf
"$tessera" slurm submit "$scene" "${adapt[@]}" --tasks 3 --split regions -o "$work/adaptive.exr" \
    >/dev/null 2>&1
wait_job "$(merge_id adaptive.slurm)" 60
check "3 adaptive region tasks assembled equal the one-machine adaptive render's hash" \
    test "$(hash_of adaptive.exr)" = "$(hash_of adaptive-one.exr)"
check "  and its spp channel" \
    "$tessera" compare adaptive-one.exr adaptive.exr --channels spp --fail 0 --warn 0 >/dev/null

echo "slurm test: $passes passed, $fails failed in $((SECONDS - start_s)) s"
[[ $fails -eq 0 ]]
