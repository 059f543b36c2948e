//! Cell-linked list with a counting sort and a CSR neighbour list
//! (docs/method.md §7).
//!
//! Cells have the size of the search radius or half of it, so the neighbours
//! of a particle lie in its own cell and the 8 around it, or the 24 around
//! it. The solver uses half-radius cells: the 5x5 block covers 6.25 re^2
//! instead of the 3x3 block's 9 re^2 around a support of pi re^2, so a
//! third fewer candidates are tested (3 % fewer instructions in a whole
//! dam-break step, measured with callgrind). Particles are binned by a
//! stable counting sort on the cell id; every row of the neighbour list then
//! comes out in a fixed order (cell by cell, particle id within a cell), so
//! runs are bit-reproducible whatever the thread count.

use serde::{Deserialize, Serialize};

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
    /// Their positions in the same order, so that a search streams through
    /// contiguous memory instead of gathering `pos[j]`.
    sorted_pos: Vec<Vec2>,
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
        self.sorted_pos.resize(pos.len(), [0.0; 2]);
        let sorted = &self.sorted;
        self.sorted_pos
            .par_iter_mut()
            .with_min_len(crate::par::MIN_LEN)
            .zip(sorted.par_iter())
            .for_each(|(q, &j)| *q = pos[j as usize]);
    }

    /// The ranges of `sorted` that hold the cells within `reach` cells of
    /// the cell of p (reach 1: the 3x3 block; 2: the 5x5 block): one
    /// contiguous range per cell row (at most five), empty ones `0..0`.
    #[inline(always)]
    fn ranges_around(&self, p: Vec2, reach: i64) -> [(usize, usize); 5] {
        let mut out = [(0, 0); 5];
        let cx = ((p[0] - self.origin[0]) / self.cell).floor() as i64;
        let cy = ((p[1] - self.origin[1]) / self.cell).floor() as i64;
        let x0 = (cx - reach).max(0);
        let x1 = (cx + reach).min(self.nx as i64 - 1);
        if x0 > x1 {
            return out;
        }
        for (slot, iy) in out.iter_mut().zip(cy - reach..=cy + reach) {
            if iy < 0 || iy >= self.ny as i64 {
                continue;
            }
            let row = iy as usize * self.nx;
            *slot = (
                self.start[row + x0 as usize] as usize,
                self.start[row + x1 as usize + 1] as usize,
            );
        }
        out
    }

    /// Cells around a particle's cell that a search of `radius` visits: 1
    /// when the cells are at least the radius, 2 when at least half of it.
    fn reach(&self, radius: Real) -> i64 {
        let tol = 1.0 + 1e-12;
        if radius <= self.cell * tol {
            1
        } else {
            assert!(
                radius <= 2.0 * self.cell * tol,
                "search radius {radius} above twice the cell size {}",
                self.cell
            );
            2
        }
    }

    /// The number of particles j != i of the built set with
    /// |pos[i] - pos[j]| < radius (radius at most twice the cell size). Counts
    /// without branches (a comparison added as 0 or 1), which the compiler
    /// can vectorise; particle i itself is counted and then taken off.
    #[inline]
    fn count_within(&self, pos: &[Vec2], i: usize, radius: Real, reach: i64) -> usize {
        let p = pos[i];
        let r2 = radius * radius;
        let mut hits = 0usize;
        for (a, b) in self.ranges_around(p, reach) {
            hits += self.sorted_pos[a..b]
                .iter()
                .map(|q| (norm2(sub(*q, p)) < r2) as usize)
                .sum::<usize>();
        }
        hits - 1
    }

    /// Writes into `row` the particles that [`CellList::count_within`]
    /// counts, in cell order, and returns how many it wrote; `row` must have
    /// exactly that length. Branch-free: every candidate is written at the
    /// cursor, which moves on only for a neighbour (a miss is overwritten by
    /// the next neighbour). A miss after the row is full would land on its
    /// last entry, so the cursor is clamped and the last neighbour kept
    /// aside and put back at the end.
    #[inline]
    fn fill_within(
        &self,
        pos: &[Vec2],
        i: usize,
        radius: Real,
        reach: i64,
        row: &mut [u32],
    ) -> usize {
        let len = row.len();
        if len == 0 {
            return 0;
        }
        let p = pos[i];
        let r2 = radius * radius;
        let (mut k, mut last) = (0usize, 0u32);
        for (a, b) in self.ranges_around(p, reach) {
            for (q, &j) in self.sorted_pos[a..b].iter().zip(&self.sorted[a..b]) {
                let hit = (norm2(sub(*q, p)) < r2) & (j as usize != i);
                row[k.min(len - 1)] = j;
                last = if hit { j } else { last };
                k += hit as usize;
            }
        }
        row[len - 1] = last;
        k
    }

    /// Particle ids in cell order (for reordering and cache-friendly sweeps).
    pub fn sorted(&self) -> &[u32] {
        &self.sorted
    }
}

/// How far ahead [`NeighborList::of`] prefetches the list: about 15
/// particles' neighbours at re_max = 3.1 l0 (2 KiB). Measured (dam break,
/// 2.6e5 particles, `mpsbench scaling`, CPU ms per step, interleaved with
/// the binary before, two runs each): collision 16.7 / 16.8 -> 7.5 / 7.3,
/// PPE assembly 48.8 / 54.4 -> 44.9 / 41.1, the other passes within the
/// noise; in single runs 1024 and 2048 pairs ahead were no better.
pub const PREFETCH_PAIRS: usize = 512;

/// Neighbour lists in compressed-row form: the neighbours of particle i are
/// `indices[offsets[i]..offsets[i + 1]]`, all j with r_ij < radius.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct NeighborList {
    pub offsets: Vec<usize>,
    pub indices: Vec<u32>,
    pub radius: Real,
    /// Scratch of `build` (not part of a checkpoint).
    #[serde(skip)]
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
        let reach = cells.reach(radius);
        self.counts.resize(n, 0);
        self.counts
            .par_iter_mut()
            .with_min_len(crate::par::MIN_LEN)
            .enumerate()
            .for_each(|(i, c)| {
                *c = if searches(i) {
                    cells.count_within(pos, i, radius, reach)
                } else {
                    0
                };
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
            let k = cells.fill_within(pos, i, radius, reach, row);
            debug_assert_eq!(k, b - a);
        });
    }

    /// Rebuilds `cells` with cells of half the radius (the solver's choice,
    /// see the module notes) and this list from them.
    pub fn search(
        &mut self,
        cells: &mut CellList,
        pos: &[Vec2],
        radius: Real,
        searches: impl Fn(usize) -> bool + Sync,
    ) {
        cells.build(pos, 0.5 * radius);
        self.build(cells, pos, radius, searches);
    }

    /// The neighbours of particle i.
    ///
    /// Also prefetches the list [`PREFETCH_PAIRS`] pairs ahead, for the
    /// passes that walk the particles in order.
    #[inline(always)]
    pub fn of(&self, i: usize) -> &[u32] {
        let a = self.offsets[i];
        crate::par::prefetch(&self.indices, a + PREFETCH_PAIRS);
        &self.indices[a..self.offsets[i + 1]]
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
