//! Typed, validated configuration: the variant (how to solve) and the scene
//! (what to solve), read from TOML with `--set key=value` overrides.
//!
//! Defaults live in one place, the `Default` impls below (docs/method.md §8).
//! Every error names the file (or the `--set` that caused it), the key, the
//! value and what is allowed.

use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use thiserror::Error;

mod run_config;
pub use run_config::{
    dotted_keys, parse_file, parse_set_value, read_table, set_dotted, split_assignment,
    variant_keys, RunConfig,
};

/// A configuration problem, reported before anything runs.
#[derive(Debug, Error)]
pub enum ConfigError {
    /// The reason is the message's last part (not a `source`, so that a
    /// printed error chain does not repeat it).
    #[error("{file}: cannot read: {error}")]
    Read {
        file: PathBuf,
        error: std::io::Error,
    },
    #[error("{file}: {message}")]
    Parse { file: PathBuf, message: String },
    #[error("{origin}: key `{key}` = {value}: {allowed}")]
    Invalid {
        origin: String,
        key: String,
        value: String,
        allowed: String,
    },
    #[error("--set {assignment}: {message}")]
    Set { assignment: String, message: String },
}

/// Weight function (docs/method.md §1.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum KernelKind {
    /// w = re/r - 1 (Koshizuka & Oka 1996).
    Standard,
    /// The seed's modified Wendland kernel (seed Eq. 3).
    Wendland,
    /// Monaghan's cubic B-spline, h = re/2.
    Bspline,
    /// (1 - r/re)^3, the kernel of Shakibaeinia & Jin's WC-MPS (§5.1).
    Poly3,
}

/// Pressure-gradient form (docs/method.md §1.3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GradientKind {
    /// G1: P_j - P̂_i with the local minimum pressure (seed Eq. 6 with Eq. 9).
    MinPressure,
    /// G2: P_j + P_i, Toyoda et al. 2005 (seed Eq. 10).
    Toyoda,
    /// CMPS: (P_i + P_j) - (P̂_i + P̂_j), Khayyer & Gotoh 2008, the
    /// momentum-conservative form of G1 (docs/method.md §1.3.1).
    Cmps,
}

/// Laplacian of the PPE (docs/method.md §2.4.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LaplacianKind {
    /// (2d/(lambda n0)) sum_j (phi_j - phi_i) w(r_ij) (Koshizuka & Oka 1996).
    Standard,
    /// HL, Khayyer & Gotoh (2010): a_HL sum_j (phi_j - phi_i) (w'' - w'/r),
    /// normalised on the lattice (a departure from the paper's 1/n0).
    HigherOrder,
}

/// Wall treatment (docs/method.md §3.2, §3.5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WallKind {
    /// BC-A: lattice wall and dummy particles (staircase on slopes).
    Staircase,
    /// BC-B: curve-conforming wall and dummy layers. On the flat,
    /// lattice-aligned walls of the tank and the dam break the conforming
    /// layers are the staircase's rows, so there `curved` is `staircase` by
    /// construction (the box builds one set of walls for both; a test holds
    /// the two runs bitwise equal).
    Curved,
    /// BC-C: one wall layer plus wall-weight tables for the missing dummies:
    /// one curve-conforming layer on the ogee, the staircase's wall row on
    /// the box of the tank and the dam break (with its corner, §3.5).
    WallWeight,
}

/// Linear solver of the PPE (docs/method.md §2.4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SolverKind {
    /// Conjugate gradients with an incomplete-Cholesky IC(0) preconditioner.
    Iccg,
    /// IC(0) plus a coarse-grid correction on aggregates of particles
    /// (src/ppe/coarse.rs): iterations that grow much slower with N.
    IccgTwoLevel,
    /// Jacobi plus the same coarse-grid correction
    /// (src/ppe/jacobi_two_level.rs): no factorisation, every pass parallel.
    JacobiTwoLevel,
    /// Conjugate gradients with a Jacobi (diagonal) preconditioner.
    JacobiCg,
    /// faer's supernodal sparse Cholesky factorisation.
    Direct,
}

