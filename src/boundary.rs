//! Boundaries: the domain trait (signed distance, bounds, the wall faces
//! the wall-weight treatment reads), the staircase lattice walls of
//! docs/method.md §3.2 (BC-A) and the open-top box of the tank and the dam
//! break. Beside it, in the order a wall is made and used: `curve` (the
//! boundary curves: segments, arcs, the ogee), `walls` (curve-conforming
//! wall layers, §3.5), `wall_weight` (BC-C's tables), `wall_model` (what
//! a treatment adds to a step, as a type), `wall_contact` (BC-C's faces
//! and terms every step) and `open_boundary` (inflow and
//! outflow, §4).

pub mod curve;
pub mod open_boundary;
pub mod wall_contact;
pub mod wall_model;
pub mod wall_weight;
pub mod walls;

use crate::math::{Real, Vec2, G, RHO};
use crate::particles::{Kind, Particles};

/// A fluid domain described by its signed distance phi (> 0 in the fluid,
/// < 0 inside the solid), docs/method.md §3.6.
pub trait Domain: Sync + Send {
    /// Signed distance to the wall, positive on the fluid side.
    fn phi(&self, p: Vec2) -> Real;
    /// The box outside which a particle counts as lost (docs/method.md §6.5).
    fn bounds(&self) -> (Vec2, Vec2);
    /// Curvature kappa (> 0 convex, averaged over an arc of length `h`)
    /// and unit normal toward the fluid of the wall point nearest to `p`;
    /// flat walls: 0 and [`Domain::normal`].
    fn wall_frame(&self, p: Vec2, _h: Real) -> (Real, Vec2) {
        (0.0, self.normal(p))
    }

    /// Whether `p` lies beyond the solid, outside the walls (a particle
    /// there went over a wall and left the domain: lost, not inside the
    /// wall). Only a domain whose walls have a known thickness can tell.
    fn outside_walls(&self, _p: Vec2) -> bool {
        false
    }

    /// The wall faces BC-C (`wall = "wall_weight"`, docs/method.md §3.5)
    /// sees from `p`, nearest first, those whose wall layer is closer than
    /// `reach`. `on_layer`: `p` is a particle of the wall layer. The default
    /// is one face, the nearest wall point's (delta = phi + l0/2, or 0 on
    /// the layer, and [`Domain::normal`]): a curve's wall. A domain of flat
    /// faces meeting at right angles (the box) overrides it.
    fn wall_faces(&self, p: Vec2, on_layer: bool, l0: Real, reach: Real) -> WallFaces {
        let delta = if on_layer {
            0.0
        } else {
            self.phi(p) + 0.5 * l0
        };
        if delta >= reach {
            return WallFaces::default();
        }
        WallFaces {
            count: 1,
            face: [
                (delta.max(0.0), self.normal(p)),
                (Real::INFINITY, [0.0, 0.0]),
            ],
            corner: false,
        }
    }

    /// Unit wall normal toward the fluid: the normalised gradient of phi by
    /// central differences (step 1e-6 of the box size).
    fn normal(&self, p: Vec2) -> Vec2 {
        let (lo, hi) = self.bounds();
        let h = 1e-6 * (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-3);
        let gx = self.phi([p[0] + h, p[1]]) - self.phi([p[0] - h, p[1]]);
        let gy = self.phi([p[0], p[1] + h]) - self.phi([p[0], p[1] - h]);
        let n = (gx * gx + gy * gy).sqrt();
        if n > 0.0 {
            [gx / n, gy / n]
        } else {
            [0.0, 1.0]
        }
    }
}

/// The wall faces a particle sees under BC-C ([`Domain::wall_faces`]): up
/// to two, each its distance delta (>= 0) from the face's wall layer and the
/// unit normal toward the fluid, the nearer first.
#[derive(Clone, Copy, Debug)]
pub struct WallFaces {
    pub count: usize,
    pub face: [(Real, Vec2); 2],
    /// The two faces meet at a right-angle corner of the solid, and each
    /// face's virtual wall holds the lattice quadrant behind that corner:
    /// the number density counts it twice and takes it off once [PROJ].
    pub corner: bool,
}

