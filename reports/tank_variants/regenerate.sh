#!/usr/bin/env bash
# Regenerates reports/tank_variants/: every shipped variant (variants/*.toml)
# on benchmarks/tank.toml (5 s, H/l0 = 40), plus the method spec's original
# defaults (standard kernel, radii 2.1/2.1/3.1, unrelaxed source) and the
# spec radii with the relaxed source, for comparison, and the default with
# the F3 surface rule.
# Two runs at a time, one thread each; about 3-4 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --quiet
bin=./target/release/mpsbench
out=reports/tank_variants/runs
rm -rf "$out"
mkdir -p "$out"
jobs=()
for v in variants/*.toml; do
  name=$(basename "$v" .toml)
  jobs+=("run benchmarks/tank.toml --variant $v --threads 1 --out $out/$name")
done
jobs+=("run benchmarks/tank.toml --threads 1 --set name=spec_defaults --set kernel=standard --set re_n=2.1 --set re_grad=2.1 --set source_relaxation=1.0 --out $out/spec_defaults")
jobs+=("run benchmarks/tank.toml --threads 1 --set name=spec_radii_relaxed --set kernel=standard --set re_n=2.1 --set re_grad=2.1 --out $out/spec_radii_relaxed")
jobs+=("run benchmarks/tank.toml --threads 1 --set name=f3_centroid --set surface=density_centroid --out $out/f3_centroid")
printf '%s\n' "${jobs[@]}" | xargs -P 2 -I{} sh -c "$bin {} | tail -n 2"
$bin table "$out"/* > reports/tank_variants/table.md
$bin table "$out"/* --keys variant,diverged,diverged_reason,diverged_time,warnings > reports/tank_variants/stability.md
echo "wrote reports/tank_variants/table.md and stability.md"