/// PPE source term (docs/method.md §2.4 table).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SourceKind {
    /// S0 (seed Eq. 15): (gamma_s/dt^2)(n* - n0)/n0, gamma_s = `source_relaxation`
    /// (1 gives the standard source, < 1 the relaxed S0r).
    Density,
    /// S1 (Tanaka & Masunaga 2010): -(1/dt) div u* + (gamma/dt^2)(n^k - n0)/n0,
    /// gamma = `source_relaxation`. The exact published coefficient is
    /// UNVERIFIED (docs/method.md §2.4); 0.01 is the range's low end.
    DivergenceDensity,
    /// HS, Khayyer & Gotoh (2009): (1/(n0 dt)) Dn*/Dt, the exact rate of
    /// the number density at (r*, u*) in place of (n* - n0)/dt
    /// (docs/method.md §2.4.1); `source_relaxation` is not used.
    HigherOrder,
    /// ECS, Khayyer & Gotoh (2011): HS plus |(n^k - n0)/n0| (1/(n0 dt))
    /// (Dn/Dt)^k and |(dt/n0)(Dn/Dt)^k| (1/dt^2)(n^k - n0)/n0, the
    /// error-compensating terms (docs/method.md §2.4.1; the form is
    /// UNVERIFIED against the paper's text).
    ErrorCompensating,
}

/// Free-surface rule (docs/method.md §3.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SurfaceRule {
    /// F1: Surface if n* < beta n0.
    Density,
    /// F3: Surface if n* < beta n0 and the neighbour centroid is off by more
    /// than `surface_theta` l0 (the nearly-symmetric-arrangement idea; rescues
    /// the second row when re_n = 3.1).
    DensityCentroid,
    /// F5 [PROJ] (docs/method.md §2.5.1): F1 for fluid particles; a wall
    /// particle is Surface only if, besides n* < beta n0, no Inner fluid
    /// particle lies within re_n. A wall under coherent (Inner) fluid is
    /// wet: no air reaches it, whatever its own n* (which drops as soon as
    /// a sheet lifts by a fraction of l0 off a convex crest), so it stays
    /// a PPE unknown and can carry the suction that holds the sheet.
    WetWalls,
    /// F6 [PROJ] (docs/method.md §2.5.1): F5, and a fluid particle whose
    /// missing neighbours lie toward a wall within re_n is Inner: the void
    /// between a sheet and the wall it is lifting from is a gap the PPE must
    /// close with suction, not air at P = 0 (beneath a sheet attached
    /// upstream no air can reach it).
    WallGap,
}

/// Dummy-particle pressure (docs/method.md §3.3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DummyPressure {
    /// D0: dummies are skipped in the Laplacian and the gradient.
    Skip,
    /// D1: P_j = P_i + rho g·r_ij, hydrostatic extrapolation (a Neumann condition).
    Hydrostatic,
    /// D2 (docs/method.md §3.3, §2.5.1): P_j = P_i + rho (g·r_ij + kappa
    /// |u_t|^2 n·r_ij), D1 plus the centripetal term of a flow along a
    /// curved wall (kappa > 0 convex, n the wall normal, u_t the
    /// tangential speed of the fluid at i). On flat walls it is D1.
    Centripetal,
}

