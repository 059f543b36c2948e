#!/usr/bin/env bash
# Regenerates reports/performance/ (issue 8): the scaling study of both
# scenes, the dam-break comparison runs at H/l0 = 50 and 100 (default
# physics, 1 and 2 threads) and the PPE tolerance study.
# Usage (from the repo root):
#   reports/performance/regenerate.sh          # full ladder up to 10^6 particles (7.3 min on 2 cores, 2026-12-14)
#   QUICK=1 reports/performance/regenerate.sh  # ladder up to ~10^5 particles (a few minutes)
set -euo pipefail
cd "$(dirname "$0")/../.."
OUT=reports/performance
cargo build --release
# A private copy of the binary, so a rebuild during the study cannot swap it.
B=$(mktemp -d)/mpsbench
cp "${CARGO_TARGET_DIR:-target}/release/mpsbench" "$B"
NOTE="Machine: $(nproc) cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)), $(date -u +%Y-%m-%d), commit $(git rev-parse --short HEAD). The machine was shared with other jobs: CPU times are process CPU times, wall times are not comparable."

# 1. Scaling: cost per step against N, 1 thread (10^3 .. 10^6 particles).
if [ -n "${QUICK:-}" ]; then
    TANK_H=30,70,140,300; DAM_H=30,70,140,300,420; BUDGET=2e6
    NOTE="$NOTE Quick ladder (QUICK=1)."
else
    TANK_H=30,70,140,300,700,1000; DAM_H=30,70,140,300,700,1400; BUDGET=5e6
fi
# Each point is measured three times from a fresh solver and the fastest
# kept: other jobs on a shared machine only ever add time.
"$B" scaling benchmarks/tank.toml --out "$OUT/scaling_tank" \
    --h-over-l0 $TANK_H --budget $BUDGET --repeats 3 --note "$NOTE"
"$B" scaling benchmarks/dam_break.toml --out "$OUT/scaling_dam_break" \
    --h-over-l0 $DAM_H --budget $BUDGET --repeats 3 --note "$NOTE"

# 2. Comparison runs: the whole dam break (t_end = 0.3 s, T = 5.5) at
# H/l0 = 50 and 100 (a/l0 = 25, 50), default variant.
R=$OUT/runs
mkdir -p "$R"
# The H/l0 = 100 runs three times each (suffixes _2, _3: the same
# results, other CPU times), interleaved, for the spread of the machine.
"$B" run benchmarks/dam_break.toml --set a_over_l0=25 --threads 1 --out "$R/dam_break_a25_t1"
for k in "" _2 _3; do
    for t in 1 2; do
        "$B" run benchmarks/dam_break.toml --set a_over_l0=50 --threads $t --out "$R/dam_break_a50_t$t$k"
    done
done

# 3. PPE tolerance against the pressure error it leaves: the tank (pressure
# error against hydrostatics) and the dam break at H/l0 = 50.
for tol in 1e-4 1e-6 1e-8 1e-10; do
    "$B" run benchmarks/tank.toml --set t_end=2 --set tolerance=$tol --threads 1 --out "$R/tank_tol$tol"
    "$B" run benchmarks/dam_break.toml --set a_over_l0=25 --set tolerance=$tol --threads 1 --out "$R/dam_break_a25_tol$tol"
done

KEYS=particles,fluid_particles,threads,steps,t_final,diverged,courant_max,cpu_seconds,wall_seconds,particle_steps_per_cpu_second,fluid_particle_steps_per_cpu_second,cpu_ms_per_particle_per_unit_time,cpu_ms_per_fluid_particle_per_unit_time,ppe_iterations_mean,front_rmse_z_shifted
{
    echo "# Dam-break comparison runs (default variant, t_end = 0.3 s)"
    echo
    echo "$NOTE"
    echo
    "$B" table "$R"/dam_break_a25_t1 "$R"/dam_break_a50_t1* "$R"/dam_break_a50_t2* --keys $KEYS
    echo
    echo "# PPE tolerance study"
    echo
    echo "Tank (H/l0 = 40, 2 s):"
    echo
    "$B" table "$R"/tank_tol* --keys ppe_iterations_mean,cpu_seconds,pressure_l2_rel,pressure_linf_rel,pressure_noise_rel,max_speed,density_drift
    echo
    echo "Dam break (H/l0 = 50, 0.3 s):"
    echo
    "$B" table "$R"/dam_break_a25_tol* --keys ppe_iterations_mean,cpu_seconds,front_rmse_z_shifted,column_rmse_h_shifted
} > "$OUT/comparison.md"
# Frames and figures of the runs are not needed in the repository.
find "$R" -name '*.svg' -delete
echo "wrote $OUT"
