//! PPE solvers: PCG (Jacobi, IC(0), IC(0) with the coarse-grid correction)
//! agrees with faer's sparse Cholesky on a matrix assembled from a real MPS
//! particle configuration.

use mpsbench::config::{SolverKind, Variant};
use mpsbench::ppe::coarse::Coarse;
use mpsbench::ppe::{Assembly, Csr, Entry, Layout, LinearSolver, Rows};
use mpsbench::scenes::tank::{example_ppe, example_ppe_at, example_ppe_of};

fn assembled() -> Assembly {
    example_ppe(16.0)
}

/// max_i |x_i - y_i|.
fn max_diff(x: &[f64], y: &[f64]) -> f64 {
    x.iter()
        .zip(y)
        .map(|(u, v)| (u - v).abs())
        .fold(0.0, f64::max)
}

/// max_i |x_i|.
fn max_abs(x: &[f64]) -> f64 {
    x.iter().map(|v| v.abs()).fold(0.0, f64::max)
}

#[test]
fn matrix_is_symmetric_with_sorted_rows() {
    let a = assembled().matrix;
    assert!(a.n > 200, "only {} unknowns", a.n);
    for i in 0..a.n {
        let row = &a.col[a.row_ptr[i]..a.row_ptr[i + 1]];
        assert!(row.windows(2).all(|w| w[0] < w[1]), "row {i} unsorted");
        for k in a.row_ptr[i]..a.row_ptr[i + 1] {
            let j = a.col[k] as usize;
            let jr = &a.col[a.row_ptr[j]..a.row_ptr[j + 1]];
            let kk = jr.binary_search(&(i as u32)).expect("symmetric pattern") + a.row_ptr[j];
            assert_eq!(a.val[k], a.val[kk], "A[{i},{j}] != A[{j},{i}]");
        }
        assert!(a.diag(i) > 0.0);
    }
}

#[test]
fn half_rows_hold_the_sorted_rows_and_solve_alike() {
    // The Jacobi solvers' rows (`Layout::Half`): diagonal first, then the
    // entries of later rows of the row's chunk (each also standing for its
    // mirror) and of rows in other chunks. Rebuilt into full rows, they
    // are the sorted rows permuted. H/l0 = 80 (about 6 300 unknowns) makes
    // two chunks.
    let (sorted, at, l0) = example_ppe_at(80.0, Rows::Sorted);
    let (half, _, _) = example_ppe_at(80.0, Rows::Half);
    let (a, f) = (&sorted.matrix, &half.matrix);
    assert_eq!((a.n, &sorted.rhs), (f.n, &half.rhs));
    let Layout::Half { chunk } = f.layout else {
        panic!("{:?}", f.layout)
    };
    assert!(a.n > chunk, "one chunk only: {} unknowns", a.n);
    let mut rows: Vec<Vec<(u32, f32)>> = vec![Vec::new(); f.n];
    let mut across = 0;
    for i in 0..f.n {
        let (s, e) = (f.row_ptr[i], f.row_ptr[i + 1]);
        assert_eq!(f.col[s], i as u32, "row {i}: diagonal not first");
        assert_eq!(f.diag(i), a.diag(i));
        for k in s..e {
            let (j, v) = (f.col[k] as usize, f.val[k]);
            rows[i].push((j as u32, v));
            if j == i {
                continue;
            }
            if j / chunk == i / chunk {
                assert!(j > i, "row {i} holds {j}, an earlier row of its chunk");
                rows[j].push((i as u32, v));
            } else {
                across += 1;
            }
        }
    }
    for (i, row) in rows.iter_mut().enumerate() {
        row.sort_by_key(|e| e.0);
        let (s, e) = (a.row_ptr[i], a.row_ptr[i + 1]);
        let want: Vec<(u32, f32)> = a.col[s..e]
            .iter()
            .copied()
            .zip(a.val[s..e].iter().copied())
            .collect();
        assert_eq!(row, &want, "row {i}");
    }
    assert!(across > 0, "no pair across chunks to test");
    // Measured here: 14.7 of 27.4 entries a row (0.54; the pairs across
    // the chunk boundary are stored in both rows).
    assert!(
        (f.nnz() as f64) < 0.6 * a.nnz() as f64,
        "{} of {} entries",
        f.nnz(),
        a.nnz()
    );
    // The product differs from the full one in the order of its additions
    // only: agreement to a few roundings of the largest term.
    let x: Vec<f64> = at.iter().map(|p| (p[0] / l0).sin() + p[1] / l0).collect();
    let (mut ya, mut yf) = (vec![0.0; a.n], vec![0.0; a.n]);
    a.spmv(&x, &mut ya);
    f.spmv(&x, &mut yf);
    let scale = (0..a.n).map(|i| a.diag(i) * x[i].abs()).fold(0.0, f64::max);
    assert!(
        max_diff(&ya, &yf) < 1e-13 * scale,
        "{:e}",
        max_diff(&ya, &yf) / scale
    );
    // The coarse matrix formed from either holds the same couplings, summed
    // in another order: the same coarse correction to rounding (measured:
    // identical here; leaving out the mirrored couplings gives 0.86).
    let coarse_of = |m: &Csr| {
        let mut c = Coarse::default();
        c.aggregate(at.iter().copied(), 4.0 * l0);
        assert!(c.factor(m));
        c.solve_restricted(&sorted.rhs).unwrap();
        c.correction().1.to_vec()
    };
    let (ea, ef) = (coarse_of(a), coarse_of(f));
    assert!(max_diff(&ea, &ef) < 1e-9 * max_abs(&ea));
    // Both forms give the Jacobi solvers the same solution to the solve
    // tolerance (1e-10 on the residual of a well-conditioned system, see
    // pcg_agrees_with_direct), not bit for bit, in about as many
    // iterations.
    for kind in [SolverKind::JacobiCg, SolverKind::JacobiTwoLevel] {
        let solve = |m: &Csr| {
            let mut s = LinearSolver::new(kind, 1e-10, None);
            s.aggregate(at.iter().copied(), 4.0 * l0);
            let mut x = vec![0.0; m.n];
            let st = s.solve(m, &sorted.rhs, &mut x);
            assert!(st.converged, "{kind:?}: {st:?}");
            (x, st.iterations)
        };
        let ((xs, is), (xf, itf)) = (solve(a), solve(f));
        let err = max_diff(&xs, &xf) / max_abs(&xs);
        assert!(err < 1e-6, "{kind:?}: {err:e}");
        assert!(
            is.abs_diff(itf) <= 1,
            "{kind:?}: {is} against {itf} iterations"
        );
    }
}

