#!/usr/bin/env bash
# AFL++ campaign against one loader:  tests/fuzz/run_campaign.sh FORMAT SECONDS [JOBS]
#   FORMAT  obj ply off stl gltf glb png exr
#   SECONDS how long afl-fuzz runs (afl-fuzz -V)
#   JOBS    parallel afl-fuzz instances (default 1; one main, the rest secondaries)
#
# Builds the harness (tests/fuzz/CMakeLists.txt: the loader sources only) with GCC
# instrumentation (afl-g++-fast, else afl-g++, from Debian's afl++; set AR_FUZZ_SANITIZE=1
# for ASan + UBSan through AFL_USE_ASAN / AFL_USE_UBSAN) in its own build folder, seeds it
# with the hand-made files of tests/support/loader_seeds.cpp, the regression inputs of
# tests/data/fuzz/FORMAT and the small files of ../shared/data, and runs afl-fuzz with the
# format's dictionary (tests/fuzz/dict/FORMAT.dict). Findings land in
# build-fuzz/out/FORMAT/*/crashes and hangs: replay one with
#   build-fuzz/ar_fuzz_loader FORMAT FILE
# and keep it as a regression input under tests/data/fuzz/FORMAT/.
set -euo pipefail

FORMAT=${1:?usage: run_campaign.sh FORMAT SECONDS [JOBS]}
SECONDS_TO_RUN=${2:?usage: run_campaign.sh FORMAT SECONDS [JOBS]}
JOBS=${3:-1}
case "$FORMAT" in obj|ply|off|stl|gltf|glb|png|exr) ;; *) echo "unknown format '$FORMAT'" >&2; exit 2 ;; esac

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
BUILD=${AR_FUZZ_BUILD:-$ROOT/build-fuzz}
SHARED=${AR_SHARED_DATA:-$ROOT/../shared/data}

command -v afl-fuzz >/dev/null || { echo "afl-fuzz not found: apt-get install afl++" >&2; exit 1; }

# GCC instrumentation: the GCC plugin (afl-g++-fast) when it loads; Debian 12's afl++ 4.04c
# plugin refuses a GCC rebuilt since ("GCC and plugin have incompatible versions"), and then
# the classic assembler-level GCC instrumentation (afl-g++) is used.
probe=$(mktemp -d)
printf 'int main() { return 0; }\n' >"$probe/p.cpp"
if afl-g++-fast -o "$probe/p" "$probe/p.cpp" >/dev/null 2>&1; then CXX=afl-g++-fast PERSISTENT=ON
else CXX=afl-g++ PERSISTENT=OFF; echo "run_campaign: afl-g++-fast unusable here, using $CXX"; fi
rm -rf "$probe"

if [ "${AR_FUZZ_SANITIZE:-0}" = "1" ]; then export AFL_USE_ASAN=1 AFL_USE_UBSAN=1; BUILD=$BUILD-asan; fi
cmake -S "$HERE" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_COMPILER=$CXX -DAR_FUZZ_PERSISTENT=$PERSISTENT >/dev/null
nice -n 19 ninja -C "$BUILD" -j"${AR_FUZZ_BUILD_JOBS:-2}" ar_fuzz_loader ar_fuzz_seeds

SEEDS=$BUILD/seeds/$FORMAT
rm -rf "$SEEDS"
mkdir -p "$SEEDS"
"$BUILD/ar_fuzz_seeds" "$FORMAT" "$SEEDS"
if [ -d "$ROOT/tests/data/fuzz/$FORMAT" ]; then
  find "$ROOT/tests/data/fuzz/$FORMAT" -type f -size -1M -exec cp {} "$SEEDS/" \;
fi
ext=$FORMAT
if [ -d "$SHARED" ]; then
  # Small shared files only: AFL++ is slow on seeds of hundreds of KB.
  find "$SHARED" -type f -iname "*.$ext" -size -256k -exec cp {} "$SEEDS/" \; || true
fi

OUT=$BUILD/out/$FORMAT
mkdir -p "$OUT"
export AFL_SKIP_CPUFREQ=1 AFL_NO_UI=1 AFL_TMPDIR=${AFL_TMPDIR:-$BUILD/tmp}
mkdir -p "$AFL_TMPDIR"
# Memory limit: a loader must never balloon, so 1 GiB is plenty (ASan needs none: -m none).
MEM=1024 TIMEOUT=2000
[ "${AR_FUZZ_SANITIZE:-0}" = "1" ] && MEM=none TIMEOUT=5000
RESUME=()
[ -d "$OUT/main/queue" ] && RESUME=(-i -) || RESUME=(-i "$SEEDS")
pids=()
for ((j = 1; j < JOBS; ++j)); do
  nice -n 19 afl-fuzz "${RESUME[@]}" -o "$OUT" -S "sec$j" -x "$HERE/dict/$FORMAT.dict" -m "$MEM" -t "$TIMEOUT" \
    -V "$SECONDS_TO_RUN" -- "$BUILD/ar_fuzz_loader" "$FORMAT" >"$OUT/sec$j.log" 2>&1 &
  pids+=($!)
done
nice -n 19 afl-fuzz "${RESUME[@]}" -o "$OUT" -M main -x "$HERE/dict/$FORMAT.dict" -m "$MEM" -t "$TIMEOUT" \
  -V "$SECONDS_TO_RUN" -- "$BUILD/ar_fuzz_loader" "$FORMAT" | tail -n 20
for p in "${pids[@]}"; do wait "$p" || true; done

crashes=$(find "$OUT" -path '*/crashes/id:*' -type f | wc -l)
hangs=$(find "$OUT" -path '*/hangs/id:*' -type f | wc -l)
echo "run_campaign: $FORMAT: $crashes crashes, $hangs hangs under $OUT"