/// Which neighbours P̂_i of the min-pressure gradient (seed Eq. 9) is the
/// minimum over (docs/method.md §2.5.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PHat {
    /// G1 as the seed writes it: i and its fluid and wall neighbours within
    /// re_grad.
    All,
    /// [PROJ] i and its fluid neighbours only. A wall particle whose
    /// pressure lies below every fluid pressure near it then attracts the
    /// fluid (its P_j - P̂_i < 0) instead of lowering P̂_i, which under G1
    /// turns the dummies behind it, at P_i + rho g·r_ij, into a repulsion
    /// from the wall of about P_i - P_wall.
    Fluid,
    /// [PROJ] G1, but P̂_i = 0 where i or a fluid neighbour within re_grad
    /// is a Surface particle. A truncated support counts its missing
    /// neighbours at P̂_i; beside a free surface they are air at P = 0. G1
    /// with suction kept counts them at the suction, and pushes the
    /// particles near the surface out of the fluid by about (P_i - P̂_i)
    /// per l0. Identical to G1 when no pressure is negative.
    SurfaceZero,
    /// [PROJ] G1, but P̂_i = 0 at a Surface particle i only: the free
    /// surface is not pushed out of the fluid by the suction below it (it
    /// is pulled in by it), while every Inner particle keeps G1's
    /// repulsive form. Identical to G1 when no pressure is negative.
    SurfaceOnly,
}

/// WC-MPS: where an inflow particle's pressure comes from (docs/method.md
/// §5.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InflowPressure {
    /// The equation of state on its summed n, as every other particle (the
    /// §5 baseline); the domain's upstream edge truncates that n.
    NumberDensity,
    /// rho |g| (y_top - y), the hydrostatic pressure of its depth below the
    /// inflow surface (gravity ramp included) [PROJ].
    Hydrostatic,
}

/// WC-MPS: the time integration of the explicit step (docs/method.md §5.3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WcScheme {
    /// Symplectic Euler on P^k (the §5 baseline) [PROJ].
    SymplecticEuler,
    /// The predictor-corrector of Shakibaeinia's codes (MPARS, Voxar-MPS
    /// [SRC]): half the pressure gradient from the last step's pressure in
    /// the predictor, half from the equation of state at the predicted
    /// positions in the corrector, and the move from r^k with the
    /// corrected velocity.
    PredictorCorrector,
}

/// What happens to negative pressures after the solve (docs/method.md §2.5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NegativePressure {
    /// C1: P <- max(P, 0).
    Clamp,
    /// C0: keep negative pressures.
    Keep,
    /// C3 [PROJ] (docs/method.md §2.5.1): clamp where a Surface particle is
    /// within re_n, keep negative pressures elsewhere. Next to a free
    /// surface the truncated kernel makes n* < n0 without any expansion,
    /// so the density source there asks for suction that is not physical;
    /// away from it (a full kernel support, walls included) a negative
    /// pressure is the fluid's own, such as the suction that holds a sheet
    /// to a convex crest.
    SurfaceBand,
}

/// How the pressure is found (docs/method.md §2 and §5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PressureKind {
    /// I-MPS: the pressure Poisson equation of the projection step (§2.1).
    Implicit,
    /// WC-MPS (Shakibaeinia & Jin 2010, §5): P from the Tait equation of
    /// state on the number density, explicit (symplectic Euler) step.
    WeaklyCompressible,
}

/// Collision model (docs/method.md §2.3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Collision {
    pub enabled: bool,
    /// alpha_col: pairs closer than `distance` * l0 and approaching collide.
    pub distance: f64,
    /// e_r: restitution coefficient of the impulse.
    pub restitution: f64,
    /// Also collide with the wall surface itself [PROJ] (docs/method.md
    /// §2.3): a fluid particle that has crossed the wall curve (phi < 0)
    /// while moving into the wall gets the impulse of a wall particle of
    /// infinite mass along the wall normal. The pair rule alone lets a
    /// particle pass midway between two wall particles 1 l0 apart (its
    /// distance to each is 0.5 l0, the collision distance); a lone spray
    /// particle feels no pressure there (it and the dry wall are Surface,
    /// P = 0), so it went through the wall, as the ogee's first surge did
    /// at the toe and the Buchner dam break's jet did at its impact. On by
    /// default since 2026-12-21 (docs/method.md §2.3 gives the measurements).
    pub walls: bool,
}

