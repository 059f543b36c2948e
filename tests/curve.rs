//! Parametric boundary curves (docs/method.md §3.5-3.7): the WES ogee against
//! `reference_data/wes_ogee_crest_profile.csv`, segment geometry, signed
//! distance against brute force, the φ grid cache and offset layers.

use std::f64::consts::PI;

use mpsbench::boundary::curve::{
    CrestKind, Curve, LayerPoint, OgeeGeometry, PhiGrid, PowerLaw, Segment,
};
use mpsbench::math::{dot, norm, sub, Real, Vec2};
use proptest::prelude::*;

const CSV: &str = include_str!("../reference_data/wes_ogee_crest_profile.csv");

/// The ogee with Hd = 1 (lengths in Hd), P = 4 Hd, 60° face.
fn ogee(crest: CrestKind) -> (OgeeGeometry, Curve) {
    let g = OgeeGeometry {
        hd: 1.0,
        p: 4.0,
        face_angle_deg: 60.0,
        crest,
        x_start: -7.0,
        x_end: 9.0,
    };
    (g, g.curve().expect("valid ogee"))
}

fn csv_rows() -> Vec<(String, Real, Real)> {
    let mut rd = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .from_reader(CSV.as_bytes());
    rd.records()
        .map(|r| {
            let r = r.expect("csv row");
            (
                r[0].to_string(),
                r[1].trim().parse().expect("x"),
                r[2].trim().parse().expect("y"),
            )
        })
        .collect()
}

#[test]
fn crest_matches_the_reference_profile() {
    // The CSV is computed from the same defining equations and rounded to 5
    // decimals: each coordinate is off by <= 0.5e-5 Hd, so the point is off
    // the true curve by <= 0.5e-5 sqrt(2) Hd; the brief adds 1e-5 Hd for the
    // rounded centres of the notes. y in the CSV is DOWN: flip it.
    let tol = 1e-5 + 0.5e-5 * 2f64.sqrt();
    let (_, c3) = ogee(CrestKind::ThreeArc);
    let (_, c2) = ogee(CrestKind::TwoArc);
    let rows = csv_rows();
    assert_eq!(rows.len(), 130, "the notes say 130 points");
    let mut checked = 0;
    for (seg, x, y) in rows {
        let p = [x, -y];
        let curves: Vec<&Curve> = if seg.starts_with("up3_") {
            vec![&c3]
        } else if seg.starts_with("up2_") {
            vec![&c2]
        } else {
            vec![&c3, &c2] // the downstream power law is shared
        };
        for c in curves {
            let d = c.phi(p);
            assert!(d.abs() <= tol, "{seg} ({x}, {y}): phi = {d:e}");
            checked += 1;
        }
    }
    assert_eq!(checked, 130 + 43);
}

#[test]
fn tangent_point_and_toe() {
    // Notes §2: (2.0917, 1.9583) Hd (y down); the brief's 7-digit values
    // (2.091668, -1.958311) are rounded to 1e-6, hence the tolerance.
    let (g, c) = ogee(CrestKind::ThreeArc);
    let t = g.tangent_point();
    assert!(
        (t[0] - 2.091668).abs() < 1e-6 && (t[1] + 1.958311).abs() < 1e-6,
        "{t:?}"
    );
    // docs/method.md §9 gives the toe to 4 decimals: 3.2704 Hd.
    assert!((g.toe()[0] - 3.2704).abs() < 0.5e-4 && g.toe()[1] == -4.0);
    assert!(c.phi(t).abs() < 1e-12);
    // Face slope at the tangent point: tangent of the curve there is -60°.
    let s = c.closest(t).s;
    let th = c.tangent(s + 1e-9)[1].atan2(c.tangent(s + 1e-9)[0]);
    assert!((th + PI / 3.0).abs() < 1e-6);
}

#[test]
fn invalid_geometry_is_an_error() {
    let ok = OgeeGeometry::default();
    assert!(ok.curve().is_ok());
    for bad in [
        OgeeGeometry { hd: 0.0, ..ok },
        OgeeGeometry { hd: -1.0, ..ok },
        OgeeGeometry {
            p: 1.9 * ok.hd,
            ..ok
        }, // above the 1.958 Hd tangent depth
        OgeeGeometry {
            face_angle_deg: 90.0,
            ..ok
        },
        OgeeGeometry {
            face_angle_deg: 0.0,
            ..ok
        },
        OgeeGeometry { x_start: 0.0, ..ok },
        OgeeGeometry {
            x_end: 3.0 * ok.hd,
            ..ok
        },
    ] {
        assert!(bad.curve().is_err(), "{bad:?}");
    }
}