impl Default for WallFaces {
    fn default() -> Self {
        WallFaces {
            count: 0,
            face: [(Real::INFINITY, [0.0, 0.0]); 2],
            corner: false,
        }
    }
}

/// N_d = ceil(re_max/l0 - 0.5): dummy layers behind the wall layer (§3.2).
pub fn dummy_layers(re_max_over_l0: Real) -> usize {
    (re_max_over_l0 - 0.5).ceil().max(1.0) as usize
}

/// Adds the staircase wall of `domain` to `out`: solid lattice points (lattice
/// `origin + (i, j) l0` for i < nx, j < ny) with -(N_d + 1) l0 < phi <= 0.
/// Those with a non-solid lattice point within 1.5 l0 are `Wall`, the others
/// `Dummy`. `keep(p)` may exclude solid points (for example above the top of
/// a tank wall). Returns the number of wall and dummy particles added.
pub fn staircase(
    domain: &dyn Domain,
    origin: Vec2,
    l0: Real,
    (nx, ny): (usize, usize),
    nd: usize,
    keep: impl Fn(Vec2) -> bool,
    out: &mut Particles,
) -> (usize, usize) {
    let at = |i: i64, j: i64| [origin[0] + i as Real * l0, origin[1] + j as Real * l0];
    let band = -((nd + 1) as Real) * l0;
    let (mut walls, mut dummies) = (0, 0);
    for j in 0..ny as i64 {
        for i in 0..nx as i64 {
            let p = at(i, j);
            let phi = domain.phi(p);
            if !(phi <= 0.0 && phi > band && keep(p)) {
                continue;
            }
            // 8-neighbourhood: a fluid lattice point within 1.5 l0 makes a wall.
            let touches_fluid = (-1..=1)
                .flat_map(|di| (-1..=1).map(move |dj| (di, dj)))
                .any(|(di, dj)| (di, dj) != (0, 0) && domain.phi(at(i + di, j + dj)) > 0.0);
            if touches_fluid {
                out.push(p, Kind::Wall);
                walls += 1;
            } else {
                out.push(p, Kind::Dummy);
                dummies += 1;
            }
        }
    }
    (walls, dummies)
}

/// An open-top rectangular tank: fluid region {0 < x < width, y > 0}, walls
/// the floor y = 0 and the sides x = 0 and x = width (up to `top`).
#[derive(Clone, Copy, Debug)]
pub struct BoxDomain {
    pub width: Real,
    pub top: Real,
    /// The solid behind the inner faces of the floor and the side walls:
    /// (N_d + 1) l0, the wall and dummy layers [`BoxDomain::add_walls`]
    /// builds. Below `top` and farther than this from the fluid region is
    /// the outside of the tank.
    pub thickness: Real,
}

impl Domain for BoxDomain {
    /// The walls end at `top`: above it there is no solid, so a splash that
    /// rises past the top beside (or over) a side wall is in the air, not in
    /// the wall. (Until 2026-12-14 this phi treated the side walls as
    /// infinitely tall, and the dam break's run-up, which climbs to about
    /// twice the tank height at H/l0 = 100, was stopped by the penetration
    /// rule of §6.5 for particles a spacing beside the wall line above its
    /// top.)
    fn phi(&self, p: Vec2) -> Real {
        let (x, y, w, top) = (p[0], p[1], self.width, self.top);
        if y <= top {
            return self.tall_walls_phi(p);
        }
        if x <= 0.0 || x >= w {
            // Straight above a wall: its top face is the nearest solid.
            y - top
        } else {
            // Above the opening: the nearer wall's top corner.
            let dy = y - top;
            (x * x + dy * dy)
                .sqrt()
                .min(((w - x) * (w - x) + dy * dy).sqrt())
        }
    }

