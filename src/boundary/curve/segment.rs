//! One smooth piece of a boundary curve (docs/method.md §3.6): a straight
//! line, a circular arc or the WES power-law crest. Every piece is
//! parametrised by its own arc length s ∈ [0, length], fluid on the LEFT of
//! increasing s, normal n̂ = (-t_y, t_x) into the fluid, curvature
//! κ = -dθ/ds (> 0 where the curve turns toward the solid, a convex crest).

use std::f64::consts::{PI, TAU};

use super::CurveError;
use crate::math::{add, dot, norm, scale, sub, Real, Vec2};

/// Exponent of the WES downstream crest y/Hd = -0.5 (x/Hd)^1.85 (HDC 111-1,
/// `reference_data/ogee_wes_profile_notes.md` §2).
pub const WES_EXPONENT: Real = 1.85;
/// Coefficient of the WES downstream crest.
pub const WES_COEFF: Real = 0.5;

/// 8-point Gauss-Legendre nodes on [-1, 1] (positive half) and weights.
const GL_X: [Real; 4] = [
    0.183_434_642_495_649_8,
    0.525_532_409_916_329,
    0.796_666_477_413_626_7,
    0.960_289_856_497_536_3,
];
const GL_W: [Real; 4] = [
    0.362_683_783_378_362,
    0.313_706_645_877_887_3,
    0.222_381_034_453_374_5,
    0.101_228_536_290_376_3,
];

/// The WES downstream crest y = -0.5 Hd (x/Hd)^1.85 (y up, crest apex at the
/// origin), traversed in +x from `x0` to `x1` (0 <= x0 < x1), so the fluid
/// (above) is on the left. Arc length s(x) = ∫ sqrt(1 + y'^2) dx by
/// 8-point Gauss-Legendre on uniform panels; s -> x by Newton with a
/// bisection guard inside the panel found in the monotone table (1e-10
/// relative, docs/method.md §3.6).
#[derive(Clone, Debug)]
pub struct PowerLaw {
    hd: Real,
    x0: Real,
    x1: Real,
    /// Panel nodes x_i (uniform), their arc lengths s_i and points.
    xs: Vec<Real>,
    ss: Vec<Real>,
    pts: Vec<Vec2>,
    /// Upper bound of the distance between panel i's chord and the curve.
    sag: Vec<Real>,
}

impl PowerLaw {
    /// The crest piece from `x0` to `x1` for design head `hd` (all in metres).
    pub fn new(hd: Real, x0: Real, x1: Real) -> Result<Self, CurveError> {
        if !(hd > 0.0 && hd.is_finite() && x0 >= 0.0 && x1 > x0 && x1.is_finite()) {
            return Err(CurveError::InvalidSegment(format!(
                "power law needs hd > 0 and 0 <= x0 < x1, got hd = {hd}, x0 = {x0}, x1 = {x1}"
            )));
        }
        let n = (((x1 - x0) / hd) * 128.0).ceil().max(64.0) as usize;
        let dx = (x1 - x0) / n as Real;
        let mut pl = PowerLaw {
            hd,
            x0,
            x1,
            xs: (0..=n).map(|i| x0 + dx * i as Real).collect(),
            ss: vec![0.0; n + 1],
            pts: Vec::with_capacity(n + 1),
            sag: Vec::with_capacity(n),
        };
        pl.xs[n] = x1;
        for i in 0..n {
            pl.ss[i + 1] = pl.ss[i] + pl.integral(pl.xs[i], pl.xs[i + 1]);
        }
        pl.pts = pl.xs.iter().map(|&x| [x, pl.y(x)]).collect();
        for i in 0..n {
            let (a, b) = (pl.xs[i], pl.xs[i + 1]);
            // Chord-to-curve gap: (b-a)^2/8 max|y''| (|y''| falls with x),
            // or the whole drop on a panel that touches the singular apex.
            let s = if a > 0.0 {
                0.125 * (b - a) * (b - a) * pl.dy2(a).abs()
            } else {
                (pl.y(b) - pl.y(a)).abs()
            };
            pl.sag.push(s * 1.01 + 1e-15 * hd);
        }
        Ok(pl)
    }

    pub fn hd(&self) -> Real {
        self.hd
    }
    pub fn x0(&self) -> Real {
        self.x0
    }
    pub fn x1(&self) -> Real {
        self.x1
    }