#[test]
fn joints_tangents_normals_and_curvature() {
    for crest in [CrestKind::ThreeArc, CrestKind::TwoArc] {
        let (g, c) = ogee(crest);
        let joints = c.joints();
        // Floor/face corner and toe turn left (toward the fluid) by 90° and
        // 60°; the 2-arc crest adds the 27.8° right turn at the face top.
        let turns: Vec<Real> = joints.iter().map(|j| j.turn.to_degrees()).collect();
        let want: Vec<Real> = match crest {
            CrestKind::ThreeArc => vec![90.0, 60.0],
            CrestKind::TwoArc => vec![90.0, -27.75, 60.0],
        };
        assert_eq!(turns.len(), want.len(), "{crest:?}: {turns:?}");
        for (t, w) in turns.iter().zip(&want) {
            // The kink is 27.748°; the notes print 27.8 and §3.6 27.7, i.e.
            // one decimal of 27.75: 0.05° is half that decimal.
            assert!((t - w).abs() < 0.05, "{crest:?}: {turns:?}");
        }
        let toe = joints.last().unwrap();
        assert!(norm(sub(toe.point, g.toe())) < 1e-12 && toe.turn > 0.0);
        // C1 joints: tangents agree to round-off (centres from tangency).
        let mut s = 0.0;
        for w in c.segments().windows(2) {
            s += w[0].length();
            let (ta, tb) = (w[0].tangent(w[0].length()), w[1].tangent(0.0));
            assert!((norm(ta) - 1.0).abs() < 1e-14 && (norm(tb) - 1.0).abs() < 1e-14);
            if !joints.iter().any(|j| (j.s - s).abs() < 1e-12) {
                assert!(norm(sub(ta, tb)) < 1e-12, "C1 joint at s = {s}");
            }
        }
        // Normals point into the fluid; unit tangents everywhere.
        for k in 0..400 {
            let s = c.length() * (k as Real + 0.5) / 400.0;
            let (p, n) = (c.point(s), c.normal(s));
            assert!((norm(c.tangent(s)) - 1.0).abs() < 1e-12);
            assert!(
                c.phi([p[0] + 1e-3 * n[0], p[1] + 1e-3 * n[1]]) > 0.0,
                "s = {s}"
            );
        }
        assert!(c.normal(1.0)[1] > 0.999, "upstream floor normal is +y");
        // Crest arcs and the power law are convex (κ > 0).
        for seg in c.segments() {
            match seg {
                Segment::Arc { radius, .. } => {
                    assert!((seg.curvature(0.5 * seg.length()) - 1.0 / radius).abs() < 1e-12)
                }
                Segment::PowerLaw(_) => {
                    for f in [1e-6, 0.1, 0.5, 0.99] {
                        assert!(seg.curvature(f * seg.length()) > 0.0);
                    }
                }
                Segment::Line { .. } => assert_eq!(seg.curvature(0.0), 0.0),
            }
        }
        // Chord-averaged curvature: finite and positive across the apex.
        let apex = c.closest([0.0, 0.0]).s;
        let k = c.curvature_avg(apex, 0.05);
        assert!(k.is_finite() && k > 0.0 && k < 20.0, "{k}");
        // Across the toe corner it is -turn/h (a left turn, concave).
        let h = 0.01;
        assert!((c.curvature_avg(toe.s, h) + toe.turn / h).abs() < 1e-9);
    }
}

