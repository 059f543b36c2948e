//! Inflow and outflow boundaries (docs/method.md §4, concept after
//! Shakibaeinia & Jin 2010): a buffer of `Inflow` particles with prescribed
//! velocity upstream of the inflow line x_in, fed column by column, and
//! deletion of fluid past the outflow line x_out.
//!
//! The buffer holds `n_in = ceil(re_max/l0)` columns in
//! [x_in - n_in l0, x_in). Inflow particles take part in the number density,
//! the PPE (rows like fluid) and their neighbours' gradients, but keep the
//! velocity U_in = q / (rows l0) and advance by dt U_in. A particle that
//! crosses x_in becomes Fluid. Columns are inserted so that the spacing
//! between the upstream-most column and the next inserted one is exactly l0
//! (the accumulator of §4 written in positions: no drift of ±U_in dt/2 per
//! insertion). The discharge delivered, inserted particles × l0² per unit
//! time, is the reference of the mass balance (§6.3); it equals q because
//! U_in is set from the whole number of rows.
//!
//! Scenes without open boundaries have no [`OpenBoundary`], and the solver
//! does none of this work for them.

use serde::{Deserialize, Serialize};

use crate::math::{Real, Vec2, G, RHO};
use crate::particles::{Kind, Particles};

/// Geometry and rates of an inflow line and an outflow line.
#[derive(Clone, Debug)]
pub struct OpenBoundary {
    /// x_in: Inflow particles that cross it become Fluid.
    pub x_in: Real,
    /// x_out: Fluid particles past it are deleted.
    pub x_out: Real,
    /// Floor of the inflow channel (the boundary line y, particles start l0/2 above).
    pub floor: Real,
    /// Rows of inflow particles, from the floor up to the inflow surface.
    pub rows: usize,
    /// Columns kept in the buffer, n_in = ceil(re_max/l0).
    pub columns: usize,
    pub l0: Real,
    /// U_in = q / (rows l0) (m/s).
    pub u_in: Real,
    /// Particles outside this box (and not past x_out) are deleted as lost.
    pub bounds: (Vec2, Vec2),
    /// x of the upstream-most column now in the buffer.
    x_back: Real,
    pub counts: OpenCounts,
    /// Sections x_s where fluid crossings are counted (docs/method.md §6.3 (a)).
    pub sections: Vec<Real>,
    /// Net downstream crossings of each section since the start.
    pub crossings: Vec<i64>,
    /// x of every particle at the start of the step (scratch).
    x_start: Vec<Real>,
}

/// What an open boundary carries from one step to the next, for a
/// checkpoint: the buffer's position and the counters.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct OpenState {
    pub x_back: Real,
    pub counts: OpenCounts,
    pub crossings: Vec<i64>,
}

/// Bookkeeping of §6.4.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct OpenCounts {
    /// Inflow particles created after t = 0.
    pub inserted: usize,
    /// Inflow particles that became Fluid at x_in.
    pub converted: usize,
    /// Fluid deleted past x_out.
    pub deleted: usize,
    /// Fluid deleted outside the domain box (not through the outflow).
    pub lost: usize,
}

impl OpenBoundary {
    /// The state a checkpoint keeps (everything else is the scene's setup).
    pub fn state(&self) -> OpenState {
        OpenState {
            x_back: self.x_back,
            counts: self.counts,
            crossings: self.crossings.clone(),
        }
    }

    /// y of the inflow's free surface: the top of its `rows` rows.
    pub fn surface(&self) -> Real {
        self.floor + self.rows as Real * self.l0
    }

    /// Puts back a state from [`OpenBoundary::state`].
    pub fn restore(&mut self, s: OpenState) {
        self.x_back = s.x_back;
        self.counts = s.counts;
        self.crossings = s.crossings;
    }

