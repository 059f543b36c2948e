//! The incompressible MPS projection step (docs/method.md §2.1), generic over
//! the kernel `K`, the gradient form `G` and the scene's domain `D`, so that
//! every particle loop is monomorphised.
//!
//! One step: neighbours at r^k (only when viscosity or collision need them)
//! -> predictor (gravity, viscosity) -> collision -> neighbours at r* ->
//! number density n* -> free-surface flags -> PPE assembly and solve ->
//! negative-pressure clamp -> pressure-gradient correction (Eq. 16) ->
//! diagnostics -> next dt.

use std::marker::PhantomData;

use crate::boundary::open_boundary::OpenBoundary;
use crate::boundary::wall_contact::WallContact;
use crate::boundary::wall_model::ParticleWalls;
use crate::boundary::wall_weight::WallWeight;
use crate::boundary::Domain;
use crate::config::{
    DummyPressure, NegativePressure, PressureKind, SourceKind, SurfaceRule, WallKind,
};
use crate::diagnostics::{Checks, Divergence, Guard, Limits};
use crate::kernel::Kernel;
use crate::math::{norm, norm2, scale, sub, Real, Vec2, G};
use crate::neighbors::{CellList, NeighborList};
use crate::operators::{self, Centripetal, Geometry, GradientForm, DIM};
use crate::particles::{Flag, Kind, Particles, PermuteScratch};
use crate::ppe::{Assembly, LinearSolver, PpeInputs, Source};
use crate::timing::{Lap, Phase, PhaseTimes};
use rayon::prelude::*;

pub use crate::math::RHO;

mod collision;
mod flags;
mod gradient;
mod measure;
mod params;
mod shifting;
mod state;
mod wcmps;
use collision::{collide, collide_walls};
use flags::{density_and_flags, wet_walls};
use gradient::{pressure_gradient, ProximityOut, WallTerms};
pub use params::Params;
pub use state::SolverState;
pub use wcmps::tait_pressure;

/// What one step did, for the time series and the metrics.
#[derive(Clone, Copy, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct StepStats {
    pub dt: Real,
    pub ppe_iterations: usize,
    pub ppe_residual: Real,
    pub ppe_converged: bool,
    pub ppe_unknowns: usize,
    pub clamped: usize,
    pub surface: usize,
    pub collisions: usize,
    pub max_speed: Real,
    pub kinetic_energy: Real,
    pub density_drift: Real,
}

/// The I-MPS solver state.
pub struct Solver<K: Kernel, G: GradientForm, D: Domain> {
    pub particles: Particles,
    pub params: Params,
    pub domain: D,
    pub limits: Limits,
    pub t: Real,
    pub step: usize,
    pub dt: Real,
    pub guard: Guard,
    pub last: StepStats,
    /// Interior flag of 6.x metrics: Inner fluid with no Surface, Wall or
    /// Dummy neighbour within 1.5 l0 (set every step; by I-MPS at r*, by
    /// WC-MPS at the end of the step, see [`Solver::measure`]).
    pub interior: Vec<bool>,
    /// Squared nearest-neighbour distance of each fluid particle at r*,
    /// from the I-MPS gradient pass.
    near: Vec<Real>,
    /// Wall and CPU seconds per phase of the step, accumulated over the run.
    pub times: PhaseTimes,
    cells: CellList,
    /// Neighbours at the predicted positions r* (radius re_max) once a step
    /// is done; during a step first those at r^k (fluid rows only).
    pub nbr: NeighborList,
    acc: Vec<Vec2>,
    /// Source scratch: n^k (S1, ECS), div u* (S1) or (Dn/Dt)* (HS, ECS),
    /// and (Dn/Dt)^k (ECS).
    n_old: Vec<Real>,
    div: Vec<Real>,
    rate_old: Vec<Real>,
    /// CMPS scratch: Q = P - P̂ (`operators::shift_by_min`).
    shifted: Vec<Real>,
    /// WC-MPS predictor-corrector scratch: r^k while the corrector works at
    /// the predicted positions.
    pos_old: Vec<Vec2>,
    asm: Assembly,
    linear: LinearSolver,
    x: Vec<Real>,
    /// Inflow and outflow, for scenes that have them (docs/method.md §4).
    pub open: Option<OpenBoundary>,
    /// BC-C wall-weight treatment, when the variant asks for it (§3.5).
    pub wall_contact: Option<WallContact>,
    /// Buffers of the renumbering in cell order ([`Solver::reorder`]).
    reorder_scratch: PermuteScratch,
    /// Whether `nbr`, built at r* of the last step with the skin, still
    /// holds every pair within re_max at the present positions (the
    /// fluid moved less than half the skin since, no particle was added,
    /// removed, renumbered or pushed back by a guard).
    nbr_current: bool,
    /// Per-chunk results of `measure`.
    measure_chunks: Vec<(Checks, Real, usize)>,
    /// Rule F5's scratch: which Surface walls are wet.
    wet: Vec<bool>,
    /// D2's centripetal term per particle, at r* and u* (`operators::Centripetal`).
    frame: Centripetal,
    _ops: PhantomData<(K, G)>,
}

