//! Background-grid cache of the signed distance φ (docs/method.md §3.6,
//! "cache it in a background grid of spacing l0/4 for speed").

use rayon::prelude::*;

use super::{Curve, CurveError};
use crate::math::{Real, Vec2};

/// φ sampled on a regular grid of spacing `h` over a box, bilinear
/// interpolation inside it, the exact [`Curve::phi`] outside it.
///
/// Error inside the box: bilinear interpolation of a function with Hessian
/// H errs by at most h²/8 (|φ_xx| + |φ_yy|) + h²/4 |φ_xy|. Near a smooth
/// wall |H| ≤ |κ|/(1 - κφ), so the error is O(κ h²) there. Near a corner or
/// on the medial axis φ has a kink, and only the Lipschitz bound holds:
/// the value is a convex combination of nodes within √2 h of p and
/// |∇φ| ≤ 1, so the error is ≤ √2 h.
#[derive(Clone, Debug)]
pub struct PhiGrid {
    curve: Curve,
    lo: Vec2,
    h: Real,
    nx: usize,
    ny: usize,
    vals: Vec<Real>,
}

impl PhiGrid {
    /// Samples φ of `curve` at lo + (i, j) h over the box [lo, hi] (nodes
    /// up to and including hi, rounded up), rows in parallel.
    pub fn new(curve: &Curve, lo: Vec2, hi: Vec2, h: Real) -> Result<PhiGrid, CurveError> {
        let ok = h > 0.0
            && h.is_finite()
            && lo.iter().chain(&hi).all(|v| v.is_finite())
            && hi[0] > lo[0]
            && hi[1] > lo[1];
        if !ok {
            return Err(CurveError::InvalidGeometry(format!(
                "phi grid needs h > 0 and lo < hi, got h = {h}, lo = {lo:?}, hi = {hi:?}"
            )));
        }
        let nx = ((hi[0] - lo[0]) / h).ceil() as usize + 1;
        let ny = ((hi[1] - lo[1]) / h).ceil() as usize + 1;
        if nx.saturating_mul(ny) > 200_000_000 {
            return Err(CurveError::InvalidGeometry(format!(
                "phi grid of {nx} x {ny} nodes is too large"
            )));
        }
        let mut vals = vec![0.0; nx * ny];
        vals.par_chunks_mut(nx).enumerate().for_each(|(j, row)| {
            let y = lo[1] + j as Real * h;
            for (i, v) in row.iter_mut().enumerate() {
                *v = curve.phi([lo[0] + i as Real * h, y]);
            }
        });
        Ok(PhiGrid {
            curve: curve.clone(),
            lo,
            h,
            nx,
            ny,
            vals,
        })
    }

    /// The curve the grid caches.
    pub fn curve(&self) -> &Curve {
        &self.curve
    }

    /// Grid spacing h.
    pub fn spacing(&self) -> Real {
        self.h
    }

    /// The box covered by grid nodes.
    pub fn bounds(&self) -> (Vec2, Vec2) {
        (
            self.lo,
            [
                self.lo[0] + (self.nx - 1) as Real * self.h,
                self.lo[1] + (self.ny - 1) as Real * self.h,
            ],
        )
    }

    /// φ(p): bilinear inside the box, exact outside.
    pub fn phi(&self, p: Vec2) -> Real {
        let fx = (p[0] - self.lo[0]) / self.h;
        let fy = (p[1] - self.lo[1]) / self.h;
        let inside =
            fx >= 0.0 && fy >= 0.0 && fx <= (self.nx - 1) as Real && fy <= (self.ny - 1) as Real;
        if !inside {
            return self.curve.phi(p);
        }
        let i = (fx.floor() as usize).min(self.nx - 2);
        let j = (fy.floor() as usize).min(self.ny - 2);
        let (tx, ty) = (fx - i as Real, fy - j as Real);
        let v = |a: usize, b: usize| self.vals[(j + b) * self.nx + i + a];
        (1.0 - ty) * ((1.0 - tx) * v(0, 0) + tx * v(1, 0))
            + ty * ((1.0 - tx) * v(0, 1) + tx * v(1, 1))
    }
}
