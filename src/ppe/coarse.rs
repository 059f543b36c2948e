//! Coarse-grid correction of the two-level preconditioners (`solver =
//! "iccg_two_level"`: M^{-1} r = IC(0)^{-1} r + P A_c^{-1} P^T r; `solver =
//! "jacobi_two_level"`: the same with D^{-1}, src/ppe/jacobi_two_level.rs).
//!
//! The unknowns are aggregated by position into square cells of side h_c;
//! P is the piecewise-constant prolongation (one column per non-empty
//! cell), A_c = P^T A P the Galerkin coarse matrix, factorised by faer's
//! sparse Cholesky once per solve. IC(0) removes the error that varies from
//! particle to particle; its iteration count grows like sqrt(N) because the
//! error that is smooth over the whole water body (the hydrostatic mode) is
//! what IC(0) damps slowest. The coarse correction solves for that part
//! directly. Both terms are symmetric positive definite, so their sum is a
//! valid CG preconditioner. [PROJ] The additive two-level form is a
//! textbook choice, not from the MPS literature; measured in README,
//! "Performance".
//!
//! A_c has at most nine entries per row when h_c is at least the matrix's
//! coupling radius (every pair lies in the same or in adjacent cells); the
//! caller sizes h_c so, and a matrix that breaks it is solved with IC(0)
//! alone.

use super::{Csr, Entry};
use crate::math::Vec2;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, LltRef, SymbolicCholesky};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, Par, Side};

/// Aggregates, coarse matrix and its factor (no allocation once the
/// buffers have grown, except for a new symbolic factorisation when the
/// pattern of A_c changes).
#[derive(Default)]
pub struct Coarse {
    /// Aggregate of each unknown (after [`Coarse::aggregate`]).
    agg: Vec<u32>,
    /// Coarse-grid cell (cx, cy) of each aggregate.
    cell: Vec<(u32, u32)>,
    /// Coarse grid: aggregate of each cell, `u32::MAX` where empty.
    grid: Vec<u32>,
    nx: usize,
    /// A_c by its 3x3 stencil, then as a symmetric CSR for faer.
    stencil: Vec<[f64; 9]>,
    row_ptr: Vec<usize>,
    col: Vec<usize>,
    val: Vec<f64>,
    /// The symbolic factorisation and the pattern it was made for: reused
    /// while the aggregates' pattern stays the same (most steps).
    symbolic: Option<SymbolicCholesky<usize>>,
    sym_row_ptr: Vec<usize>,
    sym_col: Vec<usize>,
    /// The numeric factor, valid when `factored`, and faer's scratch. Both
    /// sequential (`Par::Seq`): the coarse problem is small, and a fixed
    /// order keeps results independent of the thread count.
    numeric: Vec<f64>,
    mem: Option<MemBuffer>,
    factored: bool,
    /// Coarse vector (restricted residual, then coarse correction), and a
    /// copy of the restricted residual.
    rc: Vec<f64>,
    rc_restricted: Vec<f64>,
}

impl std::fmt::Debug for Coarse {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Coarse")
            .field("unknowns", &self.agg.len())
            .field("aggregates", &self.cell.len())
            .field("factored", &self.factored)
            .finish_non_exhaustive()
    }
}

