//! Criterion benches of every phase of the step and of a full step, for the
//! tank and the dam break at three sizes (H/l0 = 30, 70, 140: about 10^3,
//! 5 10^3 and 2 10^4 particles), default variant, one thread. Each bench
//! starts from the scene's state after a few steps. Run with
//! `cargo bench --bench phases` (or `cargo bench` for all).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use mpsbench::boundary::BoxDomain;
use mpsbench::config::Variant;
use mpsbench::kernel::Wendland;
use mpsbench::neighbors::{CellList, NeighborList};
use mpsbench::operators::{self, MinPressure};
use mpsbench::ppe::{Assembly, LinearSolver, PpeInputs, Source};
use mpsbench::scenes::{dam_break, tank, Scene};
use mpsbench::solver::{Solver, RHO};

type S = Solver<Wendland, MinPressure, BoxDomain>;

const SIZES: [f64; 3] = [30.0, 70.0, 140.0];

fn scenes(h: f64) -> Vec<(&'static str, S)> {
    let v = Variant::default();
    let t = tank::TankConfig {
        h_over_l0: h,
        ..Default::default()
    };
    let d = dam_break::DamBreakConfig {
        a_over_l0: h / 2.0,
        ..Default::default()
    };
    let mut out = vec![
        ("tank", t.solver::<Wendland, MinPressure>(&v)),
        ("dam_break", d.solver::<Wendland, MinPressure>(&v)),
    ];
    for (_, s) in &mut out {
        for _ in 0..5 {
            s.step();
        }
    }
    out
}

fn one_thread() -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
}

fn full_step(c: &mut Criterion) {
    let pool = one_thread();
    let mut g = c.benchmark_group("step");
    g.sample_size(10);
    for h in SIZES {
        for (name, mut s) in scenes(h) {
            let n = s.particles.len();
            g.bench_function(BenchmarkId::new(name, n), |b| {
                b.iter(|| pool.install(|| s.step()))
            });
        }
    }
    g.finish();
}

fn phases(c: &mut Criterion) {
    let pool = one_thread();
    let mut g = c.benchmark_group("phase");
    g.sample_size(10);
    for h in SIZES {
        for (name, s) in scenes(h) {
            let p = &s.particles;
            let n = p.len();
            let prm = &s.params;
            let re = prm.radii.re_max();
            let (mut cells, mut nbr) = (CellList::default(), NeighborList::default());
            g.bench_function(BenchmarkId::new(format!("{name}/neighbors"), n), |b| {
                b.iter(|| {
                    pool.install(|| {
                        cells.build(&p.pos, re);
                        nbr.build(&cells, &p.pos, re, |i| p.kind[i].has_pressure());
                    })
                })
            });
            let geo = s.geometry();
            let mut dens = vec![0.0; n];
            g.bench_function(BenchmarkId::new(format!("{name}/number_density"), n), |b| {
                b.iter(|| {
                    pool.install(|| {
                        operators::number_density::<Wendland>(
                            geo,
                            prm.radii.n.re,
                            |i| p.kind[i].has_pressure(),
                            &mut dens,
                        )
                    })
                })
            });
            let dt = s.dt;
            let inputs = PpeInputs {
                flag: &p.flag,
                n: &p.n,
                radii: &prm.radii,
                rho: RHO,
                dt,
                compressibility: prm.compressibility,
                relaxation: prm.relaxation,
                source: Source::Density,
                laplacian: prm.laplacian,
                dummy: prm.dummy,
                p_prev: &p.pressure,
                gravity: s.gravity(s.t),
                wall_rhs: None,
                centripetal: None,
            };
            let mut lin = LinearSolver::new(prm.solver, prm.tolerance, prm.max_iterations);
            // A stored as the variant's solver takes it in a run.
            let mut asm: Assembly = Assembly::new(lin.rows());
            g.bench_function(BenchmarkId::new(format!("{name}/ppe_assembly"), n), |b| {
                b.iter(|| pool.install(|| asm.assemble::<Wendland>(geo, inputs)))
            });
            lin.aggregate(
                asm.particle_of.iter().map(|&i| p.pos[i as usize]),
                prm.coarse_cell_size(),
            );
            let warm: Vec<f64> = asm
                .particle_of
                .iter()
                .map(|&i| p.pressure[i as usize])
                .collect();
            let mut x = warm.clone();
            g.bench_function(BenchmarkId::new(format!("{name}/ppe_solve"), n), |b| {
                b.iter(|| {
                    x.copy_from_slice(&warm);
                    pool.install(|| lin.solve(&asm.matrix, &asm.rhs, &mut x))
                })
            });
            let mut grad = vec![[0.0; 2]; n];
            let rv = &prm.radii.grad;
            g.bench_function(
                BenchmarkId::new(format!("{name}/pressure_gradient"), n),
                |b| {
                    b.iter(|| {
                        pool.install(|| {
                            for (i, o) in grad.iter_mut().enumerate() {
                                *o = operators::gradient_at::<Wendland, MinPressure>(
                                    geo,
                                    rv,
                                    &p.pressure,
                                    i,
                                    operators::DummyGradient::Skip,
                                    operators::PHatRule::All,
                                    |_, _| {},
                                )
                                .0;
                            }
                        })
                    })
                },
            );
        }
    }
    g.finish();
}

criterion_group!(benches, full_step, phases);
criterion_main!(benches);