#[test]
fn arc_lengths() {
    let line = Segment::Line {
        a: [1.0, 2.0],
        b: [4.0, 6.0],
    };
    assert_eq!(line.length(), 5.0);
    let arc = Segment::Arc {
        centre: [0.0, 0.0],
        radius: 2.0,
        theta0: 1.0,
        theta1: -0.5,
    };
    assert!((arc.length() - 3.0).abs() < 1e-15);
    assert!(
        arc.curvature(0.1) > 0.0,
        "clockwise arc turns toward the solid"
    );
    // Power law against a fine polyline. Chord error per piece is
    // κ² h³/24, summed O(κ² h² L) ~ 1e-12 with h = 1e-5 Hd; the apex
    // singularity of κ is integrable (κ² ~ x^-0.3). Tolerance 1e-9 relative.
    let pl = PowerLaw::new(1.0, 0.0, 2.091668).unwrap();
    let n = 200_000;
    let mut poly = 0.0;
    for i in 0..n {
        let (a, b) = (
            2.091668 * i as Real / n as Real,
            2.091668 * (i + 1) as Real / n as Real,
        );
        poly += norm(sub([b, pl.y(b)], [a, pl.y(a)]));
    }
    assert!(
        (pl.length() - poly).abs() < 1e-9 * poly,
        "{} vs {poly}",
        pl.length()
    );
    // Inversion s -> x to 1e-10 relative.
    for f in [0.0, 1e-7, 0.01, 0.3, 0.777, 1.0] {
        let s = f * pl.length();
        assert!((pl.s_of_x(pl.x_of_s(s)) - s).abs() < 1e-10 * pl.length());
    }
    // point(s) moves by |ds| per step: a unit-speed parametrisation.
    let seg = Segment::PowerLaw(pl);
    let ds = 1e-4;
    for f in [0.0, 0.2, 0.9] {
        let s = f * seg.length();
        let d = norm(sub(seg.point(s + ds), seg.point(s)));
        assert!((d - ds).abs() < 1e-9, "{d}");
    }
}

/// Dense polyline of the curve, extended 30 units along the end lines, and
/// a closed "solid" polygon for the sign (the region below the curve).
fn brute(c: &Curve, ds: Real) -> (Vec<Vec2>, Vec<Vec2>) {
    // Per segment, so that every vertex (corner) is a polyline node.
    let mut pts: Vec<Vec2> = vec![c.point(-30.0)];
    for seg in c.segments() {
        let n = (seg.length() / ds).ceil() as usize;
        pts.extend((0..=n).map(|i| seg.point(seg.length() * i as Real / n as Real)));
    }
    pts.push(c.point(c.length() + 30.0));
    let mut poly = pts.clone();
    let (first, last) = (pts[0], pts[pts.len() - 1]);
    poly.push([last[0], -100.0]);
    poly.push([first[0], -100.0]);
    (pts, poly)
}

fn seg_dist(p: Vec2, a: Vec2, b: Vec2) -> Real {
    let ab = sub(b, a);
    let t = (dot(sub(p, a), ab) / dot(ab, ab)).clamp(0.0, 1.0);
    norm(sub(p, [a[0] + t * ab[0], a[1] + t * ab[1]]))
}

fn inside(poly: &[Vec2], p: Vec2) -> bool {
    let mut c = false;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        if (a[1] > p[1]) != (b[1] > p[1])
            && p[0] < a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0])
        {
            c = !c;
        }
    }
    c
}

fn brute_phi(line: &[Vec2], poly: &[Vec2], p: Vec2) -> Real {
    let d = line
        .windows(2)
        .map(|w| seg_dist(p, w[0], w[1]))
        .fold(Real::INFINITY, Real::min);
    if inside(poly, p) {
        -d
    } else {
        d
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]
    /// φ against brute force over a polyline with ds = 2e-4 Hd. Sagitta
    /// error ≤ ds²/(8 R3) = 1.3e-7 Hd on the tightest arc (R3 = 0.04 Hd), and
    /// ≤ the chord drop 0.5 ds^1.85 ≈ 7e-8 Hd at the apex: tolerance 1e-6 Hd.
    #[test]
    fn phi_matches_brute_force(
        which in 0usize..2,
        x in -10.0f64..12.0, y in -5.0f64..1.0,
        corner in 0usize..6, ox in -0.3f64..0.3, oy in -0.3f64..0.3, near in proptest::bool::ANY,
    ) {
        let crest = if which == 0 { CrestKind::ThreeArc } else { CrestKind::TwoArc };
        let (_, c) = ogee(crest);
        let (line, poly) = brute(&c, 2e-4);
        // Half of the cases sit near a segment joint (corners included).
        let p = if near {
            let ends: Vec<Real> = c.segments().iter().scan(0.0, |s, g| { *s += g.length(); Some(*s) }).collect();
            let q = c.point(ends[corner % (ends.len() - 1)]);
            [q[0] + ox, q[1] + oy]
        } else {
            [x, y]
        };
        let (exact, b) = (c.phi(p), brute_phi(&line, &poly, p));
        prop_assert!((exact - b).abs() < 1e-6, "p = {:?}: {} vs {}", p, exact, b);
        let f = c.closest(p);
        prop_assert!((norm(f.normal) - 1.0).abs() < 1e-9);
        // The foot is where the distance is measured from, and the normal
        // points from it toward the fluid side of p.
        prop_assert!((norm(sub(p, f.point)) - f.distance.abs()).abs() < 1e-9);
        if f.distance.abs() > 1e-9 {
            let along = dot(sub(p, f.point), f.normal) / f.distance;
            prop_assert!((along - 1.0).abs() < 1e-6, "normal not along p - foot: {}", along);
        }
    }
}

