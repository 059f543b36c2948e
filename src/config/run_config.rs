//! The configuration of one run: the scene file, its `[variant]` table,
//! the `--variant` file and `--set` merged in that order, validated as a
//! whole, with the TOML helpers `--set` and the sweeps use.

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

use super::{ConfigError, Variant, VARIANT_OPTIONAL_KEYS};
use crate::scenes::SceneConfig;

/// Everything that determines a run, after files, overrides and validation.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunConfig {
    pub scene: SceneConfig,
    pub variant: Variant,
    pub scene_file: PathBuf,
    pub variant_file: Option<PathBuf>,
    /// Where each variant key's value came from, by dotted key:
    /// "default", "scene" (the scene file's `[variant]` table), "variant"
    /// (the `--variant` file) or "set" (`--set`); later ones override
    /// earlier ones in that order.
    pub variant_sources: std::collections::BTreeMap<String, String>,
}

/// Overlays `top` on `base` key by key (nested tables merged, not
/// replaced) and records `source` for every dotted key `top` sets.
fn overlay(
    base: &mut toml::Table,
    top: &toml::Table,
    prefix: &str,
    source: &str,
    sources: &mut std::collections::BTreeMap<String, String>,
) {
    for (k, v) in top {
        let key = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        match (base.get_mut(k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(t)) => {
                overlay(b, t, &key, source, sources)
            }
            _ => {
                base.insert(k.clone(), v.clone());
                sources.insert(key, source.to_string());
            }
        }
    }
}

/// Reads a TOML file into a table, with the file named in every error.
pub fn read_table(path: &Path) -> Result<toml::Table, ConfigError> {
    let text = std::fs::read_to_string(path).map_err(|error| ConfigError::Read {
        file: path.to_path_buf(),
        error,
    })?;
    text.parse::<toml::Table>().map_err(|e| ConfigError::Parse {
        file: path.to_path_buf(),
        message: e.to_string(),
    })
}

/// Deserialises a typed struct from a file's text, so that serde's errors
/// (unknown key, unknown enum value, wrong type) point at the line.
pub fn parse_file<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, ConfigError> {
    let text = std::fs::read_to_string(path).map_err(|error| ConfigError::Read {
        file: path.to_path_buf(),
        error,
    })?;
    toml::from_str(&text).map_err(|e| ConfigError::Parse {
        file: path.to_path_buf(),
        message: e.to_string(),
    })
}

/// The dotted keys of a serialised table (`collision.distance`, ...).
pub fn dotted_keys(table: &toml::Table, prefix: &str, out: &mut Vec<String>) {
    for (k, v) in table {
        let key = if prefix.is_empty() {
            k.clone()
        } else {
            format!("{prefix}.{k}")
        };
        if let toml::Value::Table(t) = v {
            dotted_keys(t, &key, out);
        } else {
            out.push(key);
        }
    }
}

/// Parses the right-hand side of `--set key=value` as a TOML value; a bare
/// word that is not valid TOML (such as `wendland`) is taken as a string.
pub fn parse_set_value(raw: &str) -> toml::Value {
    match format!("v = {raw}").parse::<toml::Table>() {
        Ok(mut t) => t.remove("v").unwrap_or(toml::Value::String(raw.into())),
        Err(_) => toml::Value::String(raw.to_string()),
    }
}

/// Sets a dotted key in a table, creating intermediate tables.
pub fn set_dotted(table: &mut toml::Table, key: &str, value: toml::Value) {
    let mut parts: Vec<&str> = key.split('.').collect();
    let last = parts.pop().unwrap_or(key);
    let mut t = table;
    for p in parts {
        let entry = t
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        if !entry.is_table() {
            *entry = toml::Value::Table(toml::Table::new());
        }
        t = entry.as_table_mut().expect("just made a table");
    }
    t.insert(last.to_string(), value);
}

/// The keys a variant file may hold, dotted.
pub fn variant_keys() -> Vec<String> {
    let table = toml::Table::try_from(Variant::default()).expect("variant serialises");
    let mut keys = Vec::new();
    dotted_keys(&table, "", &mut keys);
    keys.extend(VARIANT_OPTIONAL_KEYS.iter().map(|k| k.to_string()));
    keys
}

/// Splits `key=value`.
pub fn split_assignment(assignment: &str) -> Result<(&str, &str), ConfigError> {
    match assignment.split_once('=') {
        Some((k, v)) if !k.trim().is_empty() => Ok((k.trim(), v.trim())),
        _ => Err(ConfigError::Set {
            assignment: assignment.into(),
            message: "expected key=value, e.g. --set t_end=1.0".into(),
        }),
    }
}

