//! # mpsbench
//!
//! A research harness for the Moving Particle Semi-implicit (MPS) method in
//! 2-D: one incompressible MPS solver whose variant choices (kernel, pressure
//! gradient form, free-surface threshold, walls, PPE solver) are types,
//! scenes with analytic or experimental references, and metrics that say how
//! far each variant is off and what it costs.
//!
//! Modules follow the data through one step (docs/method.md §2.1):
//! [`config`] (checked against the machine by [`resources`]) -> [`scenes`] build [`particles`] and [`boundary`] ->
//! [`neighbors`] -> [`kernel`] and [`operators`] -> [`ppe`] ->
//! [`solver`] -> [`diagnostics`] -> [`run`] -> [`output`] and [`plot`].
//!
//! ```no_run
//! use mpsbench::{config::RunConfig, run::run};
//! let cfg = RunConfig::load("benchmarks/tank.toml".as_ref(), None, &["t_end=0.5".into()]).unwrap();
//! let out = run(&cfg, Default::default(), &mut |_| {}).unwrap();
//! println!("{}", out.summary("pressure_l2_rel"));
//! ```

pub mod boundary;
pub mod checkpoint;
pub mod config;
pub mod diagnostics;
pub mod harness;
pub mod kernel;
pub mod math;
pub mod neighbors;
pub mod operators;
pub mod output;
pub mod par;
pub mod particles;
pub mod plot;
pub mod ppe;
pub mod reference;
pub mod resources;
pub mod run;
pub mod scenes;
pub mod solver;
pub mod timing;
pub mod vtu;