#[test]
fn pcg_agrees_with_direct() {
    let asm = assembled();
    let (a, b) = (&asm.matrix, &asm.rhs);
    let mut direct = vec![0.0; a.n];
    let st = LinearSolver::new(SolverKind::Direct, 1e-8, None).solve(a, b, &mut direct);
    assert!(st.converged);
    let scale = max_abs(&direct);
    assert!(scale > 0.0);
    for kind in [SolverKind::Iccg, SolverKind::JacobiCg] {
        let mut x = vec![0.0; a.n];
        let st = LinearSolver::new(kind, 1e-10, None).solve(a, b, &mut x);
        assert!(st.converged, "{kind:?}: {st:?}");
        // ||r|| <= 1e-10 ||b|| bounds the error by cond(A) * 1e-10; the PPE's
        // condition number at N ~ 500 is far below 1e4, so 1e-6 relative holds.
        let err = max_diff(&x, &direct) / scale;
        assert!(
            err < 1e-6,
            "{kind:?}: max error {err:e} relative to max |P|"
        );
    }
    // IC(0) needs fewer iterations than Jacobi on the same system.
    let mut x1 = vec![0.0; a.n];
    let mut x2 = vec![0.0; a.n];
    let ic = LinearSolver::new(SolverKind::Iccg, 1e-8, None).solve(a, b, &mut x1);
    let ja = LinearSolver::new(SolverKind::JacobiCg, 1e-8, None).solve(a, b, &mut x2);
    assert!(
        ic.iterations < ja.iterations,
        "IC(0) {} vs Jacobi {}",
        ic.iterations,
        ja.iterations
    );
}

#[test]
fn warm_start_from_the_solution_needs_no_iterations() {
    let asm = assembled();
    let mut x = vec![0.0; asm.matrix.n];
    LinearSolver::new(SolverKind::Direct, 1e-8, None).solve(&asm.matrix, &asm.rhs, &mut x);
    let st = LinearSolver::new(SolverKind::Iccg, 1e-6, None).solve(&asm.matrix, &asm.rhs, &mut x);
    assert_eq!(st.iterations, 0);
}

#[test]
fn two_level_agrees_with_direct() {
    // H/l0 = 40 (about 1 600 unknowns), a smooth solution P = 1 - y/H
    // (the kind of error the coarse correction is for), from zero and
    // from a warm start with a rough error.
    let (asm, at, l0) = example_ppe_at(40.0, Rows::Sorted);
    let a = &asm.matrix;
    let h = 40.0 * l0;
    let want: Vec<f64> = at.iter().map(|p| 1.0 - p[1] / h).collect();
    let mut b = vec![0.0; a.n];
    a.spmv(&want, &mut b);
    let max_err = |x: &[f64]| max_diff(x, &want);
    for kind in [SolverKind::IccgTwoLevel, SolverKind::JacobiTwoLevel] {
        let mut x = vec![0.0; a.n];
        // Cells of 1 l0 are smaller than the coupling radius (3.1 l0): A_c
        // does not fit, and the point preconditioner works alone.
        for cell in [1.0, 3.1, 4.0, 8.0] {
            let mut s = LinearSolver::new(kind, 1e-10, None);
            s.aggregate(at.iter().copied(), cell * l0);
            for (start, x) in x.iter_mut().enumerate() {
                *x = if start % 2 == 0 { 0.0 } else { 0.5 };
            }
            let st = s.solve(a, &b, &mut x);
            assert!(st.converged, "{kind:?}, cell {cell}: {st:?}");
            // 1e-10 on the residual of a well-conditioned system (see
            // pcg_agrees_with_direct): 1e-6 of max |P| = 1.
            let err = max_err(&x);
            assert!(err < 1e-6, "{kind:?}, cell {cell}: max error {err:e}");
            // Solving again from the solution costs no iteration.
            assert_eq!(s.solve(a, &b, &mut x).iterations, 0, "{kind:?}");
        }
        // Without aggregates for this matrix, one aggregate: still a valid
        // preconditioner.
        x.iter_mut().for_each(|v| *v = 0.0);
        let st = LinearSolver::new(kind, 1e-10, None).solve(a, &b, &mut x);
        assert!(st.converged, "{kind:?}: {st:?}");
        assert!(max_err(&x) < 1e-6, "{kind:?}: one aggregate");
    }
}

