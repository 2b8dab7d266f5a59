#!/usr/bin/env bash
# System tools the test suite needs beyond the venv: tcpdump (the no-traffic-off-
# this-machine test captures on every non-loopback interface). Installed with
# apt-get when missing and we are root; otherwise the test says what is missing.
set -euo pipefail
if ! command -v tcpdump >/dev/null 2>&1 && [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null; then
  echo "[setup] installing tcpdump for the network-isolation test"
  apt-get update -qq >/dev/null 2>&1 || true
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq tcpdump >/dev/null
fi
