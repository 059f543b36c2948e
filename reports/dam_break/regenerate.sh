#!/usr/bin/env bash
# Regenerates reports/dam_break/: every shipped variant (variants/*.toml) on
# benchmarks/dam_break.toml at a/l0 = 20 and 40, and the default variant at
# a/l0 = 80 (the refinement study), with the collision distance 0.85 l0 and
# the standard kernel at a/l0 = 80 too. Two runs at a time, one thread each;
# about 6.5 minutes on 2 cores (2026-12-14), most of it the a/l0 = 80 runs.
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --quiet
bin=./target/release/mpsbench
out=reports/dam_break/runs
rm -rf "$out"
mkdir -p "$out"
jobs=("run benchmarks/dam_break.toml --threads 1 --set a_over_l0=80 --out $out/default_a80")
jobs+=("run benchmarks/dam_break.toml --threads 1 --set a_over_l0=80 --set collision.distance=0.85 --out $out/default_collision085_a80")
jobs+=("run benchmarks/dam_break.toml --threads 1 --variant variants/standard.toml --set a_over_l0=80 --out $out/standard_a80")
for v in variants/*.toml; do
  name=$(basename "$v" .toml)
  for r in 20 40; do
    jobs+=("run benchmarks/dam_break.toml --variant $v --threads 1 --set a_over_l0=$r --out $out/${name}_a$r")
  done
done
printf '%s\n' "${jobs[@]}" | xargs -P 2 -I{} sh -c "$bin {} | tail -n 2"
keys=variant,kernel,gradient,particles,diverged,front_rmse_z,front_rmse_z_shifted,front_shift_t,column_rmse_h,column_rmse_h_shifted,column_shift_tau,wall_impact_big_t,collisions,steps,ppe_iterations_mean,wall_seconds
$bin table "$out"/* --keys "$keys" > reports/dam_break/table.md
$bin table "$out"/* --keys variant,diverged,diverged_reason,diverged_time,diverged_step,probe_peaks,warnings > reports/dam_break/stability.md
# Keep the committed report small: particle snapshots only for the default at a/l0 = 40.
find "$out" -name 'snapshot_*.svg' ! -path "$out/default_a40/*" -delete
echo "wrote reports/dam_break/table.md and stability.md"
