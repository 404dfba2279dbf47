#!/usr/bin/env bash
# Installs what is missing, builds, and runs the test suite.
#   deploy/test.sh             unit + integration tests
#   deploy/test.sh --stress    also the stress tests (network impairment, long runs)
#   deploy/test.sh --sanitize  the same in an address+undefined sanitizer build (build-sanitize/)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

stress=0
build_args=()
for arg in "$@"; do
  case "$arg" in
    --stress) stress=1 ;;
    --sanitize) build_args+=(--sanitize) ;;
    *) echo "deploy/test.sh: unknown option '$arg' (use --stress, --sanitize)" >&2; exit 2 ;;
  esac
done

bash "$root/deploy/build.sh" "${build_args[@]}"

build_dir="${TETHER_BUILD_DIR:-$root/build}"
[[ " ${build_args[*]-} " == *" --sanitize "* ]] && build_dir="${TETHER_BUILD_DIR:-$root/build-sanitize}"

labels=(-LE stress)
[ "$stress" -eq 1 ] && labels=()
cd "$root"
ctest --test-dir "$build_dir" --output-on-failure --parallel 2 "${labels[@]}"
