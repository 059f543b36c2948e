//! Preconditioned conjugate gradients for the SPD PPE matrix, with a Jacobi
//! or an IC(0) preconditioner. Hand-written because it beats faer's CG about
//! 2x at large N here (brief, measured) and because it warm-starts from the
//! previous pressure.

use super::coarse::Coarse;
use super::{row_dot, Csr, Entry, Layout, SolveStats, Stop};
use crate::par;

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
}

/// Incomplete Cholesky factor L of A, IC(0): L has A's lower pattern.
///
/// Stored on A's own pattern, without index arrays of its own: for the
/// entries k of A's row i, `val[k]` holds L_ij where j = A.col[k] < i, L_ii
/// on the diagonal and L_ji (the entry (i, j) of L^T) where j > i. Both
/// triangular sweeps then gather along A's rows, and the factor costs one
/// f32 per entry of A instead of index and value arrays for L and for L^T
/// (peak memory per particle, issue 8).
///
/// The values are computed in f64 and stored in f32: a preconditioner only
/// has to be a fixed symmetric positive definite M, and L L^T of the
/// rounded L is one (positive diagonal). The CG iteration itself, its
/// residual and the tolerance test stay in f64, so the solution's accuracy
/// does not change; the sweeps stream a third fewer bytes.
#[derive(Debug, Default)]
pub struct Ic0 {
    /// Position of the diagonal in each row of A.
    diag: Vec<u32>,
    /// The factor, one value per entry of A, then a trailing 0.0.
    val: Vec<f32>,
    /// Scratch of `factor`: where each column sits in the row being
    /// factored, then the cursor of the transpose.
    slot: Vec<u32>,
}

impl Ic0 {
    /// Factorises A ~ L L^T on A's lower pattern. A pivot that would be
    /// non-positive is replaced by A's own diagonal (a standard safeguard; the
    /// PPE matrix is an M-matrix, where IC(0) exists, so it should not trigger).
    /// A must have a symmetric pattern, sorted rows and every diagonal entry
    /// (the PPE assembly with [`super::Rows::Sorted`] guarantees all three;
    /// tests/ppe.rs checks them).
    pub fn factor<V: Entry>(&mut self, a: &Csr<V>) {
        assert_eq!(a.layout, Layout::Full, "IC(0) needs every entry of A");
        let n = a.n;
        let nnz = a.nnz();
        assert!(
            nnz < u32::MAX as usize,
            "IC(0): more than 2^32 matrix entries"
        );
        self.diag.clear();
        self.diag.extend((0..n).map(|i| {
            let (ra, rb) = (a.row_ptr[i], a.row_ptr[i + 1]);
            let k = ra + a.col[ra..rb].partition_point(|&c| (c as usize) < i);
            assert!(
                k < rb && a.col[k] as usize == i,
                "IC(0): row {i} has no diagonal"
            );
            k as u32
        }));
        // Every entry left of and on the diagonal is written (from A's
        // value) before it is read; the upper ones are filled at the end.
        self.val.clear();
        self.val.resize(nnz + 1, 0.0);
        // Absent columns point at the trailing 0.0, so the dot of rows i
        // and k is one branch-free lookup per entry of row k.
        let zero = nnz;
        self.slot.clear();
        self.slot.resize(n, zero as u32);
        for i in 0..n {
            let (ra, rd) = (a.row_ptr[i], self.diag[i] as usize);
            for kk in ra..=rd {
                self.slot[a.col[kk] as usize] = kk as u32;
            }
            for kk in ra..rd {
                let k = a.col[kk] as usize;
                let (ka, kd) = (a.row_ptr[k], self.diag[k] as usize);
                // Sparse dot of rows i and k of L over columns < k, in
                // increasing column order.
                let mut s = 0.0f64;
                for q in ka..kd {
                    let m = self.slot[a.col[q] as usize] as usize;
                    s += self.val[m] as f64 * self.val[q] as f64;
                }
                self.val[kk] = ((a.val[kk].into() - s) / self.val[kd] as f64) as f32;
            }
            let mut s = 0.0f64;
            for q in ra..rd {
                s += self.val[q] as f64 * self.val[q] as f64;
            }
            let ad: f64 = a.val[rd].into();
            let d = ad - s;
            self.val[rd] = if d > 0.0 { d.sqrt() } else { ad.sqrt() } as f32;
            for kk in ra..=rd {
                self.slot[a.col[kk] as usize] = zero as u32;
            }
        }
        // L^T into the upper entries: row c's entries right of the diagonal
        // are the rows i > c that have c in their lower part, in increasing
        // i (symmetric pattern), so one cursor per row places them.
        for c in 0..n {
            self.slot[c] = self.diag[c] + 1;
        }
        for i in 0..n {
            for kk in a.row_ptr[i]..self.diag[i] as usize {
                let c = a.col[kk] as usize;
                let pos = self.slot[c] as usize;
                debug_assert_eq!(a.col[pos] as usize, i, "IC(0): asymmetric pattern");
                self.val[pos] = self.val[kk];
                self.slot[c] += 1;
            }
        }
    }

