#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ (clang, -fsanitize=fuzzer,address,undefined on our code)
# into ${BUILD_DIR:-build-fuzz} and runs each for SECONDS (default 60), one after the other.
# Fails if any target crashes, leaks, times out (-timeout=10) or exceeds -rss_limit_mb=2048; the
# input that did it is saved under build-fuzz/artifacts/TARGET/ and the command to replay it is
# printed. New coverage is kept in build-fuzz/corpus/TARGET/ (reused by the next run).
#
#   scripts/fuzz.sh [SECONDS] [TARGET...]     targets: scene_loader http_request mesh_file
set -euo pipefail
cd "$(dirname "$0")/.."

SECONDS_PER_TARGET=${1:-60}
[ $# -gt 0 ] && shift
TARGETS=("$@")
[ ${#TARGETS[@]} -gt 0 ] || TARGETS=(scene_loader http_request mesh_file)
BUILD_DIR=${BUILD_DIR:-build-fuzz}
JOBS=${JOBS:-2}

./scripts/install-deps.sh
# libFuzzer comes with clang; only this script needs it, so it is not in install-deps.sh.
CLANG_PACKAGES=(clang-14 libclang-rt-14-dev)
missing=()
for p in "${CLANG_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "fuzz: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" ||
    { $SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"; }
fi

start=$(date +%s)
cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" \
  -DCMAKE_CXX_COMPILER="${CXX:-clang++-14}" -DSPECULA_FUZZ=ON -DSPECULA_BUILD_TESTS=OFF >/dev/null
cmake --build "$BUILD_DIR" --parallel "$JOBS" --target "${TARGETS[@]/#/fuzz_}"
echo "fuzz: built in $(( $(date +%s) - start )) s"

# Seed corpus per target: the bundled scenes and test data, fuzz/seeds/TARGET, and every input a
# fuzzer ever crashed on (tests/data/fuzz/TARGET, also replayed by tests/unit/fuzz_regression_test).
seeds() {
  case "$1" in
    scene_loader) ls scenes/*.json tests/data/loader/*.json ;;
    mesh_file) ls tests/data/loader/*.ply tests/data/loader/*.obj scenes/assets/*.ply scenes/assets/*.obj ;;
  esac
  ls -d "fuzz/seeds/$1"/* "tests/data/fuzz/$1"/* 2>/dev/null || true
}
flags() {
  case "$1" in
    scene_loader) echo "-dict=fuzz/scene.dict" ;;
    # Every input starts and stops a JobService (worker threads, Embree/TBB thread state), so
    # libFuzzer's per-input leak check would run LeakSanitizer on almost every input (10x slower).
    # Leaks are still checked when the process exits, and by scripts/sanitize.sh.
    http_request) echo "-dict=fuzz/http.dict -detect_leaks=0" ;;
  esac
}

# The slow unwinder for allocation stacks (Debian's libraries have no frame pointers), so that the
# leak suppressions of scripts/lsan.supp (library-internal leaks only) can match; it halves the
# executions per second of scene_loader.
export ASAN_OPTIONS=${ASAN_OPTIONS:-fast_unwind_on_malloc=0:malloc_context_size=20:abort_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/scripts/lsan.supp:print_suppressions=0}
failed=()
for t in "${TARGETS[@]}"; do
  bin="$BUILD_DIR/fuzz/fuzz_$t"
  seedDir="$BUILD_DIR/seeds/$t"
  corpus="$BUILD_DIR/corpus/$t"
  artifacts="$BUILD_DIR/artifacts/$t/"
  rm -rf "$seedDir"
  mkdir -p "$seedDir" "$corpus" "$artifacts"
  seeds "$t" | while read -r f; do cp "$f" "$seedDir/"; done
  echo "fuzz: $t for ${SECONDS_PER_TARGET} s ($(ls "$seedDir" | wc -l) seeds, $(ls "$corpus" | wc -l) in the corpus)"
  t0=$(date +%s)
  # shellcheck disable=SC2046
  if "$bin" -max_total_time="$SECONDS_PER_TARGET" -max_len=65536 -timeout=10 -rss_limit_mb=2048 \
      -print_final_stats=1 -artifact_prefix="$artifacts" $(flags "$t") "$corpus" "$seedDir" \
      >"$BUILD_DIR/fuzz-$t.log" 2>&1; then
    echo "fuzz: $t clean after $(( $(date +%s) - t0 )) s: $(grep -E '^(stat::number_of_executed_units|#[0-9]+ +DONE)' "$BUILD_DIR/fuzz-$t.log" | tr '\n' ' ')"
  else
    echo "fuzz: $t FAILED after $(( $(date +%s) - t0 )) s; the log is $BUILD_DIR/fuzz-$t.log:"
    grep -E -A30 "ERROR: |FUZZ INVARIANT|runtime error|Test unit written|SUMMARY" "$BUILD_DIR/fuzz-$t.log" | head -60 || tail -40 "$BUILD_DIR/fuzz-$t.log"
    echo "fuzz: replay with: $bin $(ls -t "$artifacts"* 2>/dev/null | head -1)"
    failed+=("$t")
  fi
done
echo "fuzz: total $(( $(date +%s) - start )) s"
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: FAILED: ${failed[*]}"
  exit 1
fi
echo "fuzz: all targets clean"
