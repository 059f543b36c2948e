//! Weight functions w(r) and the reference values n0, lambda (docs/method.md §1).
//!
//! Every MPS operator uses w only through ratios with n0 computed from the
//! same kernel, so each kernel's normalisation constant is set to 1
//! (docs/method.md §1.1, "This does not matter in MPS").
//! Kernels are zero-sized types with associated functions: the solver is
//! generic over `K: Kernel` and the compiler inlines `K::w` in every loop.

use crate::math::Real;

/// A weight function with compact support `re` (w = 0 for r >= re).
pub trait Kernel: Copy + Send + Sync + 'static {
    /// Name used in configuration files and reports.
    const NAME: &'static str;
    /// w(r) for 0 < r; zero for r >= re.
    fn w(r: Real, re: Real) -> Real;
    /// dw/dr for 0 < r; zero for r >= re (the higher-order source HS,
    /// docs/method.md §2.4.1).
    fn dw(r: Real, re: Real) -> Real;
    /// d²w/dr² for 0 < r; zero for r >= re (the higher-order Laplacian HL).
    fn d2w(r: Real, re: Real) -> Real;
    /// The radial weight of the higher-order Laplacian of Khayyer & Gotoh
    /// (2010) in 2-D, F(r) = d²w/dr² - (1/r) dw/dr (docs/method.md §2.4.1).
    #[inline(always)]
    fn hl(r: Real, re: Real) -> Real {
        Self::d2w(r, re) - Self::dw(r, re) / r
    }
}

/// Standard MPS kernel w = re/r - 1 (Koshizuka & Oka 1996). Singular at r = 0,
/// which gives the short-range repulsion of classic MPS.
#[derive(Clone, Copy, Debug, Default)]
pub struct Standard;

impl Kernel for Standard {
    const NAME: &'static str = "standard";
    #[inline(always)]
    fn w(r: Real, re: Real) -> Real {
        if r >= re || r <= 0.0 {
            0.0
        } else {
            re / r - 1.0
        }
    }
    #[inline(always)]
    fn dw(r: Real, re: Real) -> Real {
        if r >= re || r <= 0.0 {
            0.0
        } else {
            -re / (r * r)
        }
    }
    #[inline(always)]
    fn d2w(r: Real, re: Real) -> Real {
        if r >= re || r <= 0.0 {
            0.0
        } else {
            2.0 * re / (r * r * r)
        }
    }
}

/// The seed's modified Wendland kernel (seed Eq. 3), C (1 + 4 r/re)(1 - r/re)^4,
/// with C = 1 (the constant cancels, docs/method.md §1.1). re is read as the
/// support radius, so w(re) = 0.
#[derive(Clone, Copy, Debug, Default)]
pub struct Wendland;

impl Kernel for Wendland {
    const NAME: &'static str = "wendland";
    #[inline(always)]
    fn w(r: Real, re: Real) -> Real {
        if r >= re {
            return 0.0;
        }
        // r * (1/re), not r / re: 1/re is the same for a whole loop over
        // neighbours, so the compiler hoists it and each pair costs a
        // multiplication instead of a division.
        let q = r * (1.0 / re);
        let a = 1.0 - q;
        (1.0 + 4.0 * q) * a * a * a * a
    }
    /// dw/dr = -20 q (1 - q)^3 / re.
    #[inline(always)]
    fn dw(r: Real, re: Real) -> Real {
        if r >= re {
            return 0.0;
        }
        let q = r * (1.0 / re);
        let a = 1.0 - q;
        -20.0 * q * a * a * a / re
    }
    /// d²w/dr² = -20 (1 - q)^2 (1 - 4q) / re^2.
    #[inline(always)]
    fn d2w(r: Real, re: Real) -> Real {
        if r >= re {
            return 0.0;
        }
        let q = r * (1.0 / re);
        let a = 1.0 - q;
        -20.0 * a * a * (1.0 - 4.0 * q) / (re * re)
    }
}

/// Monaghan's cubic B-spline with h = re/2 and sigma = 1.
#[derive(Clone, Copy, Debug, Default)]
pub struct CubicSpline;

impl Kernel for CubicSpline {
    const NAME: &'static str = "bspline";
    #[inline(always)]
    fn w(r: Real, re: Real) -> Real {
        let q = r * (2.0 / re);
        if q >= 2.0 {
            0.0
        } else if q >= 1.0 {
            let a = 2.0 - q;
            0.25 * a * a * a
        } else {
            1.0 - 1.5 * q * q + 0.75 * q * q * q
        }
    }
    #[inline(always)]
    fn dw(r: Real, re: Real) -> Real {
        let q = r * (2.0 / re);
        let dq = 2.0 / re;
        if q >= 2.0 {
            0.0
        } else if q >= 1.0 {
            let a = 2.0 - q;
            -0.75 * a * a * dq
        } else {
            (-3.0 * q + 2.25 * q * q) * dq
        }
    }
    #[inline(always)]
    fn d2w(r: Real, re: Real) -> Real {
        let q = r * (2.0 / re);
        let dq = 2.0 / re;
        if q >= 2.0 {
            0.0
        } else if q >= 1.0 {
            1.5 * (2.0 - q) * dq * dq
        } else {
            (-3.0 + 4.5 * q) * dq * dq
        }
    }
}

