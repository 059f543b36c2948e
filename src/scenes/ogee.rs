//! Flow over a WES ogee spillway with inflow and outflow (docs/method.md §9,
//! docs/method.md §3.5-§4, §6.3): a reservoir fed at x_in = -6 Hd, the
//! standard crest and a 60° straight face down to an apron that ends in an
//! outflow at 9 Hd. The head over the crest is an output; so are the
//! discharge coefficient, the time-averaged free surface and the wall
//! pressure along crest and face.

use serde::{Deserialize, Serialize};

use super::{Scene, SceneInfo};
use crate::boundary::curve::{CrestKind, OgeeGeometry};
use crate::boundary::walls::CurveDomain;
use crate::config::{ConfigError, Variant};
use crate::kernel::Kernel;
use crate::math::G;
use crate::operators::GradientForm;
use crate::run::{RunContext, RunError, RunOutput};
use crate::solver::Solver;

/// Crest shape of the upstream quadrant (docs/method.md §3.6).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Crest {
    /// Revised 3-arc crest (R = 0.5, 0.2, 0.04 Hd), smooth everywhere (DEFAULT).
    ThreeArc,
    /// 1952 2-arc crest, with a 27.8° kink at the vertical face.
    TwoArc,
}

/// Scene keys of `benchmarks/ogee_a.toml` and `benchmarks/ogee_b.toml`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OgeeConfig {
    /// Hd: design head (m); docs/method.md §9: 0.0508 m.
    pub hd: f64,
    /// P/Hd: crest height above the floor and the apron.
    pub p_over_hd: f64,
    /// Angle of the straight downstream face below the horizontal (degrees).
    pub face_angle_deg: f64,
    pub crest: Crest,
    /// q: imposed discharge per unit width (m²/s).
    pub q: f64,
    /// Resolution Hd/l0 (10 default; 20 works).
    pub hd_over_l0: f64,
    /// Inflow line x_in/Hd (rounded to the lattice aligned with the upstream face).
    pub x_in_over_hd: f64,
    /// Outflow line x_out/Hd on the apron.
    pub x_out_over_hd: f64,
    /// Initial head over the crest H0/Hd, which also fixes the inflow depth
    /// P + H0. 0 (default) means (q / 2.2)^(2/3), the head a discharge
    /// coefficient C = 2.2 m^0.5/s would give [MEM, a plausible value
    /// (ogee_wes_profile_notes.md §4), only a starting guess].
    pub head_guess_over_hd: f64,
    /// Start with a sheet on the crest, the face and the apron besides the
    /// reservoir at rest (docs/method.md §9): offset layers of the wall,
    /// moving along it at u = q/h with the thickness h = q / sqrt(2 g (H0 -
    /// y)) of a free fall from the initial head (floored at 2 l0). Without
    /// it the reservoir's front at x = 0 collapses over the crest like a
    /// dam break and shoots off it as a jet; in a one-phase model nothing
    /// then refills the space under the jet with suction.
    pub initial_sheet: bool,
    /// Upper limit of the run (s); it normally stops at steady state plus
    /// the averaging window.
    pub t_end: f64,
    /// t_ramp: gravity ramp (s), docs/method.md §3.7.
    pub t_ramp: f64,
    /// Time between samples of the profile, head and discharges (s).
    pub sample_interval: f64,
    /// Length of the windows compared by the steady-state test (s).
    pub steady_window: f64,
    /// Steady when, between two consecutive windows, the mean head changes
    /// by less than this fraction of itself and the section discharges by
    /// less than this fraction of q.
    pub steady_tolerance: f64,
    /// No steady state is declared before this time (s).
    pub steady_min_time: f64,
    /// Averaging window after steady state (s); docs/method.md §9: 0.5 s
    /// canonical, 2 s in benchmarks/ogee_{a,b}.toml (sampling error of C).
    pub average_window: f64,
    /// Times of the particle snapshots (s); a snapshot is also taken at the end.
    pub snapshot_times: Vec<f64>,
}