impl Default for Collision {
    fn default() -> Self {
        Collision {
            enabled: true,
            distance: 0.5,
            restitution: 0.2,
            walls: true,
        }
    }
}

/// How to solve: every choice of docs/method.md §8 that this build supports.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Variant {
    /// A label for reports.
    pub name: String,
    pub kernel: KernelKind,
    pub gradient: GradientKind,
    /// re_n, re_grad, re_lap in units of l0 (docs/method.md §1.2; our default 3.1/3.1/3.1).
    /// re_lap also serves the viscosity.
    pub re_n: f64,
    pub re_grad: f64,
    pub re_lap: f64,
    /// beta: free-surface threshold, Surface if n* < beta n0 (seed Eq. 18, rule F1).
    pub beta: f64,
    pub surface: SurfaceRule,
    /// theta_c of rule F3: the centroid threshold NPCD in units of l0.
    pub surface_theta: f64,
    /// beta_N of the neighbour-count test (rule F2, docs/method.md §3.1):
    /// a fluid particle that the density test flags Surface stays Inner
    /// while it has at least beta_N N0 neighbours within re_n (N0: the
    /// lattice count); 0 = no count test (the default). 0.85 in PolyMPS.
    pub surface_count: f64,
    pub wall: WallKind,
    pub dummy_pressure: DummyPressure,
    /// min_pressure gradient: the neighbours P̂_i is the minimum over
    /// ("all" as seed Eq. 9, or "fluid"); no effect on other forms.
    pub p_hat: PHat,
    pub solver: SolverKind,
    /// Relative residual tolerance ||r|| <= tolerance ||b|| of the iterative solvers,
    /// on the matrix with f32 entries (`ppe::Entry`): on the unrounded one the
    /// rounding alone leaves 1e-7 to 3e-7 (measured on an example PPE,
    /// `ppe::Entry`), so tighter tolerances approach the rounded matrix's
    /// solution, not the f64 one.
    pub tolerance: f64,
    /// jacobi_two_level, iccg_two_level: side of the aggregation cells of
    /// the coarse-grid correction, in units of l0 (raised to re_max where
    /// smaller).
    pub coarse_cell: f64,
    /// Iteration cap; when absent, max(2000, 10 sqrt(N_u)) (docs/method.md §2.4).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_iterations: Option<usize>,
    pub source: SourceKind,
    /// The PPE's Laplacian (`standard` or HL `higher_order`, §2.4.1).
    pub laplacian: LaplacianKind,
    /// gamma_s of the density source (S0: 1 = standard; S1: gamma, e.g. 0.01).
    pub source_relaxation: f64,
    /// alpha_c (1/Pa): weak-compressibility term alpha_c/dt^2 on the PPE diagonal.
    pub compressibility: f64,
    pub negative_pressure: NegativePressure,
    /// A of the Fickian particle shifting dr = -A |u| dt l0 grad C at the
    /// end of each I-MPS step (Lind et al. 2012 in MPS form,
    /// `solver/shifting.rs`, docs/method.md §2.5.1); 0 = none (the default).
    pub shifting: f64,
    /// nu (m^2/s): kinematic viscosity; 0 switches the viscous term off.
    pub viscosity: f64,
    /// C_CFL: dt <= cfl * l0 / max(|u|_max, U_ref) (docs/method.md §2.6).
    pub cfl: f64,
    /// Fixed time step in seconds; when absent the CFL limit is used every step.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dt: Option<f64>,
    /// Every this many steps the particles are renumbered in cell order
    /// (cells of side l0, row by row: memory locality and a better IC(0)
    /// ordering); 0 = never. Not a change of method, but of the summation
    /// order and of the order in which the collision model (§2.3, a
    /// sequential sweep over pairs in index order) applies its impulses.
    pub reorder_interval: usize,
    pub collision: Collision,
    /// implicit (I-MPS, the PPE) | weakly_compressible (WC-MPS, §5).
    pub pressure: PressureKind,
    /// WC-MPS: c0 = sound_speed_factor * U_max, U_max the scene's reference
    /// speed (§5: c0 >= 10 U_max).
    pub sound_speed_factor: f64,
    /// WC-MPS: c0 in m/s, overriding the factor; 0 = from the factor.
    pub sound_speed: f64,
    /// WC-MPS: dt <= acoustic_cfl * l0 / (c0 + |u|_max) (§5, 0.1-0.25 in the literature).
    pub acoustic_cfl: f64,
    /// WC-MPS: gamma_T of the Tait equation of state (§5: 7).
    pub tait_gamma: f64,
    /// WC-MPS: alpha of an artificial viscosity nu_art = alpha c0 l0 / 8
    /// added to `viscosity` (0 = none, the §5 baseline). Not part of
    /// Shakibaeinia & Jin's method as §5 describes it [PROJ; UNVERIFIED].
    pub artificial_viscosity: f64,
    /// WC-MPS: delta of the density diffusion (docs/method.md §5.2): n is
    /// advanced by the continuity equation with the delta-SPH diffusion of
    /// Molteni & Colagrossi (2009) in MPS form, with the hydrostatic
    /// correction of Fourtakas et al. (2019); 0 = n summed from the
    /// positions every step (the §5 baseline). 0.1 is the usual value.
    pub density_diffusion: f64,
    /// WC-MPS: the inflow buffer's pressure, "number_density" (the §5
    /// baseline) or "hydrostatic" (docs/method.md §5.2).
    pub inflow_pressure: InflowPressure,
    /// WC-MPS: "symplectic_euler" (the §5 baseline) or
    /// "predictor_corrector" (docs/method.md §5.3).
    pub wc_scheme: WcScheme,
}