/// The kernel (1 - r/re)^3 of the weakly compressible MPS of Shakibaeinia &
/// Jin (2010), as their group's codes label it (docs/method.md §1.1, §5.1;
/// that the paper prints this form is UNVERIFIED); PolyMPS weight type 3.
/// Finite at r = 0, like the Wendland kernel.
#[derive(Clone, Copy, Debug, Default)]
pub struct Poly3;

impl Kernel for Poly3 {
    const NAME: &'static str = "poly3";
    #[inline(always)]
    fn w(r: Real, re: Real) -> Real {
        if r >= re {
            return 0.0;
        }
        let a = 1.0 - r * (1.0 / re);
        a * a * a
    }
    /// dw/dr = -3 (1 - q)^2 / re.
    #[inline(always)]
    fn dw(r: Real, re: Real) -> Real {
        if r >= re {
            return 0.0;
        }
        let a = 1.0 - r * (1.0 / re);
        -3.0 * a * a / re
    }
    /// d²w/dr² = 6 (1 - q) / re^2.
    #[inline(always)]
    fn d2w(r: Real, re: Real) -> Real {
        if r >= re {
            return 0.0;
        }
        6.0 * (1.0 - r * (1.0 / re)) / (re * re)
    }
}

/// Reference values of one radius on the ideal square lattice (docs/method.md §1.4).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RefValues {
    /// Effective radius re in metres.
    pub re: Real,
    /// n0: number density of an interior lattice particle, sum of w over its neighbours.
    pub n0: Real,
    /// lambda (m^2): the discrete second moment sum(r^2 w) / sum(w), used by the Laplacian.
    pub lambda: Real,
    /// N0: number of lattice neighbours within re.
    pub count: usize,
    /// a_HL = 2d / sum(r^2 F(r)) (dimensionless; F = the kernel's
    /// [`Kernel::hl`]): the normalisation that makes the higher-order
    /// Laplacian exact for a quadratic field on the lattice, the analogue of
    /// lambda (docs/method.md §2.4.1; the paper's 1/n0 is not).
    pub a_hl: Real,
}

impl RefValues {
    /// Lattice sums of §1.4 for kernel `K`, radius `re_over_l0` (in units of l0),
    /// spacing `l0`. The sum is done with l0 = 1 and lambda scaled by l0^2
    /// afterwards, which avoids round-off.
    pub fn compute<K: Kernel>(re_over_l0: Real, l0: Real) -> Self {
        let m = re_over_l0.ceil() as i64 + 1;
        let (mut n0, mut m2, mut mhl, mut count) = (0.0, 0.0, 0.0, 0usize);
        for ix in -m..=m {
            for iy in -m..=m {
                if ix == 0 && iy == 0 {
                    continue;
                }
                let r2 = (ix * ix + iy * iy) as Real;
                let r = r2.sqrt();
                if r < re_over_l0 {
                    let w = K::w(r, re_over_l0);
                    n0 += w;
                    m2 += r2 * w;
                    mhl += r2 * K::hl(r, re_over_l0);
                    count += 1;
                }
            }
        }
        RefValues {
            re: re_over_l0 * l0,
            n0,
            lambda: m2 / n0 * l0 * l0,
            count,
            a_hl: 2.0 * 2.0 / mhl,
        }
    }
}

/// Reference values of every radius in use (number density, gradient, Laplacian).
/// The Laplacian radius also serves the viscosity and the divergence (§1.2 DEFAULT).
#[derive(Clone, Copy, Debug)]
pub struct Radii {
    pub n: RefValues,
    pub grad: RefValues,
    pub lap: RefValues,
}

impl Radii {
    pub fn compute<K: Kernel>(re_n: Real, re_grad: Real, re_lap: Real, l0: Real) -> Self {
        Radii {
            n: RefValues::compute::<K>(re_n, l0),
            grad: RefValues::compute::<K>(re_grad, l0),
            lap: RefValues::compute::<K>(re_lap, l0),
        }
    }

    /// re_max = max(re_X): the cell size of the neighbour search.
    pub fn re_max(&self) -> Real {
        self.n.re.max(self.grad.re).max(self.lap.re)
    }
}
