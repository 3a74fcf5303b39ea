#!/usr/bin/env bash
# bench_blender.sh: Blender 3.4 Cycles (Geometry Nodes "Instance on Points", the script
# `veggie export` writes) against our ray tracer on the same worlds: bench_render's 6 base meshes,
# random poses, the same camera, 512x512, 16 samples. Installs blender and python3-numpy when
# missing (as root).
# Usage: bench/bench_blender.sh BUILD_DIR [SIZES]     e.g. bench/bench_blender.sh build 1000,100000,1000000
#
# What each side counts (CPU seconds, user + system, all threads):
#   ours     "process CPU s" of bench_render: the child process of one size from fork to its PNG
#            (world generation, BVH build, render, PNG write); the parent's exec and library loading
#            is printed once ("process start").
#   Blender  the whole `blender -b --python build_scene.py` run: start-up, Python, reading the
#            instance PLY and prototypes, building the Geometry Nodes scene, Cycles' sync and
#            render, PNG write. "less start-up" subtracts an empty-scene run measured here
#            (`blender -b --factory-startup --python-expr pass`, the mean of two), so it holds only
#            the work that the scene causes.
set -euo pipefail
build=$(cd "${1:-build}" && pwd)
sizes=${2:-1000,10000,100000,1000000}
here=$(cd "$(dirname "$0")/.." && pwd)
"$here/scripts/install-deps.sh" bench
work=$(mktemp -d /tmp/veggie_bench_blender.XXXXXX)
cpu_of() { awk '{print $3 + $4}' "$1"; }
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "our tracer (and the export of the same worlds into $work):"
(cd "$work" && "$build/bench_render" --sizes "$sizes" --export "$work") | tee "$work/ours.txt"
echo
for k in 1 2; do
  /usr/bin/time -f "%e %M %U %S" -o "$work/empty$k.txt" \
    blender -b --factory-startup --python-expr pass >/dev/null 2>&1
done
start_cpu=$(awk '{s += $3 + $4} END {printf "%.2f", s / NR}' "$work/empty1.txt" "$work/empty2.txt")
start_wall=$(awk '{s += $1} END {printf "%.2f", s / NR}' "$work/empty1.txt" "$work/empty2.txt")
echo "Blender $(blender --version 2>/dev/null | head -1 | awk '{print $2}'), Cycles CPU, 512x512, 16 samples;"
echo "empty-scene start-up: $start_cpu CPU s, $start_wall s wall (mean of two runs)"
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
  echo "| $n | $build_s | $render_s | $wall | $(cpu_of "$work/$n/time.txt") | $((kb / 1024)) |"
done
echo
echo "Side by side, CPU seconds (ours: process CPU of one size; Blender: its whole run, and less its start-up):"
echo "| instances | ours CPU s | Blender CPU s | ratio | Blender less start-up CPU s | ratio | ours / Blender peak MB |"
echo "|---:|---:|---:|---:|---:|---:|---:|"
for n in ${sizes//,/ }; do
  [ -f "$work/$n/time.txt" ] || continue
  # Our smart row: | n | smart | build | render | total | build CPU | render CPU | process CPU | ... | peak |
  ours=$(awk -F'|' -v n="$n" '$2 + 0 == n && $3 ~ /smart/ {gsub(/ /, "", $9); gsub(/ /, "", $13); print $9, $13}' "$work/ours.txt")
  read -r our_cpu our_mb <<<"$ours"
  read -r wall kb user sys <"$work/$n/time.txt"
  awk -v n="$n" -v o="$our_cpu" -v b="$(cpu_of "$work/$n/time.txt")" -v s="$start_cpu" -v om="$our_mb" -v bm="$((kb / 1024))" \
    'BEGIN {printf "| %d | %.2f | %.2f | %.1fx | %.2f | %.1fx | %.0f / %d |\n", n, o, b, b / o, b - s, (b - s) / o, om, bm}'
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
echo "renders: $work/*/blender.png beside bench_render_N.png"
