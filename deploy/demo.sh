#!/usr/bin/env bash
# The main job. Installs what is missing, builds, and runs the most complete end-to-end job that
# Tether has today. The teleoperation demo (operator_station + robot_server + sim_robot on the
# simulated quadrupedal manipulator) does not exist yet: this script says so and runs, for real,
# what does exist, instead of pretending.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$root/deploy/build.sh"
bin="${TETHER_BUILD_DIR:-$root/build}/bin"
cd "$root"

echo
echo "demo: the teleoperation demo is not built yet (operator_station, robot_server and sim_robot"
echo "demo: are open issues). Running the end-to-end jobs that exist today:"
echo
echo "demo: [1] the 1 kHz real-time rate loop and the lock-free exchange that the haptic loop and the"
echo "demo:     WBC run on (bench_common, 3 s on the wall clock):"
"$bin/bench_common" --seconds 3
