//! Stability diagnostics and the "diverged" rule of docs/method.md §6.5.
//!
//! The solver measures, every step, the quantities in [`Checks`]; the
//! [`Guard`] keeps the consecutive-step counters and decides OK, WARN or
//! DIVERGED. A diverged run is a result: its reason, step and time are
//! recorded, not hidden.

use crate::math::Real;
use crate::particles::{Flag, Kind};
use serde::{Deserialize, Serialize};

/// The neighbour part of the per-step checks for one fluid particle: the
/// squared distance to its nearest neighbour (close pairs, §6.5) and
/// whether a Surface, wall or dummy particle lies within 1.5 l0 (the
/// interior set of §6 is Inner fluid without one).
#[derive(Clone, Copy, Debug)]
pub struct Proximity {
    pub d2min: Real,
    pub boundary_near: bool,
    /// (1.5 l0)^2.
    near2: Real,
}

impl Proximity {
    pub fn new(l0: Real) -> Self {
        Proximity {
            d2min: Real::MAX,
            boundary_near: false,
            near2: (1.5 * l0) * (1.5 * l0),
        }
    }

    /// Takes in a neighbour at squared distance `d2`.
    #[inline(always)]
    pub fn pair(&mut self, d2: Real, kind: Kind, flag: Flag) {
        self.d2min = self.d2min.min(d2);
        self.boundary_near |= d2 < self.near2 && !(kind == Kind::Fluid && flag != Flag::Surface);
    }
}

/// What the solver measured in one step, for the guard.
#[derive(Clone, Copy, Debug, Default)]
pub struct Checks {
    pub non_finite: bool,
    pub ppe_converged: bool,
    pub max_speed: f64,
    pub kinetic_energy: f64,
    /// Fluid particles with phi < 0 (inside the solid), and the deepest phi.
    pub penetrating: usize,
    pub min_phi: f64,
    /// Fluid particles whose nearest neighbour is closer than 0.3 l0, and the
    /// smallest nearest-neighbour distance (in units of l0).
    pub close_pairs: usize,
    pub min_distance: f64,
    /// <n/n0> - 1 over interior fluid particles.
    pub density_drift: f64,
    /// u_max dt / l0.
    pub courant: f64,
    pub lost: usize,
    pub fluid: usize,
    /// Inner particles whose negative pressure was clamped, and the Inner count.
    pub clamped: usize,
    pub inner: usize,
}

/// Scene constants the thresholds depend on.
#[derive(Clone, Copy, Debug)]
pub struct Limits {
    /// U_cap = 3 sqrt(2 g dH_max) + U_in.
    pub u_cap: f64,
    /// E_av: the energy available to the flow.
    pub e_available: f64,
    pub l0: f64,
    pub fixed_dt: bool,
}

/// Warning counts over the run, per check.
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct Warnings {
    pub ppe_not_converged: usize,
    pub speed: usize,
    pub energy: usize,
    pub penetration: usize,
    pub close_pairs: usize,
    pub density_drift: usize,
    pub courant: usize,
    pub lost: usize,
    pub clamped_fraction: usize,
}

/// The verdict that stops a run.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Divergence {
    pub reason: String,
    pub step: usize,
    pub time: f64,
}

/// The rule of §6.5 behind a [`Divergence`] reason written by
/// [`Guard::check`], as a short name ("speed", "energy", ...) for report
/// tables; "other" for a text this module did not write. The needles are
/// taken from the reason texts below, so the two stay in one place.
pub fn rule_of(reason: &str) -> &'static str {
    const RULES: [(&str, &str); 9] = [
        ("NaN or Inf", "non-finite"),
        ("PPE did not converge", "PPE"),
        ("max speed", "speed"),
        ("kinetic energy", "energy"),
        ("inside the wall", "penetration"),
        ("closer than", "close pairs"),
        ("number density off n0", "density drift"),
        ("Courant number", "Courant"),
        ("left the domain", "lost"),
    ];
    RULES
        .iter()
        .find(|(needle, _)| reason.contains(needle))
        .map_or("other", |(_, rule)| rule)
}

/// Consecutive-step counters and warning totals.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Guard {
    ppe_fail_run: usize,
    speed_run: usize,
    drift_run: usize,
    pub warnings: Warnings,
}

