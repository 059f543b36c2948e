//! Free-surface flags (docs/method.md §3.1) on n*.

use super::Params;
use crate::boundary::wall_model::WallModel;
use crate::config::SurfaceRule;
use crate::kernel::Kernel;
use crate::math::{norm, norm2, sub, Real};
use crate::operators::Geometry;
use crate::particles::{Flag, Kind};
use rayon::prelude::*;

/// The number density n*_i = sum_j w(r_ij) over all neighbours within re_n
/// (plus the BC-C wall term Z_n with `wall`), and from it the surface
/// detection (docs/method.md §3.1, rule F1 or F3, with F6's exception for
/// a void toward the wall, §2.5.1, and F2's for a fluid particle with a
/// nearly full count of neighbours), plus the rules that a
/// particle with fewer than 2 neighbours is Surface and a wall with no
/// fluid within re_lap is Ignored. Dummies are never tested (n = 0,
/// Ignored). One pass over the neighbours: the flags read only n*_i of the
/// particle itself.
pub(crate) fn density_and_flags<K: Kernel, W: WallModel>(
    geo: Geometry,
    prm: &Params,
    wall: &W,
    n: &mut [Real],
    flag: &mut [Flag],
) {
    let threshold = prm.beta * prm.radii.n.n0;
    let re_n = prm.radii.n.re;
    let centroid = prm.surface == SurfaceRule::DensityCentroid;
    let wall_gap = prm.surface == SurfaceRule::WallGap;
    let theta = prm.surface_theta * prm.l0;
    // F2: the least neighbour count of a fluid particle that stays Inner
    // below beta n0 (none when the test is off). Not beside the inflow
    // buffer (docs/method.md §3.1): its velocity is imposed, and the fluid
    // drawn away from it by the first surge is expansion the PPE cannot
    // close there.
    let count_min = if prm.surface_count > 0.0 {
        prm.surface_count * prm.radii.n.count as Real
    } else {
        Real::INFINITY
    };
    let (re_n2, re_l2) = (prm.radii.n.re.powi(2), prm.radii.lap.re.powi(2));
    flag.par_iter_mut()
        .zip(n.par_iter_mut())
        .with_min_len(crate::par::MIN_LEN)
        .enumerate()
        .for_each(|(i, (f, n))| {
            let k = geo.kind[i];
            *n = 0.0;
            if !k.has_pressure() {
                *f = Flag::Ignored;
                return;
            }
            let pi = geo.pos[i];
            let (mut count, mut fluid_near, mut inflow_near) = (0usize, false, false);
            let (mut moment, mut wsum) = ([0.0, 0.0], 0.0);
            // F6: the weighted moment of the boundary neighbours alone.
            let mut toward_wall = [0.0, 0.0];
            for &j in geo.nbr.of(i) {
                let j = j as usize;
                let r = sub(geo.pos[j], pi);
                let r2 = norm2(r);
                if r2 < re_n2 {
                    count += 1;
                    inflow_near |= geo.kind[j] == Kind::Inflow;
                    let w = K::w(r2.sqrt(), re_n);
                    wsum += w;
                    if centroid || wall_gap {
                        moment[0] += r[0] * w;
                        moment[1] += r[1] * w;
                    }
                    if wall_gap && matches!(geo.kind[j], Kind::Wall | Kind::Dummy) {
                        toward_wall[0] += r[0] * w;
                        toward_wall[1] += r[1] * w;
                    }
                }
                if r2 < re_l2 && matches!(geo.kind[j], Kind::Fluid | Kind::Inflow) {
                    fluid_near = true;
                }
            }
            *n = wsum + wall.density_term(i);
            // F2 and F6: a fluid particle below beta n0 that stays Inner.
            let kept_by_count = || !inflow_near && count as Real >= count_min;
            let kept_by_gap = || {
                wall_gap
                    && *n >= GAP_MIN_DENSITY * prm.radii.n.n0
                    && void_faces_wall(moment, toward_wall)
            };
            *f = if k == Kind::Wall && !fluid_near {
                Flag::Ignored
            } else if count < 2 {
                Flag::Surface
            } else if *n < threshold
                && (!centroid || norm(moment) > theta * wsum)
                && !(k == Kind::Fluid && (kept_by_count() || kept_by_gap()))
            {
                // F3: NPCD = |sum r_ij w| / (l0 sum w) > theta_c.
                Flag::Surface
            } else {
                Flag::Inner
            };
        });
}

