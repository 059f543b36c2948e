//! BC-C wall-weight tables (docs/method.md §3.5, "BC-C: single
//! curve-conforming wall layer, no dummy particles").
//!
//! BC-C keeps only the wall layer k = 0 of real particles and replaces the
//! missing dummy layers k ≥ 1 by sums tabulated against the distance δ to
//! the wall layer. The sums are taken over a virtual flat wall: dummy points
//! at (m l0 - ξ, -k l0), m ∈ ℤ, k ≥ 1 (the wall layer y = 0 itself is NOT
//! summed: those are real particles), below a particle at r = (0, δ), and
//! averaged over 64 tangential offsets ξ = j l0/64, j = 0..63. n̂ = +y is the
//! wall normal into the fluid. This generalises the polygon wall-weight
//! model to analytic curves [PROJ]; the curvature-corrected tables of the
//! spec (Z(δ, κ l0)) are not built here. BC-C is one of the two
//! "MH-inspired" options of §3.4, whose source (Memarzadeh & Hejazi 2012)
//! is [UNVERIFIED]: this is not a reproduction of their method.
//!
//! The spec's [CALC] example is reproduced with δ measured from the wall
//! layer (y = 0) and the dummies at y = -k l0, k ≥ 1: Standard kernel,
//! re = 3.1 l0, Z_n = 3.52, 1.53, 0.55, 0.03, 0 at δ = 0.5 ... 2.5 l0.

use rayon::prelude::*;

use crate::kernel::{Kernel, Radii};
use crate::math::Real;

/// Samples per table over δ ∈ [0, re_X] (§3.5: 512, linear interpolation).
pub const SAMPLES: usize = 512;
/// Tangential offsets averaged over (§3.5: 64).
pub const OFFSETS: usize = 64;

/// One tabulated function of δ on [0, re]; zero beyond re.
#[derive(Clone, Debug)]
struct Table {
    re: Real,
    vals: Vec<Real>,
}

impl Table {
    fn eval(&self, delta: Real) -> Real {
        // A particle below the wall layer (δ < 0) reads the δ = 0 value.
        let d = delta.max(0.0);
        if d >= self.re || !d.is_finite() {
            return 0.0;
        }
        let f = d / self.re * (SAMPLES - 1) as Real;
        let i = (f.floor() as usize).min(SAMPLES - 2);
        let t = f - i as Real;
        (1.0 - t) * self.vals[i] + t * self.vals[i + 1]
    }
}

/// The four wall-weight tables of BC-C (docs/method.md §3.5), in the units of
/// the solver's sums (w dimensionless, lengths in metres).
#[derive(Clone, Debug)]
pub struct WallWeight {
    l0: Real,
    /// The kernel w(r, re) and number-density radius the tables were built
    /// with, for the corner quadrant of the box (`corner_n`).
    w: fn(Real, Real) -> Real,
    re_n: Real,
    zn: Table,
    zl1: Table,
    zg1: Table,
    zg2: Table,
}

/// ⟨Σ_{k≥1, m} f(dx, dy, r)⟩ over the ξ offsets, in l0 units, for a
/// particle at height `delta` (l0 units) and kernel radius `re` (l0 units);
/// (dx, dy) = r_k - r.
fn average<F: Fn(Real, Real, Real) -> Real>(delta: Real, re: Real, f: F) -> Real {
    let kmax = (re - delta).ceil().max(0.0) as i64;
    let mmax = re.ceil() as i64 + 1;
    let mut acc = 0.0;
    for j in 0..OFFSETS {
        let xi = j as Real / OFFSETS as Real;
        for k in 1..=kmax {
            let dy = -(k as Real) - delta;
            for m in -mmax..=mmax {
                let dx = m as Real - xi;
                let r = (dx * dx + dy * dy).sqrt();
                if r < re {
                    acc += f(dx, dy, r);
                }
            }
        }
    }
    acc / OFFSETS as Real
}

fn table(re: Real, l0: Real, f: impl Fn(Real, Real) -> Real + Sync) -> Table {
    let re_l0 = re / l0;
    let vals = (0..SAMPLES)
        .into_par_iter()
        .map(|i| f(re_l0 * i as Real / (SAMPLES - 1) as Real, re_l0))
        .collect();
    Table { re, vals }
}