impl<K: Kernel, G: GradientForm, D: Domain> Solver<K, G, D> {
    /// Sets up the solver; `particles` hold the initial state (pressure may
    /// be hydrostatic, it is the first warm start).
    pub fn new(particles: Particles, params: Params, domain: D, limits: Limits) -> Self {
        let n = particles.len();
        let linear = LinearSolver::new(params.solver, params.tolerance, params.max_iterations);
        let rows = linear.rows();
        let mut s = Solver {
            particles,
            params,
            domain,
            limits,
            t: 0.0,
            step: 0,
            dt: 0.0,
            guard: Guard::default(),
            last: StepStats::default(),
            interior: vec![false; n],
            near: vec![Real::MAX; n],
            times: PhaseTimes::for_current_pool(),
            cells: CellList::default(),
            nbr: NeighborList::default(),
            acc: vec![[0.0; 2]; n],
            n_old: Vec::new(),
            div: Vec::new(),
            rate_old: Vec::new(),
            shifted: Vec::new(),
            pos_old: Vec::new(),
            asm: Assembly::new(rows),
            linear,
            x: Vec::new(),
            open: None,
            wall_contact: None,
            reorder_scratch: PermuteScratch::default(),
            measure_chunks: Vec::new(),
            wet: Vec::new(),
            frame: Centripetal::default(),
            nbr_current: false,
            _ops: PhantomData,
        };
        s.dt = s.next_dt();
        s
    }

    /// Switches on the BC-C wall-weight treatment with these tables.
    pub fn set_wall_weight(&mut self, tables: WallWeight) {
        self.wall_contact = Some(WallContact::new(tables, self.params.radii.re_max()));
    }

    /// The wall model of a scene whose walls are the box's particles (tank,
    /// dam break): BC-C's tables for `wall = "wall_weight"` (built with its
    /// wall row only, see `BoxDomain::water_column`), nothing for
    /// `staircase` and `curved`, whose walls are all particles.
    pub fn with_wall_model(mut self, wall: WallKind) -> Self {
        if wall == WallKind::WallWeight {
            let tables = WallWeight::build::<K>(&self.params.radii, self.params.l0);
            self.set_wall_weight(tables);
        }
        self
    }

    /// The body force per unit mass at time t: gravity less the frame's
    /// acceleration, g - a_f, with the ramp of §3.7 applied (for a frame at
    /// rest exactly (0, -g f), as before the frame entered).
    pub fn gravity(&self, t: Real) -> Vec2 {
        let f = if self.params.t_ramp > 0.0 {
            (t / self.params.t_ramp).min(1.0)
        } else {
            1.0
        };
        let a = self.params.frame_acceleration;
        [(0.0 - a[0]) * f, (-G - a[1]) * f]
    }

    fn next_dt(&self) -> Real {
        if let Some(dt) = self.params.fixed_dt {
            return dt;
        }
        let p = &self.particles;
        let umax = max_fluid_speed(p);
        let mut dt = self.params.cfl * self.params.l0 / umax.max(self.params.u_ref);
        if self.params.viscosity > 0.0 {
            // Explicit viscous limit with a factor 0.5 (docs/method.md §2.6).
            dt = dt.min(0.5 * self.params.radii.lap.lambda / (2.0 * DIM * self.params.viscosity));
        }
        if self.params.pressure == PressureKind::WeaklyCompressible {
            dt = dt.min(self.params.acoustic_dt(umax));
        }
        dt
    }

