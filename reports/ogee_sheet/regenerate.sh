#!/usr/bin/env bash
# Regenerates reports/ogee_sheet/: does the flow over the ogee stay a
# coherent sheet on the crest and the face (docs/method.md §2.5.1, §6.3)?
#   * cases A (the seed's discharge) and B (design head) at Hd/l0 = 10
#     and 20 with the scene defaults: sheet density, separation gap, crest
#     suction, C;
#   * case A with the two other choices of P̂ in the min-pressure gradient
#     (`p_hat = "fluid"` at Hd/l0 = 10 and 20, `p_hat = "surface_zero"`
#     at 10), and with the density term of the S1 source at the top of
#     its quoted range (`source_relaxation = 0.05`, Hd/l0 = 10).
# Two runs at a time, one thread each; about 30 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --quiet
bin=./target/release/mpsbench
out=reports/ogee_sheet/runs
rm -rf "$out"
mkdir -p "$out"
common="--threads 1 --set snapshot_times=[]"
jobs=()
# The longest first (13-17 CPU-minutes each).
jobs+=("run benchmarks/ogee_a.toml $common --set hd_over_l0=20 --out $out/a_hd20")
jobs+=("run benchmarks/ogee_a.toml $common --set hd_over_l0=20 --set p_hat=fluid --out $out/a_fluid_hd20")
jobs+=("run benchmarks/ogee_b.toml $common --set hd_over_l0=20 --out $out/b_hd20")
for case in a b; do
  jobs+=("run benchmarks/ogee_$case.toml $common --out $out/${case}_hd10")
done
jobs+=("run benchmarks/ogee_a.toml $common --set p_hat=fluid --out $out/a_fluid")
jobs+=("run benchmarks/ogee_a.toml $common --set p_hat=surface_zero --out $out/a_surface_zero")
jobs+=("run benchmarks/ogee_a.toml $common --set source_relaxation=0.05 --out $out/a_relax05")
printf '%s\n' "${jobs[@]}" | xargs -P 2 -I{} sh -c "$bin {} | tail -n 2"
keys=p_hat,source_relaxation,l0,particles,diverged,steady,head_over_hd,discharge_coefficient,mass_balance_error,crest_pressure_min,separation_gap_max_l0,separation_gap_max_x,attached,sheet_density_min,sheet_density_min_x,steps,wall_seconds,cpu_seconds
$bin table "$out"/* --keys "$keys" > reports/ogee_sheet/table.md
$bin table "$out"/* --keys diverged_reason,diverged_time,warnings > reports/ogee_sheet/checks.md
echo "wrote reports/ogee_sheet/table.md and checks.md"
