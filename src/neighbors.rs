//! Cell-linked list with a counting sort and a CSR neighbour list
//! (MPS_METHOD.md §7).
//!
//! Cells have the size of the search radius, so the neighbours of a particle
//! lie in its own cell and the eight around it. Particles are binned by a
//! stable counting sort on the cell id; every row of the neighbour list then
//! comes out in a fixed order (cell by cell, particle id within a cell), so
//! runs are bit-reproducible whatever the thread count.

use crate::math::{norm2, sub, Real, Vec2};
use crate::par::{offsets_from_counts, Disjoint};
use rayon::prelude::*;

/// Particles sorted by cell, built by a counting sort.
#[derive(Clone, Debug, Default)]
pub struct CellList {
    origin: Vec2,
    cell: Real,
    nx: usize,
    ny: usize,
    /// `start[c]..start[c + 1]` indexes `sorted` for the particles of cell c.
    start: Vec<u32>,
    /// Particle ids in cell order.
    sorted: Vec<u32>,
    /// Cell id of every particle (scratch of the sort).
    cell_of: Vec<u32>,
    /// Running insertion cursor per cell (scratch of the sort).
    cursor: Vec<u32>,
}

impl CellList {
    /// Bins `pos` into square cells of side `cell`, reusing this list's buffers.
    pub fn build(&mut self, pos: &[Vec2], cell: Real) {
        assert!(cell > 0.0, "cell size must be positive");
        let (mut lo, mut hi) = ([Real::MAX; 2], [Real::MIN; 2]);
        for p in pos {
            for d in 0..2 {
                lo[d] = lo[d].min(p[d]);
                hi[d] = hi[d].max(p[d]);
            }
        }
        if pos.is_empty() {
            lo = [0.0; 2];
            hi = [0.0; 2];
        }
        self.origin = lo;
        self.cell = cell;
        self.nx = ((hi[0] - lo[0]) / cell).floor() as usize + 1;
        self.ny = ((hi[1] - lo[1]) / cell).floor() as usize + 1;
        let ncell = self.nx * self.ny;
        let (origin, nx, ny) = (self.origin, self.nx, self.ny);
        self.cell_of.resize(pos.len(), 0);
        self.cell_of
            .par_iter_mut()
            .zip(pos.par_iter())
            .for_each(|(c, p)| {
                let ix = (((p[0] - origin[0]) / cell) as usize).min(nx - 1);
                let iy = (((p[1] - origin[1]) / cell) as usize).min(ny - 1);
                *c = (iy * nx + ix) as u32;
            });
        self.start.clear();
        self.start.resize(ncell + 1, 0);
        for &c in &self.cell_of {
            self.start[c as usize + 1] += 1;
        }
        for c in 0..ncell {
            self.start[c + 1] += self.start[c];
        }
        self.sorted.resize(pos.len(), 0);
        // Stable scatter: a running cursor per cell, particles in id order.
        self.cursor.clear();
        self.cursor.extend_from_slice(&self.start[..ncell]);
        for (i, &c) in self.cell_of.iter().enumerate() {
            let slot = &mut self.cursor[c as usize];
            self.sorted[*slot as usize] = i as u32;
            *slot += 1;
        }
    }

    /// Calls `f(j)` for every particle j != i with |p - pos[j]| < radius,
    /// where `radius` must not exceed the cell size.
    #[inline]
    pub fn for_each_within(&self, pos: &[Vec2], i: usize, radius: Real, mut f: impl FnMut(usize)) {
        debug_assert!(radius <= self.cell * (1.0 + 1e-12));
        let p = pos[i];
        let r2 = radius * radius;
        let cx = ((p[0] - self.origin[0]) / self.cell).floor() as i64;
        let cy = ((p[1] - self.origin[1]) / self.cell).floor() as i64;
        for iy in (cy - 1).max(0)..=(cy + 1).min(self.ny as i64 - 1) {
            let row = iy as usize * self.nx;
            let x0 = (cx - 1).max(0) as usize;
            let x1 = ((cx + 1).min(self.nx as i64 - 1)) as usize;
            if x0 > x1 {
                continue;
            }
            // Cells x0..=x1 of one row are contiguous in `sorted`.
            let a = self.start[row + x0] as usize;
            let b = self.start[row + x1 + 1] as usize;
            for &j in &self.sorted[a..b] {
                let j = j as usize;
                if j != i && norm2(sub(pos[j], p)) < r2 {
                    f(j);
                }
            }
        }
    }

    /// Particle ids in cell order (for reordering and cache-friendly sweeps).
    pub fn sorted(&self) -> &[u32] {
        &self.sorted
    }
}

/// Neighbour lists in compressed-row form: the neighbours of particle i are
/// `indices[offsets[i]..offsets[i + 1]]`, all j with r_ij < radius.
#[derive(Clone, Debug, Default)]
pub struct NeighborList {
    pub offsets: Vec<usize>,
    pub indices: Vec<u32>,
    pub radius: Real,
    counts: Vec<usize>,
}

impl NeighborList {
    /// Rebuilds the list for the particles where `searches(i)` is true (others
    /// get empty rows), in two passes (count, then fill) so that no row
    /// allocates.
    pub fn build(
        &mut self,
        cells: &CellList,
        pos: &[Vec2],
        radius: Real,
        searches: impl Fn(usize) -> bool + Sync,
    ) {
        let n = pos.len();
        self.radius = radius;
        self.counts.resize(n, 0);
        self.counts
            .par_iter_mut()
            .with_min_len(crate::par::MIN_LEN)
            .enumerate()
            .for_each(|(i, c)| {
                *c = 0;
                if searches(i) {
                    cells.for_each_within(pos, i, radius, |_| *c += 1);
                }
            });
        offsets_from_counts(&self.counts, &mut self.offsets);
        self.indices.resize(self.offsets[n], 0);
        let offsets = &self.offsets;
        let out = Disjoint::new(&mut self.indices);
        (0..n).into_par_iter().for_each(|i| {
            let (a, b) = (offsets[i], offsets[i + 1]);
            if a == b {
                return;
            }
            // SAFETY: rows a..b are disjoint for distinct i and lie inside
            // `indices` (offsets were summed from the same counts), and the
            // second pass finds exactly the neighbours counted in the first.
            let row = unsafe { out.range(a, b) };
            let mut k = 0;
            cells.for_each_within(pos, i, radius, |j| {
                row[k] = j as u32;
                k += 1;
            });
            debug_assert_eq!(k, b - a);
        });
    }

    /// The neighbours of particle i.
    #[inline(always)]
    pub fn of(&self, i: usize) -> &[u32] {
        &self.indices[self.offsets[i]..self.offsets[i + 1]]
    }

    /// Total number of stored pairs.
    pub fn pairs(&self) -> usize {
        self.indices.len()
    }
}

/// The obviously correct O(N^2) twin of the cell-list search, for tests.
pub fn naive_neighbors(pos: &[Vec2], i: usize, radius: Real) -> Vec<u32> {
    let r2 = radius * radius;
    (0..pos.len())
        .filter(|&j| j != i && norm2(sub(pos[j], pos[i])) < r2)
        .map(|j| j as u32)
        .collect()
}