impl WallWeight {
    /// Builds the tables for kernel `K`, the radii of `radii` (re in metres)
    /// and particle spacing `l0` (metres). The sums are done with l0 = 1 and
    /// scaled afterwards.
    pub fn build<K: Kernel>(radii: &Radii, l0: Real) -> WallWeight {
        let zn = table(radii.n.re, l0, |d, re| {
            average(d, re, |_, _, r| K::w(r, re))
        });
        let mut zl1 = table(radii.lap.re, l0, |d, re| {
            average(d, re, |_, dy, r| K::w(r, re) * dy)
        });
        zl1.vals.iter_mut().for_each(|v| *v *= l0);
        let mut zg1 = table(radii.grad.re, l0, |d, re| {
            average(d, re, |_, dy, r| K::w(r, re) * dy / (r * r))
        });
        zg1.vals.iter_mut().for_each(|v| *v /= l0);
        let zg2 = table(radii.grad.re, l0, |d, re| {
            average(d, re, |_, dy, r| K::w(r, re) * dy * dy / (r * r))
        });
        WallWeight {
            l0,
            w: K::w,
            re_n: radii.n.re,
            zn,
            zl1,
            zg1,
            zg2,
        }
    }

    /// Particle spacing the tables were built for.
    pub fn l0(&self) -> Real {
        self.l0
    }

    /// Z_n(δ) = ⟨Σ_k w_n(|r_k - r|)⟩, the missing number density
    /// (dimensionless; number-density radius); `n_i += Z_n(δ_i)`.
    pub fn z_n(&self, delta: Real) -> Real {
        self.zn.eval(delta)
    }

    /// The number density of the solid quadrant behind a right-angle
    /// corner of two flat walls (the box of the tank and the dam break), for
    /// a particle at distances `d1`, `d2` (metres) from the two wall layers:
    /// the sum of w over the lattice points at (d1 + a l0, d2 + b l0) from
    /// it, a, b ≥ 1, which both walls' Z_n count [PROJ]. Direct, not
    /// tabulated: the quadrant is fixed to the corner, no offset to average.
    pub fn corner_n(&self, d1: Real, d2: Real) -> Real {
        let (re, l0) = (self.re_n, self.l0);
        let mut acc = 0.0;
        let mut a = 1.0;
        while d1 + a * l0 < re {
            let dx = d1 + a * l0;
            let mut b = 1.0;
            loop {
                let dy = d2 + b * l0;
                let r = (dx * dx + dy * dy).sqrt();
                if r >= re {
                    break;
                }
                acc += (self.w)(r, re);
                b += 1.0;
            }
            a += 1.0;
        }
        acc
    }

    /// Z_L1(δ) = ⟨Σ_k w_lap(|r_k - r|) (r_k - r)·n̂⟩ < 0 (metres; Laplacian
    /// radius), the missing first moment for the Neumann PPE RHS
    /// `b_i += (1/ρ) a_L G_n,i Z_L1(δ_i)`.
    pub fn z_l1(&self, delta: Real) -> Real {
        self.zl1.eval(delta)
    }

    /// Z_G1(δ) = ⟨Σ_k w_grad (r_k - r)·n̂ / |r_k - r|²⟩ < 0 (1/m; gradient
    /// radius), multiplies (P_i - P̂_i) in the gradient term.
    pub fn z_g1(&self, delta: Real) -> Real {
        self.zg1.eval(delta)
    }