#[test]
fn jacobi_solvers_do_not_depend_on_the_thread_count() {
    // Partial sums over chunks fixed by N alone, added in order: the same
    // iterates, bit for bit, on one thread and on three. H/l0 = 160 (about
    // 25 000 unknowns) makes several chunks of the half-stored matrix.
    let (asm, at, l0) = example_ppe_at(160.0, Rows::Half);
    for kind in [SolverKind::JacobiTwoLevel, SolverKind::JacobiCg] {
        let solve = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let mut s = LinearSolver::new(kind, 1e-8, None);
                s.aggregate(at.iter().copied(), 4.0 * l0);
                let mut x = vec![0.0; asm.matrix.n];
                let st = s.solve(&asm.matrix, &asm.rhs, &mut x);
                (st.iterations, x)
            })
        };
        let (one, three) = (solve(1), solve(3));
        assert!(one.0 > 1, "{kind:?}");
        assert_eq!(one, three, "{kind:?}");
    }
}

#[test]
fn f32_entries_cost_less_than_the_default_tolerance() {
    // The solver stores A in f32 (`ppe::Entry`). The exact solution of the
    // rounded matrix, x32, leaves a residual on the unrounded (f64) one of
    // at most 2^-24 ||A|| ||x32|| (measured at H/l0 = 20 / 40 / 80: 0.33 /
    // 0.17 / 0.29 of the default tolerance 1e-6). Below half the
    // tolerance, a solve that stops at the tolerance on the rounded matrix
    // is within 1.5x of it on the unrounded one; and x32 has to be nearer
    // the exact solution than the default solver leaves it at that
    // tolerance from zero (measured: 0.57 / 0.25 / 0.29 as far). Then the
    // rounding acts as a tolerance tighter than the default, and the
    // tolerance study (reports/performance/tolerance.md) still describes
    // the solver.
    let d = Variant::default();
    fn direct<V: Entry>(m: &Csr<V>, b: &[f64]) -> Vec<f64> {
        let mut x = vec![0.0; m.n];
        let st = LinearSolver::new(SolverKind::Direct, 0.0, None).solve(m, b, &mut x);
        assert!(st.converged);
        x
    }
    let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    for h in [20.0, 40.0, 80.0] {
        let (a64, at, l0) = example_ppe_of::<f64>(h, Rows::Sorted);
        let (a32, _, _) = example_ppe_of::<f32>(h, Rows::Sorted);
        // The matrix as the default solver takes it in a run.
        let (a32_run, _, _) =
            example_ppe_of::<f32>(h, LinearSolver::new(d.solver, d.tolerance, None).rows());
        let b = &a64.rhs;
        assert_eq!(b, &a32.rhs);
        let (exact, x32) = (direct(&a64.matrix, b), direct(&a32.matrix, b));
        let mut ax = vec![0.0; b.len()];
        a64.matrix.spmv(&x32, &mut ax);
        let r: Vec<f64> = b.iter().zip(&ax).map(|(b, ax)| b - ax).collect();
        let residual = norm(&r) / norm(b);
        assert!(
            residual > 0.0 && residual < 0.5 * d.tolerance,
            "H/l0 = {h}: x32's residual on the f64 matrix: {residual:e}"
        );
        let scale = max_abs(&exact);
        let rounding = max_diff(&x32, &exact) / scale;
        let mut s = LinearSolver::new(d.solver, d.tolerance, None);
        s.aggregate(at.iter().copied(), d.coarse_cell * l0);
        let mut x = vec![0.0; a32.matrix.n];
        assert!(s.solve(&a32_run.matrix, b, &mut x).converged);
        let solve_error = max_diff(&x, &exact) / scale;
        assert!(
            rounding < solve_error,
            "H/l0 = {h}: rounding {rounding:e} against a default solve's {solve_error:e}, relative to max |P|"
        );
    }
}
