#!/usr/bin/env bash
# Fuzzing under AddressSanitizer and UndefinedBehaviorSanitizer: builds the project with clang into
# build/fuzz/ (BPM2D_FUZZ=ON) and runs each target in tests/fuzz for SECONDS_PER_TARGET seconds
# (default 60) from a seed corpus of the project's own inputs (assets/scenarios, the study,
# calibration and target files in assets/, live commands, a small World's bytes, ../shared/data). Installs Debian's clang and its sanitizer runtimes if missing (a test
# tool, not a build dependency). A crash leaves its input in build/fuzz/findings/<target>/ and
# makes the script exit non-zero. With TESTS=1 it then also builds and runs the unit tests
# (test_physics, test_checkpoint, test_verification) and the fast end-to-end ones (the scenario
# reader's and the bad-input table's, which run the sanitized bpm2d on 68 bad inputs) under the
# same sanitizers. FUZZ_SEED=N fixes libFuzzer's random seed (CI uses 1, so a run can be repeated).
# Run from anywhere; nothing else should run beside it.
#
# --ci (README's test command): TESTS=1, FUZZ_SEED=1, 20 s per target, and test_physics without
# its twelve slowest tests, test_checkpoint without its two long runs and test_verification
# without its Brazilian disks (each over 0.5 s
# unsanitized, about 27 times that under the sanitizers; the unsanitized suite runs them all), so
# that the whole takes about ten minutes on two cores, the sanitized build included.
set -euo pipefail
cd "$(dirname "$0")/../.."
physics_filter='*' checkpoint_filter='*' verification_filter='*'
if [ "${1:-}" = --ci ]; then
  TESTS=1 FUZZ_SEED=${FUZZ_SEED:-1} SECONDS_PER_TARGET=${SECONDS_PER_TARGET:-20}
  physics_filter='-Metrics.CrackDamageIgnoresBendsWithinCountingScatter:CrackDamageSpread.TheDispersionOfTheCountsIsMeasured:CrackDamageSpread.PoissonCountsTellAConvexCurveFromKnees:CrackDamageSpread.OverdispersedCountsAsMeasured:Flaws.BridgedCracksWidenTheSpecimenLessAndKeepItsStrength:Genesis.BondsBrokenInTheFinalRelaxationAreCountedNotLogged:Flaws.OpenCracksGiveTheClosureCurvatureUnderLoad:Equilibrium.AClumpedSpecimenRelaxesToRestBeforeTheStepCap:Determinism.SameSeedSameResultForOneAndTwoThreads:Genesis.SmallSpecimenIsPackedBondedAndFloaterFree:Flaws.OpenFractionAndDamageTakeTheirShareOfBondsDeterministically:Genesis.ReportsProgressAtLeastEvery200StepsSoAStopRequestIsAnsweredSoon'
  checkpoint_filter='-Checkpoint.ARestoredWorldGoesOnBitForBitOnOneAndTwoThreads:Checkpoint.APlatenTestResumedFromItsBytesEndsAsTheUninterruptedOne'
  verification_filter='-Brazilian.*'
fi
seconds=${SECONDS_PER_TARGET:-60}
if ! command -v clang++ >/dev/null || ! ls /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a >/dev/null 2>&1; then
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends clang libclang-rt-14-dev
fi
flags="-O1 -g -fno-omit-frame-pointer -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined"
cmake -S . -B build/fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" -DBPM2D_FUZZ=ON >/dev/null
cmake --build build/fuzz --target fuzz_scenario fuzz_study_files fuzz_live_command fuzz_checkpoint \
  fuzz_measured_curve fuzz_seed_world
corpus=build/fuzz/corpus
mkdir -p "$corpus"/{scenario,study_files,live_command,checkpoint,measured_curve}
cp assets/scenarios/*.toml "$corpus/scenario/"
find assets/studies -name '*.toml' -exec cp {} "$corpus/study_files/" \; 2>/dev/null || true
find assets -path '*calibrat*' -name '*.toml' -exec cp {} "$corpus/study_files/" \; 2>/dev/null || true
find assets -path '*target*' -name '*.toml' -exec cp {} "$corpus/study_files/" \; 2>/dev/null || true
printf '%s\n' "capture a.png" "set_velocity -0.01" "layer forces off" "step 100" "resume" "quit" |
  while read -r line; do printf '%s' "$line" >"$corpus/live_command/$(printf '%s' "$line" | md5sum | cut -c1-12)"; done
find ../shared/data -name '*.csv' -size -200k -exec cp {} "$corpus/measured_curve/" \; 2>/dev/null || true
build/fuzz/tests/fuzz/fuzz_seed_world "$corpus/checkpoint/small_world.bin"
status=0
printf '%-22s %12s %10s %s\n' target executions seconds result
for t in scenario study_files live_command checkpoint measured_curve; do
  mkdir -p "build/fuzz/findings/$t"
  log="build/fuzz/fuzz_$t.log"
  set +e
  ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions=tests/fuzz/lsan.supp UBSAN_OPTIONS=print_stacktrace=1 \
    "build/fuzz/tests/fuzz/fuzz_$t" -seed="${FUZZ_SEED:-0}" -max_total_time="$seconds" -max_len=65536 -timeout=10 -rss_limit_mb=2048 \
    -artifact_prefix="build/fuzz/findings/$t/" "$corpus/$t" >"$log" 2>&1
  rc=$?
  set -e
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || true)
  [ -z "$execs" ] && execs=$(grep -oE '#[0-9]+' "$log" | tail -1 | tr -d '#')
  if [ "$rc" -eq 0 ]; then result="no crash"; else result="FAILED (rc $rc, see $log)"; status=1; fi
  printf '%-22s %12s %10s %s\n' "fuzz_$t" "$execs" "$seconds" "$result"
done
if [ "${TESTS:-0}" = 1 ]; then
  cmake --build build/fuzz --target bpm2d test_physics test_checkpoint test_verification test_app
  for t in test_physics test_checkpoint test_verification test_app; do
    filter='*'
    [ "$t" = test_physics ] && filter=$physics_filter
    [ "$t" = test_checkpoint ] && filter=$checkpoint_filter
    [ "$t" = test_verification ] && filter=$verification_filter
    [ "$t" = test_app ] && filter='Scenario*:BadInputTable*'
    set +e
    # LLVM's OpenMP runtime keeps a few kB of thread state to the end (not ours): suppressed.
    ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions=tests/fuzz/lsan.supp \
      UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
      "build/fuzz/tests/$t" --gtest_brief=1 --gtest_filter="$filter" >"build/fuzz/$t.log" 2>&1
    rc=$?
    set -e
    reports=$(grep -cE 'runtime error|ERROR: (Address|Leak)Sanitizer' "build/fuzz/$t.log" || true)
    printf '%-22s %s, %s sanitizer reports\n' "$t" "$(grep -E '^\[  (PASSED|FAILED)  \]' "build/fuzz/$t.log" | tr '\n' ' ')" "$reports"
    [ "$rc" -eq 0 ] && [ "$reports" = 0 ] || status=1
  done
fi
exit $status