    /// z = (L L^T)^{-1} r: forward then backward substitution, both gathering
    /// along the rows of A (the matrix this was factored from).
    pub fn apply<V: Entry>(&self, a: &Csr<V>, r: &[f64], z: &mut [f64]) {
        let n = r.len();
        for i in 0..n {
            let (ra, rd) = (a.row_ptr[i], self.diag[i] as usize);
            let s = row_dot(&self.val[ra..rd], &a.col[ra..rd], z);
            z[i] = (r[i] - s) / self.val[rd] as f64;
        }
        for i in (0..n).rev() {
            let (rd, rb) = (self.diag[i] as usize, a.row_ptr[i + 1]);
            let s = row_dot(&self.val[rd + 1..rb], &a.col[rd + 1..rb], z);
            z[i] = (z[i] - s) / self.val[rd] as f64;
        }
    }

    /// L_ij for j <= i as (j, value) pairs of row i.
    #[cfg(test)]
    fn lower_row<V: Entry>(&self, a: &Csr<V>, i: usize) -> Vec<(usize, f64)> {
        (a.row_ptr[i]..=self.diag[i] as usize)
            .map(|k| (a.col[k] as usize, self.val[k] as f64))
            .collect()
    }
}

/// Solves A x = b to ||r|| <= tol ||b||, starting from `x`.
pub fn solve<V: Entry>(
    a: &Csr<V>,
    b: &[f64],
    x: &mut [f64],
    precond: Precond,
    stop: Stop,
    coarse: &mut Coarse,
    w: &mut Workspace,
) -> SolveStats {
    let Stop { tol, max_iter } = stop;
    let n = a.n;
    for v in [&mut w.r, &mut w.z, &mut w.p, &mut w.q] {
        v.resize(n, 0.0);
    }
    let bnorm = par::dot(b, b, &mut w.partials).sqrt();
    if n == 0 || bnorm == 0.0 {
        return SolveStats::zero_rhs(x);
    }
    match precond {
        Precond::Jacobi => a.inverse_diagonal(&mut w.inv_diag),
        Precond::Ic0 => w.ic.factor(a),
        Precond::Ic0Coarse => {
            w.ic.factor(a);
            coarse.factor(a);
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
    apply(precond, a, coarse, w);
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
        apply(precond, a, coarse, w);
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

fn apply<V: Entry>(precond: Precond, a: &Csr<V>, coarse: &mut Coarse, w: &mut Workspace) {
    match precond {
        Precond::Jacobi => {
            w.z.iter_mut()
                .zip(w.r.iter().zip(&w.inv_diag))
                .for_each(|(z, (r, d))| *z = r * d)
        }
        Precond::Ic0 => w.ic.apply(a, &w.r, &mut w.z),
        Precond::Ic0Coarse => {
            w.ic.apply(a, &w.r, &mut w.z);
            coarse.add(&w.r, &mut w.z);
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
    fn matrix(nx: usize, ny: usize, seed: u64) -> Csr<f64> {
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
    fn reference(a: &Csr<f64>) -> Vec<std::collections::BTreeMap<usize, f64>> {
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
                // Stored in f32 from f64 arithmetic: the textbook values
                // to f32 rounding (6e-8 relative) plus the rounding the
                // stored entries pass on to later ones, well below 1e-6.
                let got = ic.lower_row(&a, i);
                let want: Vec<(usize, f64)> = row.iter().map(|(&c, &v)| (c, v)).collect();
                assert_eq!(got.len(), want.len(), "row {i}, seed {seed}");
                for (g, w) in got.iter().zip(&want) {
                    assert_eq!(g.0, w.0, "row {i}, seed {seed}");
                    assert!(
                        (g.1 - w.1).abs() <= 1e-6 * w.1.abs(),
                        "L({i},{}): {} vs {}",
                        g.0,
                        g.1,
                        w.1
                    );
                }
                // The upper entries of row i hold column i of L.
                for k in ic.diag[i] as usize + 1..a.row_ptr[i + 1] {
                    let j = a.col[k] as usize;
                    let lower = ic
                        .lower_row(&a, j)
                        .into_iter()
                        .find(|e| e.0 == i)
                        .unwrap()
                        .1;
                    assert_eq!(ic.val[k] as f64, lower, "L^T({i},{j}), seed {seed}");
                }
            }
            assert_eq!(ic.val.len(), a.nnz() + 1);
        }
    }

    /// `apply` inverts L L^T: L (L^T z) gives back r to rounding (the sweeps
    /// are exact substitutions, so only about n_row * eps per entry is lost).
    #[test]
    fn ic0_apply_solves_with_the_factor() {
        let a = matrix(11, 8, 4);
        let mut ic = Ic0::default();
        ic.factor(&a);
        // The stored (f32) factor, which is what apply inverts.
        let l: Vec<Vec<(usize, f64)>> = (0..a.n).map(|i| ic.lower_row(&a, i)).collect();
        let mut rng = SplitMix64(9);
        let r: Vec<f64> = (0..a.n)
            .map(|_| rng.next_u64() as f64 / u64::MAX as f64 - 0.5)
            .collect();
        let mut z = vec![0.0; a.n];
        ic.apply(&a, &r, &mut z);
        // y = L^T z, then L y.
        let mut y = vec![0.0; a.n];
        for (i, row) in l.iter().enumerate() {
            for &(c, v) in row {
                y[c] += v * z[i];
            }
        }
        for (i, row) in l.iter().enumerate() {
            let back: f64 = row.iter().map(|&(c, v)| v * y[c]).sum();
            assert!((back - r[i]).abs() < 1e-12, "row {i}: {back} vs {}", r[i]);
        }
    }
}
