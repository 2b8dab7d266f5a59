#!/usr/bin/env bash
# Run a command inside the hydrotest environment (scripts/env.sh).
set -eo pipefail
# shellcheck disable=SC1091
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
exec "$@"