    /// An inflow of unit discharge `q` (m²/s) through `rows` rows above
    /// `floor`, a buffer of `columns` columns ending half a spacing before
    /// x_in, and an outflow at `x_out`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        x_in: Real,
        x_out: Real,
        floor: Real,
        rows: usize,
        columns: usize,
        l0: Real,
        q: Real,
        bounds: (Vec2, Vec2),
    ) -> Self {
        OpenBoundary {
            x_in,
            x_out,
            floor,
            rows: rows.max(1),
            columns: columns.max(1),
            l0,
            u_in: q / (rows.max(1) as Real * l0),
            bounds,
            x_back: x_in - (columns.max(1) as Real - 0.5) * l0,
            counts: OpenCounts::default(),
            sections: Vec::new(),
            crossings: Vec::new(),
            x_start: Vec::new(),
        }
    }

    /// Counts net fluid crossings of these sections from now on.
    pub fn with_sections(mut self, sections: &[Real]) -> Self {
        self.sections = sections.to_vec();
        self.crossings = vec![0; sections.len()];
        self
    }

    /// Remembers x of every particle before the step moves them.
    pub fn begin_step(&mut self, p: &Particles) {
        if self.sections.is_empty() {
            return;
        }
        self.x_start.clear();
        self.x_start.extend(p.pos.iter().map(|r| r[0]));
    }

    /// Adds the fluid particles that crossed each section during the step
    /// (+1 downstream, -1 upstream). The particle set is the same as at
    /// [`OpenBoundary::begin_step`]: deletion happens at the next step's start.
    pub fn end_step(&mut self, p: &Particles) {
        for (xs, count) in self.sections.iter().zip(self.crossings.iter_mut()) {
            for ((r, k), x0) in p.pos.iter().zip(&p.kind).zip(&self.x_start) {
                if *k == Kind::Fluid {
                    if *x0 < *xs && r[0] >= *xs {
                        *count += 1;
                    } else if *x0 >= *xs && r[0] < *xs {
                        *count -= 1;
                    }
                }
            }
        }
    }

    /// Unit discharge the buffer delivers, rows l0 U_in (m²/s).
    pub fn q(&self) -> Real {
        self.rows as Real * self.l0 * self.u_in
    }

    /// Height of the inflow surface above the floor, rows l0.
    pub fn depth(&self) -> Real {
        self.rows as Real * self.l0
    }

    /// Adds the initial buffer (not counted as inserted): `columns` columns
    /// at x_in - (c + 1/2) l0, with velocity U_in and pressure `p(y)`.
    pub fn fill(&self, p: &mut Particles, pressure: impl Fn(Vec2) -> Real) {
        for c in 0..self.columns {
            self.push_column(p, self.x_in - (c as Real + 0.5) * self.l0, &pressure);
        }
    }

    fn push_column(&self, p: &mut Particles, x: Real, pressure: &impl Fn(Vec2) -> Real) {
        for j in 0..self.rows {
            let r = [x, self.floor + (j as Real + 0.5) * self.l0];
            p.push(r, Kind::Inflow);
            let i = p.len() - 1;
            p.vel[i] = [self.u_in, 0.0];
            p.pressure[i] = pressure(r);
        }
    }

    /// After the buffer moved by dt U_in: converts Inflow particles past
    /// x_in to Fluid, inserts new columns at the back, deletes fluid past
    /// x_out, outside the box, or upstream of the buffer's back column.
    /// Returns true when the particle set changed in size or order (the
    /// caller resizes its scratch arrays).
    pub fn apply(&mut self, p: &mut Particles, dt: Real) -> bool {
        self.x_back += self.u_in * dt;
        for (k, r) in p.kind.iter_mut().zip(&p.pos) {
            if *k == Kind::Inflow && r[0] >= self.x_in {
                *k = Kind::Fluid;
                self.counts.converted += 1;
            }
        }
        // Upstream of the buffer's back column is outside the domain: a fluid
        // particle that spilled back over the buffer and fell behind it is
        // lost there, before a new column is inserted where it sits (one
        // did, 0.05 l0 from an inserted particle, and the PPE gave
        // -240 rho g Hd: case B at Hd/l0 = 20, t = 1.11 s).
        let behind = self.x_back;
        let mut changed = false;
        let back_limit = self.x_in - self.columns as Real * self.l0;
        while self.x_back - self.l0 >= back_limit - 1e-9 * self.l0 {
            self.x_back -= self.l0;
            // Warm start of the new column: hydrostatic below the inflow surface.
            let top = self.floor + self.depth();
            let pressure = |r: Vec2| RHO * G * (top - r[1]).max(0.0);
            self.push_column(p, self.x_back, &pressure);
            self.counts.inserted += self.rows;
            changed = true;
        }
        let (lo, hi) = self.bounds;
        let x_out = self.x_out;
        let outside = |r: &Vec2| {
            r[0] < lo[0] || r[1] < lo[1] || r[0] > hi[0] || r[1] > hi[1] || r[0] < behind
        };
        let (mut deleted, mut lost) = (0, 0);
        for (r, k) in p.pos.iter().zip(&p.kind) {
            if *k == Kind::Fluid {
                if r[0] > x_out {
                    deleted += 1;
                } else if outside(r) {
                    lost += 1;
                }
            }
        }
        if deleted + lost > 0 {
            p.retain(|r, k| k != Kind::Fluid || (r[0] <= x_out && !outside(&r)));
            self.counts.deleted += deleted;
            self.counts.lost += lost;
            changed = true;
        }
        changed
    }
}
