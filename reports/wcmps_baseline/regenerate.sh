#!/usr/bin/env bash
# Regenerates reports/wcmps_baseline/ (issue 20, README.md there): I-MPS
# against WC-MPS on the tank, the dam break and the ogee, in two sweeps
# that can each be rerun alone (a sweep resumes the complete runs of the
# same build; --fresh removes the runs of other builds, which the committed
# runs are once anything is committed after them):
#   * variants/sweeps/wcmps_baseline.toml: tank (H/l0 = 40, 5 s), dam break
#     (a/l0 = 40), ogee cases A and B at Hd/l0 = 10 with both wall
#     treatments; 20 runs, 3 966 CPU-s (about 40 minutes on the 2 cores);
#   * variants/sweeps/wcmps_baseline_hd20.toml: the ogee cases at
#     Hd/l0 = 20 with both wall treatments, I-MPS and wcmps_sj; 8 runs,
#     11 355 CPU-s (about 1.6 hours on the 2 cores).
# Two runs at a time, one thread each. The second command of each pair
# rewrites report.md, results.csv and the figures from the runs; it re-runs
# no physics.
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --quiet
bin=./target/release/mpsbench
$bin sweep variants/sweeps/wcmps_baseline.toml --out reports/wcmps_baseline --jobs 2 --fresh
$bin report reports/wcmps_baseline
$bin sweep variants/sweeps/wcmps_baseline_hd20.toml --out reports/wcmps_baseline/hd20 --jobs 2 --checkpoint-every 600 --fresh
$bin report reports/wcmps_baseline/hd20
