//! `solver = "jacobi_two_level"`: conjugate gradients preconditioned by
//! M^{-1} = D^{-1} + P A_c^{-1} P^T, Jacobi (D = diag A) plus the
//! coarse-grid correction of [`super::coarse`], in three passes over the
//! unknowns per iteration.
//!
//! Why this form: with the coarse correction taking out the error that is
//! smooth over the water body, the point preconditioner only has to damp
//! the error that varies from particle to particle, and Jacobi does that
//! nearly as well as IC(0) on the PPE matrix (re = 3.1 l0, about 29 entries
//! a row) at a fraction of the cost: no factorisation per step (IC(0)'s
//! costs about as much as a dozen matrix-vector products at that density)
//! and no sequential triangular sweeps, so every pass runs in parallel.
//! Measured (README, "Performance"): about 22 iterations against IC(0) +
//! coarse's 17, each cheaper; whole runs 1.15-1.47x the speed of
//! `iccg_two_level` from 1.3e4 to 1e6 particles (both scenes, one thread).
//! [PROJ] A textbook two-level additive preconditioner, not from the MPS
//! literature.
//!
//! The passes (r . z is known without a fourth pass: r . D^{-1} r is summed
//! in pass 2 and the coarse part (P^T r) . e comes with the coarse solve):
//! 1. q = A p, with p . q;
//! 2. x += alpha p, r -= alpha q, with r . r and r . D^{-1} r;
//!    then, sequentially, e = A_c^{-1} P^T r;
//! 3. p = D^{-1} r + P e + beta p.
//!
//! Partial sums are taken over chunks whose size depends on N only and
//! added in chunk order, so the iterates do not depend on the thread count.

use super::coarse::Coarse;
use super::{row_dot, Csr, Entry, SolveStats, Stop};
use rayon::prelude::*;

/// Reusable vectors (no allocation per step once warm).
#[derive(Debug, Default)]
pub struct Workspace {
    r: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
    inv_diag: Vec<f64>,
    /// Per-chunk partial sums of the passes.
    partials: Vec<[f64; 2]>,
}

/// Rows per chunk of the passes: at least 256 (below that a rayon task
/// costs more than its work), about 32 chunks at large N.
fn chunk_len(n: usize) -> usize {
    n.div_ceil(32).max(256)
}

/// Sums the first (k = 0) or second (k = 1) partial in chunk order.
fn total(partials: &[[f64; 2]], k: usize) -> f64 {
    partials.iter().map(|s| s[k]).sum()
}

/// Solves A x = b to ||r|| <= tol ||b||, starting from `x`. `coarse` must
/// hold the aggregates of A's unknowns (else one aggregate is used, see
/// [`Coarse::factor`]).
pub fn solve<V: Entry>(
    a: &Csr<V>,
    b: &[f64],
    x: &mut [f64],
    stop: Stop,
    coarse: &mut Coarse,
    w: &mut Workspace,
) -> SolveStats {
    let Stop { tol, max_iter } = stop;
    let n = a.n;
    let ch = chunk_len(n);
    for v in [&mut w.r, &mut w.p, &mut w.q] {
        v.resize(n, 0.0);
    }
    w.partials.resize(n.div_ceil(ch), [0.0; 2]);
    let bnorm = b.iter().map(|v| v * v).sum::<f64>().sqrt();
    if n == 0 || bnorm == 0.0 {
        return SolveStats::zero_rhs(x);
    }
    a.inverse_diagonal(&mut w.inv_diag);
    coarse.factor(a);
    // r = b - A x, with r . r and r . D^{-1} r.
    let (r, dinv) = (&mut w.r, &w.inv_diag);
    r.par_chunks_mut(ch)
        .zip(w.partials.par_iter_mut())
        .enumerate()
        .for_each(|(c, (r, s))| {
            *s = [0.0; 2];
            for (k, r) in r.iter_mut().enumerate() {
                let i = c * ch + k;
                let (ra, rb) = (a.row_ptr[i], a.row_ptr[i + 1]);
                *r = b[i] - row_dot(&a.val[ra..rb], &a.col[ra..rb], x);
                s[0] += *r * *r;
                s[1] += *r * *r * dinv[i];
            }
        });
    let mut rnorm = total(&w.partials, 0).sqrt();
    if rnorm <= tol * bnorm {
        return SolveStats {
            iterations: 0,
            relative_residual: rnorm / bnorm,
            converged: true,
        };
    }
    let mut rz = total(&w.partials, 1) + coarse.solve_restricted(&w.r).unwrap_or(0.0);
    search_direction(coarse, &w.r, &w.inv_diag, 0.0, &mut w.p, ch);
    let mut it = 0;
    while it < max_iter {
        it += 1;
        // Pass 1: q = A p, p . q.
        let p = &w.p;
        w.q.par_chunks_mut(ch)
            .zip(w.partials.par_iter_mut())
            .enumerate()
            .for_each(|(c, (q, s))| {
                s[0] = 0.0;
                for (k, q) in q.iter_mut().enumerate() {
                    let i = c * ch + k;
                    let (ra, rb) = (a.row_ptr[i], a.row_ptr[i + 1]);
                    *q = row_dot(&a.val[ra..rb], &a.col[ra..rb], p);
                    s[0] += p[i] * *q;
                }
            });
        let pq = total(&w.partials, 0);
        if pq <= 0.0 || !pq.is_finite() {
            break;
        }
        let alpha = rz / pq;
        // Pass 2: x += alpha p, r -= alpha q, r . r, r . D^{-1} r.
        let (p, q, dinv) = (&w.p, &w.q, &w.inv_diag);
        x.par_chunks_mut(ch)
            .zip(w.r.par_chunks_mut(ch))
            .zip(w.partials.par_iter_mut())
            .enumerate()
            .for_each(|(c, ((x, r), s))| {
                *s = [0.0; 2];
                let o = c * ch;
                for k in 0..r.len() {
                    x[k] += alpha * p[o + k];
                    r[k] -= alpha * q[o + k];
                    s[0] += r[k] * r[k];
                    s[1] += r[k] * r[k] * dinv[o + k];
                }
            });
        rnorm = total(&w.partials, 0).sqrt();
        if rnorm <= tol * bnorm {
            break;
        }
        let rz_new = total(&w.partials, 1) + coarse.solve_restricted(&w.r).unwrap_or(0.0);
        let beta = rz_new / rz;
        rz = rz_new;
        // Pass 3: p = D^{-1} r + P e + beta p.
        search_direction(coarse, &w.r, &w.inv_diag, beta, &mut w.p, ch);
    }
    let rel = rnorm / bnorm;
    SolveStats {
        iterations: it,
        relative_residual: rel,
        converged: rel <= tol,
    }
}

/// p = D^{-1} r + P e + beta p, with e the coarse correction of the last
/// `solve_restricted` (none without a coarse factor).
fn search_direction(coarse: &Coarse, r: &[f64], dinv: &[f64], beta: f64, p: &mut [f64], ch: usize) {
    let (agg, e) = coarse.correction();
    let with_e = coarse.is_factored();
    p.par_chunks_mut(ch).enumerate().for_each(|(c, p)| {
        let o = c * ch;
        for (k, p) in p.iter_mut().enumerate() {
            let i = o + k;
            let pe = if with_e { e[agg[i] as usize] } else { 0.0 };
            // beta = 0 starts afresh (the old p may hold anything).
            let old = if beta == 0.0 { 0.0 } else { beta * *p };
            *p = dinv[i] * r[i] + pe + old;
        }
    });
}