    /// Advances one step; `Some` when the step made the run diverge.
    pub fn step(&mut self) -> Option<Divergence> {
        if self.params.pressure == PressureKind::WeaklyCompressible {
            return self.step_explicit();
        }
        let mut lap = self.times.lap_start();
        // 0. Open boundaries and, when due, the renumbering in cell order.
        self.begin_step(&mut lap);
        let dt = self.dt;
        let g = self.gravity(self.t + dt);
        let prm = &self.params;
        let re_max = prm.radii.re_max();
        let p = &mut self.particles;
        let fluid = |kind: &[Kind], i: usize| kind[i] == Kind::Fluid;

        // 1. Neighbours at r^k, needed by the viscous term, the collision
        // model and (for all pressure particles) the S1 source's n^k. They
        // go into `nbr`, which step 4 rebuilds at r*: one list's memory
        // instead of two (peak memory per particle, issue 8). Most steps
        // need no search here: the list of the last step's step 4 is still
        // current thanks to its skin (`Params::skin`).
        let viscous = prm.viscosity > 0.0;
        let s1 = prm.source == SourceKind::DivergenceDensity;
        let ecs = prm.source == SourceKind::ErrorCompensating;
        let hs = ecs || prm.source == SourceKind::HigherOrder;
        // Sources that read n^k (S1, ECS) need the neighbours of every
        // pressure particle at r^k.
        let at_k = s1 || ecs;
        if (viscous || prm.collision.enabled || at_k) && !self.nbr_current {
            let kind = &p.kind;
            let radius = re_max + prm.skin();
            self.nbr.search(&mut self.cells, &p.pos, radius, |i| {
                if at_k {
                    kind[i].has_pressure()
                } else {
                    fluid(kind, i)
                }
            });
        }
        self.times.lap(Phase::Neighbors, &mut lap);
        if at_k {
            let geo = Geometry {
                pos: &p.pos,
                kind: &p.kind,
                nbr: &self.nbr,
            };
            let kind = &p.kind;
            self.n_old.resize(p.len(), 0.0);
            operators::number_density::<K>(
                geo,
                prm.radii.n.re,
                |i| kind[i].has_pressure(),
                &mut self.n_old,
            );
            if ecs {
                number_density_rates::<K>(geo, prm.radii.n.re, &p.vel, &mut self.rate_old);
            }
        }
        self.times.lap(Phase::DensityFlags, &mut lap);
        // 2. Predictor: u* = u + dt (g + nu lap u), r* = r + dt u*.
        if viscous {
            let geo = Geometry {
                pos: &p.pos,
                kind: &p.kind,
                nbr: &self.nbr,
            };
            let kind = &p.kind;
            operators::laplacian_vec::<K>(
                geo,
                &prm.radii.lap,
                &p.vel,
                |i| fluid(kind, i),
                &mut self.acc,
            );
        }
        let nu = prm.viscosity;
        p.vel
            .par_iter_mut()
            .zip(p.pos.par_iter_mut())
            .zip(p.kind.par_iter().zip(self.acc.par_iter()))
            .for_each(|((u, r), (k, lap))| {
                if *k == Kind::Fluid {
                    let a = if viscous {
                        [g[0] + nu * lap[0], g[1] + nu * lap[1]]
                    } else {
                        g
                    };
                    u[0] += dt * a[0];
                    u[1] += dt * a[1];
                    r[0] += dt * u[0];
                    r[1] += dt * u[1];
                } else if *k == Kind::Inflow {
                    // Prescribed velocity U_in (§4): only the position moves.
                    r[0] += dt * u[0];
                    r[1] += dt * u[1];
                }
            });
        self.times.lap(Phase::Predictor, &mut lap);
        // 3. Collision on (r*, u*).
        let collisions = self.collide_all(dt);
        self.times.lap(Phase::Collision, &mut lap);
        // 4.-6. Neighbours, number density n* and free-surface flags at r*.
        self.density_and_flags(g, &mut lap);
        let prm = &self.params;
        let p = &mut self.particles;
        let kind = &p.kind;
        let geo = Geometry {
            pos: &p.pos,
            kind: &p.kind,
            nbr: &self.nbr,
        };
        if s1 {
            self.div.resize(p.len(), 0.0);
            let (pos, vel) = (&p.pos, &p.vel);
            self.div
                .par_iter_mut()
                .with_min_len(crate::par::MIN_LEN)
                .enumerate()
                .for_each(|(i, d)| {
                    // A wall particle does not move: its one-sided
                    // divergence of the fluid's velocity beside it is no
                    // constraint of its own (next to a sheet accelerating
                    // along the wall it reads as expansion, a spurious
                    // suction), so walls keep the density term alone.
                    *d = if kind[i].has_pressure() && kind[i] != Kind::Wall {
                        operators::divergence_at::<K>(geo, &prm.radii.lap, vel, i)
                    } else {
                        0.0
                    };
                });
            let _ = pos;
        }
        if hs {
            number_density_rates::<K>(geo, prm.radii.n.re, &p.vel, &mut self.div);
        }
        self.times.lap(Phase::DensityFlags, &mut lap);
        // 7. PPE.
        self.asm.assemble::<K>(
            geo,
            PpeInputs {
                flag: &p.flag,
                n: &p.n,
                radii: &prm.radii,
                rho: RHO,
                dt,
                compressibility: prm.compressibility,
                relaxation: prm.relaxation,
                source: match prm.source {
                    SourceKind::Density => Source::Density,
                    SourceKind::DivergenceDensity => Source::DivergenceDensity {
                        div: &self.div,
                        n_old: &self.n_old,
                    },
                    SourceKind::HigherOrder => Source::HigherOrder { rate: &self.div },
                    SourceKind::ErrorCompensating => Source::ErrorCompensating {
                        rate: &self.div,
                        rate_old: &self.rate_old,
                        n_old: &self.n_old,
                    },
                },
                laplacian: prm.laplacian,
                dummy: prm.dummy,
                p_prev: &p.pressure,
                gravity: g,
                wall_rhs: self.wall_contact.as_ref().map(|w| w.rhs.as_slice()),
                centripetal: (prm.dummy == DummyPressure::Centripetal).then_some(&self.frame),
            },
        );
        self.times.lap(Phase::Assembly, &mut lap);
        let nu_count = self.asm.particle_of.len();
        self.x.resize(nu_count, 0.0);
        for (x, &i) in self.x.iter_mut().zip(&self.asm.particle_of) {
            *x = p.pressure[i as usize];
        }
        let pos = &p.pos;
        self.linear.aggregate(
            self.asm.particle_of.iter().map(|&i| pos[i as usize]),
            prm.coarse_cell_size(),
        );
        let stats = self
            .linear
            .solve(&self.asm.matrix, &self.asm.rhs, &mut self.x);
        self.times.lap(Phase::Solve, &mut lap);
        // 8. Pressures and the negative-pressure rule (§2.5: C1, C0, C3).
        p.pressure.iter_mut().for_each(|v| *v = 0.0);
        let mut clamped = 0;
        let re_n2 = prm.radii.n.re * prm.radii.n.re;
        let near_surface = |i: usize| {
            self.nbr.of(i).iter().any(|&j| {
                let j = j as usize;
                p.flag[j] == Flag::Surface && norm2(sub(p.pos[j], p.pos[i])) < re_n2
            })
        };
        for (&x, &i) in self.x.iter().zip(&self.asm.particle_of) {
            let i = i as usize;
            let clamp = x < 0.0
                && match prm.negative {
                    NegativePressure::Clamp => true,
                    NegativePressure::Keep => false,
                    NegativePressure::SurfaceBand => near_surface(i),
                };
            if clamp {
                clamped += 1;
            }
            p.pressure[i] = if clamp { 0.0 } else { x };
        }
        // 9. Correction: u' = -(dt/rho) grad P, u += u', r += dt u'.
        self.gradient_into_acc(g);
        let p = &mut self.particles;
        // The largest move |dt u'| decides whether the list built at r*
        // still holds every pair within re_max at the new positions.
        let moved = p
            .vel
            .par_iter_mut()
            .zip(p.pos.par_iter_mut())
            .zip(p.kind.par_iter().zip(self.acc.par_iter()))
            .map(|((u, r), (k, gp))| {
                if *k != Kind::Fluid {
                    return 0.0;
                }
                let du = scale(*gp, -dt / RHO);
                u[0] += du[0];
                u[1] += du[1];
                r[0] += dt * du[0];
                r[1] += dt * du[1];
                dt * norm(du)
            })
            .reduce(|| 0.0, Real::max);
        self.nbr_current = 2.0 * moved <= self.params.skin();
        if self.params.shifting > 0.0 {
            self.shift(dt);
        }
        self.times.lap(Phase::Correction, &mut lap);
        self.end_open_boundaries();
        self.times.lap(Phase::Boundaries, &mut lap);
        // 10. Diagnostics.
        let verdict = self.finish_step(dt, stats, nu_count, clamped, collisions);
        self.times.lap(Phase::Diagnostics, &mut lap);
        verdict
    }

