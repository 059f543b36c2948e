//! Preconditioned conjugate gradients for the SPD PPE matrix, with a Jacobi
//! or an IC(0) preconditioner. Hand-written because it beats faer's CG about
//! 2x at large N here (brief, measured) and because it warm-starts from the
//! previous pressure.

use super::{Csr, SolveStats};
use crate::par;
use rayon::prelude::*;

/// Preconditioner choice.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Precond {
    Jacobi,
    Ic0,
}

/// Reusable vectors of the iteration (no allocation per step once warm).
#[derive(Debug, Default)]
pub struct Workspace {
    r: Vec<f64>,
    z: Vec<f64>,
    p: Vec<f64>,
    q: Vec<f64>,
    inv_diag: Vec<f64>,
    partials: Vec<f64>,
    ic: Ic0,
}

/// Incomplete Cholesky factor L (lower triangle, same pattern as A's lower
/// triangle), stored by rows with the diagonal last in each row.
#[derive(Debug, Default)]
pub struct Ic0 {
    row_ptr: Vec<usize>,
    col: Vec<u32>,
    val: Vec<f64>,
}

impl Ic0 {
    /// Factorises A ~ L L^T on A's lower pattern. A pivot that would be
    /// non-positive is replaced by A's own diagonal (a standard safeguard; the
    /// PPE matrix is an M-matrix, where IC(0) exists, so it should not trigger).
    pub fn factor(&mut self, a: &Csr) {
        let n = a.n;
        self.row_ptr.clear();
        self.col.clear();
        self.val.clear();
        self.row_ptr.push(0);
        for i in 0..n {
            for k in a.row_ptr[i]..a.row_ptr[i + 1] {
                if a.col[k] as usize <= i {
                    self.col.push(a.col[k]);
                    self.val.push(a.val[k]);
                }
            }
            self.row_ptr.push(self.col.len());
        }
        for i in 0..n {
            let (ra, rb) = (self.row_ptr[i], self.row_ptr[i + 1]);
            for kk in ra..rb {
                let k = self.col[kk] as usize;
                // Sparse dot of rows i and k of L over columns < k.
                let (ka, kb) = (self.row_ptr[k], self.row_ptr[k + 1]);
                let (mut p, mut q, mut s) = (ra, ka, 0.0);
                while p < kk && q < kb - 1 {
                    let (cp, cq) = (self.col[p], self.col[q]);
                    if cp == cq {
                        s += self.val[p] * self.val[q];
                        p += 1;
                        q += 1;
                    } else if cp < cq {
                        p += 1;
                    } else {
                        q += 1;
                    }
                }
                if k < i {
                    let lkk = self.val[kb - 1];
                    self.val[kk] = (self.val[kk] - s) / lkk;
                } else {
                    let d = self.val[kk] - s;
                    self.val[kk] = if d > 0.0 { d.sqrt() } else { a.diag(i).sqrt() };
                }
            }
        }
    }

    /// z = (L L^T)^{-1} r: forward then backward substitution.
    pub fn apply(&self, r: &[f64], z: &mut [f64]) {
        let n = r.len();
        for i in 0..n {
            let (a, b) = (self.row_ptr[i], self.row_ptr[i + 1]);
            let mut s = r[i];
            for k in a..b - 1 {
                s -= self.val[k] * z[self.col[k] as usize];
            }
            z[i] = s / self.val[b - 1];
        }
        for i in (0..n).rev() {
            let (a, b) = (self.row_ptr[i], self.row_ptr[i + 1]);
            z[i] /= self.val[b - 1];
            let zi = z[i];
            for k in a..b - 1 {
                z[self.col[k] as usize] -= self.val[k] * zi;
            }
        }
    }
}

/// Solves A x = b to ||r|| <= tol ||b||, starting from `x`.
pub fn solve(
    a: &Csr,
    b: &[f64],
    x: &mut [f64],
    precond: Precond,
    tol: f64,
    max_iter: usize,
    w: &mut Workspace,
) -> SolveStats {
    let n = a.n;
    for v in [&mut w.r, &mut w.z, &mut w.p, &mut w.q] {
        v.resize(n, 0.0);
    }
    let bnorm = par::dot(b, b, &mut w.partials).sqrt();
    if n == 0 || bnorm == 0.0 {
        x.iter_mut().for_each(|v| *v = 0.0);
        return SolveStats {
            iterations: 0,
            relative_residual: 0.0,
            converged: true,
        };
    }
    match precond {
        Precond::Jacobi => {
            w.inv_diag.resize(n, 0.0);
            w.inv_diag
                .par_iter_mut()
                .enumerate()
                .for_each(|(i, d)| *d = 1.0 / a.diag(i));
        }
        Precond::Ic0 => w.ic.factor(a),
    }
    // r = b - A x
    a.spmv(x, &mut w.q);
    w.r.copy_from_slice(b);
    par::axpy(-1.0, &w.q, &mut w.r);
    let mut rnorm = par::dot(&w.r, &w.r, &mut w.partials).sqrt();
    let mut it = 0;
    if rnorm <= tol * bnorm {
        return SolveStats {
            iterations: 0,
            relative_residual: rnorm / bnorm,
            converged: true,
        };
    }
    apply(precond, w);
    w.p.copy_from_slice(&w.z);
    let mut rz = par::dot(&w.r, &w.z, &mut w.partials);
    while it < max_iter {
        it += 1;
        a.spmv(&w.p, &mut w.q);
        let pq = par::dot(&w.p, &w.q, &mut w.partials);
        if pq <= 0.0 || !pq.is_finite() {
            break;
        }
        let alpha = rz / pq;
        par::axpy(alpha, &w.p, x);
        par::axpy(-alpha, &w.q, &mut w.r);
        rnorm = par::dot(&w.r, &w.r, &mut w.partials).sqrt();
        if rnorm <= tol * bnorm {
            break;
        }
        apply(precond, w);
        let rz_new = par::dot(&w.r, &w.z, &mut w.partials);
        let beta = rz_new / rz;
        rz = rz_new;
        par::xpby(&w.z, beta, &mut w.p);
    }
    let rel = rnorm / bnorm;
    SolveStats {
        iterations: it,
        relative_residual: rel,
        converged: rel <= tol,
    }
}

fn apply(precond: Precond, w: &mut Workspace) {
    match precond {
        Precond::Jacobi => {
            w.z.iter_mut()
                .zip(w.r.iter().zip(&w.inv_diag))
                .for_each(|(z, (r, d))| *z = r * d)
        }
        Precond::Ic0 => w.ic.apply(&w.r, &mut w.z),
    }
}
