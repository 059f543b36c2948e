//! Scenes: what to simulate. A scene is one file here: its typed
//! configuration implementing [`Scene`] (what a run, a sweep, the cost
//! estimate and the report ask of it) and one line in [`scene_registry!`]
//! below, from which the `scene = "..."` parser, the dispatch of a run, the
//! scaling study and the report's tables are derived (docs/architecture.md,
//! "Adding a scene").

pub mod dam_break;
pub mod dam_break_reference;
pub mod impact;
pub mod ogee;
pub mod ogee_attachment;
pub mod ogee_metrics;
pub mod ogee_run;
pub mod probes;
pub mod sloshing;
pub mod tank;

use serde::{Deserialize, Serialize};
use std::path::Path;

use crate::boundary::Domain;
use crate::config::{dotted_keys, ConfigError, Variant};
use crate::kernel::Kernel;
use crate::operators::GradientForm;
use crate::run::{RunContext, RunError, RunOutput};
use crate::solver::Solver;

/// What the harness knows of a scene without one of its configurations:
/// the name a file gives, the key that sets its resolution, and the metrics
/// its report tables show. Names of metrics are keys of the scene's
/// `metrics.json`; `tests/harness.rs` runs every scene and checks that it
/// writes each one named here.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneInfo {
    /// `scene = "<name>"` in a scene file, the `scene` of `metrics.json`.
    pub name: &'static str,
    /// The metric of a run's one-line summary (unless the configuration
    /// says otherwise: [`Scene::headline`]).
    pub headline: &'static str,
    /// The key l0 is set by (the convergence study's axis).
    pub resolution_key: &'static str,
    /// The report table's metrics, the one it is judged by first.
    pub report_metrics: &'static [&'static str],
    /// The metrics of the convergence study (error against cost).
    pub convergence_metrics: &'static [&'static str],
    /// Whether `--reference` (a measured free-surface profile) applies.
    pub takes_profile: bool,
}

/// A scene: its configuration type, what a run asks of it, and how it
/// builds and runs its solver with the variant's kernel `K` and gradient
/// form `G` as types (every loop below is monomorphised).
pub trait Scene: Sized {
    /// What the harness knows of this scene by name.
    const INFO: SceneInfo;
    /// The shape of its walls (the solver's domain type).
    type Domain: Domain;

    /// Checks the configuration; `origin` names the file (and `--set`) in errors.
    fn validate(&self, origin: &str) -> Result<(), ConfigError>;
    /// l0, the initial particle spacing (m).
    fn l0(&self) -> f64;
    /// H: the initial water height (m), the length of the time scale
    /// sqrt(H/g) of the cost metrics.
    fn water_height(&self) -> f64;
    /// The simulated time (s).
    fn t_end(&self) -> f64;
    /// Sets the resolution key so that H/l0 is `h_over_l0` (the scaling
    /// study's ladder).
    fn set_resolution(&mut self, h_over_l0: f64);
    /// The particles it starts with, from its geometry alone (nothing is
    /// built), for the cost estimate; `wall_rows` rows along every wall.
    fn particles_estimate(&self, wall_rows: f64) -> f64;
    /// The metric of a run's one-line summary.
    fn headline(&self) -> &'static str {
        Self::INFO.headline
    }
    /// The solver at t = 0, as `run` starts it; benches and the scaling
    /// study step it directly.
    fn solver<K: Kernel, G: GradientForm>(&self, variant: &Variant) -> Solver<K, G, Self::Domain>;
    /// The whole run: the time loop, the scene's samples and metrics.
    fn run<K: Kernel, G: GradientForm>(&self, ctx: RunContext) -> Result<RunOutput, RunError>;
}

/// Work done with a scene's configuration as a type (one arm per scene,
/// made by [`scene_registry!`]).
pub trait SceneVisitor {
    type Output;
    fn visit<S: Scene>(self, scene: &S) -> Self::Output;
}

