//! What a solver carries from one step to the next, as one serialisable
//! value: the part of a checkpoint (`crate::checkpoint`) that belongs to
//! the solver.
//!
//! Everything else a [`Solver`] holds is either the scene's setup (the
//! parameters, the domain, the limits, the wall-weight tables), rebuilt
//! identically from the configuration, or scratch that a step fills before
//! it reads it (the PPE assembly, the warm start `x`, copied from the
//! particles' pressures, the cell list, the gradient pass's `acc`, `near`
//! and `interior`, the per-phase clocks). The
//! neighbour list is state: a step reuses the one built at r* of the last
//! step while its skin covers the moves, and a list rebuilt at the new
//! positions would sum the same pairs in another order.

use serde::{Deserialize, Serialize};

use super::{Solver, StepStats};
use crate::boundary::open_boundary::OpenState;
use crate::boundary::Domain;
use crate::diagnostics::Guard;
use crate::kernel::Kernel;
use crate::math::{Real, Vec2};
use crate::neighbors::NeighborList;
use crate::operators::GradientForm;
use crate::particles::Particles;

/// The BC-C wall distances of the last step and the guard's count.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct WallState {
    pub delta: Vec<Real>,
    pub normal: Vec<Vec2>,
    /// The second face in a corner of the box (absent in checkpoints
    /// written before the box had BC-C: a curve has one face).
    #[serde(default)]
    pub second: Vec<(Real, Vec2)>,
    #[serde(default)]
    pub n_extra: Vec<Real>,
    pub rhs: Vec<Real>,
    pub guard_events: usize,
}

/// The state of a [`Solver`] between two steps.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SolverState {
    pub particles: Particles,
    pub t: Real,
    pub step: usize,
    pub dt: Real,
    pub guard: Guard,
    pub last: StepStats,
    pub nbr: NeighborList,
    pub nbr_current: bool,
    pub open: Option<OpenState>,
    pub wall: Option<WallState>,
}

impl<K: Kernel, G: GradientForm, D: Domain> Solver<K, G, D> {
    /// The state between two steps (call it after a step, not inside one).
    pub fn state(&self) -> SolverState {
        SolverState {
            particles: self.particles.clone(),
            t: self.t,
            step: self.step,
            dt: self.dt,
            guard: self.guard.clone(),
            last: self.last,
            nbr: self.nbr.clone(),
            nbr_current: self.nbr_current,
            open: self.open.as_ref().map(|o| o.state()),
            wall: self.wall_contact.as_ref().map(|w| WallState {
                delta: w.delta.clone(),
                normal: w.normal.clone(),
                second: w.second.clone(),
                n_extra: w.n_extra.clone(),
                rhs: w.rhs.clone(),
                guard_events: w.guard_events,
            }),
        }
    }

    /// Puts back a state from [`Solver::state`] of a solver built from the
    /// same configuration; refuses a state that does not fit this solver
    /// (open boundaries or wall weights on one side only, arrays of the
    /// wrong length), leaving the solver as it was.
    pub fn restore(&mut self, st: SolverState) -> Result<(), String> {
        let n = st.particles.len();
        let p = &st.particles;
        let lengths = [
            p.vel.len(),
            p.pressure.len(),
            p.n.len(),
            p.n_cont.len(),
            p.kind.len(),
            p.flag.len(),
        ];
        if lengths.iter().any(|&l| l != n) {
            return Err(format!(
                "particle arrays of different lengths ({n} positions, {lengths:?})"
            ));
        }
        if st.nbr.offsets.len() != n + 1 || st.nbr.offsets.last() != Some(&st.nbr.indices.len()) {
            return Err("a neighbour list that does not match the particles".into());
        }
        if st.nbr.indices.iter().any(|&j| j as usize >= n) {
            return Err("a neighbour index beyond the particles".into());
        }
        if st.open.is_some() != self.open.is_some() {
            return Err("open boundaries on one side only (another scene?)".into());
        }
        if st.wall.is_some() != self.wall_contact.is_some() {
            return Err("wall weights on one side only (another wall treatment?)".into());
        }
        if let (Some(o), Some(mine)) = (&st.open, &self.open) {
            if o.crossings.len() != mine.crossings.len() {
                return Err("another number of discharge sections".into());
            }
        }
        self.particles = st.particles;
        self.t = st.t;
        self.step = st.step;
        self.dt = st.dt;
        self.guard = st.guard;
        self.last = st.last;
        self.nbr = st.nbr;
        self.nbr_current = st.nbr_current;
        if let (Some(o), Some(mine)) = (st.open, &mut self.open) {
            mine.restore(o);
        }
        if let (Some(w), Some(mine)) = (st.wall, &mut self.wall_contact) {
            mine.delta = w.delta;
            mine.normal = w.normal;
            mine.second = w.second;
            mine.n_extra = w.n_extra;
            mine.rhs = w.rhs;
            mine.guard_events = w.guard_events;
        }
        Ok(())
    }
}