#[test]
fn beyond_the_ends_the_floor_lines_extend() {
    let (_, c) = ogee(CrestKind::ThreeArc);
    assert!((c.phi([-20.0, -3.7]) - 0.3).abs() < 1e-12);
    assert!((c.phi([25.0, -4.5]) + 0.5).abs() < 1e-12);
    let f = c.closest([-20.0, -3.7]);
    assert!(
        (f.s + 13.0).abs() < 1e-12,
        "s < 0 on the extension: {}",
        f.s
    );
}

#[test]
fn phi_grid_is_exact_to_its_interpolation_error() {
    let l0 = 0.05; // Hd/l0 = 20
    let h = l0 / 4.0;
    let (_, c) = ogee(CrestKind::ThreeArc);
    let grid = PhiGrid::new(&c, [-7.5, -4.6], [9.5, 0.6], h).unwrap();
    let joints: Vec<Vec2> = c.segments().iter().map(|s| s.point(0.0)).collect();
    // Arc-length range of R1 (R = 0.5 Hd, the only arc wider than the cells).
    let mut r1 = (0.0, 0.0);
    let mut s0 = 0.0;
    for seg in c.segments() {
        if matches!(seg, Segment::Arc { radius, .. } if *radius == 0.5) {
            r1 = (s0, s0 + seg.length());
        }
        s0 += seg.length();
    }
    let mut rng = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        (rng >> 11) as Real / (1u64 << 53) as Real
    };
    let (mut n_line, mut n_arc) = (0, 0);
    for _ in 0..20_000 {
        let p = [-7.5 + 17.0 * next(), -4.6 + 5.2 * next()];
        let (g, e) = (grid.phi(p), c.phi(p));
        // Everywhere: a convex combination of nodes within sqrt(2) h of p,
        // φ 1-Lipschitz.
        assert!((g - e).abs() <= 2f64.sqrt() * h, "{p:?}");
        if e.abs() > 2.0 * l0 {
            continue;
        }
        let f = c.closest(p);
        let far_from_joints = joints.iter().all(|j| norm(sub(p, *j)) > 6.0 * l0);
        let k = c.curvature(f.s);
        if k == 0.0 && far_from_joints && f.s > 0.0 && f.s < c.length() {
            // Next to a straight wall, away from corners, φ is linear in all
            // four nodes: bilinear interpolation is exact up to round-off.
            assert!((g - e).abs() < 1e-12, "{p:?}: {g} vs {e}");
            n_line += 1;
        } else if f.s > r1.0 + 4.0 * h && f.s < r1.1 - 4.0 * h {
            // Beside R1 with all four nodes' feet on R1 (they are within
            // sqrt(2) h of p): |Hessian| ≤ 1/(R - |φ| - 2h) and the bilinear
            // error ≤ h²/8 (|φxx| + |φyy|) + h²/4 |φxy| ≤ h²/2 |Hessian|.
            let bound = h * h / 2.0 / (0.5 - e.abs() - 2.0 * h);
            assert!((g - e).abs() <= bound, "{p:?}: {} > {bound}", (g - e).abs());
            n_arc += 1;
        }
    }
    assert!(n_line > 100 && n_arc > 3, "{n_line} {n_arc}");
    // Outside the box: the exact curve.
    assert_eq!(grid.phi([-30.0, -3.0]), c.phi([-30.0, -3.0]));
}

