#!/usr/bin/env bash
# Runs the whole test suite: builds (setup.sh), runs every CTest label (unit, golden, stat, pov,
# slurm: a one-node Slurm cluster started as root, skipped when not root),
# then builds the unit tests under ThreadSanitizer and runs the concurrent ones (sampler, queues,
# batches), and under AddressSanitizer + UBSan and runs all of them. Exits non-zero if anything
# failed; the last line is a one-line summary.
# Environment: BUILD_DIR (default build, or build-<san> with TESSERA_SANITIZE), JOBS (default
#              nproc), TESSERA_SANITIZE (run the main suite under that sanitizer),
#              TESSERA_SKIP_TSAN=1 (skip the TSan step), TSAN_FILTER (gtest filter, default
#              'Render*:*Queue*:*Sampler*:*Batch*:*PartialMerge*:*MipMap*'); tests/tsan.supp is used if present;
#              TESSERA_SKIP_ASAN=1 (skip the ASan+UBSan step); TESSERA_FUZZ_SECONDS=N (also
#              run every libFuzzer harness N s with scripts/fuzz; off by default: the fuzz
#              build and 7 × 30 s do not fit the CI budget, the regression inputs run as unit).
set -Euo pipefail

repo_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$repo_root"

jobs="${JOBS:-$(nproc)}"
sanitize="${TESSERA_SANITIZE:-}"
if [[ -n "$sanitize" ]]; then
    build_dir="${BUILD_DIR:-build-${sanitize//,/-}}"
else
    build_dir="${BUILD_DIR:-build}"
