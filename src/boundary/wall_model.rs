//! What a wall treatment adds, particle by particle, to the passes of a
//! step for the solid it does not hold as particles. The staircase (BC-A)
//! and the curve-conforming layers (BC-B) hold their walls whole as wall
//! and dummy particles and add nothing ([`ParticleWalls`]); BC-C holds the
//! wall layer alone and adds the missing dummies' part from its tables
//! ([`super::wall_contact::WallContact`], docs/method.md §3.5).
//!
//! The number-density and pressure-gradient passes are monomorphised over
//! the model: the step makes one `match` on the solver's wall treatment
//! and calls the pass with the model as a type, so the staircase's loops
//! carry no wall test at all. A new treatment that replaces wall particles
//! implements this trait, builds its particles in the scenes' builders,
//! and gets its arm in that `match` (docs/architecture.md, "Wall
//! treatments").

use crate::math::{Real, Vec2};

/// A wall treatment's terms for particle `i` of the current step.
pub trait WallModel: Sync {
    /// Whether particle `i` sees a wall face the model adds terms for.
    fn touches(&self, i: usize) -> bool;
    /// The missing wall's part of the number density n_i (0 when none).
    fn density_term(&self, i: usize) -> Real;
    /// The missing wall's part of <grad P>_i before the d/n0 factor, given
    /// the gradient form's pair factor `pair` = f(P_i, P_i, P̂_i); read
    /// only where [`WallModel::touches`].
    fn gradient(&self, i: usize, pair: Real, rho: Real, g: Vec2) -> Vec2;
}

/// Walls held whole as particles (staircase, curved): nothing to add.
pub struct ParticleWalls;

impl WallModel for ParticleWalls {
    #[inline(always)]
    fn touches(&self, _: usize) -> bool {
        false
    }
    #[inline(always)]
    fn density_term(&self, _: usize) -> Real {
        0.0
    }
    #[inline(always)]
    fn gradient(&self, _: usize, _: Real, _: Real, _: Vec2) -> Vec2 {
        [0.0, 0.0]
    }
}
