#!/usr/bin/env bash
# Regenerates reports/stability/: four sweeps and their reports, about
# 6 minutes on 2 cores.
#   courant/       kernel x gradient x cfl on the tank and the dam break (stability maps)
#   perturbation/  kernel x gradient x initial perturbation x beta on the tank
#   long/          60 s tank runs, kernel x gradient (drift.svg per run)
#   resolution/    kernel x gradient x H/l0 in {10, 20, 40} on the tank
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --quiet
bin=./target/release/mpsbench
for s in courant perturbation long resolution; do
  rm -rf "reports/stability/$s"
  $bin sweep "variants/sweeps/stability_$s.toml" --out "reports/stability/$s" --jobs 2
  $bin report "reports/stability/$s"
done
# Keep the committed report small: only the long runs keep their figures and
# time series (the reports read metrics.json and point.json alone).
find reports/stability/courant/runs reports/stability/perturbation/runs reports/stability/resolution/runs \( -name '*.svg' -o -name timeseries.csv \) -delete
