#!/usr/bin/env bash
# The main job: Tether's teleoperation of the simulated legged manipulator, end to end, in real
# time. Installs what is missing and builds (deploy/build.sh), then runs three processes over DDS on
# loopback: sim_robot (Bullet, 1 kHz), robot_server (MPC + 400 Hz whole-body controller) and
# operator_station (1 kHz haptic loop with the simulated device and the human-operator model
# replaying deploy/demo/session.csv: free motion, then a steady push on the wooden block). Stops them
# with SIGTERM (robot_server puts the robot on hold first) and prints a report; logs (CSV) and plots
# (PNG) go to out/demo/. tether_bridge serves the session live to Foxglove or Lichtblick
# (ws://127.0.0.1:8765) and records it to out/demo/session.mcap. With --two-hosts, as on two computers: the robot side and the operator
# station each in a network namespace of their own, joined by a veth pair, the operator station
# also in a time namespace (its CLOCK_MONOTONIC an hour ahead); removed again however the demo ends.
# With --urdf FILE [--profile FILE], the same on any robot (README "Your robot"): its bring-up check
# (tether_robot_check) first, then the session in deploy/sim.yaml's scene (or --sim-config FILE).
# With --walk, walking on at both ends (walk.enabled): the operator walks the robot 2 m to the
# block by clutch strokes (deploy/demo/walk_session.csv) and pushes its face; the report adds the
# walk's figures (distance, tracking and MPC rate while the base moves, falls).
#   deploy/demo.sh [--duration S] [--mode MODE] [--robot ROBOT | --urdf FILE [--profile FILE]]
#                  [--sim-config FILE] [--walk] [--impair SPEC] [--gui] [--secure]
#                  [--domain N] [--two-hosts [--operator-clock-offset S]] [--bridge-port P]
#                  [--no-build]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

usage() {
  cat <<'EOF'
deploy/demo.sh: the teleoperation demo (sim_robot + robot_server + operator_station over DDS)
  --duration S       seconds of the scripted session (default 31; the script lasts 30 s: free
                     motion to 13 s, contact from about 18 s, a steady push to 28.5 s, lift-off)
  --mode MODE        robot_server controller: baseline, feedforward, augmented (default),
                     full_feedback, oracle
  --robot ROBOT      quadruped_manipulator (default) or arm_fixed_base
  --urdf FILE        any robot (a fixed-base arm or a legged robot, with or without an arm)
  --profile FILE     its robot profile (default: <urdf stem>.profile.yaml beside the URDF, else
                     inferred; see README "Your robot")
  --sim-config FILE  the simulated scene for --urdf (default deploy/sim.yaml; its robot section is
                     replaced by the robot of --urdf)
  --walk             walking while teleoperating (the quadruped): the operator indexes the target
                     2 m ahead with seven clutch strokes, the base trots after it, then the hand
                     pushes the block's face (deploy/demo/walk_session.csv: strokes to 12.7 s,
                     still to 17 s, contact from about 19 s, a steady push to 27 s)
  --impair SPEC      network impairments on the operator <-> robot link, each direction impaired
                     once at its sender, e.g. delay=25ms,jitter=5ms,loss=1%,seed=1
  --gui              the operator station's window (needs a display)
  --secure           DDS Security on every link (makes out/pki with deploy/security/make-pki.sh
                     if it is missing)
  --domain N         DDS domain (default 0)
  --two-hosts        robot side (sim_robot, robot_server) and operator station in two network
                     namespaces linked by a veth pair (10.77.255.1 and .2), each with --interface
                     and --peer; the operator station in a time namespace too (needs root)
  --operator-clock-offset S
                     with --two-hosts: the operator's CLOCK_MONOTONIC ahead of the robot's by S
                     seconds (default 3600; 0: one clock)
  --bridge-port P     tether_bridge's WebSocket port (default 8765; 0: no bridge)
  --no-build         use the executables already built (skip deploy/build.sh)
