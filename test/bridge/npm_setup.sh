#!/bin/sh
# Installs the tests' npm packages (test/bridge/npm/package.json, pinned by its lock file) into
# the build tree: npm_setup.sh <source dir test/bridge/npm> <destination build/npm>. Idempotent:
# nothing is fetched when the installed packages already load. Nothing is written outside <dest>.
set -eu
src=$1
dest=$2
command -v node >/dev/null || { echo "npm_setup: node is missing (deploy/install-deps.sh installs it)" >&2; exit 1; }
command -v npm >/dev/null || { echo "npm_setup: npm is missing (deploy/install-deps.sh installs it)" >&2; exit 1; }
mkdir -p "$dest"
if cmp -s "$src/package-lock.json" "$dest/package-lock.json" &&
   NODE_PATH="$dest/node_modules" node -e 'require("@foxglove/ws-protocol"); require("@mcap/core"); require("ws"); require("fzstd")' 2>/dev/null; then
  exit 0
fi
cp "$src/package.json" "$src/package-lock.json" "$dest/"
npm ci --prefix "$dest" --no-audit --no-fund --cache "$dest/.npm-cache" --loglevel=error
