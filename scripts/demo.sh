#!/usr/bin/env bash
# The main job of `make demo`: renders the built-in default scene in every style into OUT.
set -euo pipefail
build="${1:-build}"
out="${2:-out}"
"$build/tools/ar-dump" -o "$out" --style all --width 960 --height 640
"$build/tools/ar-dump" --export-textures -o "$out/textures"
echo "demo: images in $out/:"
ls -1 "$out" | sed 's/^/  /'
