#!/usr/bin/env bash
# AFL++ campaign against one loader:  tests/fuzz/run_campaign.sh FORMAT SECONDS [JOBS]
#   FORMAT  obj ply off stl gltf glb png exr
#   SECONDS how long afl-fuzz runs (afl-fuzz -V)
#   JOBS    parallel afl-fuzz instances (default 1; one main, the rest secondaries)
#
# Builds the harness (tests/fuzz/CMakeLists.txt: the loader sources only) with GCC
# instrumentation (see MODE below; AR_FUZZ_SANITIZE=1 adds ASan + UBSan) in its own build
# folder (build-fuzz[-asan]-MODE), seeds it with the hand-made files of
# tests/support/loader_seeds.cpp, the regression inputs of tests/data/fuzz/FORMAT and the
# small files of ../shared/data, and runs afl-fuzz with the format's dictionary
# (tests/fuzz/dict/FORMAT.dict). Findings land in build-fuzz*/out/FORMAT/*/crashes and
# hangs: replay one with
#   build-fuzz-asan-tracepc/ar_fuzz_loader FORMAT FILE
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

# GCC instrumentation, fastest first:
# - plugin: afl-g++-fast (AFL++'s GCC plugin), persistent; Debian 12's afl++ 4.04c plugin
#   refuses a GCC rebuilt since ("GCC and plugin have incompatible versions");
# - tracepc: GCC's own -fsanitize-coverage=trace-pc feeding AFL's map (afl_trace_pc.c) with
#   AFL++'s runtime linked in, persistent (about 50x the executions of classic here);
# - classic: afl-g++ (assembler-level), fork server only.
# AR_FUZZ_MODE picks one by hand.
probe=$(mktemp -d)
printf 'int main() { return 0; }\n' >"$probe/p.cpp"
MODE=${AR_FUZZ_MODE:-}
if [ -z "$MODE" ]; then
  if afl-g++-fast -o "$probe/p" "$probe/p.cpp" >/dev/null 2>&1; then MODE=plugin
  elif [ -f /usr/lib/afl/afl-compiler-rt.o ] || [ -f /usr/local/lib/afl/afl-compiler-rt.o ]; then MODE=tracepc
  else MODE=classic; fi
fi
rm -rf "$probe"
SAN=OFF
case "$MODE" in
  plugin) CXX=afl-g++-fast CC=afl-gcc-fast ;;
  classic) CXX=afl-g++ CC=afl-gcc ;;
  tracepc) CXX=g++ CC=gcc ;;
  *) echo "unknown AR_FUZZ_MODE '$MODE'" >&2; exit 2 ;;
esac
echo "run_campaign: $FORMAT with $MODE instrumentation"
if [ "${AR_FUZZ_SANITIZE:-0}" = "1" ]; then
  BUILD=$BUILD-asan
  if [ "$MODE" = tracepc ]; then SAN=ON; else export AFL_USE_ASAN=1 AFL_USE_UBSAN=1; fi
fi
BUILD=$BUILD-$MODE
cmake -S "$HERE" -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_COMPILER=$CXX -DCMAKE_C_COMPILER=$CC -DAR_FUZZ_MODE=$MODE -DAR_FUZZ_SANITIZE=$SAN >/dev/null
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
  # Small seeds only: a 200 KB seed costs 100x the executions of a 2 KB one. Text formats get
  # the first 300 lines of each shared file (the parsers accept a truncated face list).
  find "$SHARED" -type f -iname "*.$ext" -size -32k -exec cp {} "$SEEDS/" \; || true
  case "$FORMAT" in obj|off|ply)
    while IFS= read -r f; do
      if head -c 512 "$f" | grep -qa -e 'format binary'; then continue; fi
      head -n 300 "$f" >"$SEEDS/head_$(basename "$f")"
    done < <(find "$SHARED" -type f -iname "*.$ext" -size +31k) ;;
  esac
fi

OUT=$BUILD/out/$FORMAT
mkdir -p "$OUT"
export AFL_SKIP_CPUFREQ=1 AFL_NO_UI=1 AFL_TMPDIR=${AFL_TMPDIR:-$BUILD/tmp}
mkdir -p "$AFL_TMPDIR"
# Memory limit: a loader must never balloon, so 1 GiB is plenty (ASan needs none: -m none).
MEM=1024 TIMEOUT=2000
[ "${AR_FUZZ_SANITIZE:-0}" = "1" ] && MEM=none TIMEOUT=5000
# A mode other than plugin reads its input from stdin; tracepc runs persistent with a deferred
# fork server, which afl-fuzz finds from the signatures fuzz_loader.cpp embeds.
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
