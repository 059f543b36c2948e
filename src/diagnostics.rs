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
    /// Fluid particles whose nearest neighbour is closer than
    /// [`threshold::CLOSE_PAIR`] l0, and the smallest nearest-neighbour
    /// distance (in units of l0).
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

/// The thresholds of the table of §6.5, each named once: the guard's tests
/// and the reasons it writes both read them. [PROJ] where §6.5 leaves a
/// value open.
pub mod threshold {
    /// Consecutive unconverged PPE solves that stop a run.
    pub const PPE_FAIL_STEPS: usize = 3;
    /// max |u| above this many U_cap stops at once.
    pub const SPEED_FACTOR: f64 = 10.0;
    /// Consecutive steps above U_cap that stop a run.
    pub const SPEED_STEPS: usize = 20;
    /// Kinetic energy above this many E_av stops a run.
    pub const ENERGY_FACTOR: f64 = 2.0;
    /// Penetrating fluid above this fraction of the fluid stops a run ...
    pub const PENETRATION_FRACTION: f64 = 0.005;
    /// ... and so does one deeper than this (l0).
    pub const PENETRATION_DEPTH: f64 = 1.0;
    /// A fluid particle whose nearest neighbour is closer (l0) is a close pair.
    pub const CLOSE_PAIR: f64 = 0.3;
    /// Close pairs above this fraction of the fluid stop a run ...
    pub const CLOSE_FRACTION: f64 = 0.01;
    /// ... and so does a pair closer than this (l0).
    pub const CLOSE_MIN: f64 = 0.05;
    /// |<n/n0> - 1| of the interior above this warns ...
    pub const DRIFT_WARN: f64 = 0.02;
    /// ... above this counts toward a stop ...
    pub const DRIFT_STOP: f64 = 0.05;
    /// ... after this many consecutive steps.
    pub const DRIFT_STEPS: usize = 50;
    /// With a fixed dt: a Courant number above this warns, above
    /// `COURANT_STOP` it stops.
    pub const COURANT_WARN: f64 = 0.3;
    pub const COURANT_STOP: f64 = 1.0;
    /// Particles lost above this fraction of the fluid stop a run.
    pub const LOST_FRACTION: f64 = 0.01;
    /// Clamped negative pressures on more than this fraction of the Inner
    /// particles warn.
    pub const CLAMPED_FRACTION: f64 = 0.2;
}

use threshold::*;

/// The rule of §6.5 that stopped a run.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Rule {
    NonFinite,
    Ppe,
    Speed,
    Energy,
    Penetration,
    ClosePairs,
    DensityDrift,
    Courant,
    Lost,
}

impl Rule {
    pub const ALL: [Rule; 9] = [
        Rule::NonFinite,
        Rule::Ppe,
        Rule::Speed,
        Rule::Energy,
        Rule::Penetration,
        Rule::ClosePairs,
        Rule::DensityDrift,
        Rule::Courant,
        Rule::Lost,
    ];

    /// Short name for report tables.
    pub fn name(self) -> &'static str {
        match self {
            Rule::NonFinite => "non-finite",
            Rule::Ppe => "PPE",
            Rule::Speed => "speed",
            Rule::Energy => "energy",
            Rule::Penetration => "penetration",
            Rule::ClosePairs => "close pairs",
            Rule::DensityDrift => "density drift",
            Rule::Courant => "Courant",
            Rule::Lost => "lost",
        }
    }

    /// A phrase every reason of this rule contains (how [`rule_of`] reads
    /// the reason of a run written to disk).
    fn needle(self) -> &'static str {
        match self {
            Rule::NonFinite => "NaN or Inf",
            Rule::Ppe => "PPE did not converge",
            Rule::Speed => "max speed",
            Rule::Energy => "kinetic energy",
            Rule::Penetration => "inside the wall",
            Rule::ClosePairs => "closer than",
            Rule::DensityDrift => "number density off n0",
            Rule::Courant => "Courant number",
            Rule::Lost => "left the domain",
        }
    }
}

/// The verdict that stops a run.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Divergence {
    pub rule: Rule,
    pub reason: String,
    pub step: usize,
    pub time: f64,
}

