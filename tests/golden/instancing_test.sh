#!/usr/bin/env bash
# Object instancing (Embree instances) renders the same picture as the same geometry written out
# flat; compared with OpenImageIO's idiff as an independent comparator.
# Usage: instancing_test.sh TESSERA SOURCE_DIR WORK_DIR
set -eu
tessera=$1 src=$2 work=$3
mkdir -p "$work" && cd "$work"
opts=(--spp 16 --seed 5 --spectrum s8v --quiet)
"$tessera" render "$src/tests/golden/scenes/instancing-instanced.pbrt" "${opts[@]}" -o inst.exr
"$tessera" render "$src/tests/golden/scenes/instancing-flat.pbrt" "${opts[@]}" -o flat.exr
# Same samples, same shading: only float rounding of the instance transform may differ.
idiff -fail 1e-4 -failpercent 0.5 inst.exr flat.exr
