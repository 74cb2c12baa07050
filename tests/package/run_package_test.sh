#!/usr/bin/env bash
# PackageTest.InstallAndSampleHosts: installs the built project into a fresh prefix, builds
# examples/ against the installed package (find_package(ApparentRelief CONFIG)), runs both
# sample hosts with validation and checks the pkg-config file.
#   run_package_test.sh <main build dir> <source dir>
set -euo pipefail

if [ $# -ne 2 ]; then
  echo "usage: $0 <build dir> <source dir>" >&2
  exit 2
fi
BUILD_DIR=$(cd "$1" && pwd)
SOURCE_DIR=$(cd "$2" && pwd)
JOBS=${AR_PACKAGE_TEST_JOBS:-2}

WORK=$(mktemp -d "${TMPDIR:-/tmp}/ar_package_test.XXXXXX")
trap 'rm -rf "$WORK"' EXIT
PREFIX=$WORK/prefix
EXAMPLES_BUILD=$WORK/examples-build
step() { echo "== $*"; }
fail() { echo "FAILED: $*" >&2; exit 1; }

step "install $BUILD_DIR into $PREFIX"
cmake --install "$BUILD_DIR" --prefix "$PREFIX" >"$WORK/install.log" || { cat "$WORK/install.log"; fail "cmake --install"; }
for f in include/apparent_relief/apparent_relief.h include/apparent_relief/ar_gbuffer.glsl \
         lib/libapparent_relief.a lib/libapparent_relief.so lib/cmake/ApparentRelief/ApparentReliefConfig.cmake \
         lib/pkgconfig/apparent_relief.pc; do
  [ -e "$PREFIX/$f" ] || fail "the install lacks $f"
done

step "pkg-config --cflags --libs apparent_relief"
PC_OUT=$(PKG_CONFIG_PATH="$PREFIX/lib/pkgconfig" pkg-config --cflags --libs apparent_relief) || fail "pkg-config"
echo "$PC_OUT"
case " $PC_OUT " in
  *" -lapparent_relief "*) ;;
  *) fail "pkg-config output does not mention -lapparent_relief" ;;
esac
PC_LIBDIR=$(printf '%s\n' "$PC_OUT" | tr ' ' '\n' | sed -n 's/^-L//p' | head -1)
[ "$(readlink -f "$PC_LIBDIR")" = "$(readlink -f "$PREFIX/lib")" ] ||
  fail "apparent_relief.pc does not point into the install prefix $PREFIX: $PC_OUT"

step "configure examples/ against the installed package"
cmake -S "$SOURCE_DIR/examples" -B "$EXAMPLES_BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release \
      -DCMAKE_PREFIX_PATH="$PREFIX" >"$WORK/configure.log" 2>&1 || { cat "$WORK/configure.log"; fail "configure examples"; }
step "build examples"
cmake --build "$EXAMPLES_BUILD" -j "$JOBS" || fail "build examples"

# The hosts must use the installed library, not the build tree's.
# (ldd's output is captured first: `ldd | grep -q` under pipefail fails whenever grep exits
# before ldd has written its last line, which a loaded machine makes likely.)
if command -v ldd >/dev/null; then
  C_LIBS=$(ldd "$EXAMPLES_BUILD/ar_c_host")
  CPP_LIBS=$(ldd "$EXAMPLES_BUILD/ar_cpp_host")
  grep -qF "$PREFIX/lib/libapparent_relief.so" <<<"$C_LIBS" ||
    { echo "$C_LIBS"; fail "ar_c_host does not load the installed libapparent_relief.so"; }
  if grep -q libapparent_relief <<<"$CPP_LIBS"; then
    fail "ar_cpp_host links libapparent_relief.so; it should link the static library"
  fi
fi

step "ar_c_host --validate"
"$EXAMPLES_BUILD/ar_c_host" --validate -o "$WORK/c.png" || fail "ar_c_host"
[ -s "$WORK/c.png" ] || fail "ar_c_host wrote no PNG"
head -c 8 "$WORK/c.png" | od -An -tx1 | grep -q "89 50 4e 47 0d 0a 1a 0a" || fail "c.png is not a PNG"

step "ar_cpp_host --validate"
"$EXAMPLES_BUILD/ar_cpp_host" --validate || fail "ar_cpp_host"

echo "PASSED"