    /// Particle shifting at the end of the step (`solver/shifting.rs`),
    /// with the list built at r* (its skin covers the correction's moves;
    /// pairs it misses only weaken a regularising term). The list is not
    /// current afterwards.
    fn shift(&mut self, dt: Real) {
        let prm = &self.params;
        let p = &mut self.particles;
        let geo = Geometry {
            pos: &p.pos,
            kind: &p.kind,
            nbr: &self.nbr,
        };
        let rv = &prm.radii.grad;
        shifting::shifts::<K>(
            geo,
            &p.vel,
            &p.flag,
            rv.re,
            rv.n0,
            prm.l0,
            dt,
            prm.shifting,
            &mut self.acc,
        );
        p.pos
            .par_iter_mut()
            .zip(self.acc.par_iter())
            .for_each(|(r, d)| {
                r[0] += d[0];
                r[1] += d[1];
            });
        self.nbr_current = false;
    }

    /// The collision model of §2.3 on the present state and pairs, then the
    /// wall-surface collision when it is on; the number of impulses.
    fn collide_all(&mut self, dt: Real) -> usize {
        let (prm, p) = (&self.params, &mut self.particles);
        let mut count = if prm.collision.enabled {
            collide(p, &self.nbr, &prm.collision, prm.l0, dt)
        } else {
            0
        };
        if prm.collision.walls {
            count += collide_walls(p, &self.domain, &prm.collision, dt);
        }
        count
    }

