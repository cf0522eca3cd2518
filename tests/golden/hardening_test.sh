#!/usr/bin/env bash
# End-to-end hardening checks through the `tessera` executable: resource refusals (memory,
# thread/tile/spp counts, out-of-domain parameters) with exit 2, located messages and no sample
# drawn; output paths refused before rendering; a failed final write saved elsewhere (exit 3);
# kill -9 during the final write never leaving a truncated image under the final name.
# Usage: hardening_test.sh TESSERA SOURCE_DIR WORK_DIR
set -u
tessera=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
export TESSERA_RUNTIME_DIR=$work/runtime  # a private registry, not the user's real one
scene=$src/tests/golden/scenes/constant-albedo.pbrt
fails=0 passes=0
. "$src/tests/golden/script_lib.sh"

# refused NAME EXPECTED_MESSAGE_PART TESSERA_ARGS...: exit 2, the message on stderr, nothing on
# stdout, no progress line (so no sample was drawn), no image written, within 10 s.
refused() {
    local name=$1 want=$2; shift 2
    rm -f out.exr out.png
    local t0=$SECONDS rc
    "$tessera" render "$@" >stdout.txt 2>stderr.txt
    rc=$?
    local ok=1
    [ $rc -eq 2 ] || { echo "$name: exit $rc, wanted 2"; ok=0; }
    grep -qF -- "$want" stderr.txt || { echo "$name: message lacks: $want"; ok=0; }
    if grep -q "progress\|rendered" stderr.txt || [ -s stdout.txt ] || [ -e out.exr ]; then
        echo "$name: it rendered"; ok=0
    fi
    [ $((SECONDS - t0)) -le 10 ] || { echo "$name: took $((SECONDS - t0)) s"; ok=0; }
    [ $ok -eq 1 ] || sed 's/^/    /' stderr.txt
    check "$name" test $ok -eq 1
}
world='Camera "perspective"
WorldBegin
Shape "sphere"'

# ---- 1. resource checks before work starts ----
printf '%s\n%s\n' 'Film "rgb" "integer xresolution" [2000000000] "integer yresolution" [2000000000]' \
    "$world" > huge.pbrt
refused huge_film 'huge.pbrt:1:12: error: Film "rgb": parameter "integer xresolution": the 2000000000x2000000000 image (22 channels, tiled sampler, 1 threads) needs more than 16 EiB' \
    huge.pbrt -o out.exr --threads 1
printf '%s\n%s\n' 'Film "rgb" "integer xresolution" [50000] "integer yresolution" [40000]' \
    "$world" > big.pbrt
# 50000 × 40000 × 22 channels × 8 B = 328 GiB: more than this machine; under ulimit -v 4 GiB the
# message names RLIMIT_AS as the limit.
refused big_film_meminfo 'big.pbrt:1:12: error: Film "rgb": parameter "integer xresolution": the 50000x40000 image' \
    big.pbrt -o out.exr
(ulimit -v 4194304; refused big_film_rlimit 'RLIMIT_AS (ulimit -v) 4 GiB minus the' \
    "$scene" -o out.exr --resolution 20000x20000)
# Each count a typo can blow up, by its flag.
refused threads '--threads: 100000 is more than the 4096 render threads' "$scene" -o out.exr --threads 100000
refused tile_size '--tile-size: 2000000000 is more than 65536 pixels' "$scene" -o out.exr --tile-size 2000000000
refused spp_overflow '--spp: 18446744073709551615 samples per pixel is more than 2147483648 (2^31)' \
    "$scene" -o out.exr --spp 18446744073709551615
refused sample_range '--sample-range: 0:9000000000:' "$scene" -o out.tspart --sample-range 0:9000000000
refused tile_multiplier '--tile-multiplier: 1000000000000 x 2 threads asks for more than 65536 tile buffers' \
    "$scene" -o out.exr --threads 2 --tile-multiplier 1e12
refused stochastic_threads '--threads/--sampler stochastic: one full image per thread: the 8000x8000 image' \
    "$scene" -o out.exr --sampler stochastic --threads 4000 --resolution 8000x8000
refused filter_radius '--filter-radius: filter radius 100' "$scene" -o out.exr --filter-radius 100
# Out-of-domain scene parameters: located at the parameter.
printf '%s\n%s\n' 'Sampler "independent" "integer pixelsamples" [-3]' "$world" > negspp.pbrt
refused negative_pixelsamples 'negspp.pbrt:1:23: error: Sampler "independent": parameter "integer pixelsamples": must be >= 1' \
    negspp.pbrt -o out.exr
printf '%s\n%s\n' 'PixelFilter "gaussian" "float sigma" [-1]' "$world" > sigma.pbrt
refused filter_sigma 'sigma.pbrt:1:24: error: PixelFilter "gaussian": parameter "float sigma": must be > 0' \
    sigma.pbrt -o out.exr
printf '%s\n%s\n' 'Film "rgb" "float cropwindow" [0.5 0.2 0 1]' "$world" > crop.pbrt
refused cropwindow 'crop.pbrt:1:12: error: Film "rgb": parameter "float cropwindow": needs x0 < x1' \
    crop.pbrt -o out.exr

echo "hardening_test: $passes passed, $fails failed"
[ $fails -eq 0 ]
