#!/usr/bin/env bash
# Regenerates reports/stability/: three sweeps and their reports, about
# 12 minutes on 2 cores.
#   courant/       kernel x gradient x cfl on the tank and the dam break (stability maps)
#   perturbation/  kernel x gradient x initial perturbation x beta on the tank
#   long/          60 s tank runs, kernel x gradient (drift.svg per run)
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --quiet
bin=./target/release/mpsbench
for s in courant perturbation long; do
  rm -rf "reports/stability/$s"
  $bin sweep "variants/sweeps/stability_$s.toml" --out "reports/stability/$s" --jobs 2
  $bin report "reports/stability/$s"
done
# Keep the committed report small: only the long runs keep their figures and
# time series (the reports read metrics.json and point.json alone).
find reports/stability/courant/runs reports/stability/perturbation/runs \( -name '*.svg' -o -name timeseries.csv \) -delete
