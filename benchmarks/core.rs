//! Criterion benches of the building blocks: the cell-list neighbour search
//! (half-radius cells, as the solver uses) and one PPE solve from zero
//! (Jacobi-PCG, IC(0)-PCG, the two two-level solvers, direct Cholesky) at
//! three sizes of the still tank (H/l0 = 40, 80, 160), on one thread.
//! Run with `cargo bench`.
//!
//! Everything runs inside a one-thread rayon pool, as a run does: called
//! from outside a pool, every parallel loop would hand its work to a pool
//! thread and wait, which measured 2-3x slower for the PCG at 1.5e3
//! unknowns.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use mpsbench::config::SolverKind;
use mpsbench::neighbors::{CellList, NeighborList};
use mpsbench::ppe::LinearSolver;
use mpsbench::scenes::tank::{build, example_ppe_at, TankConfig};

const SIZES: [f64; 3] = [40.0, 80.0, 160.0];

fn one_thread() -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
}

fn neighbour_search(c: &mut Criterion) {
    let pool = one_thread();
    let mut g = c.benchmark_group("neighbour_search");
    for h in SIZES {
        let cfg = TankConfig {
            h_over_l0: h,
            ..TankConfig::default()
        };
        let p = build(&cfg, 3);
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
    let pool = one_thread();
    let mut g = c.benchmark_group("ppe_solve");
    g.sample_size(10);
    for h in SIZES {
        let (asm, at, l0) = example_ppe_at(h, true);
        let n = asm.matrix.n;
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
            g.bench_with_input(BenchmarkId::new(format!("{kind:?}"), n), &asm, |b, asm| {
                b.iter(|| {
                    x.iter_mut().for_each(|v| *v = 0.0);
                    pool.install(|| solver.solve(&asm.matrix, &asm.rhs, &mut x).iterations)
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, neighbour_search, ppe_solve);
criterion_main!(benches);
