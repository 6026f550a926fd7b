#!/usr/bin/env bash
# Sanitizer runs of the test suite (our code instrumented; Debian's Embree, TBB, OpenImageIO and
# httplib are not):
#   asan: -fsanitize=address,undefined into ${ASAN_DIR:-build-asan}, then
#         ctest -L '^(unit|accuracy|robustness|cli|server|allocation)$' (not client, browser, ...)
#   tsan: -fsanitize=thread into ${TSAN_DIR:-build-tsan}, then the server tests (the hostile-input
#         corpus aside: ASan's) and the tests that drive the tile scheduler and the film on several
#         threads (renderer control, determinism, render threads, film)
# Not under either (RUN_ONCE below): the status timing tests and cluster mode's suites.
# The gtest programs run as 2 shards each (SPECULA_TEST_SHARDS, tests/CMakeLists.txt), not one
# process per case: a process start costs ~1.5 s under ASan.
# Both use -O1 -g1 (line tables for the reports), -fno-sanitize-recover=all and
# -fno-omit-frame-pointer. Reports from every process (test binaries and the `specula` children
# the cli and server tests start) go to BUILD/sanitizer-reports/; any report fails the run, even
# when the test it came from passed. Suppressions, for library-internal findings only:
# scripts/lsan.supp and scripts/tsan.supp.
#
#   scripts/sanitize.sh [asan] [tsan]     (default: both)     CXX=clang++-14 to build with clang
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
MODES=("$@")
[ ${#MODES[@]} -gt 0 ] || MODES=(asan tsan)
JOBS=${JOBS:-2}
CXX=${CXX:-g++}

./scripts/install-deps.sh

configure_and_build() {  # dir sanitize targets...
  local dir=$1 sanitize=$2
  shift 2
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
    -DCMAKE_CXX_COMPILER="$CXX" -DSPECULA_SANITIZE="$sanitize" -DSPECULA_TEST_SHARDS=2 >/dev/null
  cmake --build "$dir" --parallel "$JOBS" ${1:+--target "$@"}
}

reset_reports() { rm -rf "$1/sanitizer-reports"; mkdir -p "$1/sanitizer-reports"; }

# Fails if any process wrote a sanitizer report into DIR/sanitizer-reports (printed here).
check_reports() {  # dir
  local reports="$1/sanitizer-reports"
  compgen -G "$reports/*" >/dev/null || return 0
  echo "sanitize: sanitizer reports in $reports:"
  for f in "$reports"/*; do
    echo "----- $f"
    head -80 "$f"
  done
  return 1
}

run_tests() {  # dir ctest-args...
  local dir=$1
  shift
  ctest --test-dir "$dir" --output-on-failure --no-tests=error --parallel "$JOBS" --timeout 900 "$@"
}

# Run once, in the normal build (scripts/test.sh), not per sanitizer: the status timing tests (their
# clock bounds measure the build, not our code) and cluster mode's replicas and PostgreSQL suites
# (minutes each; their code's memory use is covered by the unit and server tests that share it).
RUN_ONCE='^server_status_forecast$'

failed=()
for mode in "${MODES[@]}"; do
  start=$(date +%s)
  case "$mode" in
    asan)
      dir=${ASAN_DIR:-build-asan}
      configure_and_build "$dir" "address,undefined" specula unit_tests accuracy_tests robustness_tests cli_tests server_tests \
        server_edge_tests server_hostile_tests allocation_tests
      echo "sanitize: asan built in $(( $(date +%s) - start )) s"
      # The slow unwinder: Debian's libraries have no frame pointers, and the fast one stops at the
      # first of their frames, so a leak's stack would not show who allocated it (lsan.supp).
      export ASAN_OPTIONS="fast_unwind_on_malloc=0:malloc_context_size=20:abort_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1:log_path=$ROOT/$dir/sanitizer-reports/asan"
      export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:log_path=$ROOT/$dir/sanitizer-reports/ubsan"
      export LSAN_OPTIONS="suppressions=$ROOT/scripts/lsan.supp:print_suppressions=0"
      reset_reports "$dir"
      rc=0
      run_tests "$dir" -L '^(unit|accuracy|robustness|cli|server|allocation)$' -E "$RUN_ONCE" || rc=1
      check_reports "$dir" || rc=1
      [ $rc -eq 0 ] || failed+=(asan)
      unset ASAN_OPTIONS UBSAN_OPTIONS LSAN_OPTIONS
      ;;
    tsan)
      dir=${TSAN_DIR:-build-tsan}
      configure_and_build "$dir" "thread" specula server_tests server_edge_tests threading_tests
      echo "sanitize: tsan built in $(( $(date +%s) - start )) s"
      export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$ROOT/scripts/tsan.supp:print_suppressions=0:log_path=$ROOT/$dir/sanitizer-reports/tsan"
      reset_reports "$dir"
      rc=0
      run_tests "$dir" -L server -E "$RUN_ONCE|^server_hostile_corpus$" || rc=1
      run_tests "$dir" -L threading || rc=1
      check_reports "$dir" || rc=1
      [ $rc -eq 0 ] || failed+=(tsan)
      unset TSAN_OPTIONS
      ;;
    *)
      echo "sanitize: unknown mode '$mode' (asan, tsan)" >&2
      exit 2
      ;;
  esac
  echo "sanitize: $mode finished in $(( $(date +%s) - start )) s"
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "sanitize: FAILED: ${failed[*]}"
  exit 1
fi
echo "sanitize: clean (${MODES[*]})"
