//! The numerical parameters of a run, derived once from the variant and
//! the scene (docs/method.md §1-§2): radii, n0 and lambda, the PPE's
//! settings, the time-step limits and the WC-MPS constants.

use super::wcmps;
use crate::config::{
    Collision, DummyPressure, InflowPressure, LaplacianKind, NegativePressure, PHat, PressureKind,
    SolverKind, SourceKind, SurfaceRule, Variant, WcScheme,
};
use crate::kernel::{Kernel, Radii};
use crate::math::{Real, Vec2};

/// Numerical parameters of a run, derived from the variant and the scene.
#[derive(Clone, Debug)]
pub struct Params {
    /// l0: the initial particle spacing (m).
    pub l0: Real,
    pub radii: Radii,
    /// beta of rule F1 (seed Eq. 18).
    pub beta: Real,
    pub surface: SurfaceRule,
    pub surface_theta: Real,
    /// beta_N of rule F2 (0 = off).
    pub surface_count: Real,
    /// nu (m^2/s).
    pub viscosity: Real,
    pub cfl: Real,
    pub fixed_dt: Option<Real>,
    /// Steps between renumberings of the particles in cell order (0 = never).
    pub reorder_interval: usize,
    pub collision: Collision,
    pub dummy: DummyPressure,
    /// Which neighbours P̂_i is the minimum over (`p_hat`).
    pub p_hat: PHat,
    pub negative: NegativePressure,
    /// A of the particle shifting (0 = none), `solver/shifting.rs`.
    pub shifting: Real,
    pub compressibility: Real,
    pub relaxation: Real,
    pub source: SourceKind,
    /// The PPE's Laplacian (standard or HL, docs/method.md §2.4.1).
    pub laplacian: LaplacianKind,
    pub solver: SolverKind,
    pub tolerance: Real,
    pub max_iterations: Option<usize>,
    /// Two-level solvers: aggregation cell side in units of l0.
    pub coarse_cells: Real,
    /// t_ramp: gravity grows linearly from 0 to g over [0, t_ramp] (§3.7).
    pub t_ramp: Real,
    /// a_f: the acceleration of the frame the scene is written in (a tank
    /// that accelerates, `TankConfig::acceleration`); the body force per
    /// unit mass is g - a_f, ramped with gravity. Zero for a frame at rest.
    pub frame_acceleration: Vec2,
    /// U_ref: the scene's characteristic speed (sqrt(g H)), a floor under
    /// |u|_max in the CFL limit so a fluid at rest does not get a huge dt.
    pub u_ref: Real,
    /// WC-MPS switches and constants (docs/method.md §5, `wcmps`).
    pub pressure: PressureKind,
    /// c0 (m/s): `sound_speed`, or `sound_speed_factor` * u_ref.
    pub sound_speed: Real,
    pub acoustic_cfl: Real,
    pub tait_gamma: Real,
    /// nu_art = alpha c0 l0 / 8 (m^2/s), the WC-MPS artificial viscosity
    /// (`artificial_viscosity` = alpha); 0 for I-MPS. The 1/8 is the 2-D
    /// factor of Monaghan's SPH equivalence nu = alpha h c / 8, used here
    /// with h = l0 on the MPS Laplacian [PROJ; UNVERIFIED].
    pub artificial_nu: Real,
    /// delta of the WC-MPS density diffusion (`density_diffusion`, §5.2);
    /// 0: n summed from the positions.
    pub density_diffusion: Real,
    /// WC-MPS: the inflow buffer's pressure (§5.2).
    pub inflow_pressure: InflowPressure,
    /// WC-MPS: the time integration (§5.3).
    pub wc_scheme: WcScheme,
}

impl Params {
    /// Side of the aggregation cells of the two-level solvers (m): `coarse_cell`
    /// l0, at least the coupling radius re_max so that A_c keeps a 3x3
    /// stencil (src/ppe/coarse.rs).
    pub fn coarse_cell_size(&self) -> Real {
        (self.coarse_cells * self.l0).max(1.0001 * self.radii.re_max())
    }

    /// The skin of the neighbour lists: they hold the pairs within
    /// re_max + skin, so that the list built at r* of one step serves the
    /// viscous term and the collision model at r^{k+1} of the next as long
    /// as no particle moved more than skin / 2 in the correction (a pair
    /// then comes at most `skin` closer). 0.05 l0 [PROJ]: measured on the
    /// dam break at H/l0 = 100, the largest correction move per step has a
    /// median of 0.002 l0 and exceeds 0.025 l0 in 0.5 % of the steps (those
    /// rebuild), and the wider radius adds 3 % pairs to the sums at r*.
    pub fn skin(&self) -> Real {
        0.05 * self.l0
    }

    pub fn new<K: Kernel>(v: &Variant, l0: Real, t_ramp: Real, u_ref: Real) -> Self {
        let c0 = wcmps::sound_speed(v, u_ref);
        Params {
            l0,
            radii: Radii::compute::<K>(v.re_n, v.re_grad, v.re_lap, l0),
            beta: v.beta,
            surface: v.surface,
            surface_theta: v.surface_theta,
            surface_count: v.surface_count,
            viscosity: v.viscosity,
            cfl: v.cfl,
            fixed_dt: v.dt,
            reorder_interval: v.reorder_interval,
            collision: v.collision.clone(),
            dummy: v.dummy_pressure,
            p_hat: v.p_hat,
            negative: v.negative_pressure,
            shifting: v.shifting,
            compressibility: v.compressibility,
            relaxation: v.source_relaxation,
            source: v.source,
            laplacian: v.laplacian,
            solver: v.solver,
            tolerance: v.tolerance,
            max_iterations: v.max_iterations,
            coarse_cells: v.coarse_cell,
            t_ramp,
            frame_acceleration: [0.0, 0.0],
            u_ref,
            pressure: v.pressure,
            sound_speed: c0,
            acoustic_cfl: v.acoustic_cfl,
            tait_gamma: v.tait_gamma,
            artificial_nu: v.artificial_viscosity * c0 * l0 / 8.0,
            density_diffusion: v.density_diffusion,
            inflow_pressure: v.inflow_pressure,
            wc_scheme: v.wc_scheme,
        }
    }
}
