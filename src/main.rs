//! The `mpsbench` command line: a thin layer over the library.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use mpsbench::config::RunConfig;
use mpsbench::run::RunOptions;
use mpsbench::{output, run};

/// A research harness for the Moving Particle Semi-implicit (MPS) method:
/// run a scene with a variant and get metrics against the analytic or
/// experimental reference, a time series and figures.
#[derive(Parser)]
#[command(name = "mpsbench", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run one scene with one variant and write its results.
    ///
    /// Writes DIR/resolved.toml (everything that determined the run),
    /// DIR/metrics.json, DIR/timeseries.csv and the scene's SVG figures, then
    /// prints a one-line summary. A diverged run still writes its results
    /// (`diverged` and `diverged_reason` in metrics.json) and exits 0.
    Run {
        /// Scene file, e.g. benchmarks/tank.toml.
        scene: PathBuf,
        /// Variant file, e.g. variants/toyoda.toml (default: the built-in
        /// defaults, the same as variants/default.toml).
        #[arg(long)]
        variant: Option<PathBuf>,
        /// Override any key of the scene or variant by the name it has there,
        /// dotted for nested tables: --set t_end=1.0 --set kernel=wendland
        /// --set collision.enabled=false. Prefix scene. or variant. when a
        /// name exists in both. Repeatable.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        sets: Vec<String>,
        /// Output folder (created; a previous result folder there is replaced).
        #[arg(long)]
        out: PathBuf,
        /// Number of threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Write N evenly spaced frames (at k t_end / N, k = 1..N) as ParaView
        /// VTU files under DIR/frames/, with DIR/frames.pvd to open them.
        #[arg(long, value_name = "N", default_value_t = 0)]
        frames: usize,
    },
    /// Print a markdown table of metrics from result folders written by `run`.
    Table {
        /// Result folders (each holding a metrics.json).
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Comma-separated metric keys, the columns of the table.
        #[arg(
            long,
            value_delimiter = ',',
            default_value = "kernel,gradient,diverged,pressure_l2_rel,pressure_l2_rel_surface_half_l0,pressure_linf_rel,pressure_noise_rel,max_speed,surface_drift_rel,steps,ppe_iterations_mean,wall_seconds"
        )]
        keys: Vec<String>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Run {
            scene,
            variant,
            sets,
            out,
            threads,
            frames,
        } => match run_cmd(scene, variant, sets, out, RunOptions { threads, frames }) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("error: {e:#}");
                ExitCode::from(2)
            }
        },
        Command::Table { dirs, keys } => match output::markdown_table(&dirs, &keys) {
            Ok(t) => {
                print!("{t}");
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(2)
            }
        },
    }
}

fn run_cmd(
    scene: PathBuf,
    variant: Option<PathBuf>,
    sets: Vec<String>,
    out: PathBuf,
    opts: RunOptions,
) -> anyhow::Result<()> {
    let cfg = RunConfig::load(&scene, variant.as_deref(), &sets)?;
    output::check_target(&out)?;
    if let Some(n) = opts.threads {
        anyhow::ensure!(n > 0, "--threads must be at least 1");
    }
    let bar = if std::io::stderr().is_terminal() {
        let b = ProgressBar::new(1000);
        b.set_style(
            ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {bar:40} {msg} (ETA {eta})",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
        b
    } else {
        ProgressBar::hidden()
    };
    let result = run::run(&cfg, opts, &mut |p| {
        bar.set_position((1000.0 * p.t / p.t_end).min(1000.0) as u64);
        bar.set_message(format!(
            "t = {:.3} / {:.3} s, step {}",
            p.t, p.t_end, p.step
        ));
    })?;
    bar.finish_and_clear();
    output::write_run(&out, &cfg, &result)?;
    let headline = match cfg.scene.name() {
        "tank" => "pressure_l2_rel",
        "dam_break" => "front_rmse_z_shifted",
        _ => "steps",
    };
    println!("{}", result.summary(headline));
    println!("results in {}", out.display());
    Ok(())
}