    fn bounds(&self) -> (Vec2, Vec2) {
        let m = 0.5 * self.width.max(self.top);
        ([-m, -m], [self.width + m, self.top + m])
    }

    /// Below the top of the walls and more than `thickness` outside the
    /// fluid region: beside or under the tank, which only a particle that
    /// flew over a side wall can reach (phi there is the depth it would have
    /// inside an endless wall, tens of l0, not a penetration).
    fn outside_walls(&self, p: Vec2) -> bool {
        p[1] <= self.top && self.tall_walls_phi(p) < -self.thickness
    }

    /// BC-C on the box [PROJ]: the floor (its wall layer at y = -l0/2) and
    /// the nearer side wall (at x = -l0/2 or width + l0/2, below `top`),
    /// each a flat face with its own table, and the corner between them.
    /// One face (the nearest wall point's, as on a curve) would leave the
    /// fluid in a corner without the other wall's solid: n/n0 = 0.923 one
    /// spacing from both walls (Standard kernel, re = 3.1 l0; measured in
    /// `wall_contact`'s tests), below beta, a free surface in the corner. Both faces' virtual walls hold the solid quadrant behind the
    /// corner. The tables' Laplacian term w (g·n̂)((r_k - r)·n̂) and the
    /// gradient's Z_G1 term w ((r_k - r)·n̂) n̂ / r² are projections on
    /// n̂, and n̂_floor n̂_floorᵀ + n̂_side n̂_sideᵀ is the identity: summed
    /// over the two faces they give the quadrant's own terms once. The
    /// number density counts it twice (`WallFaces::corner`). Z_G2's
    /// (g·n̂)((r_k - r)·n̂)² keeps no cross terms, on one face as on two.
    /// A particle is never within reach of both side walls of the scenes'
    /// tanks (wider than 2 re_max); were it, the farther one is left out.
    fn wall_faces(&self, p: Vec2, _on_layer: bool, l0: Real, reach: Real) -> WallFaces {
        let (x, y) = (p[0], p[1]);
        let floor = ((y + 0.5 * l0).max(0.0), [0.0, 1.0]);
        let side = if x < 0.5 * self.width {
            ((x + 0.5 * l0).max(0.0), [1.0, 0.0])
        } else {
            ((self.width - x + 0.5 * l0).max(0.0), [-1.0, 0.0])
        };
        let floor_in = floor.0 < reach;
        let side_in = side.0 < reach && y <= self.top;
        let mut out = WallFaces::default();
        match (floor_in, side_in) {
            (true, true) => {
                out.count = 2;
                out.face = if side.0 < floor.0 {
                    [side, floor]
                } else {
                    [floor, side]
                };
                out.corner = true;
            }
            (true, false) => (out.count, out.face[0]) = (1, floor),
            (false, true) => (out.count, out.face[0]) = (1, side),
            (false, false) => {}
        }
        out
    }
}

impl BoxDomain {
    /// The signed distance as if the side walls went on upward forever.
    fn tall_walls_phi(&self, p: Vec2) -> Real {
        let (x, y, w) = (p[0], p[1], self.width);
        if (0.0..=w).contains(&x) && y >= 0.0 {
            x.min(w - x).min(y)
        } else {
            let dx = (-x).max(x - w).max(0.0);
            let dy = (-y).max(0.0);
            -(dx * dx + dy * dy).sqrt()
        }
    }

