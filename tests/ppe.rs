//! PPE solvers: PCG (Jacobi, IC(0)) agrees with faer's sparse Cholesky on a
//! matrix assembled from a real MPS particle configuration.

use mpsbench::config::{DummyPressure, SolverKind};
use mpsbench::kernel::{Radii, Standard};
use mpsbench::neighbors::{CellList, NeighborList};
use mpsbench::operators::{self, Geometry};
use mpsbench::particles::{Flag, Kind};
use mpsbench::ppe::{Assembly, LinearSolver, PpeInputs};
use mpsbench::scenes::tank::{build, TankConfig};

/// A perturbed tank at H/l0 = 16 with its PPE assembled as the solver does.
fn assembled() -> Assembly {
    let c = TankConfig {
        h_over_l0: 16.0,
        width: 0.4,
        ..TankConfig::default()
    };
    let l0 = c.l0();
    let mut p = build(&c, 3);
    // Deterministic jiggle of the fluid so n* differs from n0 (a real source).
    for i in 0..p.len() {
        if p.kind[i] == Kind::Fluid {
            let s = (i as f64 * 12.9898).sin() * 43758.5453;
            p.pos[i][0] += 0.05 * l0 * (s - s.floor() - 0.5);
            p.pos[i][1] += 0.05 * l0 * ((s * 7.0).fract() - 0.5);
        }
    }
    let radii = Radii::compute::<Standard>(2.1, 2.1, 3.1, l0);
    let mut cells = CellList::default();
    cells.build(&p.pos, radii.re_max());
    let mut nbr = NeighborList::default();
    nbr.build(&cells, &p.pos, radii.re_max(), |i| p.kind[i].has_pressure());
    let geo = Geometry {
        pos: &p.pos,
        kind: &p.kind,
        nbr: &nbr,
    };
    let mut n = vec![0.0; p.len()];
    operators::number_density::<Standard>(geo, radii.n.re, |i| p.kind[i].has_pressure(), &mut n);
    let flag: Vec<Flag> = (0..p.len())
        .map(|i| {
            if n[i] < 0.97 * radii.n.n0 {
                Flag::Surface
            } else {
                Flag::Inner
            }
        })
        .collect();
    let mut asm = Assembly::default();
    asm.assemble::<Standard>(
        geo,
        PpeInputs {
            flag: &flag,
            n: &n,
            radii: &radii,
            rho: 1000.0,
            dt: 1e-3,
            compressibility: 1e-9,
            relaxation: 1.0,
            divergence_source: None,
            dummy: DummyPressure::Hydrostatic,
            p_prev: &p.pressure,
            gravity: [0.0, -9.81],
        },
    );
    asm
}

#[test]
fn matrix_is_symmetric_with_sorted_rows() {
    let a = assembled().matrix;
    assert!(a.n > 200, "only {} unknowns", a.n);
    for i in 0..a.n {
        let row = &a.col[a.row_ptr[i]..a.row_ptr[i + 1]];
        assert!(row.windows(2).all(|w| w[0] < w[1]), "row {i} unsorted");
        for k in a.row_ptr[i]..a.row_ptr[i + 1] {
            let j = a.col[k];
            let jr = &a.col[a.row_ptr[j]..a.row_ptr[j + 1]];
            let kk = jr.binary_search(&i).expect("symmetric pattern") + a.row_ptr[j];
            assert_eq!(a.val[k], a.val[kk], "A[{i},{j}] != A[{j},{i}]");
        }
        assert!(a.diag(i) > 0.0);
    }
}

#[test]
fn pcg_agrees_with_direct() {
    let asm = assembled();
    let (a, b) = (&asm.matrix, &asm.rhs);
    let mut direct = vec![0.0; a.n];
    let st = LinearSolver::new(SolverKind::Direct, 1e-8, None).solve(a, b, &mut direct);
    assert!(st.converged);
    let scale = direct.iter().map(|v| v.abs()).fold(0.0, f64::max);
    assert!(scale > 0.0);
    for kind in [SolverKind::Iccg, SolverKind::JacobiCg] {
        let mut x = vec![0.0; a.n];
        let st = LinearSolver::new(kind, 1e-10, None).solve(a, b, &mut x);
        assert!(st.converged, "{kind:?}: {st:?}");
        // ||r|| <= 1e-10 ||b|| bounds the error by cond(A) * 1e-10; the PPE's
        // condition number at N ~ 500 is far below 1e4, so 1e-6 relative holds.
        let err = x
            .iter()
            .zip(&direct)
            .map(|(u, v)| (u - v).abs())
            .fold(0.0, f64::max)
            / scale;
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
