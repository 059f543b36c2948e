//! Structure-of-arrays particle store (MPS_METHOD.md §0).
//!
//! Kinds are fixed for a particle's lifetime (`Inflow` may later turn into
//! `Fluid`). The per-step state flag says how the particle enters the PPE.

use crate::math::{Real, Vec2};

/// What a particle is (MPS_METHOD.md §0 table).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Kind {
    /// Moves; in number density; PPE unknown unless Surface.
    Fluid = 0,
    /// First boundary layer: fixed, in number density, PPE unknown unless Surface/Ignored.
    Wall = 1,
    /// Inner boundary layers: fixed, in number density, never a PPE unknown.
    Dummy = 2,
    /// Inflow buffer with prescribed velocity (reserved for the ogee scene).
    Inflow = 3,
}

impl Kind {
    /// Particles that carry a PPE row and a pressure of their own.
    #[inline(always)]
    pub fn has_pressure(self) -> bool {
        !matches!(self, Kind::Dummy)
    }
}

/// Per-step state of F, W and I particles (MPS_METHOD.md §0).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Flag {
    /// A PPE unknown.
    Inner = 0,
    /// Free surface: Dirichlet P = 0.
    Surface = 1,
    /// A wall particle with no fluid within re_lap: P = 0, no PPE row.
    Ignored = 2,
}

/// Positions, velocities and pressures of all particles, one array per field.
#[derive(Clone, Debug, Default)]
pub struct Particles {
    pub pos: Vec<Vec2>,
    pub vel: Vec<Vec2>,
    pub pressure: Vec<Real>,
    /// Number density n_i (MPS_METHOD.md §1.3), at the predicted positions r*.
    pub n: Vec<Real>,
    pub kind: Vec<Kind>,
    pub flag: Vec<Flag>,
}

impl Particles {
    pub fn with_capacity(cap: usize) -> Self {
        Particles {
            pos: Vec::with_capacity(cap),
            vel: Vec::with_capacity(cap),
            pressure: Vec::with_capacity(cap),
            n: Vec::with_capacity(cap),
            kind: Vec::with_capacity(cap),
            flag: Vec::with_capacity(cap),
        }
    }

    pub fn push(&mut self, pos: Vec2, kind: Kind) {
        self.pos.push(pos);
        self.vel.push([0.0, 0.0]);
        self.pressure.push(0.0);
        self.n.push(0.0);
        self.kind.push(kind);
        self.flag.push(Flag::Inner);
    }

    pub fn len(&self) -> usize {
        self.pos.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Number of particles of one kind.
    pub fn count(&self, kind: Kind) -> usize {
        self.kind.iter().filter(|&&k| k == kind).count()
    }
}