/// The offset-layer checks of the brief: consecutive spacing within
/// [0.7, 1.3] spacing (the resampling aims at exactly `spacing` of the
/// offset's arc length; 0.7 admits the chord across a trimmed 90° corner,
/// ≥ spacing/√2); |φ - d| ≤ 0.25 spacing (§3.5 trim rule); no two points
/// closer than 0.6 spacing (§3.5 point 5).
fn check_layer(c: &Curve, layer: &[LayerPoint], d: Real, spacing: Real, what: &str) {
    assert!(layer.len() >= 2, "{what}: {} points", layer.len());
    for w in layer.windows(2) {
        let g = norm(sub(w[1].pos, w[0].pos)) / spacing;
        assert!(
            (0.7..=1.3).contains(&g),
            "{what}: gap {g} at {:?}",
            w[0].pos
        );
    }
    for q in layer {
        let e = (c.phi(q.pos) - d).abs();
        assert!(
            e <= 0.25 * spacing,
            "{what}: |phi - d| = {e} at {:?}",
            q.pos
        );
        // The root is within |d| plus one dense step (spacing/16) of the
        // point, 0.1 spacing allowed.
        let r = c.point(q.s);
        assert!(
            norm(sub(q.pos, r)) <= d.abs() + 0.1 * spacing,
            "{what}: root too far"
        );
    }
    for (i, a) in layer.iter().enumerate() {
        for b in &layer[i + 1..] {
            let g = norm(sub(a.pos, b.pos));
            assert!(
                g >= 0.6 * spacing,
                "{what}: {g} between {:?} {:?}",
                a.pos,
                b.pos
            );
        }
    }
}

#[test]
fn offset_layers_of_a_line_and_arcs() {
    let l0 = 0.1;
    let line = Curve::new(vec![Segment::Line {
        a: [0.0, 0.0],
        b: [3.0, 0.0],
    }])
    .unwrap();
    for k in [-3.0, -1.0, 1.0, 2.0] {
        let layer = line.offset_layer(k * l0, l0);
        check_layer(&line, &layer, k * l0, l0, "line");
        assert_eq!(layer.len(), 31);
    }
    // A convex (clockwise, κ = +1/R) quarter arc from a vertical wall onto
    // a horizontal one, and a concave (counter-clockwise) one from a floor
    // onto a vertical wall; the solid and fluid regions are both wide.
    // R = 5 l0, and a tight R = 1.2 l0 where 1 - κ|d| = -1.5 < 0.3 on the
    // inner side of layer 3 (the arc acts as a corner).
    for r in [0.5, 0.12] {
        let convex = Curve::new(vec![
            Segment::Line {
                a: [-r, -1.0],
                b: [-r, 0.0],
            },
            Segment::Arc {
                centre: [0.0, 0.0],
                radius: r,
                theta0: PI,
                theta1: PI / 2.0,
            },
            Segment::Line {
                a: [0.0, r],
                b: [2.0, r],
            },
        ])
        .unwrap();
        let concave = Curve::new(vec![
            Segment::Line {
                a: [-2.0, 0.0],
                b: [0.0, 0.0],
            },
            Segment::Arc {
                centre: [0.0, r],
                radius: r,
                theta0: -PI / 2.0,
                theta1: 0.0,
            },
            Segment::Line {
                a: [r, r],
                b: [r, 2.0],
            },
        ])
        .unwrap();
        assert!(convex.curvature(1.0 + 0.1 * r) > 0.0 && concave.curvature(2.0 + 0.1 * r) < 0.0);
        for (c, name) in [(&convex, "convex"), (&concave, "concave")] {
            for k in [-3.0, -2.0, -1.0, 1.0, 2.0, 3.0] {
                let layer = c.offset_layer(k * l0, l0);
                check_layer(
                    c,
                    &layer,
                    k * l0,
                    l0,
                    &format!("{name} arc R = {r}, k = {k}"),
                );
            }
        }
    }
}

#[test]
fn offset_layers_of_the_ogee() {
    for crest in [CrestKind::ThreeArc, CrestKind::TwoArc] {
        for hd_over_l0 in [10.0, 20.0] {
            let (_, c) = ogee(crest);
            let l0 = 1.0 / hd_over_l0;
            for k in [-3.0, -2.0, -1.0, 1.0, 2.0] {
                let layer = c.offset_layer(k * l0, l0);
                check_layer(
                    &c,
                    &layer,
                    k * l0,
                    l0,
                    &format!("{crest:?} Hd/l0 = {hd_over_l0} k = {k}"),
                );
                // Arc length resampling: the count follows the offset length
                // L - d·(total turning) (Steiner: ds_d = (1 - κ d) ds with
                // κ = -θ'), within a few points for the trimmed corners
                // (2|d| tan(turn/2) instead of |d| turn) and collapsed arcs.
                let expect = (c.length() - k * l0 * turning(&c)) / l0;
                let got = layer.len() as Real;
                assert!((got - expect).abs() < 6.0, "{got} vs {expect}");
            }
        }
    }
}

/// Total signed turning θ(L) - θ(0) (corners included), sign as turn.
fn turning(c: &Curve) -> Real {
    c.theta(c.length()) - c.theta(0.0)
}