/// F6: the least n*/n0 of a fluid particle the gap rule applies to.
const GAP_MIN_DENSITY: Real = 0.5;

/// Rule F6 (`surface = "wall_gap"`, docs/method.md §2.5.1) [PROJ]: the
/// missing neighbours of a fluid particle lie on the side of the wall, so
/// what it lacks is the fluid of a gap between it and the wall, not air.
/// `moment` = sum_j r_ij w over all neighbours points to where the
/// neighbours are, so the void lies along -moment; `toward_wall` is the same
/// sum over the wall and dummy neighbours alone (zero when no wall is within
/// re_n). The void faces the wall when it lies within 60 degrees of the
/// wall's direction.
///
/// Spray is kept out of it: the particle must belong to coherent fluid (n*
/// at least [`GAP_MIN_DENSITY`] n0; a particle on a flat free surface has
/// 0.64 n0 at re_n = 3.1 l0, a lone droplet far less).
fn void_faces_wall(moment: [Real; 2], toward_wall: [Real; 2]) -> bool {
    let c = -(moment[0] * toward_wall[0] + moment[1] * toward_wall[1]);
    c > 0.5 * norm(moment) * norm(toward_wall)
}

/// Rule F5 (`surface = "wet_walls"`, also part of F6) after [`density_and_flags`]: every
/// Surface wall particle with an Inner fluid particle within re_n becomes
/// Inner. `wet` is scratch (one entry per particle).
pub(crate) fn wet_walls(geo: Geometry, re_n: Real, flag: &mut [Flag], wet: &mut Vec<bool>) {
    let re2 = re_n * re_n;
    wet.resize(flag.len(), false);
    let fl: &[Flag] = flag;
    wet.par_iter_mut()
        .with_min_len(crate::par::MIN_LEN)
        .enumerate()
        .for_each(|(i, w)| {
            *w = geo.kind[i] == Kind::Wall
                && fl[i] == Flag::Surface
                && geo.nbr.of(i).iter().any(|&j| {
                    let j = j as usize;
                    geo.kind[j] == Kind::Fluid
                        && fl[j] == Flag::Inner
                        && norm2(sub(geo.pos[j], geo.pos[i])) < re2
                });
        });
    flag.par_iter_mut()
        .zip(wet.par_iter())
        .filter(|(_, w)| **w)
        .for_each(|(f, _)| *f = Flag::Inner);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boundary::wall_model::ParticleWalls;
    use crate::config::Variant;
    use crate::kernel::Standard;
    use crate::neighbors::{CellList, NeighborList};
    use crate::operators;
    use crate::particles::Particles;

    /// All neighbours within `re` of every particle of `p`.
    fn neighbours(p: &Particles, re: Real) -> NeighborList {
        let mut nbr = NeighborList::default();
        nbr.search(&mut CellList::default(), &p.pos, re, |_| true);
        nbr
    }

    /// A flat, static free surface on a square lattice (docs/method.md §1.2
    /// table): with re_n = 3.1 and beta = 0.97, F1 flags the top two rows
    /// (n/n0 = 0.641, 0.918) and F3 with theta_c = 0.2 only the top one
    /// (NPCD = 0.69 and 0.18).
    #[test]
    fn f1_flags_two_rows_and_f3_one_at_re_3_1() {
        let l0 = 1.0;
        let mut p = Particles::default();
        for j in 0..12 {
            for i in 0..30 {
                p.push([i as Real, j as Real], Kind::Fluid);
            }
        }
        let v = Variant::default();
        let mut prm = Params::new::<Standard>(&v, l0, 0.0, 1.0);
        let nbr = neighbours(&p, prm.radii.re_max());
        let geo = Geometry {
            pos: &p.pos,
            kind: &p.kind,
            nbr: &nbr,
        };
        let mut n_ref = vec![0.0; p.len()];
        operators::number_density::<Standard>(geo, prm.radii.n.re, |_| true, &mut n_ref);
        let rows_flagged = |prm: &Params| {
            let (mut flag, mut n) = (vec![Flag::Inner; p.len()], vec![0.0; p.len()]);
            density_and_flags::<Standard, _>(geo, prm, &ParticleWalls, &mut n, &mut flag);
            // The fused pass sums the same terms in the same order.
            assert_eq!(n, n_ref);
            // Depths of the flagged rows in the middle column, upper half (the
            // block is free at the bottom and the sides too).
            (6..12)
                .filter(|j| flag[j * 30 + 15] == Flag::Surface)
                .map(|j| 11 - j)
                .collect::<Vec<_>>()
        };
        assert_eq!(rows_flagged(&prm), vec![1, 0]);
        prm.surface = SurfaceRule::DensityCentroid;
        assert_eq!(rows_flagged(&prm), vec![0]);
    }

    /// Rule F2 (`surface_count`): the density test alone flags a whole
    /// interior that is uniformly 3 % stretched (n* below beta n0 = 0.97 n0
    /// without any free surface); with the count test it stays Inner, since
    /// every neighbour is there, except within re_n of an inflow buffer. On
    /// the flat free surface of the unstretched block the count decides by
    /// row: the top row has 17 of N0 = 28
    /// lattice neighbours (0.61), the second 22 (0.79), so beta_N = 0.75
    /// keeps the second row Inner and 0.85 (PolyMPS) flags both, as F1 does.
    #[test]
    fn f2_keeps_a_full_support_inner_below_beta() {
        let block = |h: Real| {
            let mut p = Particles::default();
            for j in 0..12 {
                for i in 0..30 {
                    p.push([i as Real * h, j as Real * h], Kind::Fluid);
                }
            }
            p
        };
        let flags = |p: &Particles, count: Real| {
            let v = Variant {
                surface_count: count,
                ..Variant::default()
            };
            let prm = Params::new::<Standard>(&v, 1.0, 0.0, 1.0);
            assert_eq!(prm.radii.n.count, 28);
            let nbr = neighbours(p, prm.radii.re_max());
            let geo = Geometry {
                pos: &p.pos,
                kind: &p.kind,
                nbr: &nbr,
            };
            let (mut flag, mut n) = (vec![Flag::Inner; p.len()], vec![0.0; p.len()]);
            density_and_flags::<Standard, _>(geo, &prm, &ParticleWalls, &mut n, &mut flag);
            (flag, n, prm.beta * prm.radii.n.n0)
        };
        // Column 15, row 5: every lattice neighbour within re_n is in the block.
        // Column 0 is an inflow buffer: within re_n of it F1 decides.
        let (mid, by_inflow) = (5 * 30 + 15, 5 * 30 + 2);
        let mut stretched = block(1.03);
        for j in 0..12 {
            stretched.kind[j * 30] = Kind::Inflow;
        }
        let (f1, n, threshold) = flags(&stretched, 0.0);
        for i in [mid, by_inflow] {
            assert!(n[i] < threshold, "the stretch must take n* below beta n0");
            assert_eq!(f1[i], Flag::Surface);
        }
        let f2 = flags(&stretched, 0.85).0;
        assert_eq!((f2[mid], f2[by_inflow]), (Flag::Inner, Flag::Surface));
        // The free top of the unstretched block, middle column.
        let p = block(1.0);
        let top_two = |f: &[Flag]| (f[11 * 30 + 15], f[10 * 30 + 15]);
        assert_eq!(top_two(&flags(&p, 0.0).0), (Flag::Surface, Flag::Surface));
        assert_eq!(top_two(&flags(&p, 0.85).0), (Flag::Surface, Flag::Surface));
        assert_eq!(top_two(&flags(&p, 0.75).0), (Flag::Surface, Flag::Inner));
    }

    /// Rule F5: a Surface wall next to Inner fluid becomes Inner; one next
    /// to Surface fluid only, or farther than re_n from any Inner fluid,
    /// stays Surface; fluid flags are untouched.
    #[test]
    fn wet_walls_follow_their_inner_fluid() {
        let mut p = Particles::default();
        p.push([0.0, 0.0], Kind::Wall); // 0: beside Inner fluid
        p.push([10.0, 0.0], Kind::Wall); // 1: beside Surface fluid only
        p.push([20.0, 0.0], Kind::Wall); // 2: Inner fluid 3.5 away
        p.push([0.0, 1.0], Kind::Fluid); // 3: Inner
        p.push([10.0, 1.0], Kind::Fluid); // 4: Surface
        p.push([20.0, 3.5], Kind::Fluid); // 5: Inner, beyond re_n = 3.1
        let nbr = neighbours(&p, 4.0);
        let geo = Geometry {
            pos: &p.pos,
            kind: &p.kind,
            nbr: &nbr,
        };
        use Flag::{Inner, Surface};
        let mut flag = vec![Surface, Surface, Surface, Inner, Surface, Inner];
        let mut wet = Vec::new();
        wet_walls(geo, 3.1, &mut flag, &mut wet);
        assert_eq!(flag, vec![Inner, Surface, Surface, Inner, Surface, Inner]);
    }

    /// Rule F6 on a sheet lifted off a flat floor: a lattice block
    /// (rows 3..=14) over a floor of one wall and three dummy rows (rows
    /// 0..=-3), so rows 1 and 2 are an empty gap of 2 l0. Row 3, the
    /// underside, lacks the gap's fluid: F1 flags it (and row 4, beyond
    /// re_n from the wall, which F6 leaves alone), F6 keeps it Inner; the
    /// free top rows stay Surface, and so do a lone particle above the floor
    /// (too few neighbours) and both rows of a thin sheet lying on it (their
    /// void is above them, not toward the wall).
    #[test]
    fn f6_keeps_the_underside_of_a_lifted_sheet_inner() {
        // Rows `rows` of columns `cols` on a floor at y = 0: a wall row,
        // dummies below, fluid above.
        let floor = |p: &mut Particles, cols: std::ops::Range<i32>, rows: &[i32]| {
            for &j in rows {
                for i in cols.clone() {
                    let kind = match j {
                        0 => Kind::Wall,
                        j if j < 0 => Kind::Dummy,
                        _ => Kind::Fluid,
                    };
                    p.push([i as Real, j as Real], kind);
                }
            }
        };
        let mut p = Particles::default();
        let block: Vec<i32> = (-3..=14).filter(|j| *j != 1 && *j != 2).collect();
        floor(&mut p, 0..40, &block);
        let lone = p.len();
        p.push([55.0, 1.5], Kind::Fluid);
        // A floor at x = 70..110 (wall and dummies) with a sheet of two rows.
        let sheet = p.len();
        floor(&mut p, 70..110, &[-3, -2, -1, 0, 1, 2]);
        for i in 45..65 {
            p.push([i as Real, 0.0], Kind::Wall);
        }
        let v = Variant {
            surface: SurfaceRule::WallGap,
            ..Variant::default()
        };
        let mut prm = Params::new::<Standard>(&v, 1.0, 0.0, 1.0);
        let nbr = neighbours(&p, prm.radii.re_max());
        let geo = Geometry {
            pos: &p.pos,
            kind: &p.kind,
            nbr: &nbr,
        };
        // Index of the fluid particle in row j (3..=14), column 20.
        let at = |j: usize| 4 * 40 + (j - 3) * 40 + 20;
        // The thin sheet's rows 1 and 2, column 90.
        let thin = |j: usize| sheet + (3 + j) * 40 + 20;
        let flags = |prm: &Params| {
            let (mut flag, mut n) = (vec![Flag::Inner; p.len()], vec![0.0; p.len()]);
            density_and_flags::<Standard, _>(geo, prm, &ParticleWalls, &mut n, &mut flag);
            flag
        };
        let f1 = {
            let mut q = prm.clone();
            q.surface = SurfaceRule::Density;
            flags(&q)
        };
        assert_eq!(
            (f1[at(3)], f1[at(4)], f1[at(5)]),
            (Flag::Surface, Flag::Surface, Flag::Inner)
        );
        let f6 = flags(&prm);
        // Row 4 is 4 l0 from the wall, beyond re_n: F6 does not reach it.
        assert_eq!((f6[at(3)], f6[at(4)]), (Flag::Inner, Flag::Surface));
        assert_eq!((f6[at(13)], f6[at(14)]), (Flag::Surface, Flag::Surface));
        assert_eq!(f6[lone], Flag::Surface);
        assert_eq!((p.pos[thin(1)], p.pos[thin(2)]), ([90.0, 1.0], [90.0, 2.0]));
        assert_eq!((f1[thin(1)], f1[thin(2)]), (Flag::Surface, Flag::Surface));
        assert_eq!((f6[thin(1)], f6[thin(2)]), (Flag::Surface, Flag::Surface));
        prm.surface = SurfaceRule::WetWalls;
        assert_eq!(flags(&prm)[at(3)], Flag::Surface);
    }
}