impl Default for Variant {
    fn default() -> Self {
        Variant {
            name: "default".into(),
            // The seed's Wendland kernel: on the 5 s tank it gave
            // pressure_l2_rel 0.028 against 0.039 for the standard kernel
            // (reports/tank_variants); docs/method.md §8 proposes Std.
            kernel: KernelKind::Wendland,
            gradient: GradientKind::MinPressure,
            // docs/method.md §1.2 proposes 2.1/2.1/3.1; measured on the 5 s
            // tank (H/l0 = 40) that choice let kinetic energy grow from the
            // free-surface corners, while 3.1/3.1/3.1 stayed stable (README).
            re_n: 3.1,
            re_grad: 3.1,
            re_lap: 3.1,
            beta: 0.97,
            surface: SurfaceRule::Density,
            surface_theta: 0.2,
            surface_count: 0.0,
            wall: WallKind::Staircase,
            dummy_pressure: DummyPressure::Hydrostatic,
            p_hat: PHat::All,
            // Measured (README, "Performance"): the coarse-grid correction
            // keeps the PCG iterations nearly flat in N where IC(0) alone
            // grows like sqrt(N); with it, Jacobi needs a third more
            // iterations than IC(0) but no factorisation and no sequential
            // sweeps: 1.15-1.47x the speed of `iccg_two_level` from 1.3e4
            // to 1e6 particles.
            solver: SolverKind::JacobiTwoLevel,
            // Measured (reports/performance/tolerance.md): from 1e-10 to
            // 1e-4 the tank pressure error and the dam-break errors do not
            // move beyond their run-to-run spread; 1e-6 needs about 30 %
            // fewer iterations than the spec's 1e-8. Not so on the ogee:
            // its C comes out 1.4-1.6 % below the lowest of 1e-7, 1e-8
            // and 1e-10 at 1e-6 (reports/ogee).
            tolerance: 1e-6,
            max_iterations: None,
            coarse_cell: 4.0,
            source: SourceKind::Density,
            laplacian: LaplacianKind::Standard,
            // gamma_s = 0.2 as in MPS-Basic [SRC]; the unrelaxed S0 (1.0)
            // diverged on the tank within 0.3 s (README, "Defaults").
            source_relaxation: 0.2,
            compressibility: 1e-9,
            negative_pressure: NegativePressure::Clamp,
            shifting: 0.0,
            viscosity: 1e-6,
            cfl: 0.2,
            dt: None,
            reorder_interval: REORDER_INTERVAL,
            collision: Collision::default(),
            pressure: PressureKind::Implicit,
            sound_speed_factor: 10.0,
            sound_speed: 0.0,
            acoustic_cfl: 0.1,
            tait_gamma: 7.0,
            artificial_viscosity: 0.0,
            density_diffusion: 0.0,
            inflow_pressure: InflowPressure::NumberDensity,
            wc_scheme: WcScheme::SymplecticEuler,
        }
    }
}

