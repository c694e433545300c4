#!/usr/bin/env bash
# Sets everything up, then runs the main job: the reference circuit's tripod.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
.venv/bin/hexcpg cpg --gait tripod --out runs/cpg-tripod "$@"
