#!/usr/bin/env bash
# Builds Tessera (through setup.sh, quick when already done), renders the measured Cornell box
# and prints the absolute paths of the EXR and PNG. Idempotent: re-running overwrites out/.
# Usage: scripts/demo.sh [extra `tessera render` flags, e.g. --spp 16]
# Environment: BUILD_DIR (default build), OUT_DIR (default out), and setup.sh's knobs.
set -Eeuo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo_root"

step="setup (scripts/setup.sh)"
trap 'echo "demo.sh: FAILED during: ${step} (exit $?)" >&2' ERR

# The demo renders with the plain build; a sanitizer in the environment would pick build-<san>.
# Build chatter goes to stderr so that stdout is just the two paths.
# Only the tessera target (and the OpenImageIO module it loads): the tests build in test.sh.
env -u TESSERA_SANITIZE TARGET="${TARGET:-tessera}" bash "$repo_root/scripts/setup.sh" >&2

build_dir="${BUILD_DIR:-build}"
[[ "$build_dir" = /* ]] || build_dir="$repo_root/$build_dir"
out_dir="${OUT_DIR:-out}"
[[ "$out_dir" = /* ]] || out_dir="$repo_root/$out_dir"
scene="$repo_root/references/scenes/cornell-box/cornell-box.pbrt"

step="creating $out_dir"
mkdir -p "$out_dir"

step="rendering $scene"
echo "==> rendering $scene" >&2
"$build_dir/tessera" render "$scene" -o "$out_dir/cornell-box.exr" \
    --png "$out_dir/cornell-box.png" "$@" >&2

step="checking the outputs"
for f in "$out_dir/cornell-box.exr" "$out_dir/cornell-box.png"; do
    [[ -s "$f" ]] || { echo "demo.sh: render finished but $f is missing or empty" >&2; false; }
done
echo "$out_dir/cornell-box.exr"
echo "$out_dir/cornell-box.png"