/// Default of `reorder_interval` (steps between renumberings in cell order).
/// Measured on the dam break, one thread, t_end = 0.3 s, paired runs
/// (`examples/reorder_ab.rs`, cells of side l0): particle-steps per
/// CPU-second +9-10 % at H/l0 = 50 and +13 % at H/l0 = 100 against no
/// renumbering, mostly fewer IC(0)-PCG iterations (23.2 -> 17.9 and
/// 40.7 -> 32.0 per step); tank and ogee within 2 %. At H/l0 = 50 every
/// 10, 20 and 50 steps tie, 100 gives a point less.
pub const REORDER_INTERVAL: usize = 20;

/// Keys whose default is "absent" (`Option`), so that `--set` knows them.
const VARIANT_OPTIONAL_KEYS: &[&str] = &["max_iterations", "dt"];

impl Variant {
    /// Checks every value against its allowed range; `origin` says where the
    /// values came from (a file, possibly with `--set` overrides).
    pub fn validate(&self, origin: &str) -> Result<(), ConfigError> {
        let bad = |key: &str, value: String, allowed: &str| ConfigError::Invalid {
            origin: origin.to_string(),
            key: key.into(),
            value,
            allowed: allowed.into(),
        };
        if !(self.beta > 0.0 && self.beta < 1.0) {
            return Err(bad("beta", self.beta.to_string(), "allowed: 0 < beta < 1"));
        }
        if !(self.surface_theta > 0.0 && self.surface_theta < 1.0) {
            return Err(bad(
                "surface_theta",
                self.surface_theta.to_string(),
                "allowed: 0 < surface_theta < 1 (in units of l0)",
            ));
        }
        if !(self.surface_count >= 0.0 && self.surface_count < 1.0) {
            return Err(bad(
                "surface_count",
                self.surface_count.to_string(),
                "allowed: 0 <= surface_count < 1 (a fraction of N0; 0 = off)",
            ));
        }
        for (key, re) in [
            ("re_n", self.re_n),
            ("re_grad", self.re_grad),
            ("re_lap", self.re_lap),
        ] {
            if !(re > 1.0 && re <= 6.0) {
                return Err(bad(key, re.to_string(), "allowed: 1 < re/l0 <= 6"));
            }
        }
        if !(self.tolerance > 0.0 && self.tolerance < 1.0) {
            return Err(bad(
                "tolerance",
                self.tolerance.to_string(),
                "allowed: 0 < tolerance < 1",
            ));
        }
        if !(self.coarse_cell > 0.0 && self.coarse_cell.is_finite()) {
            return Err(bad(
                "coarse_cell",
                self.coarse_cell.to_string(),
                "allowed: a positive number (units of l0)",
            ));
        }
        if self.max_iterations == Some(0) {
            return Err(bad(
                "max_iterations",
                "0".into(),
                "allowed: a positive integer",
            ));
        }
        if self.laplacian == LaplacianKind::HigherOrder && self.wall == WallKind::WallWeight {
            return Err(bad(
                "laplacian",
                "\"higher_order\"".into(),
                "allowed with wall = \"wall_weight\": \"standard\" (the wall-weight tables are sums of w, not of HL's weight)",
            ));
        }
        if self.pressure == PressureKind::WeaklyCompressible {
            if self.laplacian != LaplacianKind::Standard {
                return Err(bad(
                    "laplacian",
                    enum_name(&self.laplacian),
                    "allowed with pressure = \"weakly_compressible\": \"standard\" (WC-MPS solves no PPE)",
                ));
            }
            if matches!(
                self.source,
                SourceKind::HigherOrder | SourceKind::ErrorCompensating
            ) {
                return Err(bad(
                    "source",
                    enum_name(&self.source),
                    "allowed with pressure = \"weakly_compressible\": \"density\" or \"divergence_density\" (WC-MPS solves no PPE)",
                ));
            }
        }
        if !(self.source_relaxation > 0.0 && self.source_relaxation <= 1.0) {
            return Err(bad(
                "source_relaxation",
                self.source_relaxation.to_string(),
                "allowed: 0 < source_relaxation <= 1",
            ));
        }
        if !(self.compressibility >= 0.0 && self.compressibility.is_finite()) {
            return Err(bad(
                "compressibility",
                self.compressibility.to_string(),
                "allowed: a finite alpha_c >= 0 in 1/Pa",
            ));
        }
        if !(0.0..=10.0).contains(&self.shifting) {
            return Err(bad(
                "shifting",
                self.shifting.to_string(),
                "allowed: 0 <= shifting <= 10 (Lind's A; 0 = no shifting, 2 the usual value)",
            ));
        }
        if self.shifting > 0.0 && self.pressure != PressureKind::Implicit {
            return Err(bad(
                "shifting",
                self.shifting.to_string(),
                "allowed: 0 unless pressure = \"implicit\" (shifting is implemented for I-MPS only)",
            ));
        }
        if !(self.viscosity >= 0.0 && self.viscosity.is_finite()) {
            return Err(bad(
                "viscosity",
                self.viscosity.to_string(),
                "allowed: nu >= 0 in m^2/s",
            ));
        }
        if !(self.cfl > 0.0 && self.cfl <= 1.0) {
            return Err(bad("cfl", self.cfl.to_string(), "allowed: 0 < cfl <= 1"));
        }
        if let Some(dt) = self.dt {
            if !(dt > 0.0 && dt.is_finite()) {
                return Err(bad(
                    "dt",
                    dt.to_string(),
                    "allowed: a fixed time step dt > 0 in seconds",
                ));
            }
        }
        self.validate_wc(&bad)?;
        let c = &self.collision;
        if !(c.distance > 0.0 && c.distance < 1.0) {
            return Err(bad(
                "collision.distance",
                c.distance.to_string(),
                "allowed: 0 < distance < 1 (in units of l0)",
            ));
        }
        if !(0.0..=1.0).contains(&c.restitution) {
            return Err(bad(
                "collision.restitution",
                c.restitution.to_string(),
                "allowed: 0 <= restitution <= 1",
            ));
        }
        Ok(())
    }
}

