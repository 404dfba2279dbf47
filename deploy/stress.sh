#!/usr/bin/env bash
# The whole network-impairment sweep in lockstep: one-way delay 0/10/25/50/100 ms each
# way x jitter 0/20 ms x loss 0/1/5 %, two Gilbert-Elliott burst profiles, and every delay with the
# one-port and with the two-port passivity layer on; per cell the free-motion tracking error, a contact trial's force std, the
# watchdog holds and whether it stayed stable. Writes out/stress/table.md and out/stress/sweep.png
# (tracking error and force std against the delay, one line per profile, passivity on/off). Then
# the passivity table (7 delays x with/without jitter and loss x off, one_port, two_port x a steady
# push, a tap and a slide, 6 trials each): out/stress/passivity.md, .json, .png and
# passivity_forces.png (~40 min).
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
# The passivity table: the contact tasks and free motion per one-way delay, jitter/loss and passivity
# layer (off, one_port, two_port) side by side: out/stress/passivity.md, .json and .png.
passivity_args=()
for ((i = 0; i < ${#args[@]}; i += 2)); do
  [ "${args[i]}" = "--modes" ] || passivity_args+=("${args[i]}" "${args[i+1]}")
done
"$build_dir/bin/tether_experiments" --sweep passivity --out "$out" "${passivity_args[@]}"