impl RunConfig {
    /// Loads the scene file and the optional variant file, applies the
    /// `--set` overrides (each key must name exactly one key of the scene or
    /// the variant; `scene.` or `variant.` in front settles a clash) and
    /// validates the result.
    pub fn load(
        scene_file: &Path,
        variant_file: Option<&Path>,
        sets: &[String],
    ) -> Result<RunConfig, ConfigError> {
        // A scene file may carry a `[variant]` table: defaults of the variant
        // keys for that scene, which the variant file and `--set` override.
        let mut scene_table = read_table(scene_file)?;
        let scene_variant = match scene_table.remove("variant") {
            None => toml::Table::new(),
            Some(toml::Value::Table(t)) => t,
            Some(v) => {
                return Err(ConfigError::Parse {
                    file: scene_file.to_path_buf(),
                    message: format!(
                        "key `variant` = {v}: expected a table `[variant]` of variant keys (defaults for this scene)"
                    ),
                })
            }
        };
        let scene = SceneConfig::from_table(scene_table, scene_file)?;
        // Each layer is parsed typed first, so that serde's errors (unknown
        // key, bad value) name the file and, for a variant file, the line.
        toml::Value::Table(scene_variant.clone())
            .try_into::<Variant>()
            .map_err(|e| ConfigError::Parse {
                file: scene_file.to_path_buf(),
                message: format!("table [variant]: {}", e.message()),
            })?;
        let file_variant = match variant_file {
            Some(p) => {
                parse_file::<Variant>(p)?;
                read_table(p)?
            }
            None => toml::Table::new(),
        };
        let mut table = toml::Table::try_from(Variant::default()).expect("variant serialises");
        let mut sources = std::collections::BTreeMap::new();
        for key in variant_keys() {
            sources.insert(key, "default".to_string());
        }
        overlay(&mut table, &scene_variant, "", "scene", &mut sources);
        overlay(&mut table, &file_variant, "", "variant", &mut sources);
        let variant: Variant =
            table
                .try_into()
                .map_err(|e: toml::de::Error| ConfigError::Parse {
                    file: variant_file.unwrap_or(scene_file).to_path_buf(),
                    message: e.message().to_string(),
                })?;
        let mut cfg = RunConfig {
            scene,
            variant,
            scene_file: scene_file.to_path_buf(),
            variant_file: variant_file.map(Path::to_path_buf),
            variant_sources: sources,
        };
        for assignment in sets {
            cfg.apply_set(assignment)?;
        }
        let mut origin = match &cfg.variant_file {
            Some(p) => p.display().to_string(),
            None => "default variant".into(),
        };
        if cfg.variant_sources.values().any(|s| s == "scene") {
            origin.push_str(&format!(
                " over the [variant] table of {}",
                scene_file.display()
            ));
        }
        if !sets.is_empty() {
            origin.push_str(" with --set overrides");
        }
        cfg.variant.validate(&origin)?;
        let mut scene_origin = scene_file.display().to_string();
        if !sets.is_empty() {
            scene_origin.push_str(" with --set overrides");
        }
        cfg.scene.validate(&scene_origin)?;
        Ok(cfg)
    }

    fn apply_set(&mut self, assignment: &str) -> Result<(), ConfigError> {
        let (key, raw) = split_assignment(assignment)?;
        let set_err = |message: String| ConfigError::Set {
            assignment: assignment.into(),
            message,
        };
        let (target, key) = if let Some(k) = key.strip_prefix("scene.") {
            (Some(true), k)
        } else if let Some(k) = key.strip_prefix("variant.") {
            (Some(false), k)
        } else {
            (None, key)
        };
        let in_scene = self.scene.keys().iter().any(|k| k == key);
        let in_variant = variant_keys().iter().any(|k| k == key);
        let to_scene = match (target, in_scene, in_variant) {
            (Some(true), true, _) => true,
            (Some(false), _, true) => false,
            (None, true, false) => true,
            (None, false, true) => false,
            (None, true, true) => {
                return Err(set_err(format!(
                    "`{key}` is a key of both the scene and the variant; write scene.{key} or variant.{key}"
                )))
            }
            _ => {
                let mut allowed = self.scene.keys();
                allowed.extend(variant_keys());
                return Err(set_err(format!(
                    "unknown key `{key}`; allowed: {}",
                    allowed.join(", ")
                )));
            }
        };
        let value = parse_set_value(raw);
        if to_scene {
            let mut table = self.scene.to_table();
            set_dotted(&mut table, key, value);
            self.scene = SceneConfig::from_table(table, &self.scene_file)
                .map_err(|e| set_err(e.to_string()))?;
        } else {
            let mut table = toml::Table::try_from(&self.variant).expect("variant serialises");
            set_dotted(&mut table, key, value);
            self.variant = table
                .try_into()
                .map_err(|e: toml::de::Error| set_err(format!("key `{key}`: {}", e.message())))?;
            self.variant_sources.insert(key.to_string(), "set".into());
        }
        Ok(())
    }

    /// The resolved configuration as TOML: the scene table and the variant table.
    pub fn to_toml(&self) -> toml::Table {
        let mut t = toml::Table::new();
        t.insert("scene".into(), toml::Value::Table(self.scene.to_table()));
        t.insert(
            "variant".into(),
            toml::Value::Table(toml::Table::try_from(&self.variant).expect("variant serialises")),
        );
        t
    }
}