    /// <grad P> of the current pressures at the current positions into
    /// `acc`, and the pass's proximity results (nearest neighbour, interior
    /// set) into `near` and `interior`: the correction of both pressure
    /// models.
    fn gradient_into_acc(&mut self, g: Vec2) {
        let p = &self.particles;
        let geo = Geometry {
            pos: &p.pos,
            kind: &p.kind,
            nbr: &self.nbr,
        };
        let prox = ProximityOut {
            flag: &p.flag,
            near: &mut self.near,
            interior: &mut self.interior,
        };
        let field = if G::SHIFTED {
            // CMPS: the gradient of Q = P - P̂ with Toyoda's pair factor.
            self.shifted.resize(p.len(), 0.0);
            let kind = &p.kind;
            operators::shift_by_min(
                geo,
                self.params.radii.grad.re,
                &p.pressure,
                |i| kind[i].has_pressure(),
                &mut self.shifted,
            );
            &self.shifted
        } else {
            &p.pressure
        };
        let (prm, frame, out) = (&self.params, &self.frame, &mut self.acc);
        match self.wall_contact.as_ref() {
            Some(wc) => {
                let walls = WallTerms {
                    contact: wc,
                    centripetal: frame,
                };
                pressure_gradient::<K, G, _>(geo, field, prm, g, walls, out, prox)
            }
            None => {
                let walls = WallTerms {
                    contact: &ParticleWalls,
                    centripetal: frame,
                };
                pressure_gradient::<K, G, _>(geo, field, prm, g, walls, out, prox)
            }
        }
    }