    /// y(x) = -0.5 Hd (x/Hd)^1.85.
    pub fn y(&self, x: Real) -> Real {
        -WES_COEFF * self.hd * (x / self.hd).max(0.0).powf(WES_EXPONENT)
    }
    /// y'(x) = -0.925 (x/Hd)^0.85.
    pub fn dy(&self, x: Real) -> Real {
        -WES_COEFF * WES_EXPONENT * (x / self.hd).max(0.0).powf(WES_EXPONENT - 1.0)
    }
    /// y''(x) = -0.78625/Hd (x/Hd)^-0.15, singular (-inf) at the apex.
    pub fn dy2(&self, x: Real) -> Real {
        -WES_COEFF * WES_EXPONENT * (WES_EXPONENT - 1.0) / self.hd
            * (x / self.hd).max(0.0).powf(WES_EXPONENT - 2.0)
    }

    fn ds_dx(&self, x: Real) -> Real {
        let d = self.dy(x);
        (1.0 + d * d).sqrt()
    }

    fn integral(&self, a: Real, b: Real) -> Real {
        let (m, h) = (0.5 * (a + b), 0.5 * (b - a));
        let mut acc = 0.0;
        for k in 0..4 {
            acc += GL_W[k] * (self.ds_dx(m - h * GL_X[k]) + self.ds_dx(m + h * GL_X[k]));
        }
        acc * h
    }

    fn panel_of_x(&self, x: Real) -> usize {
        let n = self.xs.len() - 1;
        let t = (x - self.x0) / (self.x1 - self.x0) * n as Real;
        (t.floor().max(0.0) as usize).min(n - 1)
    }

    /// Arc length from x0 to x.
    pub fn s_of_x(&self, x: Real) -> Real {
        let x = x.clamp(self.x0, self.x1);
        let i = self.panel_of_x(x);
        self.ss[i] + self.integral(self.xs[i], x)
    }

    /// Inverse of [`PowerLaw::s_of_x`], to 1e-10 relative.
    pub fn x_of_s(&self, s: Real) -> Real {
        let len = self.length();
        let s = s.clamp(0.0, len);
        let i = match self.ss.partition_point(|&v| v <= s) {
            0 => 0,
            k => (k - 1).min(self.xs.len() - 2),
        };
        let (mut lo, mut hi) = (self.xs[i], self.xs[i + 1]);
        let frac = (s - self.ss[i]) / (self.ss[i + 1] - self.ss[i]);
        let mut x = lo + frac * (hi - lo);
        let tol = 1e-13 * len.max(self.hd);
        for _ in 0..100 {
            let f = self.s_of_x(x) - s;
            if f.abs() <= tol {
                break;
            }
            if f > 0.0 {
                hi = x;
            } else {
                lo = x;
            }
            let xn = x - f / self.ds_dx(x);
            x = if xn > lo && xn < hi {
                xn
            } else {
                0.5 * (lo + hi)
            };
        }
        x
    }

    pub fn length(&self) -> Real {
        self.ss[self.ss.len() - 1]
    }

    /// Closest point: chord distances of the panels prune, then a
    /// safeguarded Newton on g(x) = (x - px) + (y - py) y' in each
    /// candidate panel. Returns (x, unsigned distance).
    fn closest_x(&self, p: Vec2) -> (Real, Real) {
        let n = self.xs.len() - 1;
        let chord: Vec<Real> = (0..n)
            .map(|i| seg_dist(p, self.pts[i], self.pts[i + 1]))
            .collect();
        let best_chord = chord.iter().cloned().fold(Real::INFINITY, Real::min);
        let (mut bx, mut bd) = (self.x0, Real::INFINITY);
        for (i, (c, sag)) in chord.iter().zip(&self.sag).enumerate() {
            if c - sag > best_chord {
                continue;
            }
            let (x, d) = self.closest_in_panel(p, self.xs[i], self.xs[i + 1]);
            if d < bd {
                (bx, bd) = (x, d);
            }
        }
        (bx, bd)
    }

    fn closest_in_panel(&self, p: Vec2, a: Real, b: Real) -> (Real, Real) {
        let g = |x: Real| (x - p[0]) + (self.y(x) - p[1]) * self.dy(x);
        let dist = |x: Real| norm(sub([x, self.y(x)], p));
        let (ga, gb) = (g(a), g(b));
        let mut cands = vec![a, b];
        if ga < 0.0 && gb > 0.0 {
            let (mut lo, mut hi) = (a, b);
            let mut x = 0.5 * (a + b);
            for _ in 0..200 {
                let gx = g(x);
                if gx > 0.0 {
                    hi = x;
                } else {
                    lo = x;
                }
                if hi - lo <= 1e-14 * self.hd || gx == 0.0 {
                    break;
                }
                let d = self.dy(x);
                let gp = 1.0 + d * d + (self.y(x) - p[1]) * self.dy2(x);
                let xn = x - gx / gp;
                x = if gp.is_finite() && gp > 0.0 && xn > lo && xn < hi {
                    xn
                } else {
                    0.5 * (lo + hi)
                };
            }
            cands.push(x);
        }
        cands
            .into_iter()
            .map(|x| (x, dist(x)))
            .fold(
                (a, Real::INFINITY),
                |acc, c| if c.1 < acc.1 { c } else { acc },
            )
    }
}

