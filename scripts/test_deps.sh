#!/usr/bin/env bash
# What the test suite needs beyond the venv: tcpdump (the no-traffic-off-
# this-machine test captures on every non-loopback interface). Installed with
# apt-get when missing and we are root; otherwise the test says what is missing.
set -euo pipefail
if ! command -v tcpdump >/dev/null 2>&1 && [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null; then
  echo "[setup] installing tcpdump for the network-isolation test"
  apt-get update -qq >/dev/null 2>&1 || true
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq tcpdump >/dev/null
fi
# The real ROS 2 Jazzy command line (ros2 run/param/service/topic), where the project's
# shared kit lies beside the clone: tests/graph/test_separate_terminals.py drives the graph
# with it as a user on a Jazzy install does (skipped where the kit is absent). Idempotent:
# about 3 s once installed.
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
kit="$root/../shared/ros2-jazzy-cli/install.sh"
if [ -f "$kit" ]; then
  log="$root/build/ros2-jazzy-cli.out"
  bash "$kit" "$root/.venv" "$root/build/ros2-jazzy-cli" > "$log" 2>&1 || { cat "$log" >&2; exit 1; }
  grep -m1 'ready:' "$log" || true
fi