    /// Neighbour lists at the current positions (timed as neighbours), the
    /// number density of every F/W/I particle with the BC-C wall term
    /// Z_n, and the free-surface flags (§3.1): shared by both pressure models.
    fn density_and_flags(&mut self, g: Vec2, lap: &mut Lap) {
        let prm = &self.params;
        let re_max = prm.radii.re_max();
        let p = &mut self.particles;
        // The skin lets the next step reuse this list (see `Params::skin`).
        let kind = &p.kind;
        let radius = re_max + prm.skin();
        self.nbr
            .search(&mut self.cells, &p.pos, radius, |i| kind[i].has_pressure());
        self.nbr_current = false;
        self.times.lap(Phase::Neighbors, lap);
        let geo = Geometry {
            pos: &p.pos,
            kind: &p.kind,
            nbr: &self.nbr,
        };
        if let Some(wc) = &mut self.wall_contact {
            wc.update(&self.domain, p, prm.l0, g);
        }
        // The one match on the wall treatment (docs/architecture.md).
        match self.wall_contact.as_ref() {
            Some(wc) => density_and_flags::<K, _>(geo, prm, wc, &mut p.n, &mut p.flag),
            None => density_and_flags::<K, _>(geo, prm, &ParticleWalls, &mut p.n, &mut p.flag),
        }
        if matches!(prm.surface, SurfaceRule::WetWalls | SurfaceRule::WallGap) {
            wet_walls(geo, prm.radii.n.re, &mut p.flag, &mut self.wet);
        }
        if prm.dummy == DummyPressure::Centripetal {
            centripetal_frame(geo, &p.vel, &self.domain, prm, &mut self.frame);
        }
    }

    /// The start of a step (either pressure model), while no neighbour list
    /// or other per-particle array refers to particle indices: the open
    /// boundaries (§4; the buffer moved by the last step's dt: convert,
    /// insert and delete now, timed as boundaries), then, every
    /// `reorder_interval` steps, the renumbering in cell order (timed as
    /// neighbours), then the section positions of the open boundaries for
    /// this step, and the scratch sized to the new count.
    fn begin_step(&mut self, lap: &mut Lap) {
        if let Some(ob) = &mut self.open {
            // Particles are inserted and deleted: the list is not current.
            ob.apply(&mut self.particles, self.last.dt);
            self.nbr_current = false;
        }
        self.times.lap(Phase::Boundaries, lap);
        let every = self.params.reorder_interval;
        if every > 0 && self.step.is_multiple_of(every) {
            self.reorder();
        }
        self.times.lap(Phase::Neighbors, lap);
        if let Some(ob) = &mut self.open {
            ob.begin_step(&self.particles);
        }
        let n = self.particles.len();
        self.acc.resize(n, [0.0, 0.0]);
        self.near.resize(n, Real::MAX);
        self.interior.resize(n, false);
        self.times.lap(Phase::Boundaries, lap);
    }

    /// Renumbers the particles in cell order with cells of side l0, row by
    /// row (bottom to top, left to right; particles of one cell in their old
    /// order): close to the row-major lattice order the scenes are built
    /// in, kept as the fluid moves, with the walls and dummies mixed in.
    /// Measured better than cells of side re_max (the neighbour-search
    /// cells), which cost the ogee 8 % (README, "Performance"). Deterministic
    /// and independent of the thread count (a stable counting sort). Only
    /// `particles` needs permuting: every other per-particle array of the
    /// solver (neighbour lists, `interior`, `acc`, `n_old`, `div`, the PPE
    /// maps and warm start `x`, the BC-C wall distances) is rebuilt from the
    /// particles before it is read in a step, and the open boundaries keep
    /// no indices across steps. Callers must not hold particle indices
    /// across steps; after a call from outside a step, `nbr` and `interior`
    /// describe the old numbering until the next step rebuilds them.
    pub fn reorder(&mut self) {
        self.nbr_current = false;
        self.cells.build(&self.particles.pos, self.params.l0);
        self.particles
            .permute(self.cells.sorted(), &mut self.reorder_scratch);
    }

