//! Preconditioned conjugate gradients for the SPD PPE matrix, with a Jacobi
//! or an IC(0) preconditioner. Hand-written because it beats faer's CG about
//! 2x at large N here (brief, measured) and because it warm-starts from the
//! previous pressure.

use super::{row_dot, Csr, SolveStats};
use crate::par;
use rayon::prelude::*;

/// Preconditioner choice.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Precond {
    Jacobi,
    Ic0,
    /// IC(0) plus the coarse-grid correction of [`super::coarse`].
    Ic0Coarse,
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
    pub(super) coarse: super::coarse::Coarse,
}

/// Incomplete Cholesky factor L (lower triangle, same pattern as A's lower
/// triangle), stored by rows with the diagonal last in each row.
#[derive(Debug, Default)]
pub struct Ic0 {
    row_ptr: Vec<usize>,
    col: Vec<u32>,
    val: Vec<f64>,
    /// L^T by rows (L by columns), diagonal first in each row, so that the
    /// backward sweep gathers like the forward one instead of scattering.
    t_ptr: Vec<usize>,
    t_col: Vec<u32>,
    t_val: Vec<f64>,
    /// Scratch of `factor`: where each column sits in the row being factored.
    slot: Vec<u32>,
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
        // Position of each column in the current row i; absent columns
        // point at a trailing 0.0, so the dot of rows i and k is one
        // branch-free lookup per entry of row k.
        let zero = self.val.len();
        self.val.push(0.0);
        self.slot.clear();
        self.slot.resize(n, zero as u32);
        for i in 0..n {
            let (ra, rb) = (self.row_ptr[i], self.row_ptr[i + 1]);
            for kk in ra..rb {
                self.slot[self.col[kk] as usize] = kk as u32;
            }
            for kk in ra..rb - 1 {
                let k = self.col[kk] as usize;
                let (ka, kb) = (self.row_ptr[k], self.row_ptr[k + 1]);
                // Sparse dot of rows i and k of L over columns < k, in
                // increasing column order.
                let mut s = 0.0;
                for q in ka..kb - 1 {
                    let m = self.slot[self.col[q] as usize] as usize;
                    s += self.val[m] * self.val[q];
                }
                self.val[kk] = (self.val[kk] - s) / self.val[kb - 1];
            }
            let mut s = 0.0;
            for q in ra..rb - 1 {
                s += self.val[q] * self.val[q];
            }
            let d = self.val[rb - 1] - s;
            self.val[rb - 1] = if d > 0.0 { d.sqrt() } else { a.diag(i).sqrt() };
            for kk in ra..rb {
                self.slot[self.col[kk] as usize] = zero as u32;
            }
        }
        self.val.pop();
        self.transpose();
    }

    /// Fills `t_*` with L^T (a counting sort of L's entries by column; rows
    /// of L^T come out in increasing column order, the diagonal first).
    fn transpose(&mut self) {
        let n = self.row_ptr.len() - 1;
        self.t_ptr.clear();
        self.t_ptr.resize(n + 1, 0);
        for &c in &self.col {
            self.t_ptr[c as usize + 1] += 1;
        }
        for i in 0..n {
            self.t_ptr[i + 1] += self.t_ptr[i];
        }
        self.t_col.resize(self.col.len(), 0);
        self.t_val.resize(self.col.len(), 0.0);
        // `slot` serves as the cursor (`factor` resets it before use).
        for i in 0..n {
            self.slot[i] = self.t_ptr[i] as u32;
        }
        for i in 0..n {
            for k in self.row_ptr[i]..self.row_ptr[i + 1] {
                let c = self.col[k] as usize;
                let dst = self.slot[c] as usize;
                self.t_col[dst] = i as u32;
                self.t_val[dst] = self.val[k];
                self.slot[c] += 1;
            }
        }
    }

    /// z = (L L^T)^{-1} r: forward then backward substitution.
    pub fn apply(&self, r: &[f64], z: &mut [f64]) {
        let n = r.len();
        for i in 0..n {
            let (a, b) = (self.row_ptr[i], self.row_ptr[i + 1]);
            let s = row_dot(&self.val[a..b - 1], &self.col[a..b - 1], z);
            z[i] = (r[i] - s) / self.val[b - 1];
        }
        for i in (0..n).rev() {
            let (a, b) = (self.t_ptr[i], self.t_ptr[i + 1]);
            let s = row_dot(&self.t_val[a + 1..b], &self.t_col[a + 1..b], z);
            z[i] = (z[i] - s) / self.t_val[a];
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
        Precond::Ic0Coarse => {
            w.ic.factor(a);
            w.coarse.factor(a);
        }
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
        Precond::Ic0Coarse => {
            w.ic.apply(&w.r, &mut w.z);
            w.coarse.add(&w.r, &mut w.z);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::particles::SplitMix64;

    /// A shifted 2-D Laplacian with 8 neighbours per node on an nx x ny grid,
    /// nodes numbered by a seeded random permutation (so that the rows of L
    /// have every kind of pattern), as CSR with sorted columns.
    fn matrix(nx: usize, ny: usize, seed: u64) -> Csr {
        let n = nx * ny;
        let mut perm: Vec<usize> = (0..n).collect();
        let mut rng = SplitMix64(seed);
        for k in (1..n).rev() {
            perm.swap(k, (rng.next_u64() % (k as u64 + 1)) as usize);
        }
        let mut rows: Vec<Vec<(u32, f64)>> = vec![Vec::new(); n];
        for y in 0..ny {
            for x in 0..nx {
                let i = perm[y * nx + x];
                let mut diag = 0.5;
                for (dx, dy) in [
                    (-1i64, -1i64),
                    (0, -1),
                    (1, -1),
                    (-1, 0),
                    (1, 0),
                    (-1, 1),
                    (0, 1),
                    (1, 1),
                ] {
                    let (xj, yj) = (x as i64 + dx, y as i64 + dy);
                    if xj < 0 || yj < 0 || xj >= nx as i64 || yj >= ny as i64 {
                        continue;
                    }
                    let w = if dx == 0 || dy == 0 { 1.0 } else { 0.5 };
                    rows[i].push((perm[yj as usize * nx + xj as usize] as u32, -w));
                    diag += w;
                }
                rows[i].push((i as u32, diag));
            }
        }
        let mut a = Csr {
            n,
            row_ptr: vec![0],
            ..Csr::default()
        };
        for mut r in rows {
            r.sort_by_key(|e| e.0);
            for (c, v) in r {
                a.col.push(c);
                a.val.push(v);
            }
            a.row_ptr.push(a.col.len());
        }
        a
    }

    /// The textbook IC(0) on A's lower pattern, entry by entry from a map,
    /// with the sums in increasing column order.
    fn reference(a: &Csr) -> Vec<std::collections::BTreeMap<usize, f64>> {
        let n = a.n;
        let mut l: Vec<std::collections::BTreeMap<usize, f64>> = vec![Default::default(); n];
        for i in 0..n {
            for k in a.row_ptr[i]..a.row_ptr[i + 1] {
                let j = a.col[k] as usize;
                if j > i {
                    continue;
                }
                let mut s = 0.0;
                for (&c, &lic) in l[i].range(..j) {
                    if let Some(&ljc) = l[j].get(&c) {
                        s += lic * ljc;
                    }
                }
                let v = if j < i {
                    (a.val[k] - s) / l[j][&j]
                } else {
                    (a.val[k] - s).sqrt()
                };
                l[i].insert(j, v);
            }
        }
        l
    }

    #[test]
    fn ic0_matches_the_textbook_factorisation_exactly() {
        for seed in [1, 2, 3] {
            let a = matrix(9, 7, seed);
            let mut ic = Ic0::default();
            ic.factor(&a);
            // Twice, to check that the reused scratch starts clean.
            ic.factor(&a);
            let l = reference(&a);
            for (i, row) in l.iter().enumerate() {
                let (ra, rb) = (ic.row_ptr[i], ic.row_ptr[i + 1]);
                let got: Vec<(usize, f64)> =
                    (ra..rb).map(|k| (ic.col[k] as usize, ic.val[k])).collect();
                let want: Vec<(usize, f64)> = row.iter().map(|(&c, &v)| (c, v)).collect();
                assert_eq!(got, want, "row {i}, seed {seed}");
            }
            assert_eq!(ic.val.len(), ic.col.len());
        }
    }

    /// `apply` inverts L L^T: L (L^T z) gives back r to rounding (the sweeps
    /// are exact substitutions, so only about n_row * eps per entry is lost).
    #[test]
    fn ic0_apply_solves_with_the_factor() {
        let a = matrix(11, 8, 4);
        let mut ic = Ic0::default();
        ic.factor(&a);
        let l = reference(&a);
        let mut rng = SplitMix64(9);
        let r: Vec<f64> = (0..a.n)
            .map(|_| rng.next_u64() as f64 / u64::MAX as f64 - 0.5)
            .collect();
        let mut z = vec![0.0; a.n];
        ic.apply(&r, &mut z);
        // y = L^T z, then L y.
        let mut y = vec![0.0; a.n];
        for (i, row) in l.iter().enumerate() {
            for (&c, &v) in row {
                y[c] += v * z[i];
            }
        }
        for (i, row) in l.iter().enumerate() {
            let back: f64 = row.iter().map(|(&c, &v)| v * y[c]).sum();
            assert!((back - r[i]).abs() < 1e-12, "row {i}: {back} vs {}", r[i]);
        }
    }
}
