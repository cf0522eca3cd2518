#!/usr/bin/env bash
# Bilinear patches end to end: a malformed bilinearmesh exits 2 naming file:line:col and the
# parameter; planar patches render the picture of the same quads as triangle pairs (same samples:
# only float rounding may differ; compared with OpenImageIO's idiff); a bilinear-patch emitter
# agrees with its two-triangle version by the z-test against an 8-run reference (mean +
# variance), since the two area lights are sampled differently.
# Usage: bilinear_test.sh TESSERA SOURCE_DIR WORK_DIR
set -eu
tessera=$1 src=$2 work=$3
scenes=$src/tests/golden/scenes
mkdir -p "$work" && cd "$work"

# 1. Malformed meshes: exit 2, message at the parameter.
expect_error() {  # expect_error NAME SHAPE-LINE TEXT...
    local name=$1 shape=$2
    shift 2
    printf 'Camera "perspective"\nWorldBegin\n%s\n' "$shape" >"$name.pbrt"
    set +e
    "$tessera" render "$name.pbrt" --spp 1 --resolution 4x4 --quiet -o "$name.exr" 2>"$name.err"
    local rc=$?
    set -e
    if [ "$rc" -ne 2 ]; then echo "$name: exit $rc, expected 2"; cat "$name.err"; exit 1; fi
    for text in "$name.pbrt:3:" "$@"; do
        grep -qF -- "$text" "$name.err" || { echo "$name: no '$text' in:"; cat "$name.err"; exit 1; }
    done
}
P4='"point3 P" [0 0 0 1 0 0 0 1 0 1 1 0]'
expect_error count "Shape \"bilinearmesh\" $P4 \"integer indices\" [0 1 2 3 0]" \
    '"integer indices"' 'multiple of 4'
expect_error range "Shape \"bilinearmesh\" $P4 \"integer indices\" [0 1 2 7]" \
    '"integer indices"' 'out of range'
expect_error uv "Shape \"bilinearmesh\" $P4 \"point2 uv\" [0 0 1 1]" '"point2 uv"'
expect_error normals "Shape \"bilinearmesh\" $P4 \"normal N\" [0 0 1 0 0 1]" '"normal N"'

# 2. Planar patches = triangle pairs, sample for sample.
opts=(--spp 8 --seed 3 --spectrum s8v --quiet)
"$tessera" render "$scenes/bilinear-quad.pbrt" "${opts[@]}" -o quad.exr
"$tessera" render "$scenes/bilinear-quad-triangles.pbrt" "${opts[@]}" -o quad-tri.exr
idiff -fail 1e-4 -failpercent 0.5 quad.exr quad-tri.exr

# 3. Emitter (direct lighting: light sampling and BSDF-sampled hits of the emitter, MIS): the
# reference is the triangle version as 8 sample ranges of 64 spp (mean of 512 spp and the
# per-sample variance); the bilinear version at 128 spp with another seed must pass the z-test.
# The whole-image Z per channel decides (it fails for an emitter 3 % too bright: Z ≈ 5); with
# only 8 runs behind each pixel's variance the per-pixel |z| is t-tailed, hence --zfailpercent 2.
eopts=(--spectrum s8v --filter box --integrator direct --quiet)
for k in 0 1 2 3 4 5 6 7; do
    "$tessera" render "$scenes/bilinear-emitter-triangles.pbrt" "${eopts[@]}" --spp 512 --seed 1 \
        --sample-range $((k * 64)):$(((k + 1) * 64)) -o "part$k.tspart"
    "$tessera" merge "part$k.tspart" -o "run$k.exr"
done
"$tessera" merge part?.tspart -o reference.exr
"$tessera" compare --make-variance variance.exr --spp 64 --quiet run?.exr
"$tessera" render "$scenes/bilinear-emitter.pbrt" "${eopts[@]}" --spp 128 --seed 2 -o emitter.exr
"$tessera" compare emitter.exr reference.exr --variance variance.exr --channels R,G,B \
    --zfailpercent 2