/// The registry: one line per scene, `Variant(module::Config)`. The
/// variant's snake_case name is the `scene = "..."` of a file and must be
/// its `Scene::INFO.name` (a test checks).
macro_rules! scene_registry {
    ($($(#[$doc:meta])* $variant:ident($ty:ty)),+ $(,)?) => {
        /// A scene file: `scene = "<name>"` selects the scene, the other
        /// keys are its own.
        #[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
        #[serde(tag = "scene", rename_all = "snake_case")]
        pub enum SceneConfig {
            $($(#[$doc])* $variant($ty),)+
        }

        /// Every scene, in the order of the registry.
        pub const SCENES: &[SceneInfo] = &[$(<$ty as Scene>::INFO),+];

        impl SceneConfig {
            /// Calls `v` with the configuration as its own type.
            pub fn visit<V: SceneVisitor>(&self, v: V) -> V::Output {
                match self {
                    $(SceneConfig::$variant(c) => v.visit(c),)+
                }
            }

            /// What the harness knows of this configuration's scene.
            pub fn info(&self) -> &'static SceneInfo {
                match self {
                    $(SceneConfig::$variant(_) => &<$ty as Scene>::INFO,)+
                }
            }

            /// [`Scene::validate`].
            pub fn validate(&self, origin: &str) -> Result<(), ConfigError> {
                match self {
                    $(SceneConfig::$variant(c) => c.validate(origin),)+
                }
            }

            /// [`Scene::l0`].
            pub fn l0(&self) -> f64 {
                match self {
                    $(SceneConfig::$variant(c) => Scene::l0(c),)+
                }
            }

            /// [`Scene::water_height`].
            pub fn water_height(&self) -> f64 {
                match self {
                    $(SceneConfig::$variant(c) => c.water_height(),)+
                }
            }

            /// [`Scene::t_end`].
            pub fn t_end(&self) -> f64 {
                match self {
                    $(SceneConfig::$variant(c) => c.t_end(),)+
                }
            }

            /// [`Scene::headline`].
            pub fn headline(&self) -> &'static str {
                match self {
                    $(SceneConfig::$variant(c) => c.headline(),)+
                }
            }

            /// [`Scene::set_resolution`].
            pub fn set_resolution(&mut self, h_over_l0: f64) {
                match self {
                    $(SceneConfig::$variant(c) => c.set_resolution(h_over_l0),)+
                }
            }

            /// [`Scene::particles_estimate`].
            pub fn particles_estimate(&self, wall_rows: f64) -> f64 {
                match self {
                    $(SceneConfig::$variant(c) => c.particles_estimate(wall_rows),)+
                }
            }
        }
    };
}

scene_registry! {
    /// Hydrostatic tank (docs/method.md §6.1).
    Tank(tank::TankConfig),
    /// Dam break against Martin & Moyce 1952 or Buchner 2002 (docs/method.md §6.2).
    DamBreak(dam_break::DamBreakConfig),
    /// Flow over a WES ogee spillway with inflow and outflow (docs/method.md §9).
    Ogee(ogee::OgeeConfig),
    /// Sloshing tank against linear standing-wave theory (docs/method.md §6.8).
    Sloshing(sloshing::SloshingConfig),
}

/// The particles of a scene of `fluid_area` (m²) and walls `wall_length`
/// long (m), `wall_rows` rows along every wall, at spacing `l0`: the
/// geometric estimate of [`Scene::particles_estimate`].
pub fn particles_of(fluid_area: f64, wall_length: f64, l0: f64, wall_rows: f64) -> f64 {
    fluid_area / (l0 * l0) + wall_rows * (wall_length / l0 + 2.0 * wall_rows)
}

/// The scene of that name.
pub fn info(name: &str) -> Option<&'static SceneInfo> {
    SCENES.iter().find(|s| s.name == name)
}

impl SceneConfig {
    /// Reads a scene from a parsed TOML table; `file` names the source in errors.
    pub fn from_table(table: toml::Table, file: &Path) -> Result<Self, ConfigError> {
        let parse_err = |message: String| ConfigError::Parse {
            file: file.to_path_buf(),
            message,
        };
        let allowed = SCENES
            .iter()
            .map(|s| format!("\"{}\"", s.name))
            .collect::<Vec<_>>()
            .join(", ");
        match table.get("scene") {
            None => {
                return Err(parse_err(format!(
                    "missing key `scene`; allowed: scene = one of {allowed}"
                )))
            }
            Some(toml::Value::String(s)) if info(s).is_some() => {}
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

    /// The scene's name, `scene = "<name>"`.
    pub fn name(&self) -> &'static str {
        self.info().name
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The registry's names are the names serde parses: `scene = NAME`
    /// alone reads as that scene's defaults, which answer to NAME and
    /// round-trip through TOML.
    #[test]
    fn registry_names_are_the_file_names() {
        for info in SCENES {
            let mut t = toml::Table::new();
            t.insert("scene".into(), toml::Value::String(info.name.into()));
            let c = SceneConfig::from_table(t, Path::new("t.toml")).unwrap();
            assert_eq!(c.name(), info.name);
            c.validate("defaults").unwrap();
            let back = SceneConfig::from_table(c.to_table(), Path::new("t.toml")).unwrap();
            assert_eq!(back, c);
        }
        let mut names: Vec<&str> = SCENES.iter().map(|s| s.name).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), SCENES.len(), "scene names are unique");
    }
}