    /// After the particles moved: the BC-C penetration guard and the
    /// section crossings of the open boundaries.
    fn end_open_boundaries(&mut self) {
        if let Some(wc) = &mut self.wall_contact {
            // A particle the guard pushed back moved after the list was
            // built: only then is the list not current. (Until eb57bff every
            // BC-C step dropped it, and searched again: the neighbour phase
            // of a BC-C tank took 23 % of the step against the staircase's
            // 16 %, reports/box_walls.)
            let events = wc.guard(
                &self.domain,
                &mut self.particles,
                self.params.collision.restitution,
            );
            if events > 0 {
                self.nbr_current = false;
            }
        }
        if let Some(ob) = &mut self.open {
            ob.end_step(&self.particles);
        }
    }

    /// Whether the neighbour list (built at r* of the last step, radius
    /// re_max + skin) will serve the next step's terms at r^k unrebuilt.
    pub fn neighbours_current(&self) -> bool {
        self.nbr_current
    }

    /// Neighbour list geometry at the current positions (valid after a step).
    pub fn geometry(&self) -> Geometry<'_> {
        Geometry {
            pos: &self.particles.pos,
            kind: &self.particles.kind,
            nbr: &self.nbr,
        }
    }
}

/// Largest fluid speed.
pub fn max_fluid_speed(p: &Particles) -> Real {
    p.vel
        .iter()
        .zip(&p.kind)
        .filter(|(_, k)| **k == Kind::Fluid)
        .map(|(u, _)| norm(*u))
        .fold(0.0, Real::max)
}

/// D2's term per particle (`operators::Centripetal`): for every F, W or I
/// particle within re_max of a wall, c_i = kappa |u_t|^2 with kappa the
/// wall curvature (averaged over l0 of arc) at the nearest wall point and
/// |u_t|^2 the mean squared tangential speed of the fluid among i and its
/// neighbours within re_n (a wall particle takes its fluid's), and n_i the
/// wall normal there; 0 elsewhere.
fn centripetal_frame<D: Domain>(
    geo: Geometry,
    vel: &[Vec2],
    domain: &D,
    prm: &Params,
    out: &mut Centripetal,
) {
    let n = geo.pos.len();
    out.c.resize(n, 0.0);
    out.n.resize(n, [0.0, 0.0]);
    let (re_max, re_n2) = (prm.radii.re_max(), prm.radii.n.re * prm.radii.n.re);
    out.c
        .par_iter_mut()
        .zip(out.n.par_iter_mut())
        .with_min_len(crate::par::MIN_LEN)
        .enumerate()
        .for_each(|(i, (c, nrm))| {
            (*c, *nrm) = (0.0, [0.0, 0.0]);
            if !geo.kind[i].has_pressure() || domain.phi(geo.pos[i]) > re_max {
                return;
            }
            let (kappa, wn) = domain.wall_frame(geo.pos[i], prm.l0);
            let ut2 = |u: Vec2| {
                let un = u[0] * wn[0] + u[1] * wn[1];
                norm2([u[0] - un * wn[0], u[1] - un * wn[1]])
            };
            let (mut sum, mut count) = (0.0, 0usize);
            if geo.kind[i] == Kind::Fluid {
                sum += ut2(vel[i]);
                count += 1;
            }
            for &j in geo.nbr.of(i) {
                let j = j as usize;
                if geo.kind[j] == Kind::Fluid && norm2(sub(geo.pos[j], geo.pos[i])) < re_n2 {
                    sum += ut2(vel[j]);
                    count += 1;
                }
            }
            if count > 0 {
                *c = kappa * sum / count as Real;
                *nrm = wn;
            }
        });
}

/// (Dn/Dt)_i ([`operators::number_density_rate_at`]) of every pressure
/// particle at the present positions and velocities into `out` (0 for
/// dummies): the HS and ECS sources (docs/method.md §2.4.1).
fn number_density_rates<K: Kernel>(geo: Geometry, re: Real, vel: &[Vec2], out: &mut Vec<Real>) {
    out.resize(geo.pos.len(), 0.0);
    out.par_iter_mut()
        .with_min_len(crate::par::MIN_LEN)
        .enumerate()
        .for_each(|(i, d)| {
            *d = if geo.kind[i].has_pressure() {
                operators::number_density_rate_at::<K>(geo, re, vel, i)
            } else {
                0.0
            };
        });
}
