#!/usr/bin/env bash
# Runs one fuzz target for a given time: tools/fuzz.sh TARGET SECONDS
#   TARGET: splat_ply | points_ply | transforms | colmap_bin | colmap_txt | assets
# Builds build-fuzz with clang (libFuzzer + ASan + UBSan), seeds the corpus from ../shared/data
# (when present) and from the files the tests generated (build/tmp), runs with -max_total_time,
# and copies any crash, leak or timeout input into fuzz/regressions/TARGET/ so it becomes a test.
set -euo pipefail
cd "$(dirname "$0")/.."
target=${1:?usage: tools/fuzz.sh TARGET SECONDS}
seconds=${2:-60}
data=${VW_DATA:-../shared/data}
scripts/install-deps.sh test
CC=clang cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DVW_FUZZ=ON >/dev/null
cmake --build build-fuzz --target "fuzz_$target" >/dev/null
corpus=build-fuzz/corpus/$target
crashes=build-fuzz/crashes/$target
mkdir -p "$corpus" "$crashes" "fuzz/regressions/$target"
seed() { [ -e "$1" ] && cp -f "$1" "$corpus/seed-$(basename "$(dirname "$1")")-$(basename "$1")" || true; }
case $target in
  splat_ply) seed "$data/gsplat_ply_train1000/train-1000.ply"
             find build/tmp -name '*.ply' 2>/dev/null | head -50 | while read -r f; do seed "$f"; done ;;
  points_ply) seed "$data/fox/points3D.ply"
              find build/tmp -name '*.ply' 2>/dev/null | head -50 | while read -r f; do seed "$f"; done ;;
  transforms) for f in "$data"/nerf_synthetic_lego_400/transforms_val.json "$data"/fox/transforms.json; do seed "$f"; done
              find build/tmp -name 'transforms*.json' 2>/dev/null | head -50 | while read -r f; do seed "$f"; done ;;
  colmap_bin|colmap_txt)
    # Seeds in fuzz_split's layout: two uint16 lengths, then cameras, images, points3D.
    ext=${target#colmap_}
    for dir in $(find "$data/colmap_test_scene" build/tmp -name "cameras.$ext" -printf '%h\n' 2>/dev/null | head -20); do
      out="$corpus/seed-$(echo "$dir" | tr / _)"
      python3 - "$dir" "$ext" "$out" <<'PY'
import struct, sys
d, ext, out = sys.argv[1:]
import os
names = [f"{d}/{n}.{ext}" for n in ("cameras", "images", "points3D")]
if not all(os.path.exists(n) for n in names): sys.exit(0)
parts = [open(n, "rb").read() for n in names]
parts[1] = parts[1][:65535]; parts[0] = parts[0][:65535]
open(out, "wb").write(struct.pack("<HH", len(parts[0]), len(parts[1])) + b"".join(parts))
PY
    done ;;
  assets) for f in "$data"/kenney_food_kit/Models/GLB\ format/{apple,carrot,broccoli}.glb; do
            [ -e "$f" ] && { printf '\003' | cat - "$f" > "$corpus/seed-$(basename "$f")"; } || true; done ;;
  *) echo "unknown target $target" >&2; exit 2 ;;
esac
echo "fuzzing $target for ${seconds}s with $(ls "$corpus" | wc -l) seeds"
set +e
LSAN_OPTIONS=suppressions=fuzz/lsan.supp ASAN_OPTIONS=detect_leaks=1:fast_unwind_on_malloc=0 ./build-fuzz/fuzz_$target "$corpus" -max_total_time="$seconds" -timeout=60 \
  -rss_limit_mb=4096 -artifact_prefix="$crashes/" -print_final_stats=1 2>&1 | tail -25
rc=${PIPESTATUS[0]}
set -e
# Keep what fails again when run alone: on a loaded machine a slow moment can pass for a timeout.
for f in "$crashes"/*; do
  [ -e "$f" ] || continue
  if LSAN_OPTIONS=suppressions=fuzz/lsan.supp ASAN_OPTIONS=fast_unwind_on_malloc=0 \
     timeout 120 "./build-fuzz/fuzz_$target" "$f" >/dev/null 2>&1; then
    echo "did not fail again when run alone (machine load?): $f"
  else
    cp "$f" "fuzz/regressions/$target/"
    echo "failing input kept as a regression: fuzz/regressions/$target/$(basename "$f")"
  fi
done
rm -rf /dev/shm/vw-fuzz-* /tmp/vw-fuzz-* 2>/dev/null
exit "$rc"