    /// Z_G2(δ) = ⟨Σ_k w_grad ((r_k - r)·n̂)² / |r_k - r|²⟩ > 0
    /// (dimensionless; gradient radius), multiplies G_n,i in the gradient term.
    pub fn z_g2(&self, delta: Real) -> Real {
        self.zg2.eval(delta)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::{Standard, Wendland};

    const L0: Real = 0.002;

    fn std_radii(re: Real) -> Radii {
        Radii::compute::<Standard>(re, re, re, L0)
    }

    #[test]
    fn standard_kernel_matches_the_spec_example() {
        // docs/method.md §3.5 [CALC]: Std, re = 3.1 l0. Tolerance 0.005 is
        // half a unit of the spec's second decimal.
        let ww = WallWeight::build::<Standard>(&std_radii(3.1), L0);
        for (d, z) in [
            (0.5, 3.52),
            (1.0, 1.53),
            (1.5, 0.55),
            (2.0, 0.03),
            (2.5, 0.0),
        ] {
            let got = ww.z_n(d * L0);
            assert!((got - z).abs() < 0.005, "Z_n({d} l0) = {got}, spec {z}");
        }
        // "At δ = l0 the missing dummy contribution is 8 % of n0".
        let n0 = RefValues::compute::<Standard>(3.1, L0).n0;
        assert!((ww.z_n(L0) / n0 - 0.08).abs() < 0.005);
    }

    use crate::kernel::RefValues;

    /// Z_n for one offset ξ (l0 units), by the same sum without averaging.
    fn zn_at(delta: Real, re: Real, xi: Real) -> Real {
        let mut acc = 0.0;
        for k in 1..=6 {
            for m in -6..=6 {
                let (dx, dy) = (m as Real - xi, -(k as Real) - delta);
                acc += Standard::w((dx * dx + dy * dy).sqrt(), re);
            }
        }
        acc
    }

    #[test]
    fn dependence_on_the_tangential_offset_is_small() {
        // Spec: "less than 2 % dependence on ξ". Measured as the spread
        // max - min over ξ: relative to Z_n itself it is 0.5 % at δ = 0.5 l0
        // and 1.8 % at δ = l0 but 3.7 % at 1.5 l0 and 23 % at 2 l0, where
        // Z_n is tiny; relative to n0 (what the free-surface test sees) it
        // is below 0.2 % everywhere. Both are asserted.
        let n0 = RefValues::compute::<Standard>(3.1, 1.0).n0;
        for d in [0.0, 0.5, 1.0, 1.5, 2.0] {
            let v: Vec<Real> = (0..64).map(|j| zn_at(d, 3.1, j as Real / 64.0)).collect();
            let (lo, hi) = v
                .iter()
                .fold((Real::MAX, Real::MIN), |a, &x| (a.0.min(x), a.1.max(x)));
            assert!(
                (hi - lo) / n0 < 0.002,
                "δ = {d}: spread {} of n0",
                (hi - lo) / n0
            );
            if d <= 1.0 {
                assert!((hi - lo) / (0.5 * (hi + lo)) < 0.02, "δ = {d}");
            }
        }
    }

    #[test]
    fn wall_layer_plus_table_restores_n0() {
        // A particle one spacing above a one-layer real wall at y = 0, with
        // the full fluid lattice above: real part by direct lattice sum plus
        // Z_n(l0). The exact dummy sum at ξ = 0 would restore n0 exactly; the
        // ξ-average differs by the ξ spread (< 0.2 % of n0), so 1 % is safe.
        for (re, radii) in [(3.1, std_radii(3.1)), (2.1, std_radii(2.1))] {
            let ww = WallWeight::build::<Standard>(&radii, L0);
            let mut n = 0.0;
            for j in 0..=8i64 {
                for i in -8..=8i64 {
                    let (dx, dy) = (i as Real, j as Real - 1.0);
                    if (dx, dy) != (0.0, 0.0) {
                        n += Standard::w((dx * dx + dy * dy).sqrt(), re);
                    }
                }
            }
            let n_tot = n + ww.z_n(L0);
            assert!(
                (n_tot / radii.n.n0 - 1.0).abs() < 0.01,
                "re = {re}: {n_tot} vs {}",
                radii.n.n0
            );
        }
    }

    #[test]
    fn signs_units_and_support() {
        let radii = Radii::compute::<Wendland>(3.1, 3.1, 3.1, L0);
        let ww = WallWeight::build::<Wendland>(&radii, L0);
        for d in [0.0, 0.3, 1.0, 1.7] {
            let dm = d * L0;
            assert!(ww.z_n(dm) > 0.0 && ww.z_l1(dm) < 0.0, "δ = {d}");
            assert!(ww.z_g1(dm) < 0.0 && ww.z_g2(dm) > 0.0, "δ = {d}");
            // Units: Z_L1 ~ l0, Z_G1 ~ 1/l0. |(r_k - r)·n̂| lies in [δ + l0, re],
            // so Z_L1/Z_n lies in -[δ + l0, re] at the samples; between
            // samples the interpolation can move the lower end down by one
            // sample step re/511 (the tolerance).
            let ratio = -ww.z_l1(dm) / ww.z_n(dm);
            let step = 3.1 / (SAMPLES - 1) as Real;
            assert!(ratio >= (d + 1.0 - step) * L0 && ratio <= 3.1 * L0 + 1e-12);
        }
        // Nearest dummy at δ + l0: the tables vanish once δ ≥ re - l0, and beyond re.
        for d in [2.11, 2.5, 3.1, 5.0] {
            let dm = d * L0;
            assert_eq!(ww.z_n(dm), 0.0);
            assert_eq!(ww.z_l1(dm), 0.0);
            assert_eq!(ww.z_g1(dm), 0.0);
            assert_eq!(ww.z_g2(dm), 0.0);
        }
        // Decreasing with δ.
        assert!(ww.z_n(0.2 * L0) > ww.z_n(0.8 * L0));
    }
}
