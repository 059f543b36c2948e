//! Scenes: what to simulate. Each scene has a typed configuration, a builder
//! (particles, domain, what the scene needs) and its own probes and metrics.

pub mod dam_break;
pub mod dam_break_reference;
pub mod impact;
pub mod ogee;
pub mod ogee_attachment;
pub mod ogee_metrics;
pub mod ogee_run;
pub mod probes;
pub mod tank;

use serde::{Deserialize, Serialize};
use std::path::Path;

use crate::config::{dotted_keys, ConfigError};

/// A scene file: `scene = "<name>"` selects the scene, the other keys are its own.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "scene", rename_all = "snake_case")]
pub enum SceneConfig {
    /// Hydrostatic tank (docs/method.md §6.1).
    Tank(tank::TankConfig),
    /// Dam break against Martin & Moyce 1952 (docs/method.md §6.2).
    DamBreak(dam_break::DamBreakConfig),
    /// Flow over a WES ogee spillway with inflow and outflow (docs/method.md §9).
    Ogee(ogee::OgeeConfig),
}

/// The scene names a file may give.
pub const SCENE_NAMES: &[&str] = &["tank", "dam_break", "ogee"];

impl SceneConfig {
    /// Reads a scene from a parsed TOML table; `file` names the source in errors.
    pub fn from_table(table: toml::Table, file: &Path) -> Result<Self, ConfigError> {
        let parse_err = |message: String| ConfigError::Parse {
            file: file.to_path_buf(),
            message,
        };
        let allowed = SCENE_NAMES
            .iter()
            .map(|s| format!("\"{s}\""))
            .collect::<Vec<_>>()
            .join(", ");
        match table.get("scene") {
            None => {
                return Err(parse_err(format!(
                    "missing key `scene`; allowed: scene = one of {allowed}"
                )))
            }
            Some(toml::Value::String(s)) if SCENE_NAMES.contains(&s.as_str()) => {}
            Some(v) => {
                return Err(parse_err(format!(
                    "key `scene` = {v}: unknown scene; allowed: {allowed}"
                )))
            }
        }
        toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| parse_err(e.message().to_string()))
    }

    /// The scene as a TOML table (with its `scene` key).
    pub fn to_table(&self) -> toml::Table {
        toml::Table::try_from(self).expect("scene serialises")
    }

    /// The keys `--set` may change.
    pub fn keys(&self) -> Vec<String> {
        let mut t = self.to_table();
        t.remove("scene");
        let mut keys = Vec::new();
        dotted_keys(&t, "", &mut keys);
        keys
    }

    pub fn name(&self) -> &'static str {
        match self {
            SceneConfig::Tank(_) => "tank",
            SceneConfig::DamBreak(_) => "dam_break",
            SceneConfig::Ogee(_) => "ogee",
        }
    }

    /// The metric a run's one-line summary gives.
    pub fn headline(&self) -> &'static str {
        match self {
            SceneConfig::Tank(_) => "pressure_l2_rel",
            SceneConfig::DamBreak(c) => match c.experiment {
                impact::Experiment::MartinMoyce1952 => "front_rmse_z_shifted",
                impact::Experiment::Buchner2002 => "probe_reference_rmse",
            },
            SceneConfig::Ogee(_) => "discharge_coefficient",
        }
    }

    pub fn validate(&self, origin: &str) -> Result<(), ConfigError> {
        match self {
            SceneConfig::Tank(c) => c.validate(origin),
            SceneConfig::DamBreak(c) => c.validate(origin),
            SceneConfig::Ogee(c) => c.validate(origin),
        }
    }

    /// l0, the initial particle spacing.
    pub fn l0(&self) -> f64 {
        match self {
            SceneConfig::Tank(c) => c.l0(),
            SceneConfig::DamBreak(c) => c.l0(),
            SceneConfig::Ogee(c) => c.l0(),
        }
    }

    /// H: the initial water height (tank depth, dam-break column height),
    /// the length of the time scale sqrt(H/g) of the cost metrics.
    pub fn water_height(&self) -> f64 {
        match self {
            SceneConfig::Tank(c) => c.depth,
            SceneConfig::DamBreak(c) => c.column_height,
            SceneConfig::Ogee(c) => c.p_over_hd * c.hd + c.head_guess(),
        }
    }

    pub fn t_end(&self) -> f64 {
        match self {
            SceneConfig::Tank(c) => c.t_end,
            SceneConfig::DamBreak(c) => c.t_end,
            SceneConfig::Ogee(c) => c.t_end,
        }
    }
}
