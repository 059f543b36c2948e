#!/usr/bin/env bash
# Regenerates reports/ogee/: the ogee spillway (OGEE_SCENE.md) at Hd/l0 = 10,
# case B (design head, q = 0.0252 m2/s) with each wall treatment and both
# gradient forms of the seed variant, and case A (q = 0.0467 m2/s) with the
# curved and staircase walls, and case B with curved walls at Hd/l0 = 20.
# Also case A and B with curved walls and the PPE solved to 1e-7, 1e-8 and
# 1e-10 instead of the default 1e-6. Two runs at a time, one thread each;
# about 17 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --quiet
bin=./target/release/mpsbench
out=reports/ogee/runs
rm -rf "$out"
mkdir -p "$out"
jobs=()
for case in b a; do
  jobs+=("run benchmarks/ogee_$case.toml --variant variants/seed.toml --threads 1 --out $out/${case}_curved")
  jobs+=("run benchmarks/ogee_$case.toml --variant variants/seed.toml --set wall=\"staircase\" --threads 1 --out $out/${case}_staircase")
done
jobs+=("run benchmarks/ogee_b.toml --variant variants/seed.toml --set wall=\"wall_weight\" --threads 1 --out $out/b_wall_weight")
jobs+=("run benchmarks/ogee_b.toml --variant variants/seed_toyoda.toml --threads 1 --out $out/b_curved_toyoda")
# The PPE tolerance check: case A and B, curved walls, solved to 1e-7,
# 1e-8 and 1e-10 instead of the default 1e-6.
for case in b a; do
  for tol in 1e-7 1e-8 1e-10; do
    jobs+=("run benchmarks/ogee_$case.toml --variant variants/seed.toml --set tolerance=$tol --set snapshot_times=[] --threads 1 --out $out/${case}_curved_tol$tol")
  done
done
# The resolution check, Hd/l0 = 20 (about 9 CPU-minutes; no snapshots).
jobs+=("run benchmarks/ogee_b.toml --variant variants/seed.toml --set hd_over_l0=20 --set snapshot_times=[] --threads 1 --out $out/b_curved_hd20")
printf '%s\n' "${jobs[@]}" | xargs -P 2 -I{} sh -c "$bin {} | tail -n 2"
keys=variant,wall,gradient,l0,particles,diverged,steady,steady_time,t_final,head_over_hd,discharge_coefficient,cd,q_section_x0,q_section_x2hd,mass_balance_error,wall_pressure_roughness,steps,ppe_iterations_mean,wall_seconds
$bin table "$out"/* --keys "$keys" > reports/ogee/table.md
$bin table "$out"/* --keys variant,wall,diverged_reason,diverged_time,density_check,open_boundary,warnings > reports/ogee/checks.md
# Keep the committed report small: particle snapshots only for case B, curved walls.
find "$out" -name 'snapshot_*.svg' ! -path "$out/b_curved/*" -delete
echo "wrote reports/ogee/table.md and checks.md"
