#!/usr/bin/env bash
# End-to-end checks through the `tessera` executable: exit codes and flag errors, --pixel and
# --crop against the full render, --sample-range partials merged by `tessera merge` against
# the whole range, --debug-sample output, and an interrupted render still writing its image.
# Usage: cli_test.sh TESSERA SOURCE_DIR WORK_DIR
set -u
tessera=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
scene=$src/references/scenes/cornell-box/cornell-box.pbrt
common=(--resolution 32x32 --spp 6 --seed 3 --spectrum s8v --quiet)
fails=0 passes=0
. "$src/tests/golden/script_lib.sh"

# Full render, then a crop, a pixel and two sample ranges.
"$tessera" render "$scene" "${common[@]}" --threads 2 -o full.exr || { echo "render failed"; exit 1; }
"$tessera" render "$scene" "${common[@]}" --threads 1 --tile-size 4 --crop 3,5,20,17 -o crop.exr
check "crop equals the full render's pixels" \
    test "$(hash_of crop.exr)" = "$(hash_of full.exr --window 3,5,20,17)"
"$tessera" render "$scene" "${common[@]}" --threads 2 --pixel 9,21 -o pixel.exr
check "pixel equals the full render's pixel" \
    test "$(hash_of pixel.exr)" = "$(hash_of full.exr --window 9,21,10,22)"
"$tessera" render "$scene" "${common[@]}" --sample-range 0:2 -o a.tspart
"$tessera" render "$scene" "${common[@]}" --threads 3 --sample-range 2:6 -o b.tspart
check "merge exits 0" "$tessera" merge a.tspart b.tspart -o merged.exr
check "merged partials equal the whole range" test "$(hash_of merged.exr)" = "$(hash_of full.exr)"
check "a partial alone differs" test "$(hash_of full.exr)" != "$("$tessera" merge a.tspart -o a.exr && hash_of a.exr)"
"$tessera" render "$scene" "${common[@]}" --sample-range 1:3 -o c.tspart
"$tessera" merge a.tspart c.tspart -o bad.exr 2> overlap.err
check "overlapping sample ranges are refused with exit 2" test $? -eq 2
check "overlap message names the ranges" grep -q "0:2" overlap.err

# Flag and scene errors: exit 2, message names the flag or the file:line:col.
"$tessera" render "$scene" --crop 1,2,3 2> e1.err
check "malformed --crop exits 2" test $? -eq 2
check "malformed --crop names the flag" grep -q -- "--crop" e1.err
"$tessera" render "$scene" --spectrum s99x 2> e2.err
check "unknown --spectrum exits 2" test $? -eq 2
check "unknown --spectrum names the flag" grep -q -- "--spectrum" e2.err
printf 'WorldBegin\nShape "sphere" "float radius" "abc"\n' > bad.pbrt
"$tessera" render bad.pbrt 2> e3.err
check "bad scene parameter exits 2" test $? -eq 2
check "bad scene parameter names file:line:col" grep -q "bad.pbrt:2:31" e3.err
printf 'WorldBegin\nShape "torus"\n' > unsupported.pbrt
"$tessera" render unsupported.pbrt 2> e4.err
check "unsupported shape exits 2" test $? -eq 2
check "unsupported shape names the directive" grep -q 'unsupported.pbrt:2:1: error: Shape "torus"' e4.err
# Integrators: other estimators of the same image render with path (one warning, recorded in
# the header); ambientocclusion/aov are refused naming --integrator; --integrator replaces the
# file's choice before it is checked, even an unknown one.
printf 'Integrator "bdpt" "integer maxdepth" [3] "bool visualizestrategies" false\nWorldBegin\nShape "sphere"\n' > bdpt.pbrt
check "bdpt renders" "$tessera" render bdpt.pbrt --spp 1 --resolution 8x8 -o bdpt.exr 2> bdpt.err
check "bdpt: one warning names the substitution" test "$(grep -c 'Integrator "bdpt" is rendered with Tessera.s "path"' bdpt.err)" = 1
check "bdpt: no unused-parameter warning for its own parameters" bash -c "! grep -q 'not used' bdpt.err"
check "bdpt: the header records the substitution" grep -aq 'bdpt -> path' bdpt.exr
check "bdpt: the header keeps maxdepth" grep -aq 'path:maxdepth=3' bdpt.exr
printf 'Integrator "ambientocclusion"\nWorldBegin\nShape "sphere"\n' > ao.pbrt
"$tessera" render ao.pbrt --spp 1 --resolution 8x8 -o ao.exr 2> ao.err
check "ambientocclusion exits 2" test $? -eq 2
check "ambientocclusion is refused naming --integrator at file:line:col" grep -q 'ao.pbrt:1:1: error: Integrator "ambientocclusion".*--integrator' ao.err
check "--integrator overrides a refused file integrator" "$tessera" render ao.pbrt --integrator path --spp 1 --resolution 8x8 -o ao.exr --quiet
printf 'Integrator "frobnicate"\nWorldBegin\nShape "sphere"\n' > unknown-integrator.pbrt
"$tessera" render unknown-integrator.pbrt --spp 1 --resolution 8x8 -o u.exr 2> e10.err
check "an unknown integrator exits 2 naming it" grep -q 'Integrator "frobnicate" is not supported' e10.err
check "--integrator direct overrides an unknown one" "$tessera" render unknown-integrator.pbrt --integrator direct --spp 1 --resolution 8x8 -o u.exr --quiet
"$tessera" render unknown-integrator.pbrt --integrator nope --spp 1 --resolution 8x8 -o u.exr 2> e11.err
check "a bad --integrator names the flag" grep -q -- '--integrator' e11.err