/// Distance from p to the segment [a, b].
pub(crate) fn seg_dist(p: Vec2, a: Vec2, b: Vec2) -> Real {
    let ab = sub(b, a);
    let l2 = dot(ab, ab);
    let t = if l2 > 0.0 {
        (dot(sub(p, a), ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    norm(sub(p, add(a, scale(ab, t))))
}

/// Where a segment's closest point lies.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum At {
    Interior,
    Start,
    End,
}

/// Foot of the perpendicular on one segment: local s, point, unsigned
/// distance and whether it was clamped to an end.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SegFoot {
    pub s: Real,
    pub point: Vec2,
    pub dist: Real,
    pub at: At,
}

/// One smooth piece of a composite boundary curve (docs/method.md §3.6).
#[derive(Clone, Debug)]
pub enum Segment {
    /// Straight line from `a` to `b`.
    Line { a: Vec2, b: Vec2 },
    /// Circular arc c + R (cos θ, sin θ), θ running linearly from `theta0`
    /// to `theta1` (radians). theta1 < theta0 is clockwise: the curve turns
    /// right, toward the solid, κ = +1/R (convex); theta1 > theta0 is
    /// counter-clockwise, κ = -1/R (concave).
    Arc {
        centre: Vec2,
        radius: Real,
        theta0: Real,
        theta1: Real,
    },
    /// The WES crest y = -0.5 Hd (x/Hd)^1.85, traversed in +x.
    PowerLaw(PowerLaw),
}

impl Segment {
    pub(crate) fn validate(&self) -> Result<(), CurveError> {
        let bad = |m: String| Err(CurveError::InvalidSegment(m));
        match *self {
            Segment::Line { a, b } => {
                if !(a.iter().chain(&b).all(|v| v.is_finite()) && norm(sub(b, a)) > 0.0) {
                    return bad(format!(
                        "line needs two distinct finite points: {a:?} {b:?}"
                    ));
                }
            }
            Segment::Arc {
                centre,
                radius,
                theta0,
                theta1,
            } => {
                let d = (theta1 - theta0).abs();
                if !(radius > 0.0
                    && radius.is_finite()
                    && centre.iter().all(|v| v.is_finite())
                    && d > 0.0
                    && d <= TAU + 1e-12)
                {
                    return bad(format!(
                        "arc needs radius > 0 and 0 < |theta1 - theta0| <= 2 pi: R = {radius}, {theta0} -> {theta1}"
                    ));
                }
            }
            Segment::PowerLaw(_) => {}
        }
        Ok(())
    }

    /// Arc length of the piece.
    pub fn length(&self) -> Real {
        match self {
            Segment::Line { a, b } => norm(sub(*b, *a)),
            Segment::Arc {
                radius,
                theta0,
                theta1,
                ..
            } => radius * (theta1 - theta0).abs(),
            Segment::PowerLaw(p) => p.length(),
        }
    }

    fn arc_sign(theta0: Real, theta1: Real) -> Real {
        if theta1 >= theta0 {
            1.0
        } else {
            -1.0
        }
    }

    /// Point at local arc length s.
    pub fn point(&self, s: Real) -> Vec2 {
        match self {
            Segment::Line { a, b } => {
                let l = norm(sub(*b, *a));
                add(*a, scale(sub(*b, *a), s / l))
            }
            &Segment::Arc {
                centre,
                radius,
                theta0,
                theta1,
            } => {
                let th = theta0 + Self::arc_sign(theta0, theta1) * s / radius;
                add(centre, [radius * th.cos(), radius * th.sin()])
            }
            Segment::PowerLaw(p) => {
                let x = p.x_of_s(s);
                [x, p.y(x)]
            }
        }
    }

    /// Unit tangent at local arc length s.
    pub fn tangent(&self, s: Real) -> Vec2 {
        match self {
            Segment::Line { a, b } => scale(sub(*b, *a), 1.0 / norm(sub(*b, *a))),
            &Segment::Arc {
                radius,
                theta0,
                theta1,
                ..
            } => {
                let sg = Self::arc_sign(theta0, theta1);
                let th = theta0 + sg * s / radius;
                [-sg * th.sin(), sg * th.cos()]
            }
            Segment::PowerLaw(p) => {
                let d = p.dy(p.x_of_s(s));
                let h = (1.0 + d * d).sqrt();
                [1.0 / h, d / h]
            }
        }
    }

    /// Exact signed curvature κ = -dθ/ds at local s (+inf at the apex of a
    /// power law that starts at x = 0).
    pub fn curvature(&self, s: Real) -> Real {
        match self {
            Segment::Line { .. } => 0.0,
            &Segment::Arc {
                radius,
                theta0,
                theta1,
                ..
            } => -Self::arc_sign(theta0, theta1) / radius,
            Segment::PowerLaw(p) => {
                let x = p.x_of_s(s);
                let d = p.dy(x);
                -p.dy2(x) / (1.0 + d * d).powf(1.5)
            }
        }
    }

    /// Tangent angle change θ(s) - θ(0) (continuous, radians).
    pub(crate) fn turning(&self, s: Real) -> Real {
        match self {
            Segment::Line { .. } => 0.0,
            &Segment::Arc {
                radius,
                theta0,
                theta1,
                ..
            } => Self::arc_sign(theta0, theta1) * s / radius,
            Segment::PowerLaw(p) => p.dy(p.x_of_s(s)).atan() - p.dy(p.x0).atan(),
        }
    }

    /// Total |turning| of the piece (bounds the length of its offsets).
    pub(crate) fn total_turn(&self) -> Real {
        self.turning(self.length()).abs()
    }

    /// Axis-aligned box containing the piece (a superset for arcs).
    pub(crate) fn bbox(&self) -> (Vec2, Vec2) {
        let (a, b) = (self.point(0.0), self.point(self.length()));
        match self {
            &Segment::Arc { centre, radius, .. } => (
                [centre[0] - radius, centre[1] - radius],
                [centre[0] + radius, centre[1] + radius],
            ),
            _ => (
                [a[0].min(b[0]), a[1].min(b[1])],
                [a[0].max(b[0]), a[1].max(b[1])],
            ),
        }
    }

    /// Closest point of the piece to p.
    pub(crate) fn closest(&self, p: Vec2) -> SegFoot {
        let len = self.length();
        let at_of = |s: Real| {
            if s <= 0.0 {
                At::Start
            } else if s >= len {
                At::End
            } else {
                At::Interior
            }
        };
        match self {
            &Segment::Line { a, b } => {
                let ab = sub(b, a);
                let s = (dot(sub(p, a), ab) / len).clamp(0.0, len);
                let q = add(a, scale(ab, s / len));
                SegFoot {
                    s,
                    point: q,
                    dist: norm(sub(p, q)),
                    at: at_of(s),
                }
            }
            &Segment::Arc {
                centre,
                radius,
                theta0,
                theta1,
            } => {
                let sg = Self::arc_sign(theta0, theta1);
                let span = (theta1 - theta0).abs();
                let v = sub(p, centre);
                let r = norm(v);
                let t = if r > 0.0 {
                    ((v[1].atan2(v[0]) - theta0) * sg).rem_euclid(TAU)
                } else {
                    PI.max(span) + 1.0 // the centre: both ends are as close
                };
                if t <= span {
                    let s = radius * t;
                    let q = self.point(s);
                    SegFoot {
                        s,
                        point: q,
                        dist: (r - radius).abs(),
                        at: at_of(s),
                    }
                } else {
                    let (qa, qb) = (self.point(0.0), self.point(len));
                    let (da, db) = (norm(sub(p, qa)), norm(sub(p, qb)));
                    if da <= db {
                        SegFoot {
                            s: 0.0,
                            point: qa,
                            dist: da,
                            at: At::Start,
                        }
                    } else {
                        SegFoot {
                            s: len,
                            point: qb,
                            dist: db,
                            at: At::End,
                        }
                    }
                }
            }
            Segment::PowerLaw(pl) => {
                let (x, d) = pl.closest_x(p);
                let s = if x <= pl.x0 {
                    0.0
                } else if x >= pl.x1 {
                    len
                } else {
                    pl.s_of_x(x)
                };
                SegFoot {
                    s,
                    point: [x, pl.y(x)],
                    dist: d,
                    at: at_of(s),
                }
            }
        }
    }
}
