//! Criterion benches of the building blocks: the cell-list neighbour search
//! (half-radius cells, as the solver uses) and one PPE solve from zero
//! (Jacobi-PCG, IC(0)-PCG, the two two-level solvers, direct Cholesky) at
//! three sizes of the still tank (H/l0 = 40, 80, 160), on one thread.
//! Run with `cargo bench`.
//!
//! `handoff` measures why two threads do not pay on a 7 000-particle step
//! (README, "Performance"): one parallel loop of about 25 us of work (one
//! thread) over 7 000 values, after a serial stretch of 0 or 50 us in
//! which a second rayon worker has nothing to do, on one and on two
//! threads. The time per iteration includes the serial stretch.
//!
//! `stream` measures what a second thread gives a pass of the PCG kind
//! (y = a y + b x with the dot x . y: x read, y read and written, 24 bytes
//! a value) at
//! 5e3 values (in cache: the cost of the fork-join itself), 2.6e5 (in L3)
//! and 4e6 (in DRAM: memory bandwidth), one pass after another; `handoff`'s
//! `long_loop` case, 400 square roots a value (about 18 ms on one thread
//! here), shows what two threads give where neither applies.
//!
//! Everything runs inside a one-thread rayon pool, as a run does: called
//! from outside a pool, every parallel loop would hand its work to a pool
//! thread and wait, which measured 2-3x slower for the PCG at 1.5e3
//! unknowns.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use mpsbench::config::SolverKind;
use mpsbench::neighbors::{CellList, NeighborList};
use mpsbench::ppe::{LinearSolver, Rows};
use mpsbench::scenes::tank::{build, example_ppe_at, TankConfig};
use mpsbench::scenes::Scene;

const SIZES: [f64; 3] = [40.0, 80.0, 160.0];

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

fn neighbour_search(c: &mut Criterion) {
    let pool = pool(1);
    let mut g = c.benchmark_group("neighbour_search");
    for h in SIZES {
        let cfg = TankConfig {
            h_over_l0: h,
            ..TankConfig::default()
        };
        let p = build(&cfg, 3, true);
        let re = 3.1 * cfg.l0();
        let (mut cells, mut nbr) = (CellList::default(), NeighborList::default());
        g.bench_with_input(BenchmarkId::from_parameter(p.len()), &p, |b, p| {
            b.iter(|| {
                pool.install(|| {
                    nbr.search(&mut cells, &p.pos, re, |i| p.kind[i].has_pressure());
                    nbr.pairs()
                })
            })
        });
    }
    g.finish();
}

fn ppe_solve(c: &mut Criterion) {
    let pool = pool(1);
    let mut g = c.benchmark_group("ppe_solve");
    g.sample_size(10);
    for h in SIZES {
        // Each solver gets A as it takes it in a run (`LinearSolver::rows`).
        let (sorted, at, l0) = example_ppe_at(h, Rows::Sorted);
        let (half, _, _) = example_ppe_at(h, Rows::Half);
        let n = sorted.matrix.n;
        for kind in [
            SolverKind::JacobiCg,
            SolverKind::Iccg,
            SolverKind::IccgTwoLevel,
            SolverKind::JacobiTwoLevel,
            SolverKind::Direct,
        ] {
            let mut solver = LinearSolver::new(kind, 1e-8, None);
            solver.aggregate(at.iter().copied(), 4.0 * l0);
            let mut x = vec![0.0; n];
            let asm = match solver.rows() {
                Rows::Sorted => &sorted,
                Rows::Half => &half,
            };
            g.bench_with_input(BenchmarkId::new(format!("{kind:?}"), n), asm, |b, asm| {
                b.iter(|| {
                    x.iter_mut().for_each(|v| *v = 0.0);
                    pool.install(|| solver.solve(&asm.matrix, &asm.rhs, &mut x).iterations)
                })
            });
        }
    }
    g.finish();
}

fn handoff(c: &mut Criterion) {
    let mut g = c.benchmark_group("handoff");
    let mut v = vec![1.0f64; 7000];
    for threads in [1, 2] {
        let pool = pool(threads);
        // (serial gap in us, square roots per value): the 25 us loop after
        // no gap or a 50 us one, and the long loop of arithmetic.
        for (gap_us, rounds) in [(0u64, 4), (50, 4), (0, 400)] {
            let case = if rounds == 4 {
                format!("gap_{gap_us}us")
            } else {
                "long_loop".into()
            };
            let id = BenchmarkId::new(format!("{threads}_threads"), case);
            // The whole measurement inside the pool: from outside, every
            // iteration would be a hand-off of its own.
            g.bench_function(id, |b| {
                pool.install(|| {
                    b.iter(|| {
                        use rayon::prelude::*;
                        // The serial stretch: the caller busy, the other
                        // worker idle (it goes to sleep after a while).
                        let t = std::time::Instant::now();
                        while t.elapsed() < std::time::Duration::from_micros(gap_us) {
                            std::hint::spin_loop();
                        }
                        v.par_chunks_mut(256).for_each(|c| {
                            for x in c.iter_mut() {
                                for _ in 0..rounds {
                                    *x = (*x * 1.000_000_1 + 1e-9).sqrt();
                                }
                            }
                        });
                    })
                })
            });
        }
    }
    g.finish();
}

fn stream(c: &mut Criterion) {
    use rayon::prelude::*;
    let mut g = c.benchmark_group("stream");
    for threads in [1, 2] {
        let pool = pool(threads);
        for n in [5_000usize, 260_000, 4_000_000] {
            // Chunks as the Jacobi solvers' passes take them.
            let ch = n.div_ceil(32).max(256);
            let x = vec![0.5f64; n];
            let mut y = vec![1.0f64; n];
            let mut partials = vec![0.0f64; n.div_ceil(ch)];
            let id = BenchmarkId::new(format!("{threads}_threads"), n);
            g.bench_function(id, |b| {
                pool.install(|| {
                    b.iter(|| {
                        y.par_chunks_mut(ch)
                            .zip(x.par_chunks(ch))
                            .zip(partials.par_iter_mut())
                            .for_each(|((y, x), s)| {
                                let mut sum = 0.0;
                                for (y, x) in y.iter_mut().zip(x) {
                                    *y = 0.999 * *y + 1e-3 * x;
                                    sum += *y * x;
                                }
                                *s = sum;
                            });
                        partials.iter().sum::<f64>()
                    })
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, neighbour_search, ppe_solve, handoff, stream);
criterion_main!(benches);