impl Default for OgeeConfig {
    fn default() -> Self {
        OgeeConfig {
            hd: 0.0508,
            p_over_hd: 4.0,
            face_angle_deg: 60.0,
            crest: Crest::ThreeArc,
            q: 0.0252,
            hd_over_l0: 10.0,
            x_in_over_hd: -6.0,
            x_out_over_hd: 9.0,
            head_guess_over_hd: 0.0,
            initial_sheet: false,
            t_end: 8.0,
            t_ramp: 0.1,
            sample_interval: 0.01,
            steady_window: 0.25,
            steady_tolerance: 0.03,
            steady_min_time: 1.0,
            average_window: 0.5,
            snapshot_times: vec![1.0],
        }
    }
}

impl OgeeConfig {
    /// H0: the initial head over the crest (m).
    pub fn head_guess(&self) -> f64 {
        if self.head_guess_over_hd > 0.0 {
            self.head_guess_over_hd * self.hd
        } else {
            (self.q / 2.2).powf(2.0 / 3.0)
        }
    }

    /// The spillway outline from `x_start` to `x_end` (m).
    pub fn geometry(&self, x_start: f64, x_end: f64) -> OgeeGeometry {
        OgeeGeometry {
            hd: self.hd,
            p: self.p_over_hd * self.hd,
            face_angle_deg: self.face_angle_deg,
            crest: match self.crest {
                Crest::ThreeArc => CrestKind::ThreeArc,
                Crest::TwoArc => CrestKind::TwoArc,
            },
            x_start,
            x_end,
        }
    }

    /// x of the vertical upstream face (m).
    pub fn x_face(&self) -> f64 {
        match self.crest {
            Crest::ThreeArc => -0.2818 * self.hd,
            Crest::TwoArc => -0.282 * self.hd,
        }
    }
}

impl Scene for OgeeConfig {
    const INFO: SceneInfo = SceneInfo {
        name: "ogee",
        headline: "discharge_coefficient",
        resolution_key: "hd_over_l0",
        report_metrics: &["mass_balance_error", "wall_pressure_roughness"],
        // Case B is the design head: the crest pressure there is close to
        // atmospheric (docs/method.md §9), so |crest_pressure_min| is an
        // error against the physics, with the mass balance.
        convergence_metrics: &["mass_balance_error", "crest_pressure_min"],
        takes_profile: true,
    };
    type Domain = CurveDomain;

    fn l0(&self) -> f64 {
        self.hd / self.hd_over_l0
    }

    /// P + H0: the reservoir's initial depth.
    fn water_height(&self) -> f64 {
        self.p_over_hd * self.hd + self.head_guess()
    }

    fn t_end(&self) -> f64 {
        self.t_end
    }

    fn set_resolution(&mut self, h_over_l0: f64) {
        self.hd_over_l0 = h_over_l0 * self.hd / self.water_height();
    }

    /// The reservoir from the inflow to the upstream face at depth P + H0,
    /// the flow over the crest and face (about H0 deep) to the outflow, the
    /// floor, face and apron as walls.
    fn particles_estimate(&self, wall_rows: f64) -> f64 {
        let (hd, p, h0) = (self.hd, self.p_over_hd * self.hd, self.head_guess());
        let upstream = (-self.x_in_over_hd * hd) * (p + h0);
        let downstream = self.x_out_over_hd * hd * h0;
        let wall = self.x_out_over_hd * hd - self.x_in_over_hd * hd + 2.0 * p;
        super::particles_of(upstream + downstream, wall, self.l0(), wall_rows)
    }

    fn solver<K: Kernel, Gr: GradientForm>(&self, variant: &Variant) -> Solver<K, Gr, CurveDomain> {
        super::ogee_run::solver(self, variant).solver
    }

    fn run<K: Kernel, Gr: GradientForm>(&self, ctx: RunContext) -> Result<RunOutput, RunError> {
        super::ogee_run::run::<K, Gr>(self, ctx)
    }

