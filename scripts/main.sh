#!/usr/bin/env bash
# Sets everything up, then runs the main job: a 10 s tripod walk that writes
# runs/tripod/{trajectory.csv,config.toml,summary.json,path.png,walk.mp4,gait.json,gait.png,phases.png,viewer.html}.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
.venv/bin/hexcpg walk --gait tripod --duration 10 --out runs/tripod --overwrite "$@"