EOF
}

duration=31
mode=augmented
robot=quadruped_manipulator
urdf=""
profile=""
custom_sim_config=""
impair=""
gui=0
secure=0
domain=0
two_hosts=0
clock_offset=3600
build=1
bridge_port=8765
walk=0
while [ $# -gt 0 ]; do
  case "$1" in
    --duration) duration="${2:?--duration needs seconds}"; shift 2 ;;
    --mode) mode="${2:?--mode needs a controller mode}"; shift 2 ;;
    --robot) robot="${2:?--robot needs a robot}"; shift 2 ;;
    --urdf) urdf="$(realpath -e "${2:?--urdf needs a URDF file}")" ||
              { echo "deploy/demo.sh: --urdf '$2': no such file" >&2; exit 2; }; shift 2 ;;
    --profile) profile="$(realpath -e "${2:?--profile needs a profile file}")" ||
                 { echo "deploy/demo.sh: --profile '$2': no such file" >&2; exit 2; }; shift 2 ;;
    --sim-config) custom_sim_config="$(realpath -e "${2:?--sim-config needs a file}")" ||
                    { echo "deploy/demo.sh: --sim-config '$2': no such file" >&2; exit 2; }; shift 2 ;;
    --walk) walk=1; shift ;;
    --impair) impair="${2:?--impair needs a SPEC, e.g. delay=25ms,loss=1%}"; shift 2 ;;
    --gui) gui=1; shift ;;
    --secure) secure=1; shift ;;
    --domain) domain="${2:?--domain needs a number}"; shift 2 ;;
    --two-hosts) two_hosts=1; shift ;;
    --operator-clock-offset) clock_offset="${2:?--operator-clock-offset needs seconds}"; shift 2 ;;
    --no-build) build=0; shift ;;
    --bridge-port) bridge_port="${2:?--bridge-port needs a port}"; shift 2 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "deploy/demo.sh: unknown option '$1'" >&2; usage >&2; exit 2 ;;
  esac
done
case "$mode" in
  baseline|feedforward|augmented|full_feedback|oracle) ;;
  *) echo "deploy/demo.sh: --mode '$mode' is not one of baseline, feedforward, augmented, full_feedback, oracle" >&2; exit 2 ;;
esac
if [ "$walk" = 1 ] && { [ -n "$urdf" ] || [ "$robot" != quadruped_manipulator ]; }; then
  echo "deploy/demo.sh: --walk is the quadruped's (quadruped_manipulator): drop --urdf and --robot" >&2
  exit 2
fi
if [ -n "$urdf" ]; then
  robot="$(basename "$urdf" .urdf)"
  sim_config="${custom_sim_config:-$root/deploy/sim.yaml}"
else
  [ -z "$profile" ] || { echo "deploy/demo.sh: --profile needs --urdf" >&2; exit 2; }
  [ -z "$custom_sim_config" ] || { echo "deploy/demo.sh: --sim-config needs --urdf" >&2; exit 2; }
  case "$robot" in
    quadruped_manipulator)
      sim_config="$root/deploy/demo/sim.yaml"
      [ "$walk" = 1 ] && sim_config="$root/deploy/demo/sim_walk.yaml" ;;
    arm_fixed_base) sim_config="$root/deploy/demo/sim_arm.yaml" ;;
    *) echo "deploy/demo.sh: --robot '$robot' is not quadruped_manipulator or arm_fixed_base (any other robot: --urdf FILE)" >&2; exit 2 ;;
  esac
fi
[[ "$duration" =~ ^[0-9]+([.][0-9]+)?$ ]] && awk "BEGIN{exit !($duration >= 5)}" ||
  { echo "deploy/demo.sh: --duration '$duration' must be a number of seconds, at least 5" >&2; exit 2; }
[[ "$domain" =~ ^[0-9]+$ ]] && [ "$domain" -le 232 ] ||
  { echo "deploy/demo.sh: --domain '$domain' must be 0 .. 232" >&2; exit 2; }
