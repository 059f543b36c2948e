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
//! Pass 1 goes by the chunks of a half-stored matrix ([`Layout::Half`],
//! what a run assembles for this solver), the others by chunks of their
//! own. Partial sums are taken over chunks whose size depends on N only
//! and added in chunk order, so the iterates do not depend on the thread
//! count.
//!
//! [`Layout::Half`]: super::Layout::Half

use super::coarse::Coarse;
use super::{Csr, Entry, SolveStats, Stop};
use rayon::prelude::*;

/// Reusable vectors (no allocation per step once warm).
#[derive(Debug, Default)]
pub struct Workspace {
    r: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
    /// D^{-1} in f32: the rounded diagonal is still positive, so M stays
    /// a fixed SPD preconditioner (the iteration uses the same values for
    /// r . M^{-1} r), and passes 2 and 3 each stream 4 bytes a row less.
    inv_diag: Vec<f32>,
    /// Per-chunk partial sums of the passes.
    partials: Vec<[f64; 2]>,
}

/// Rows per chunk of the passes: at least 256 (below that a rayon task
/// costs more than its work), about 32 chunks at large N.
fn pass_len(n: usize) -> usize {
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
    let ch = pass_len(n);
    // The products go by the matrix's own chunks where it has them.
    let ch_a = a.chunk_or(ch);
    for v in [&mut w.r, &mut w.p, &mut w.q] {
        v.resize(n, 0.0);
    }
    w.partials
        .resize(n.div_ceil(ch).max(n.div_ceil(ch_a)), [0.0; 2]);
    let bnorm = b.iter().map(|v| v * v).sum::<f64>().sqrt();
    if n == 0 || bnorm == 0.0 {
        return SolveStats::zero_rhs(x);
    }
    a.inverse_diagonal(&mut w.inv_diag);
    coarse.factor(a);
    // r = b - A x, with r . r and r . D^{-1} r.
    let (r, dinv) = (&mut w.r, &w.inv_diag);
    let x0: &[f64] = x;
    r.par_chunks_mut(ch_a)
        .zip(w.partials.par_iter_mut())
        .enumerate()
        .for_each(|(c, (r, s))| {
            *s = [0.0; 2];
            let o = c * ch_a;
            a.product_rows(o, x0, r);
            for (k, r) in r.iter_mut().enumerate() {
                *r = b[o + k] - *r;
                s[0] += *r * *r;
                s[1] += *r * *r * dinv[o + k] as f64;
            }
        });
    let chunks_a = n.div_ceil(ch_a);
    let mut rnorm = total(&w.partials[..chunks_a], 0).sqrt();
    if rnorm <= tol * bnorm {
        return SolveStats {
            iterations: 0,
            relative_residual: rnorm / bnorm,
            converged: true,
        };
    }
    let mut rz = total(&w.partials[..chunks_a], 1) + coarse.solve_restricted(&w.r).unwrap_or(0.0);
    search_direction(coarse, &w.r, &w.inv_diag, 0.0, &mut w.p, ch);
    let mut it = 0;
    while it < max_iter {
        it += 1;
        // Pass 1: q = A p, p . q.
        let p = &w.p;
        w.q.par_chunks_mut(ch_a)
            .zip(w.partials.par_iter_mut())
            .enumerate()
            .for_each(|(c, (q, s))| {
                let o = c * ch_a;
                a.product_rows(o, p, q);
                s[0] = q.iter().zip(&p[o..]).map(|(q, p)| p * q).sum();
            });
        let pq = total(&w.partials[..chunks_a], 0);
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
                    s[1] += r[k] * r[k] * dinv[o + k] as f64;
                }
            });
        let chunks = &w.partials[..n.div_ceil(ch)];
        rnorm = total(chunks, 0).sqrt();
        if rnorm <= tol * bnorm {
            break;
        }
        let rz_new = total(chunks, 1) + coarse.solve_restricted(&w.r).unwrap_or(0.0);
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
fn search_direction(coarse: &Coarse, r: &[f64], dinv: &[f32], beta: f64, p: &mut [f64], ch: usize) {
    let (agg, e) = coarse.correction();
    let with_e = coarse.is_factored();
    p.par_chunks_mut(ch).enumerate().for_each(|(c, p)| {
        let o = c * ch;
        for (k, p) in p.iter_mut().enumerate() {
            let i = o + k;
            let pe = if with_e { e[agg[i] as usize] } else { 0.0 };
            // beta = 0 starts afresh (the old p may hold anything).
            let old = if beta == 0.0 { 0.0 } else { beta * *p };
            *p = dinv[i] as f64 * r[i] + pe + old;
        }
    });
}