fi
[[ "$build_dir" = /* ]] || build_dir="$repo_root/$build_dir"
tsan_dir="$repo_root/build-thread"
tsan_filter="${TSAN_FILTER:-Render*:*Queue*:*Sampler*:*Batch*:*PartialMerge*:*MipMap*}"

setup_status="not run"
ctest_status="not run"
tsan_status="not run"
asan_status="not run"
fuzz_status="not run"
failed=0
start_s=$SECONDS

summary() {
    local verdict="PASSED"
    ((failed)) && verdict="FAILED"
    echo "test.sh: ${verdict}: setup ${setup_status}; ctest ${ctest_status};" \
        "tsan ${tsan_status}; asan+ubsan ${asan_status}; fuzz ${fuzz_status}" \
        "($((SECONDS - start_s)) s)"
}

# --- Build -----------------------------------------------------------------------------------
echo "==> setup (scripts/setup.sh)" >&2
if TESSERA_SANITIZE="$sanitize" BUILD_DIR="$build_dir" JOBS="$jobs" bash scripts/setup.sh; then
    setup_status="ok"
else
    setup_status="FAILED (exit $?)"
    failed=1
    summary
    exit 1
fi

# --- Every CTest label -------------------------------------------------------------------------
echo "==> ctest (all labels) in $build_dir" >&2
# The slurm label runs alone afterwards: its cluster's CPUs would race the other tests.
if ctest --test-dir "$build_dir" --output-on-failure -j"$jobs" -LE slurm &&
        ctest --test-dir "$build_dir" --output-on-failure -L slurm; then
    ctest_status="ok"
else
    ctest_status="FAILED (exit $?)"
    failed=1
fi

# --- ThreadSanitizer run of the concurrent unit tests ---------------------------------------
if [[ "${TESSERA_SKIP_TSAN:-0}" == "1" ]]; then
    tsan_status="skipped (TESSERA_SKIP_TSAN=1)"
else
    echo "==> TSan build of tessera_unit_tests in $tsan_dir" >&2
    if ! TESSERA_SANITIZE=thread BUILD_DIR="$tsan_dir" BUILD_TYPE=Sanitize JOBS="$jobs" \
            TARGET=tessera_unit_tests bash scripts/setup.sh; then
        tsan_status="build FAILED"
        failed=1
    else
        unit_bin="$tsan_dir/tests/tessera_unit_tests"
        if [[ ! -x "$unit_bin" ]]; then
            unit_bin="$(find "$tsan_dir" -type f -name tessera_unit_tests -perm -u+x | head -n 1)"
        fi
        if [[ -z "$unit_bin" || ! -x "$unit_bin" ]]; then
            tsan_status="FAILED (tessera_unit_tests not found in $tsan_dir)"
            failed=1
        else
            echo "==> TSan: $unit_bin --gtest_filter='$tsan_filter'" >&2
            tsan_log="$(mktemp)"
            export TSAN_OPTIONS="halt_on_error=1${TSAN_OPTIONS:+:$TSAN_OPTIONS}"
            # Uninstrumented libraries (Embree's TBB workers) may need suppressions; honour a
            # checked-in file if there is one.
            if [[ -f "$repo_root/tests/tsan.supp" ]]; then
                TSAN_OPTIONS="$TSAN_OPTIONS:suppressions=$repo_root/tests/tsan.supp"
            fi
            "$unit_bin" --gtest_filter="$tsan_filter" 2>&1 | tee "$tsan_log"
            rc=${PIPESTATUS[0]}
            # GCC 12's TSan cannot map its shadow memory with the high mmap ASLR entropy of newer
            # kernels ("unexpected memory mapping"); rerun with ASLR off for this process only.
            if ((rc != 0)) && grep -q 'unexpected memory mapping' "$tsan_log" &&
                    command -v setarch >/dev/null 2>&1; then
                echo "==> TSan could not map its shadow memory; rerun with ASLR off" >&2
                setarch "$(uname -m)" -R "$unit_bin" --gtest_filter="$tsan_filter" 2>&1 |
                    tee "$tsan_log"
                rc=${PIPESTATUS[0]}
            fi
            ran="$(grep -Eo '^\[==========\] [0-9]+ tests? from' "$tsan_log" | tail -n 1 |
                   grep -Eo '[0-9]+' || true)"
            rm -f "$tsan_log"
            if ((rc == 0)) && [[ "${ran:-0}" == "0" ]]; then
                tsan_status="ok, but no test matched '$tsan_filter'"
            elif ((rc == 0)); then
                tsan_status="ok (${ran} test(s))"
            else
                tsan_status="FAILED (exit $rc)"
                failed=1
            fi
        fi
    fi
fi

# --- AddressSanitizer + UndefinedBehaviorSanitizer run of every unit test ---------------------
if [[ "${TESSERA_SKIP_ASAN:-0}" == "1" ]]; then
    asan_status="skipped (TESSERA_SKIP_ASAN=1)"
else
    asan_dir="$repo_root/build-address-undefined"
    echo "==> ASan+UBSan build of tessera_unit_tests in $asan_dir" >&2
    if ! TESSERA_SANITIZE=address,undefined BUILD_DIR="$asan_dir" BUILD_TYPE=Sanitize \
            JOBS="$jobs" TARGET=tessera_unit_tests bash scripts/setup.sh; then
        asan_status="build FAILED"
        failed=1
    else
        # Leak checking is off: Embree/TBB keep worker-thread state alive until exit.
        if ASAN_OPTIONS="detect_leaks=0:abort_on_error=0${ASAN_OPTIONS:+:$ASAN_OPTIONS}" \
                UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1" \
                "$asan_dir/tests/tessera_unit_tests" --gtest_brief=1; then
            asan_status="ok"
        else
            asan_status="FAILED (exit $?)"
            failed=1
        fi
    fi
fi

if [[ -n "${TESSERA_FUZZ_SECONDS:-}" ]]; then
    if JOBS="$jobs" scripts/fuzz --seconds "$TESSERA_FUZZ_SECONDS"; then
        fuzz_status="ok (${TESSERA_FUZZ_SECONDS} s each)"
    else
        fuzz_status="FAILED"
        failed=1
    fi
fi

summary
exit "$failed"