[[ "$bridge_port" =~ ^[0-9]+$ ]] && [ "$bridge_port" -le 65535 ] ||
  { echo "deploy/demo.sh: --bridge-port '$bridge_port' must be 0 .. 65535" >&2; exit 2; }
[[ "$clock_offset" =~ ^[0-9]+$ ]] ||
  { echo "deploy/demo.sh: --operator-clock-offset '$clock_offset' must be whole seconds >= 0" >&2; exit 2; }
if [ "$two_hosts" = 1 ]; then
  [ "$(id -u)" = 0 ] || { echo "deploy/demo.sh: --two-hosts needs root (network and time namespaces)" >&2; exit 2; }
  for tool in ip unshare; do
    command -v "$tool" >/dev/null || { echo "deploy/demo.sh: --two-hosts needs $tool (iproute2, util-linux)" >&2; exit 2; }
  done
fi
if [ "$gui" = 1 ] && [ -z "${DISPLAY:-}" ] && [ -z "${WAYLAND_DISPLAY:-}" ]; then
  echo "deploy/demo.sh: --gui needs a display (DISPLAY is not set); the run writes out/demo/operator.png anyway" >&2
  exit 2
fi

if [ "$build" = 1 ]; then bash "$root/deploy/build.sh"; fi
bin="${TETHER_BUILD_DIR:-$root/build}/bin"
for exe in sim_robot robot_server operator_station demo_report tether_robot_check; do
  [ -x "$bin/$exe" ] || { echo "deploy/demo.sh: $bin/$exe is missing (run deploy/build.sh, or set TETHER_BUILD_DIR)" >&2; exit 1; }
