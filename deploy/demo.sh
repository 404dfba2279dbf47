#!/usr/bin/env bash
# The main job. Installs what is missing, builds, and runs the most complete end-to-end job that
# Tether has today, for real, and says what it is. The full teleoperation demo (operator_station +
# robot_server + sim_robot on the simulated quadrupedal manipulator) needs robot_server, which is
# not built yet; until it is, the operator station's haptic loop runs against its loopback peer.
#   deploy/demo.sh [--duration SECONDS]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
duration=10
while [ $# -gt 0 ]; do
  case "$1" in
    --duration) duration="${2:?--duration needs seconds}"; shift 2 ;;
    *) echo "deploy/demo.sh: unknown option '$1' (use --duration SECONDS)" >&2; exit 2 ;;
  esac
done

bash "$root/deploy/build.sh"
bin="${TETHER_BUILD_DIR:-$root/build}/bin"
out="$root/out/demo"
mkdir -p "$out"
cd "$root"

echo
echo "demo: robot_server (MPC + WBC) does not exist yet, so this is not the teleoperation demo of the"
echo "demo: simulated legged manipulator. What runs, for real, in real time on the wall clock:"
echo "demo:   operator_station's 1 kHz haptic loop with the simulated omega.3-like device, driven by the"
echo "demo:   human-operator model (approach and push with 5 N), coupled to the in-process loopback peer"
echo "demo:   (a tracked point end effector in front of a 5 kN/m spring wall) and rendering its force back."
echo
"$bin/operator_station" --config "$root/deploy/operator.yaml" --device sim --motion push \
    --duration "$duration" --record "$out/operator.csv" --snapshot "$out/operator.png"
echo
echo "demo: the simulated robot: sim_robot stands the quadrupedal manipulator with its bring-up PD and"
echo "demo: gravity compensation from the model, paced to the wall clock (Bullet, 1 kHz):"
"$bin/sim_robot" --hold --duration 5 --snapshot "$out/sim_robot.png"
if [ -x "$bin/model_info" ] && [ -f "$root/deploy/robots/quadruped_manipulator.urdf" ]; then
  echo
  echo "demo: the robot model at its standing configuration (model_info, JSON to $out/model_info.json):"
  "$bin/model_info" --urdf "$root/deploy/robots/quadruped_manipulator.urdf" --base floating > "$out/model_info.json"
  python3 - "$out/model_info.json" <<'PY' 2>/dev/null || head -c 400 "$out/model_info.json"
import json, sys
m = json.load(open(sys.argv[1]))
print(f"  {len(m['joint_names'])} actuated joints, nq {m['nq']}, nv {m['nv']}, total mass {m['total_mass']:.2f} kg, "
      f"CoM {[round(c, 3) for c in m['com']]}, ee at {[round(c, 3) for c in m['frames']['ee']['position']]}")
PY
fi
echo
echo "demo: recorded ticks in $out/operator.csv, final operator view in $out/operator.png,"
echo "demo: the standing robot in $out/sim_robot.png"
