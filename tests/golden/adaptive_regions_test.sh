#!/usr/bin/env bash
# Adaptive renders split by region: three --crop partials (-o NAME.tspart, each with other
# threads and tile sizes) assembled by `tessera merge --regions` equal the one-machine
# `tessera render --adaptive`: the same hash (every channel, spp and error included), the same
# per-pixel sample counts (the spp channel alone) and the same mean spp / share stopped early.
# Refusals: regions of different adaptive rules, an adaptive region with a uniform one, adaptive
# partials merged as sample ranges, and --adaptive with --sample-range.
# Usage: adaptive_regions_test.sh TESSERA SOURCE_DIR WORK_DIR
set -u
tessera=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
scene=$src/references/scenes/cornell-box/cornell-box.pbrt
# A threshold that stops some pixels at the minimum and runs others to the maximum.
base=(--resolution 32x32 --spp 64 --seed 3 --spectrum s8v --adaptive --adaptive-min-spp 8
      --adaptive-step 8)
common=("${base[@]}" --adaptive-threshold 0.01)
other=("${base[@]}" --adaptive-threshold 0.02)
fails=0 passes=0
. "$src/tests/golden/script_lib.sh"

"$tessera" render "$scene" "${common[@]}" --threads 2 -o full.exr 2>full.err ||
    { cat full.err; echo "render failed"; exit 1; }
"$tessera" render "$scene" "${common[@]}" --quiet --threads 1 --crop 0,0,32,10 -o r1.tspart
"$tessera" render "$scene" "${common[@]}" --quiet --threads 2 --tile-size 8 --crop 0,10,32,21 -o r2.tspart
"$tessera" render "$scene" "${common[@]}" --quiet --threads 2 --tile-size 5 --crop 0,21,32,32 -o r3.tspart
check "adaptive regions assemble (exit 0)" "$tessera" merge --regions r3.tspart r1.tspart r2.tspart -o asm.exr 2>asm.err
check "the assembly equals the one-machine adaptive render's hash" \
    test "$(hash_of asm.exr)" = "$(hash_of full.exr)"
# The spp channel alone (each pixel's sample count) and the error channel, compared exactly; an
# assembly of regions of another threshold differs there (the comparison can fail).
check "the spp channel equals the render's" \
    "$tessera" compare full.exr asm.exr --channels spp --fail 0 --warn 0 >/dev/null
check "the error channel equals the render's" \
    "$tessera" compare full.exr asm.exr --channels error --fail 0 --warn 0 >/dev/null
check "the stats line (mean spp, share stopped early) is the render's" \
    test "$(grep '^adaptive:' asm.err)" = "$(grep '^adaptive:' full.err)"
check "some pixels stopped early and some did not (the test can tell)" \
    grep -Eq '^adaptive: mean ([1-5][0-9]|[89])\.[0-9]+ spp \(maximum 64\), ([1-9][0-9]?)\.[0-9] % ' full.err
check "a region alone differs" \
    test "$("$tessera" merge --regions r1.tspart r2.tspart -o part.exr 2>/dev/null && hash_of part.exr)" != "$(hash_of full.exr)"
# A merge of the assembly as a partial again, then written: the same image.
check "assembled to a partial, then written, equals too" \
    bash -c "\"$tessera\" merge --regions r1.tspart r2.tspart r3.tspart -o asm.tspart 2>/dev/null &&
             \"$tessera\" merge --regions asm.tspart -o asm2.exr 2>/dev/null &&
             test \"\$(\"$tessera\" hash asm2.exr)\" = \"\$(\"$tessera\" hash full.exr)\""

# Different adaptive rules, or a uniform region among adaptive ones: refused naming the file.
"$tessera" render "$scene" "${other[@]}" --quiet --crop 0,21,32,32 -o t3.tspart
for r in 0,0,32,10 0,10,32,21; do
    "$tessera" render "$scene" "${other[@]}" --quiet --crop $r -o "t-$r.tspart"
done
"$tessera" merge --regions t-*.tspart t3.tspart -o other.exr 2>/dev/null
check "regions of another threshold assemble" test -s other.exr
check "  with other spp (negative control)" \
    bash -c "! \"$tessera\" compare full.exr other.exr --channels spp --fail 0 --warn 0 >/dev/null"
"$tessera" merge --regions r1.tspart r2.tspart t3.tspart -o bad.exr 2>rule.err
check "another adaptive threshold exits 2" test $? -eq 2
check "  and names the file and both rules" \
    grep -q "t3.tspart is another picture than r1.tspart: its sampling is adaptive threshold=0.02.*that of the first is adaptive threshold=0.01" rule.err
check "  and writes nothing" test ! -e bad.exr
"$tessera" render "$scene" --resolution 32x32 --spp 64 --seed 3 --spectrum s8v --quiet --crop 0,21,32,32 -o u3.tspart
"$tessera" merge --regions r1.tspart r2.tspart u3.tspart -o bad.exr 2>mixed.err
check "a uniform region among adaptive ones exits 2" test $? -eq 2
check "  naming the file and 'uniform sampling'" grep -q "u3.tspart is another picture .*none (uniform sampling)" mixed.err
"$tessera" merge r1.tspart -o bad.exr 2>range.err
check "adaptive partials merged as sample ranges exit 2" test $? -eq 2
check "  naming the file and --regions" grep -q "r1.tspart is a partial of an adaptive render.*--regions" range.err
"$tessera" render "$scene" "${common[@]}" --quiet --sample-range 0:8 -o x.tspart 2>sr.err
check "--adaptive with --sample-range exits 2" test $? -eq 2
check "  naming both flags and the region split" grep -q -- "--sample-range cannot be combined with --adaptive.*--split regions" sr.err
check "  and writes nothing" test ! -e x.tspart

# The Slurm task path without Slurm (submit --dry-run writes the job directory; `slurm task`
# and `slurm finish` are what the array tasks and the merge job run): a region task sent
# SIGTERM mid-render leaves its adaptive checkpoint and no partial, its rerun resumes it, and
# the assembly equals the one-machine render.
long=(--resolution 48x48 --spp 512 --seed 4 --spectrum s8v --adaptive --adaptive-threshold 0.003
      --adaptive-min-spp 8 --adaptive-step 8)
"$tessera" render "$scene" "${long[@]}" --quiet -o long.exr
"$tessera" slurm submit "$scene" "${long[@]}" --checkpoint-every 0.2 --tasks 2 --split regions \
    --dir "$work/job" -o "$work/job.exr" --dry-run >/dev/null
ckpt=job/checkpoints/region-0-0-48-24.tspart.checkpoint
"$tessera" slurm task job 0 2>task0.err &
pid=$!
wait_for 60 test -e "$ckpt"
kill -TERM $pid
wait $pid
check "a region task sent SIGTERM exits 143" test $? -eq 143
check "  leaving its checkpoint" test -e "$ckpt"
check "  and no partial" test ! -e job/parts/region-0-0-48-24.tspart
"$tessera" slurm task job 0 2>task0-rerun.err
check "its rerun exits 0" test $? -eq 0
check "  resuming the checkpoint" grep -q "resuming .*region-0-0-48-24.tspart.checkpoint" task0-rerun.err
check "  and removing it" test ! -e "$ckpt"
check "the other task renders" "$tessera" slurm task job 1 2>/dev/null
check "slurm finish assembles them" "$tessera" slurm finish job 2>/dev/null
check "the resumed adaptive regions equal the one-machine render's hash" \
    test "$(hash_of job.exr)" = "$(hash_of long.exr)"

echo "$passes passed, $fails failed"
test $fails -eq 0
