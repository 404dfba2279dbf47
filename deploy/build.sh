#!/usr/bin/env bash
# Installs what is missing, then configures and builds Tether.
#   deploy/build.sh [--sanitize] [--debug]
# Build directory: build/ (build-sanitize/ with --sanitize); override with TETHER_BUILD_DIR.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

sanitize=""
build_type="Release"
for arg in "$@"; do
  case "$arg" in
    --sanitize) sanitize="address,undefined" ;;
    --debug) build_type="Debug" ;;
    *) echo "deploy/build.sh: unknown option '$arg' (use --sanitize, --debug)" >&2; exit 2 ;;
  esac
done

bash "$root/deploy/install-deps.sh"

default_dir="$root/build"
[ -n "$sanitize" ] && default_dir="$root/build-sanitize"
build_dir="${TETHER_BUILD_DIR:-$default_dir}"

generator=()
if [ ! -f "$build_dir/CMakeCache.txt" ] && command -v ninja >/dev/null 2>&1; then generator=(-G Ninja); fi
cmake -S "$root" -B "$build_dir" "${generator[@]}" -DCMAKE_BUILD_TYPE="$build_type" \
      -DTETHER_SANITIZE="$sanitize"
cmake --build "$build_dir" --parallel "$(nproc)"
echo "deploy/build.sh: built into $build_dir (executables in $build_dir/bin)"
