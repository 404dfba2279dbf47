#!/usr/bin/env bash
# The whole network-impairment sweep of issue 10 in lockstep: one-way delay 0/10/25/50/100 ms each
# way x jitter 0/20 ms x loss 0/1/5 %, two Gilbert-Elliott burst profiles, and every delay with the
# passivity layer on; per cell the free-motion tracking error, a contact trial's force std, the
# watchdog holds and whether it stayed stable. Writes out/stress/table.md and out/stress/sweep.png
# (tracking error and force std against the delay, one line per profile, passivity on/off).
#   deploy/stress.sh [--modes augmented,baseline] [--duration 5] [--out DIR]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${TETHER_BUILD_DIR:-$root/build}"
out="$root/out/stress"
duration=5
args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --duration) duration="$2"; shift 2 ;;
    --modes|--seed|--mpc-latency) args+=("$1" "$2"); shift 2 ;;
    *) echo "deploy/stress.sh: unknown option '$1' (use --out, --modes, --duration, --seed, --mpc-latency)" >&2; exit 2 ;;
  esac
done
if [ ! -x "$build_dir/bin/tether_experiments" ]; then
  bash "$root/deploy/build.sh"
fi
cd "$root"
"$build_dir/bin/tether_experiments" --sweep full --out "$out" --duration "$duration" "${args[@]}"