    fn validate(&self, origin: &str) -> Result<(), ConfigError> {
        let bad = |key: &str, value: f64, allowed: &str| {
            Err(ConfigError::invalid(origin, key, value, allowed))
        };
        let pos = |v: f64| v > 0.0 && v.is_finite();
        for (k, v, what) in [
            ("hd", self.hd, "allowed: hd > 0 (m)"),
            ("q", self.q, "allowed: q > 0 (m^2/s)"),
            ("t_end", self.t_end, "allowed: t_end > 0 (s)"),
            (
                "sample_interval",
                self.sample_interval,
                "allowed: sample_interval > 0 (s)",
            ),
            (
                "steady_window",
                self.steady_window,
                "allowed: steady_window > 0 (s)",
            ),
            (
                "steady_tolerance",
                self.steady_tolerance,
                "allowed: steady_tolerance > 0",
            ),
            (
                "average_window",
                self.average_window,
                "allowed: average_window > 0 (s)",
            ),
        ] {
            if !pos(v) {
                return bad(k, v, what);
            }
        }
        if !(self.hd_over_l0 >= 4.0 && self.hd_over_l0 <= 200.0) {
            return bad(
                "hd_over_l0",
                self.hd_over_l0,
                "allowed: 4 <= hd_over_l0 <= 200",
            );
        }
        if !(self.face_angle_deg > 10.0 && self.face_angle_deg < 85.0) {
            return bad(
                "face_angle_deg",
                self.face_angle_deg,
                "allowed: 10 < face_angle_deg < 85 (degrees below the horizontal)",
            );
        }
        // The face must reach the tangent point above the floor.
        let shape = self.geometry(-10.0 * self.hd, 10.0 * self.hd);
        let y_t = -shape.tangent_point()[1] / self.hd;
        if !(self.p_over_hd > y_t + 0.5 && self.p_over_hd <= 50.0) {
            return bad(
                "p_over_hd",
                self.p_over_hd,
                &format!(
                    "allowed: {:.3} < p_over_hd <= 50 (the crest curve meets the face {y_t:.3} Hd below the crest)",
                    y_t + 0.5
                ),
            );
        }
        if !(self.x_in_over_hd <= -2.0 && self.x_in_over_hd >= -100.0) {
            return bad(
                "x_in_over_hd",
                self.x_in_over_hd,
                "allowed: -100 <= x_in_over_hd <= -2 (upstream of the head section at -4 Hd is recommended)",
            );
        }
        let toe = shape.toe()[0] / self.hd;
        if !(self.x_out_over_hd > toe + 1.0 && self.x_out_over_hd <= 200.0) {
            return bad(
                "x_out_over_hd",
                self.x_out_over_hd,
                &format!(
                    "allowed: {:.3} < x_out_over_hd <= 200 (at least 1 Hd past the toe at {toe:.3} Hd)",
                    toe + 1.0
                ),
            );
        }
        if !(self.head_guess_over_hd >= 0.0 && self.head_guess_over_hd <= 5.0) {
            return bad(
                "head_guess_over_hd",
                self.head_guess_over_hd,
                "allowed: 0 (from q) or 0 < head_guess_over_hd <= 5",
            );
        }
        if !(self.t_ramp >= 0.0 && self.t_ramp < self.t_end) {
            return bad("t_ramp", self.t_ramp, "allowed: 0 <= t_ramp < t_end (s)");
        }
        if !(self.steady_min_time >= 0.0 && self.steady_min_time < self.t_end) {
            return bad(
                "steady_min_time",
                self.steady_min_time,
                "allowed: 0 <= steady_min_time < t_end (s)",
            );
        }
        if self.sample_interval > self.steady_window {
            return bad(
                "sample_interval",
                self.sample_interval,
                "allowed: sample_interval <= steady_window",
            );
        }
        if let Some(t) = self
            .snapshot_times
            .iter()
            .find(|t| !(**t > 0.0 && t.is_finite()))
        {
            return bad("snapshot_times", *t, "allowed: positive times (s)");
        }
        // U_in must stay well below the wave speed of the reservoir.
        let u_in = self.q / (self.p_over_hd * self.hd + self.head_guess());
        if u_in > 0.3 * (G * self.p_over_hd * self.hd).sqrt() {
            return bad(
                "q",
                self.q,
                "allowed: a discharge whose inflow speed q/(P + H0) is below 0.3 sqrt(g P)",
            );
        }
        Ok(())
    }
}