/// The rule's short name of a [`Divergence`] reason read back from a
/// result folder ("speed", "energy", ...), "other" for a text
/// [`Guard::check`] does not write.
pub fn rule_of(reason: &str) -> &'static str {
    Rule::ALL
        .iter()
        .find(|r| reason.contains(r.needle()))
        .map_or("other", |r| r.name())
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
        let stop = |rule: Rule, reason: String| {
            Some(Divergence {
                rule,
                reason,
                step,
                time,
            })
        };
        if c.non_finite {
            return stop(
                Rule::NonFinite,
                "NaN or Inf in positions, velocities or pressures".into(),
            );
        }
        if c.ppe_converged {
            self.ppe_fail_run = 0;
        } else {
            w.ppe_not_converged += 1;
            self.ppe_fail_run += 1;
            if self.ppe_fail_run >= PPE_FAIL_STEPS {
                return stop(
                    Rule::Ppe,
                    format!("PPE did not converge in {PPE_FAIL_STEPS} consecutive steps"),
                );
            }
        }
        if c.max_speed > lim.u_cap {
            w.speed += 1;
            self.speed_run += 1;
            if c.max_speed > SPEED_FACTOR * lim.u_cap {
                return stop(
                    Rule::Speed,
                    format!(
                        "max speed {:.3} m/s exceeds {SPEED_FACTOR} U_cap = {:.3} m/s",
                        c.max_speed,
                        SPEED_FACTOR * lim.u_cap
                    ),
                );
            }
            if self.speed_run >= SPEED_STEPS {
                return stop(
                    Rule::Speed,
                    format!(
                        "max speed above U_cap = {:.3} m/s for {SPEED_STEPS} consecutive steps",
                        lim.u_cap
                    ),
                );
            }
        } else {
            self.speed_run = 0;
        }
        if c.kinetic_energy > lim.e_available {
            w.energy += 1;
            if c.kinetic_energy > ENERGY_FACTOR * lim.e_available {
                return stop(
                    Rule::Energy,
                    format!(
                        "kinetic energy {:.4e} J/m exceeds twice the available energy {:.4e} J/m",
                        c.kinetic_energy, lim.e_available
                    ),
                );
            }
        }
        if c.penetrating > 0 {
            w.penetration += 1;
            if c.penetrating as f64 > PENETRATION_FRACTION * c.fluid as f64
                || c.min_phi < -PENETRATION_DEPTH * lim.l0
            {
                return stop(
                    Rule::Penetration,
                    format!(
                        "{} fluid particles inside the wall (deepest {:.2} l0)",
                        c.penetrating,
                        c.min_phi / lim.l0
                    ),
                );
            }
        }
        if c.close_pairs > 0 {
            w.close_pairs += 1;
            if c.close_pairs as f64 > CLOSE_FRACTION * c.fluid as f64 || c.min_distance < CLOSE_MIN
            {
                return stop(
                    Rule::ClosePairs,
                    format!(
                        "{} fluid particles closer than {CLOSE_PAIR} l0 to a neighbour (closest {:.3} l0)",
                        c.close_pairs, c.min_distance
                    ),
                );
            }
        }
        if c.density_drift.abs() > DRIFT_WARN {
            w.density_drift += 1;
        }
        if c.density_drift.abs() > DRIFT_STOP {
            self.drift_run += 1;
            if self.drift_run >= DRIFT_STEPS {
                return stop(
                    Rule::DensityDrift,
                    format!(
                        "interior number density off n0 by {:.3} for {DRIFT_STEPS} consecutive steps",
                        c.density_drift
                    ),
                );
            }
        } else {
            self.drift_run = 0;
        }
        if lim.fixed_dt && c.courant > COURANT_WARN {
            w.courant += 1;
            if c.courant > COURANT_STOP {
                return stop(
                    Rule::Courant,
                    format!(
                        "Courant number {:.2} > {COURANT_STOP} with a fixed dt",
                        c.courant
                    ),
                );
            }
        }
        if c.lost > 0 {
            w.lost += 1;
            if c.lost as f64 > LOST_FRACTION * c.fluid as f64 {
                return stop(Rule::Lost, format!("{} particles left the domain", c.lost));
            }
        }
        if c.inner > 0 && c.clamped as f64 > CLAMPED_FRACTION * c.inner as f64 {
            w.clamped_fraction += 1;
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every stop that `Guard::check` can write carries its rule, and
    /// `rule_of` reads the same rule back from its reason.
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
            assert_eq!(d.rule.name(), rule, "{}", d.reason);
        }
        assert_eq!(rule_of("something else"), "other");
    }
}
