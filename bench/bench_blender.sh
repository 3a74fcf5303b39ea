#!/usr/bin/env bash
# bench_blender.sh: Blender 3.4 Cycles (Geometry Nodes "Instance on Points", the script
# `veggie export` writes) against our ray tracer on the same worlds: bench_render's 6 base meshes,
# random poses, 512x512, 16 samples. Installs blender and python3-numpy when missing (as root).
# Usage: bench/bench_blender.sh BUILD_DIR [SIZES]     e.g. bench/bench_blender.sh build 1000,100000,1000000
set -euo pipefail
build=$(cd "${1:-build}" && pwd)
sizes=${2:-1000,10000,100000,1000000}
here=$(cd "$(dirname "$0")/.." && pwd)
"$here/scripts/install-deps.sh" bench
work=$(mktemp -d /tmp/veggie_bench_blender.XXXXXX)
echo "our tracer (and the export of the same worlds into $work):"
(cd "$work" && "$build/bench_render" --sizes "$sizes" --export "$work")
echo
echo "Blender $(blender --version 2>/dev/null | head -1 | awk '{print $2}'), Cycles CPU, 512x512, 16 samples:"
echo "| instances | build s | render s | total wall s | total CPU s | peak MB |"
echo "|---:|---:|---:|---:|---:|---:|"
for n in ${sizes//,/ }; do
  log="$work/$n/blender.log"
  /usr/bin/time -f "%e %M %U %S" -o "$work/$n/time.txt" \
    blender -b --factory-startup --python "$work/$n/build_scene.py" -- --out "$work/$n/blender.png" >"$log" 2>&1 || {
      echo "| $n | failed: see $log | | | | |"; continue; }
  build_s=$(sed -n 's/^veggie: built .* in \([0-9.]*\) s$/\1/p' "$log")
  render_s=$(sed -n 's/^veggie: rendered .* in \([0-9.]*\) s$/\1/p' "$log")
  read -r wall kb user sys <"$work/$n/time.txt"
  echo "| $n | $build_s | $render_s | $wall | $(awk "BEGIN{print $user + $sys}") | $((kb / 1024)) |"
done
echo "renders: $work/*/blender.png beside bench_render_N.png"
