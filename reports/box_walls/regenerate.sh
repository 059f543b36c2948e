#!/usr/bin/env bash
# Regenerates reports/box_walls: the staircase against the wall-weight
# treatment on the tank and the dam break (variants/sweeps/box_walls.toml,
# 48 runs) and its report. About 5 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/../.."
exec bash reports/sweep_report.sh variants/sweeps/box_walls.toml reports/box_walls
