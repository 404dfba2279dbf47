#!/usr/bin/env bash
# Installs the Debian packages Tether builds and runs with, only when one is missing.
# Idempotent: a machine that has them all is left untouched (no apt-get update, no install).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git clang-format
  libeigen3-dev
  cyclonedds-dev cyclonedds-tools
  libbullet-dev
  libassimp-dev             # sim_robot: mesh collision geometry (STL, OBJ, DAE)
  liburdfdom-dev liburdfdom-headers-dev
  libopencv-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libyaml-cpp-dev libcli11-dev libspdlog-dev libfmt-dev
  libalglib-dev
  openssl libssl-dev
  iproute2                  # ip netns: the two-computer tests and deploy/demo.sh --two-hosts
  libwebsocketpp-dev nlohmann-json3-dev libzstd-dev   # tether_bridge (Foxglove WebSocket, MCAP)
)
# Node and npm for the bridge's tests (the official Foxglove clients, installed by npm into the
# build tree), only when missing: a nodejs from elsewhere (NodeSource) ships its own npm, which
# Debian's npm package conflicts with.
command -v node >/dev/null || packages+=(nodejs)
command -v npm >/dev/null || packages+=(npm)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} Debian packages present"
  exit 0
fi

echo "install-deps: missing: ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update
"${sudo_cmd[@]}" apt-get install -y --no-install-recommends "${missing[@]}"
echo "install-deps: installed ${#missing[@]} package(s)"