    /// Adds the staircase floor and side walls (N_d dummy layers) of this
    /// tank, on the lattice whose fluid points are ((i + 1/2) l0, (j + 1/2) l0).
    /// A column of water `width` x `height` at rest against the left wall:
    /// fluid on the lattice ((i + 1/2) l0, (j + 1/2) l0), displaced by a
    /// seeded random `perturbation` (in l0), then the staircase walls, and
    /// the hydrostatic pressure rho g (h - y) on the column and the walls
    /// beside and below it (the first PPE's warm start). Without `dummies`
    /// (BC-C) only the wall row of the staircase is kept, the row and
    /// column next to the fluid and their corner; the tables stand in for
    /// the rest.
    pub fn water_column(
        &self,
        (width, height): (Real, Real),
        l0: Real,
        nd: usize,
        perturbation: Real,
        seed: u64,
        dummies: bool,
    ) -> Particles {
        let (nx, ny) = (
            (width / l0).round() as usize,
            (height / l0).round() as usize,
        );
        let mut p = Particles::default();
        for j in 0..ny {
            for i in 0..nx {
                p.push(
                    [(i as Real + 0.5) * l0, (j as Real + 0.5) * l0],
                    Kind::Fluid,
                );
            }
        }
        p.perturb_fluid(perturbation * l0, seed);
        self.add_walls(l0, nd, &mut p);
        if !dummies {
            p.retain(|_, k| k != Kind::Dummy);
        }
        let h = ny as Real * l0;
        for (r, pr) in p.pos.iter().zip(p.pressure.iter_mut()) {
            if r[0] < width + l0 && r[1] < h {
                *pr = RHO * G * (h - r[1]);
            }
        }
        p
    }

    pub fn add_walls(&self, l0: Real, nd: usize, out: &mut Particles) -> (usize, usize) {
        let cells = self.width / l0;
        if (cells - cells.round()).abs() > 1e-6 {
            return self.add_walls_off_lattice(l0, nd, out);
        }
        let nx = cells.round() as usize;
        let ny = (self.top / l0).round() as usize;
        let off = (nd + 1) as Real;
        let top = self.top;
        // Built from the tall walls' phi, cut at `top`: the top row of each
        // side wall stays a dummy row, as in every run before the open top
        // entered `phi` (the open air above it would make it a wall row and
        // change every tank and dam-break run). [PROJ]
        staircase(
            &TallWalls(*self),
            [(-off + 0.5) * l0, (-off + 0.5) * l0],
            l0,
            (nx + 2 * (nd + 1), ny + nd + 1),
            nd,
            |q| q[1] < top,
            out,
        )
    }

    /// The walls of a tank whose width is not a whole number of spacings
    /// (docs/method.md §6.2.2) [PROJ]: the left wall and the whole floor,
    /// on to beneath the right wall, on the lattice of the fluid, anchored
    /// at x = 0; the right wall above the floor (y > 0) on a lattice
    /// anchored at x = width, so that its wall row stands l0/2 behind the
    /// true face like the others. The seam runs between the floor's top row
    /// (y = -l0/2) and the right wall's lowest row (y = l0/2), one spacing
    /// apart, so no pair of wall particles is closer than l0 and the floor
    /// under the fluid has no gap.
    fn add_walls_off_lattice(&self, l0: Real, nd: usize, out: &mut Particles) -> (usize, usize) {
        let ny = (self.top / l0).round() as usize;
        let off = (nd + 1) as Real;
        let (top, w) = (self.top, self.width);
        let tall = TallWalls(*self);
        let nx = (w / l0).ceil() as usize;
        let (walls, dummies) = staircase(
            &tall,
            [(-off + 0.5) * l0, (-off + 0.5) * l0],
            l0,
            (nx + 2 * (nd + 1), ny + nd + 1),
            nd,
            |q| q[1] < top && (q[1] < 0.0 || q[0] < w),
            out,
        );
        let right = staircase(
            &tall,
            [w + 0.5 * l0, 0.5 * l0],
            l0,
            (nd + 1, ny),
            nd,
            |q| q[1] < top,
            out,
        );
        (walls + right.0, dummies + right.1)
    }
}

/// A [`BoxDomain`] whose side walls go on upward forever (the wall build).
struct TallWalls(BoxDomain);

impl Domain for TallWalls {
    fn phi(&self, p: Vec2) -> Real {
        self.0.tall_walls_phi(p)
    }

    fn bounds(&self) -> (Vec2, Vec2) {
        self.0.bounds()
    }
}