impl Variant {
    /// The WC-MPS keys (§5), checked whatever `pressure` is so that a bad
    /// value never waits for the day the switch is flipped.
    fn validate_wc(
        &self,
        bad: &dyn Fn(&str, String, &str) -> ConfigError,
    ) -> Result<(), ConfigError> {
        // A factor >= 10 keeps Mach <= 0.1 and, because every scene's U_max
        // is at least sqrt(g H), also c0 >= 10 sqrt(g H) (§5).
        if !(self.sound_speed_factor >= 10.0 && self.sound_speed_factor <= 1000.0) {
            return Err(bad(
                "sound_speed_factor",
                self.sound_speed_factor.to_string(),
                "allowed: 10 <= sound_speed_factor <= 1000 (c0 / U_max, docs/method.md §5)",
            ));
        }
        if !(self.sound_speed >= 0.0 && self.sound_speed <= 1e4) {
            return Err(bad(
                "sound_speed",
                self.sound_speed.to_string(),
                "allowed: 0 <= sound_speed <= 1e4 m/s (0 = sound_speed_factor * U_max)",
            ));
        }
        if !(self.acoustic_cfl > 0.0 && self.acoustic_cfl <= 1.0) {
            return Err(bad(
                "acoustic_cfl",
                self.acoustic_cfl.to_string(),
                "allowed: 0 < acoustic_cfl <= 1",
            ));
        }
        if !(self.tait_gamma >= 1.0 && self.tait_gamma <= 10.0) {
            return Err(bad(
                "tait_gamma",
                self.tait_gamma.to_string(),
                "allowed: 1 <= tait_gamma <= 10",
            ));
        }
        if !(0.0..=1.0).contains(&self.artificial_viscosity) {
            return Err(bad(
                "artificial_viscosity",
                self.artificial_viscosity.to_string(),
                "allowed: 0 <= artificial_viscosity <= 1 (alpha; nu_art = alpha c0 l0 / 8)",
            ));
        }
        if self.artificial_viscosity > 0.0 && self.pressure != PressureKind::WeaklyCompressible {
            return Err(bad(
                "artificial_viscosity",
                self.artificial_viscosity.to_string(),
                "allowed: 0 unless pressure = \"weakly_compressible\" (I-MPS has no sound speed)",
            ));
        }
        if !(0.0..=1.0).contains(&self.density_diffusion) {
            return Err(bad(
                "density_diffusion",
                self.density_diffusion.to_string(),
                "allowed: 0 <= density_diffusion <= 1 (delta; 0 = n summed from the positions, 0.1 the usual value)",
            ));
        }
        if self.inflow_pressure != InflowPressure::NumberDensity
            && self.pressure != PressureKind::WeaklyCompressible
        {
            return Err(bad(
                "inflow_pressure",
                enum_name(&self.inflow_pressure),
                "allowed: \"number_density\" unless pressure = \"weakly_compressible\" (I-MPS solves the inflow's pressure in the PPE)",
            ));
        }
        if self.wc_scheme != WcScheme::SymplecticEuler {
            if self.pressure != PressureKind::WeaklyCompressible {
                return Err(bad(
                    "wc_scheme",
                    enum_name(&self.wc_scheme),
                    "allowed: \"symplectic_euler\" unless pressure = \"weakly_compressible\" (the I-MPS step is the projection of §2)",
                ));
            }
            if self.density_diffusion > 0.0 {
                return Err(bad(
                    "wc_scheme",
                    enum_name(&self.wc_scheme),
                    "allowed: \"symplectic_euler\" with density_diffusion > 0 (the evolved n is advanced once a step, from r^k, §5.2)",
                ));
            }
        }
        if self.density_diffusion > 0.0 && self.pressure != PressureKind::WeaklyCompressible {
            return Err(bad(
                "density_diffusion",
                self.density_diffusion.to_string(),
                "allowed: 0 unless pressure = \"weakly_compressible\" (I-MPS does not evolve n)",
            ));
        }
        Ok(())
    }
}

/// The TOML spelling of a unit enum value.
pub fn enum_name<T: Serialize>(value: &T) -> String {
    match toml::Value::try_from(value) {
        Ok(toml::Value::String(s)) => s,
        _ => "?".into(),
    }
}

impl ConfigError {
    /// A key whose value is not allowed: `origin` names the file (and
    /// `--set`), `allowed` says what is.
    pub fn invalid(origin: &str, key: &str, value: impl std::fmt::Display, allowed: &str) -> Self {
        ConfigError::Invalid {
            origin: origin.into(),
            key: key.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}
