#!/usr/bin/env bash
# PackageTest.SharedLibraryExportsOnlyTheCApi: every dynamic symbol the shared library
# defines must be a C API function (^ar[A-Z]), and at least 20 of them must be there; with
# the header given, every function it declares (AR_API ... arName() must be exported.
#   check_exports.sh <libapparent_relief.so> [apparent_relief.h]
set -euo pipefail
LIB=${1:?usage: $0 <shared library>}
[ -f "$LIB" ] || { echo "FAILED: $LIB does not exist" >&2; exit 1; }
SYMBOLS=$(nm -D --defined-only "$LIB" | awk 'NF >= 3 { print $3 } NF == 2 { print $2 }' | sed 's/@.*//')
COUNT=$(printf '%s\n' "$SYMBOLS" | grep -c . || true)
BAD=$(printf '%s\n' "$SYMBOLS" | grep -v '^ar[A-Z]' | grep . || true)
echo "$LIB: $COUNT defined dynamic symbols"
if [ -n "$BAD" ]; then
  echo "FAILED: symbols outside the C API (^ar[A-Z]):" >&2
  printf '  %s\n' $BAD >&2
  exit 1
fi
if [ "$COUNT" -lt 20 ]; then
  echo "FAILED: only $COUNT C API symbols exported (expected at least 20)" >&2
  exit 1
fi
HEADER=${2:-}
if [ -n "$HEADER" ]; then
  DECLARED=$(grep -o 'AR_API[^(]*(' "$HEADER" | sed -nE 's/.*[ *](ar[A-Z][A-Za-z0-9_]*)\($/\1/p' | sort -u)
  MISSING=$(comm -23 <(printf '%s\n' "$DECLARED") <(printf '%s\n' "$SYMBOLS" | sort -u) | grep . || true)
  echo "$HEADER: $(printf '%s\n' "$DECLARED" | grep -c .) declared functions"
  if [ -n "$MISSING" ]; then
    echo "FAILED: declared in the header but not exported:" >&2
    printf '  %s\n' $MISSING >&2
    exit 1
  fi
fi
echo "PASSED"
