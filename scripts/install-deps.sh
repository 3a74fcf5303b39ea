#!/usr/bin/env bash
# Installs the Debian packages Veggie World needs, only those missing.
# As root it runs apt-get itself; otherwise it prints the one line to run.
# Usage: scripts/install-deps.sh [build|test|bench]
set -euo pipefail
# colmap and ffmpeg: veggie process drives them (structure from motion; splitting videos)
need=(build-essential cmake ninja-build pkg-config clang-format git libstb-dev libcjson-dev libembree-dev libassimp-dev libgif-dev libmicrohttpd-dev colmap ffmpeg)
case "${1:-build}" in
  test) need+=(chromium clang libclang-rt-14-dev valgrind) ;;  # chromium: the report's and the viewer's screenshot tests
  bench) need+=(clang libclang-rt-14-dev valgrind time blender python3-numpy) ;;
esac
missing=()
for p in "${need[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# npm fetches the viewer page's JavaScript (web/package-lock.json); any Node.js with npm will do.
command -v npm >/dev/null 2>&1 || missing+=(nodejs npm)
[ ${#missing[@]} -eq 0 ] && exit 0
if [ "$(id -u)" -eq 0 ]; then
  echo "installing: ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
else
  echo "missing Debian packages; run:" >&2
  echo "  sudo apt-get install -y ${missing[*]}" >&2
  exit 1
fi
