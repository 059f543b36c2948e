#!/usr/bin/env bash
# Regenerates reports/ogee_sheet/: does the flow over the ogee stay a
# coherent sheet on the crest and the face (docs/method.md §2.5.1, §6.3)?
#   * cases A (the seed's discharge) and B (design head) at Hd/l0 = 10
#     and 20 with the scene defaults: sheet density, separation gap, crest
#     suction, C;
#   * both cases with P̂ = 0 at free-surface particles (`p_hat =
#     "surface_only"`) at Hd/l0 = 10 and 20, alone and with the
#     neighbour-count test F2 (`surface_count = 0.85`), and case A at
#     Hd/l0 = 10 with F2 alone;
#   * case A at Hd/l0 = 10 with the other choices of P̂ (`p_hat =
#     "fluid"`, `"surface_zero"`), with the density term of the S1 source
#     at the top of its quoted range (`source_relaxation = 0.05`), and
#     with the clamp C1 (with S0r and F1, the seed variant as it was, and
#     with the scene's S1 and F6): which ingredient makes the sheet spray.
# Two runs at a time, one thread each; about 45 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --quiet
bin=./target/release/mpsbench
out=reports/ogee_sheet/runs
rm -rf "$out"
mkdir -p "$out"
common="--threads 1 --set snapshot_times=[]"
jobs=()
f2="--set p_hat=surface_only --set surface_count=0.85"
# The longest first (8-14 CPU-minutes each).
for case in a b; do
  jobs+=("run benchmarks/ogee_$case.toml $common --set hd_over_l0=20 --out $out/${case}_hd20")
  jobs+=("run benchmarks/ogee_$case.toml $common --set hd_over_l0=20 --set p_hat=surface_only --out $out/${case}_surface_only_hd20")
  jobs+=("run benchmarks/ogee_$case.toml $common --set hd_over_l0=20 $f2 --out $out/${case}_surface_only_f2_hd20")
done
for case in a b; do
  jobs+=("run benchmarks/ogee_$case.toml $common --out $out/${case}_hd10")
  jobs+=("run benchmarks/ogee_$case.toml $common --set p_hat=surface_only --out $out/${case}_surface_only")
  jobs+=("run benchmarks/ogee_$case.toml $common $f2 --out $out/${case}_surface_only_f2")
done
jobs+=("run benchmarks/ogee_a.toml $common --set surface_count=0.85 --out $out/a_f2")
jobs+=("run benchmarks/ogee_a.toml $common --set p_hat=fluid --out $out/a_fluid")
jobs+=("run benchmarks/ogee_a.toml $common --set p_hat=surface_zero --out $out/a_surface_zero")
jobs+=("run benchmarks/ogee_a.toml $common --set source_relaxation=0.05 --out $out/a_relax05")
jobs+=("run benchmarks/ogee_a.toml $common --set negative_pressure=clamp --set source=density --set source_relaxation=0.2 --set surface=density --out $out/a_clamp")
jobs+=("run benchmarks/ogee_a.toml $common --set negative_pressure=clamp --out $out/a_clamp_s1_f6")
jobs+=("run benchmarks/ogee_a.toml $common --set source=density --set source_relaxation=0.2 --set surface=density --out $out/a_keep_s0_f1")
printf '%s\n' "${jobs[@]}" | xargs -P 2 -I{} sh -c "$bin {} | tail -n 2"
keys=negative_pressure,source,source_relaxation,surface,surface_count,p_hat,l0,particles,diverged,steady,head_over_hd,discharge_coefficient,mass_balance_error,crest_pressure_min,separation_gap_max_l0,separation_gap_max_x,attached,sheet_density_min,sheet_density_min_x,steps,wall_seconds,cpu_seconds
$bin table "$out"/* --keys "$keys" > reports/ogee_sheet/table.md
$bin table "$out"/* --keys diverged_reason,diverged_time,warnings > reports/ogee_sheet/checks.md
echo "wrote reports/ogee_sheet/table.md and checks.md"