done
out="$root/out/demo"
mkdir -p "$out"
rm -f "$out"/*.csv "$out"/*.png "$out"/*.log "$out"/*.mcap "$out"/report.json "$out"/report.txt \
      "$out"/*_walk.yaml
cd "$root"

secure_args=()
if [ "$secure" = 1 ]; then
  # Idempotent: makes out/pki (CA keys in out/pki-ca-private), or moves an old layout's CA keys.
  [ -d "$root/out/pki" ] || echo "demo: making the DDS Security PKI in out/pki (deploy/security/make-pki.sh)"
  bash "$root/deploy/security/make-pki.sh" --quiet
  secure_args=(--secure --pki "$root/out/pki")
fi
sim_args=(--config "$sim_config" --dds --hold --robot-name sim --domain "$domain"
          --snapshot "$out/sim_robot.png")
server_args=(--sim dds --mode "$mode" --robot-name sim --domain "$domain" --record "$out/robot.csv")
session="$root/deploy/demo/session.csv"
operator_config=()
walk_note=""
if [ "$walk" = 1 ]; then
  walk_note=", walking to the block"
  # deploy/robot.yaml and deploy/operator.yaml with walk.enabled true (the first key of walk:).
  for side in robot operator; do
    awk '/^walk:/ { w = 1 } w && /^  enabled: false/ { sub(/false/, "true"); w = 0 } { print }' \
        "$root/deploy/$side.yaml" > "$out/${side}_walk.yaml"
    grep -A1 '^walk:' "$out/${side}_walk.yaml" | grep -q 'enabled: true' ||
      { echo "deploy/demo.sh: --walk: found no 'walk: enabled: false' to turn on in deploy/$side.yaml" >&2; exit 1; }
  done
  server_args+=(--config "$out/robot_walk.yaml")
  operator_config=(--config "$out/operator_walk.yaml")
  session="$root/deploy/demo/walk_session.csv"
fi
if [ -n "$urdf" ]; then
  robot_args=(--urdf "$urdf")
  [ -n "$profile" ] && robot_args+=(--profile "$profile")
  # The bring-up check first: what was inferred, and every problem (exit 2 on any).
  echo "demo: bring-up check of $urdf (tether_robot_check)"
  "$bin/tether_robot_check" "${robot_args[@]}" --snapshot "$out/robot_check.png" ||
    { echo "demo: tether_robot_check found problems with $urdf: fix them first (README \"Your robot\")" >&2; exit 2; }
  sim_args+=("${robot_args[@]}")
  server_args+=("${robot_args[@]}")
else
  server_args+=(--robot "$robot")
fi
# The session's own length plus a margin: demo.sh stops the operator station itself.
operator_args=(--link dds --robot sim --domain "$domain" --device sim "${operator_config[@]}"
               --trajectory "$session" --duration "$(awk "BEGIN{print $duration + 30}")"
               --record "$out/operator.csv" --snapshot "$out/operator.png")
if [ -n "$impair" ]; then
  # Each direction once, at its sender: targets at the operator station, wrench and status at the
  # robot server (operator_station --impair would also impair what it receives).
  operator_args+=(--impair-up "$impair")
  server_args+=(--impair "$impair")
fi
[ "$gui" = 1 ] && operator_args+=(--gui)
# tether_bridge: the same robot (URDF and profile) as the others.
bridge_args=(--robot-name sim --domain "$domain" --port "$bridge_port" --bind 127.0.0.1
             --record "$out/session.mcap")
if [ -n "$urdf" ]; then bridge_args+=("${robot_args[@]}"); else bridge_args+=(--urdf "$root/deploy/robots/$robot.urdf"); fi
if [ "$bridge_port" != 0 ] && [ "$secure" = 1 ]; then
  echo "demo: --secure: no tether_bridge (it has no DDS Security identity yet)" >&2
  bridge_port=0
fi
if [ "$bridge_port" != 0 ] && [ ! -x "$bin/tether_bridge" ]; then
  echo "demo: $bin/tether_bridge is missing: no live view and no .mcap" >&2
  bridge_port=0
fi

# --two-hosts: two network namespaces joined by a veth pair; each process runs behind its host's
# prefix (the operator station also in a time namespace).
robot_ns="tdemo$$-robot"; operator_ns="tdemo$$-operator"
robot_if="tdemo$$a"; operator_if="tdemo$$b"
robot_addr=10.77.255.1; operator_addr=10.77.255.2
hosts_made=0
remove_hosts() {
  [ "$hosts_made" = 1 ] || return 0
  ip netns delete "$robot_ns" 2>/dev/null || true
  ip netns delete "$operator_ns" 2>/dev/null || true
  hosts_made=0
}
make_hosts() {
  local ns pid
  for ns in $(ip netns list 2>/dev/null | awk '{ print $1 }' | grep '^tdemo[0-9]*-' || true); do
    pid="${ns#tdemo}"; pid="${pid%%-*}"
    kill -0 "$pid" 2>/dev/null || { echo "demo: removing the stale namespace $ns" >&2; ip netns delete "$ns"; }
  done
  hosts_made=1
  ip netns add "$robot_ns"
  ip netns add "$operator_ns"
  ip link add "$robot_if" netns "$robot_ns" type veth peer name "$operator_if" netns "$operator_ns"
  ip -n "$robot_ns" addr add "$robot_addr/30" dev "$robot_if"
  ip -n "$operator_ns" addr add "$operator_addr/30" dev "$operator_if"
  for ns in "$robot_ns" "$operator_ns"; do ip -n "$ns" link set lo up; done
  ip -n "$robot_ns" link set "$robot_if" up
  ip -n "$operator_ns" link set "$operator_if" up
}
prefix_of() {  # prefix_of NAME: the command words in front of NAME's executable
  [ "$two_hosts" = 1 ] || return 0
  case "$1" in
    operator_station)
      echo ip netns exec "$operator_ns"
      [ "$clock_offset" = 0 ] || echo unshare --time --monotonic "$clock_offset" --fork --kill-child=SIGTERM ;;
    *) echo ip netns exec "$robot_ns" ;;
  esac
}
if [ "$two_hosts" = 1 ]; then
  sim_args+=(--interface "$robot_if" --peer "$operator_addr")
  server_args+=(--interface "$robot_if" --peer "$operator_addr")
  operator_args+=(--interface "$operator_if" --peer "$robot_addr")
  bridge_args+=(--interface "$robot_if" --peer "$operator_addr")
  if [ -n "${CYCLONEDDS_URI:-}" ]; then
    echo "demo: --two-hosts: unsetting CYCLONEDDS_URI (it would override --interface/--peer)" >&2
    unset CYCLONEDDS_URI
  fi
fi

pids=()      # the programs themselves (signalled)
waiters=()   # what this shell waits for: the program, or the unshare in front of it
names=()
cleanup() {  # on an early exit: robot_server first (it holds the robot), sim_robot last
  for want in robot_server operator_station sim_robot tether_bridge; do
    for i in "${!pids[@]}"; do
      if [ "${names[$i]}" = "$want" ] && kill -0 "${pids[$i]}" 2>/dev/null; then
        echo "demo: stopping $want (pid ${pids[$i]})" >&2
        kill -TERM "${pids[$i]}" 2>/dev/null || true
        wait "${waiters[$i]}" 2>/dev/null || true
      fi
    done
  done
  remove_hosts
}
trap cleanup EXIT
trap 'echo "demo: interrupted" >&2; exit 130' INT TERM

leaf_of() {  # leaf_of PID: its deepest first descendant (the program behind ip netns exec/unshare)
  local pid="$1" child
  while child=$(cut -d' ' -f1 "/proc/$pid/task/$pid/children" 2>/dev/null) && [ -n "$child" ]; do
    pid="$child"
  done
  echo "$pid"
}
start() {  # start NAME ARGS...: in the background, output to out/demo/NAME.log
  local name="$1"; shift
  local prefix
  read -r -a prefix <<< "$(prefix_of "$name" | tr '\n' ' ')"
  "${prefix[@]}" "$bin/$name" "$@" > "$out/$name.log" 2>&1 &
  local waiter=$! pid=$!
  if [ "${#prefix[@]}" -gt 4 ]; then  # behind unshare --fork: signal the program, not unshare
    for _ in $(seq 50); do
      pid=$(leaf_of "$waiter")
      [ "$pid" != "$waiter" ] && break
      sleep 0.05
    done
  fi
  pids+=("$pid")
  waiters+=("$waiter")
  names+=("$name")
}
running() { kill -0 "$1" 2>/dev/null; }
wait_for() {  # wait_for PID LOG PATTERN SECONDS WHAT
  local pid="$1" log="$2" pattern="$3" seconds="$4" what="$5"
  for _ in $(seq $((seconds * 10))); do
    grep -q -- "$pattern" "$log" 2>/dev/null && return 0
    running "$pid" || { echo "demo: $what exited early; its log ($log):" >&2; tail -20 "$log" >&2; exit 1; }
    sleep 0.1
  done
  echo "demo: $what not ready after $seconds s; its log ($log):" >&2
  tail -20 "$log" >&2
  exit 1
}
cpu_share() {  # cpu_share PID: its CPU time over its lifetime, in % of one core
  local hz up
  hz=$(getconf CLK_TCK)
  up=$(cut -d' ' -f1 /proc/uptime)
  awk -v hz="$hz" -v up="$up" '{ sub(/^.*\) /, ""); printf "%.0f", 100 * ($12 + $13) / hz / (up - $20 / hz) }' \
      "/proc/$1/stat" 2>/dev/null || echo "?"
}
waiter_of() {  # waiter_of PID: what this shell waits for to reap PID's program
  local i
  for i in "${!pids[@]}"; do [ "${pids[$i]}" = "$1" ] && { echo "${waiters[$i]}"; return; }; done
  echo "$1"
}
stop() {  # stop PID NAME: SIGTERM and wait for it to exit
  local pid="$1" name="$2"
  kill -TERM "$pid" 2>/dev/null || true
  for _ in $(seq 100); do running "$pid" || break; sleep 0.1; done
  if running "$pid"; then
    echo "demo: $name did not stop within 10 s of SIGTERM; killing it" >&2
    kill -KILL "$pid" 2>/dev/null || true
  fi
  wait "$(waiter_of "$pid")" 2>/dev/null || echo "demo: $name exited with status $?" >&2
}

where="on loopback"
two_hosts_note=""
if [ "$two_hosts" = 1 ]; then
  make_hosts
  where="across two hosts (namespaces $robot_ns $robot_addr, $operator_ns $operator_addr)"
  two_hosts_note="two hosts, operator clock +$clock_offset s"
fi
echo
echo "demo: $robot$walk_note, robot_server mode $mode, DDS domain $domain $where${two_hosts_note:+, operator clock +$clock_offset s}${impair:+, impaired link $impair}${secure_args:+, DDS Security}"
echo "demo: starting sim_robot (Bullet, 1 kHz, scene $(realpath --relative-to="$root" "$sim_config"))"
start sim_robot "${sim_args[@]}" "${secure_args[@]}"
sim_pid="${pids[-1]}"
wait_for "$sim_pid" "$out/sim_robot.log" "publishing tether/sim/state" 20 sim_robot
echo "demo: starting robot_server (MPC + WBC 400 Hz, commanding sim_robot over DDS)"
start robot_server "${server_args[@]}" "${secure_args[@]}"
server_pid="${pids[-1]}"
wait_for "$server_pid" "$out/robot_server.log" "the MPC's policy is back" 30 robot_server
wait_for "$sim_pid" "$out/sim_robot.log" "joint commands arriving" 10 "sim_robot (joint commands)"
if [ "$bridge_port" != 0 ]; then
  start tether_bridge "${bridge_args[@]}"
  bridge_pid="${pids[-1]}"
  bridge_t0=$(date +%s.%N)
  wait_for "$bridge_pid" "$out/tether_bridge.log" "open ws://" 10 tether_bridge
  echo "demo: watch live: in Foxglove or Lichtblick, Open connection > Foxglove WebSocket > ws://127.0.0.1:$bridge_port"
  [ "$two_hosts" = 1 ] && echo "demo:   (--two-hosts: the bridge runs in $robot_ns; reach it from there)"
  echo "demo:   (the 3D panel: add a URDF layer from the topic /robot_description; /tf moves it)"
  echo "demo: recording: $out/session.mcap (open it in Foxglove or Lichtblick to replay)"
fi
echo "demo: starting operator_station (simulated device and operator, $(realpath --relative-to="$root" "$session"), $duration s)"
start operator_station "${operator_args[@]}" "${secure_args[@]}"
operator_pid="${pids[-1]}"
if [ "$two_hosts" = 1 ] && [ "$clock_offset" != 0 ]; then
  echo "demo: the operator's clock is $clock_offset s ahead of the robot's: each end estimates the other's clock from the target/wrench echoes (the summaries' link and clock lines)"
fi
wait_for "$server_pid" "$out/robot_server.log" "following the operator" 15 "robot_server (operator)"
if [ "$walk" = 1 ]; then
  echo "demo:   1.5 s seven clutch strokes, 2 m ahead | 12.7 s still, the robot arrives | ~19 s contact, steady push | 27 s back"
else
  echo "demo:   0 s free motion | 13 s over the block | ~18 s contact, steady push | 28.5 s lift-off"
fi
t0=$(date +%s.%N)
while awk "BEGIN{exit !($(date +%s.%N) - $t0 < $duration)}"; do
  running "$operator_pid" || { echo "demo: operator_station exited early:" >&2; tail -20 "$out/operator_station.log" >&2; exit 1; }
  running "$server_pid" || { echo "demo: robot_server exited early:" >&2; tail -20 "$out/robot_server.log" >&2; exit 1; }
  running "$sim_pid" || { echo "demo: sim_robot exited early:" >&2; tail -20 "$out/sim_robot.log" >&2; exit 1; }
  sleep 0.5
done
cpu="CPU (average over each process's life, % of one core; the machine has $(nproc) cores):"
cpu+=" sim_robot $(cpu_share "$sim_pid") %, robot_server $(cpu_share "$server_pid") %,"
cpu+=" operator_station $(cpu_share "$operator_pid") %"
[ "$bridge_port" != 0 ] && cpu+=", tether_bridge $(cpu_share "$bridge_pid") %"
cpu+="; load average $(cut -d' ' -f1-3 /proc/loadavg)"
echo "demo: stopping: robot_server (it holds the robot first), operator_station, sim_robot (SIGTERM)"
stop "$server_pid" robot_server
stop "$operator_pid" operator_station
stop "$sim_pid" sim_robot
if [ "$bridge_port" != 0 ]; then
  stop "$bridge_pid" tether_bridge
  bridge_s=$(awk "BEGIN{print $(date +%s.%N) - $bridge_t0}")
fi
trap remove_hosts EXIT
remove_hosts

# While robot_server commanded it, sim_robot must never have fallen back to its hold controller:
# count the fallbacks logged before robot_server began its shutdown (spdlog time stamps compare
# as text).
stop_stamp=$(grep -m1 "stopping: the robot holds" "$out/robot_server.log" | cut -c2-24 || true)
fallbacks=$(grep "no valid joint command" "$out/sim_robot.log" | cut -c2-24 |
            awk -v stop="${stop_stamp:-9999}" '$0 < stop { n++ } END { print n + 0 }')

{
  echo
  echo "================================ Tether demo report ================================"
  echo "$robot, mode $mode, ${duration} s session$walk_note${impair:+, link impaired: $impair}${secure_args:+, DDS Security}${two_hosts_note:+, $two_hosts_note}"
  echo
  # The operator station's rendering scale (deploy/operator.yaml), for the felt fraction.
  render_scale=$(awk '/^rendering:/ { r = 1; next } r && /^[^ #]/ { r = 0 }
                      r && $1 == "scale:" { print $2; exit }' "$root/deploy/operator.yaml")
  "$bin/demo_report" --robot "$out/robot.csv" --operator "$out/operator.csv" --out "$out" \
    ${render_scale:+--rendering-scale "$render_scale"}
  echo
  echo "processes (their own summaries):"
  echo " operator_station"
  grep -E "^  (loop|period|packets|round trip|force|link) " "$out/operator_station.log" || true
  echo " robot_server"
  grep -E "^  (wbc|mpc|targets|clock|safety|shutdown) " "$out/robot_server.log" || true
  grep -o "mpc [0-9.]* Hz" "$out/robot_server.log" |
    awk '{ s = s " " $2 } END { if (s != "") print "  mpc rate      per 5 s:" s " Hz" }'
  echo " sim_robot"
  grep -o "simulated .* dropped" "$out/sim_robot.log" | sed 's/^/  physics       /' || true
  echo "  fallbacks     to its hold controller while robot_server commanded it: $fallbacks"
  echo
  echo "$cpu"
  echo
  echo "logs: $out/{robot.csv,operator.csv,*.log,report.json}"
  if [ "$bridge_port" != 0 ] && [ -f "$out/session.mcap" ]; then
    echo "recording: $out/session.mcap ($(awk -v b="$(stat -c %s "$out/session.mcap")" -v d="$bridge_s" \
      'BEGIN { printf "%.1f MB over %.0f s, %.1f MB/min", b / 1e6, d, b / 1e6 / (d / 60) }')); replay it in Foxglove or Lichtblick"
  fi
  echo "plots: $out/{tracking.png,force.png,timing.png,tracking_error_box.png,operator.png,sim_robot.png}"
} | tee "$out/report.txt"