# Alpha cut-outs: a constant and a float texture render; a missing or spectrum texture is a
# located error.
printf 'WorldBegin\nShape "sphere" "float alpha" [0.5]\n' > alpha.pbrt
check "float alpha 0.5 renders" "$tessera" render alpha.pbrt --quiet --spp 2 --resolution 8x8 -o alpha.exr
printf 'WorldBegin\nTexture "c" "float" "checkerboard"\nShape "sphere" "texture alpha" "c"\n' > alphatex.pbrt
check "texture alpha renders" "$tessera" render alphatex.pbrt --quiet --spp 2 --resolution 8x8 -o alphatex.exr
printf 'WorldBegin\nShape "sphere" "texture alpha" "nope"\n' > alphamiss.pbrt
"$tessera" render alphamiss.pbrt --quiet 2> e8.err
check "texture alpha naming no texture exits 2" test $? -eq 2
check "missing alpha texture names file:line:col and the parameter" grep -q 'alphamiss.pbrt:2:16: error: Shape "sphere": parameter "texture alpha": no float texture named "nope"' e8.err
printf 'WorldBegin\nTexture "s" "spectrum" "checkerboard"\nShape "sphere" "texture alpha" "s"\n' > alphaspec.pbrt
"$tessera" render alphaspec.pbrt --quiet 2> e9.err
check "texture alpha naming a spectrum texture exits 2" test $? -eq 2
check "spectrum alpha texture is a located error" grep -q 'alphaspec.pbrt:3:16: error: .*is a spectrum texture' e9.err
"$tessera" render does-not-exist.pbrt 2> e5.err
check "missing scene exits 2" test $? -eq 2
"$tessera" render "$scene" --threads 0 2> e6.err
check "--threads 0 exits 2" test $? -eq 2
check "--threads 0 names the flag" grep -q -- "--threads" e6.err
"$tessera" render "$scene" "${common[@]}" -o image.png 2> e7.err
check "-o with a .png name exits 2" test $? -eq 2
check "-o with a .png name names the flag and suggests --png" grep -q -- "-o/--output.*--png" e7.err
check "-o with a .png name writes nothing" test ! -e image.png
# A Film filename ending in .png (pbrt-v4 would write a PNG): the EXR beside it and the PNG.
sed 's/"string filename" *\[* *"[^"]*"/"string filename" "film-name.png"/' "$scene" > film-png.pbrt
grep -q 'film-name.png' film-png.pbrt || echo "cli_test: the scene has no Film filename to replace"
"$tessera" render film-png.pbrt "${common[@]}"
check "Film filename .png: the EXR has the same stem" test -s film-name.exr
check "Film filename .png: the PNG is written there" test "$(head -c 4 film-name.png | tail -c 3)" = PNG
check "--version" eval "\"$tessera\" --version > version.txt"
check "render --help" eval "\"$tessera\" render --help > help.txt"

# --debug-sample prints the path of exactly one sample.
"$tessera" render "$scene" "${common[@]}" --debug-sample 16,16,2 > debug.txt
check "debug sample prints the pixel and sample" grep -q "pixel (16, 16) sample 2" debug.txt
check "debug sample prints the splat" grep -q "splat to pixel (16, 16)" debug.txt

# SIGINT during an unlimited render writes the image and exits 130.
"$tessera" render "$scene" --resolution 32x32 --spp 0 --spectrum s8v --quiet -o interrupted.exr &
pid=$!
wait_registered $pid
sleep 0.5
kill -INT $pid
wait $pid
check "SIGINT exits 130" test $? -eq 130
check "SIGINT wrote the image" test -s interrupted.exr
"$tessera" render "$scene" --resolution 32x32 --spp 0 --spectrum s8v --quiet -o terminated.exr &
pid=$!
wait_registered $pid
sleep 0.5
kill -TERM $pid
wait $pid
check "SIGTERM exits 143" test $? -eq 143
check "SIGTERM wrote the image" test -s terminated.exr

echo "$passes passed, $fails failed"
test $fails -eq 0