impl Coarse {
    /// Assigns each unknown (at `pos[u]`) to the square cell of side `h`
    /// that holds it; aggregates are numbered in cell order (row by row).
    pub fn aggregate(&mut self, pos: impl ExactSizeIterator<Item = Vec2> + Clone, h: f64) {
        assert!(h > 0.0, "coarse cell size must be positive");
        let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
        for p in pos.clone() {
            for d in 0..2 {
                lo[d] = lo[d].min(p[d]);
                hi[d] = hi[d].max(p[d]);
            }
        }
        let n = pos.len();
        self.agg.resize(n, 0);
        self.cell.clear();
        if n == 0 {
            return;
        }
        let nx = ((hi[0] - lo[0]) / h).floor() as usize + 1;
        let ny = ((hi[1] - lo[1]) / h).floor() as usize + 1;
        self.nx = nx;
        self.grid.clear();
        self.grid.resize(nx * ny, u32::MAX);
        let at = |p: Vec2| {
            let cx = (((p[0] - lo[0]) / h) as usize).min(nx - 1);
            let cy = (((p[1] - lo[1]) / h) as usize).min(ny - 1);
            (cx, cy)
        };
        // Mark the non-empty cells, then number them in cell order.
        for p in pos.clone() {
            let (cx, cy) = at(p);
            self.grid[cy * nx + cx] = 0;
        }
        for (c, g) in self.grid.iter_mut().enumerate() {
            if *g == 0 {
                *g = self.cell.len() as u32;
                self.cell.push(((c % nx) as u32, (c / nx) as u32));
            }
        }
        for (a, p) in self.agg.iter_mut().zip(pos) {
            let (cx, cy) = at(p);
            *a = self.grid[cy * nx + cx];
        }
    }