impl Guard {
    /// Applies the table of §6.5 to one step; `Some` stops the run.
    pub fn check(
        &mut self,
        c: &Checks,
        lim: &Limits,
        step: usize,
        time: f64,
    ) -> Option<Divergence> {
        let w = &mut self.warnings;
        let stop = |reason: String| Some(Divergence { reason, step, time });
        if c.non_finite {
            return stop("NaN or Inf in positions, velocities or pressures".into());
        }
        if c.ppe_converged {
            self.ppe_fail_run = 0;
        } else {
            w.ppe_not_converged += 1;
            self.ppe_fail_run += 1;
            if self.ppe_fail_run >= 3 {
                return stop("PPE did not converge in 3 consecutive steps".into());
            }
        }
        if c.max_speed > lim.u_cap {
            w.speed += 1;
            self.speed_run += 1;
            if c.max_speed > 10.0 * lim.u_cap {
                return stop(format!(
                    "max speed {:.3} m/s exceeds 10 U_cap = {:.3} m/s",
                    c.max_speed,
                    10.0 * lim.u_cap
                ));
            }
            if self.speed_run >= 20 {
                return stop(format!(
                    "max speed above U_cap = {:.3} m/s for 20 consecutive steps",
                    lim.u_cap
                ));
            }
        } else {
            self.speed_run = 0;
        }
        if c.kinetic_energy > lim.e_available {
            w.energy += 1;
            if c.kinetic_energy > 2.0 * lim.e_available {
                return stop(format!(
                    "kinetic energy {:.4e} J/m exceeds twice the available energy {:.4e} J/m",
                    c.kinetic_energy, lim.e_available
                ));
            }
        }
        if c.penetrating > 0 {
            w.penetration += 1;
            if c.penetrating as f64 > 0.005 * c.fluid as f64 || c.min_phi < -lim.l0 {
                return stop(format!(
                    "{} fluid particles inside the wall (deepest {:.2} l0)",
                    c.penetrating,
                    c.min_phi / lim.l0
                ));
            }
        }
        if c.close_pairs > 0 {
            w.close_pairs += 1;
            if c.close_pairs as f64 > 0.01 * c.fluid as f64 || c.min_distance < 0.05 {
                return stop(format!(
                    "{} fluid particles closer than 0.3 l0 to a neighbour (closest {:.3} l0)",
                    c.close_pairs, c.min_distance
                ));
            }
        }
        if c.density_drift.abs() > 0.02 {
            w.density_drift += 1;
        }
        if c.density_drift.abs() > 0.05 {
            self.drift_run += 1;
            if self.drift_run >= 50 {
                return stop(format!(
                    "interior number density off n0 by {:.3} for 50 consecutive steps",
                    c.density_drift
                ));
            }
        } else {
            self.drift_run = 0;
        }
        if lim.fixed_dt && c.courant > 0.3 {
            w.courant += 1;
            if c.courant > 1.0 {
                return stop(format!(
                    "Courant number {:.2} > 1 with a fixed dt",
                    c.courant
                ));
            }
        }
        if c.lost > 0 {
            w.lost += 1;
            if c.lost as f64 > 0.01 * c.fluid as f64 {
                return stop(format!("{} particles left the domain", c.lost));
            }
        }
        if c.inner > 0 && c.clamped as f64 > 0.2 * c.inner as f64 {
            w.clamped_fraction += 1;
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every stop that `Guard::check` can write is named by `rule_of`.
    #[test]
    fn every_stop_reason_has_a_rule() {
        let lim = Limits {
            u_cap: 1.0,
            e_available: 1.0,
            l0: 1.0,
            fixed_dt: true,
        };
        let ok = Checks {
            ppe_converged: true,
            fluid: 100,
            min_distance: 1.0,
            ..Checks::default()
        };
        let cases: [(Checks, usize, &str); 9] = [
            (
                Checks {
                    non_finite: true,
                    ..ok
                },
                1,
                "non-finite",
            ),
            (
                Checks {
                    ppe_converged: false,
                    ..ok
                },
                3,
                "PPE",
            ),
            (
                Checks {
                    max_speed: 11.0,
                    ..ok
                },
                1,
                "speed",
            ),
            (
                Checks {
                    kinetic_energy: 3.0,
                    ..ok
                },
                1,
                "energy",
            ),
            (
                Checks {
                    penetrating: 1,
                    min_phi: -2.0,
                    ..ok
                },
                1,
                "penetration",
            ),
            (
                Checks {
                    close_pairs: 1,
                    min_distance: 0.01,
                    ..ok
                },
                1,
                "close pairs",
            ),
            (
                Checks {
                    density_drift: 0.1,
                    ..ok
                },
                50,
                "density drift",
            ),
            (Checks { courant: 2.0, ..ok }, 1, "Courant"),
            (Checks { lost: 5, ..ok }, 1, "lost"),
        ];
        for (c, steps, rule) in cases {
            let mut guard = Guard::default();
            let stop = (0..steps).find_map(|s| guard.check(&c, &lim, s, 0.0));
            let d = stop.unwrap_or_else(|| panic!("{rule}: no stop"));
            assert_eq!(rule_of(&d.reason), rule, "{}", d.reason);
        }
        assert_eq!(rule_of("something else"), "other");
    }
}