    /// Forms A_c = P^T A P and factorises it. Without aggregates for this A
    /// (none set, or set for another size) every unknown goes into one
    /// aggregate. Returns false when the Cholesky factorisation failed, in
    /// which case [`Coarse::add`] does nothing.
    pub fn factor<V: Entry>(&mut self, a: &Csr<V>) -> bool {
        if self.agg.len() != a.n {
            self.agg.clear();
            self.agg.resize(a.n, 0);
            self.cell.clear();
            self.cell.push((0, 0));
            self.grid.clear();
            self.grid.push(0);
            self.nx = 1;
        }
        let nc = self.cell.len();
        self.stencil.clear();
        self.stencil.resize(nc, [0.0; 9]);
        for i in 0..a.n {
            let ci = self.agg[i] as usize;
            let (xi, yi) = self.cell[ci];
            // In half storage an entry (i, j) with i < j < mirror_end(i)
            // stands for (j, i) too, which goes to the opposite slot
            // (8 - d) of j's aggregate; one unsigned comparison.
            let later = a.mirror_end(i) - i - 1;
            a.prefetch_entries(a.row_ptr[i]);
            // Four partial stencils, entry by entry in turn: most entries of
            // a row land on the same slot (the own aggregate), and adding
            // them into one array made every add wait for the previous one;
            // four chains overlap. Forming and factorising A_c over 0.1 s of
            // the H/l0 = 100 dam break: 0.37 -> 0.30 CPU-s (measured).
            let mut acc = [[0.0; 9]; 4];
            for (t, k) in (a.row_ptr[i]..a.row_ptr[i + 1]).enumerate() {
                let j = a.col[k] as usize;
                let cj = self.agg[j] as usize;
                let (xj, yj) = self.cell[cj];
                let dx = (xj as i64 - xi as i64 + 1) as usize;
                let dy = (yj as i64 - yi as i64 + 1) as usize;
                if dx >= 3 || dy >= 3 {
                    // A coupling beyond the adjacent cells: the aggregation
                    // does not fit this matrix; solve with IC(0) alone.
                    self.factored = false;
                    return false;
                }
                let v: f64 = a.val[k].into();
                acc[t & 3][dy * 3 + dx] += v;
                if j.wrapping_sub(i + 1) < later {
                    self.stencil[cj][8 - (dy * 3 + dx)] += v;
                }
            }
            for (d, s) in self.stencil[ci].iter_mut().enumerate() {
                *s += (acc[0][d] + acc[1][d]) + (acc[2][d] + acc[3][d]);
            }
        }
        // CSR with increasing columns: stencil order (dy, then dx) visits
        // the neighbouring aggregates in their numbering order.
        self.row_ptr.clear();
        self.col.clear();
        self.val.clear();
        self.row_ptr.push(0);
        let nx = self.nx as i64;
        let ny = (self.grid.len() / self.nx) as i64;
        for (ci, s) in self.stencil.iter().enumerate() {
            let (x, y) = (self.cell[ci].0 as i64, self.cell[ci].1 as i64);
            for (d, &v) in s.iter().enumerate() {
                let (xj, yj) = (x + d as i64 % 3 - 1, y + d as i64 / 3 - 1);
                if xj < 0 || yj < 0 || xj >= nx || yj >= ny {
                    continue;
                }
                let cj = self.grid[(yj * nx + xj) as usize];
                if cj != u32::MAX {
                    self.col.push(cj as usize);
                    self.val.push(v);
                }
            }
            self.row_ptr.push(self.col.len());
        }
        self.rc.resize(nc, 0.0);
        let pattern = SymbolicSparseColMatRef::new_checked(nc, nc, &self.row_ptr, None, &self.col);
        if self.symbolic.is_none() || self.sym_row_ptr != self.row_ptr || self.sym_col != self.col {
            self.symbolic = factorize_symbolic_cholesky(
                pattern,
                Side::Lower,
                Default::default(),
                Default::default(),
            )
            .ok();
            self.mem = self.symbolic.as_ref().and_then(|sym| {
                let req = sym
                    .factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default())
                    .or(sym.solve_in_place_scratch::<f64>(1, Par::Seq));
                MemBuffer::try_new(req).ok()
            });
            self.sym_row_ptr.clone_from(&self.row_ptr);
            self.sym_col.clone_from(&self.col);
        }
        self.factored = false;
        if let (Some(sym), Some(mem)) = (&self.symbolic, &mut self.mem) {
            self.numeric.resize(sym.len_val(), 0.0);
            let mat = SparseColMatRef::new(pattern, &self.val);
            self.factored = sym
                .factorize_numeric_llt::<f64>(
                    &mut self.numeric,
                    mat,
                    Side::Lower,
                    Default::default(),
                    Par::Seq,
                    MemStack::new(mem),
                    Default::default(),
                )
                .is_ok();
        }
        self.factored
    }

    /// z += P A_c^{-1} P^T r.
    pub fn add(&mut self, r: &[f64], z: &mut [f64]) {
        if self.solve_restricted(r).is_none() {
            return;
        }
        for (&a, zi) in self.agg.iter().zip(z.iter_mut()) {
            *zi += self.rc[a as usize];
        }
    }

    /// e = A_c^{-1} P^T r, kept for [`Coarse::correction`]; returns
    /// (P^T r) . e, the coarse part of r . M^{-1} r, or `None` (and no e)
    /// without a factor.
    pub fn solve_restricted(&mut self, r: &[f64]) -> Option<f64> {
        let (Some(sym), Some(mem)) = (&self.symbolic, &mut self.mem) else {
            return None;
        };
        if !self.factored {
            return None;
        }
        self.rc.iter_mut().for_each(|v| *v = 0.0);
        for (&a, &ri) in self.agg.iter().zip(r) {
            self.rc[a as usize] += ri;
        }
        self.rc_restricted.clone_from(&self.rc);
        LltRef::new(sym, &self.numeric).solve_in_place_with_conj(
            Conj::No,
            faer::ColMut::from_slice_mut(&mut self.rc).as_mat_mut(),
            Par::Seq,
            MemStack::new(mem),
        );
        Some(
            self.rc_restricted
                .iter()
                .zip(&self.rc)
                .map(|(u, v)| u * v)
                .sum(),
        )
    }

    /// Whether the last [`Coarse::factor`] succeeded.
    pub fn is_factored(&self) -> bool {
        self.factored
    }

    /// The aggregate of each unknown and the coarse correction e of the
    /// last [`Coarse::solve_restricted`]: (P e)_i = e[agg[i]].
    pub fn correction(&self) -> (&[u32], &[f64]) {
        (&self.agg, &self.rc)
    }
}
