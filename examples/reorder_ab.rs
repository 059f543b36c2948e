//! Paired measurement of the particle renumbering (`reorder_interval`) on a
//! scene (default variant, one thread): one solver per setting, all from the
//! same initial state, advanced round-robin in chunks of `CHUNK` steps to the
//! scene's `t_end`, so that a load change on a shared machine hits every
//! setting alike. Prints per setting the steps, CPU seconds, particle-steps
//! per CPU-second, mean PPE iterations and CPU milliseconds per step of each
//! phase.
//!
//! ```text
//! cargo run --release --example reorder_ab -- SCENE.toml [key=value ...] -- SETTING...
//! cargo run --release --example reorder_ab -- benchmarks/dam_break.toml a_over_l0=50 -- 0 20
//! ```
//!
//! `key=value` are `--set` overrides of the scene or variant. A SETTING is
//! `K`: `reorder_interval = K` (0 = never); `fK`: every K steps only the
//! fluid, in cell order, first, the other particles after it in their old
//! order; `cF:K`: every K steps all particles in the order of cells of side
//! F l0 instead of re_max. The `f` and `c` renumberings run outside the step
//! (their cost is in the CPU total, not in a phase).

use std::path::Path;

use mpsbench::boundary::Domain;
use mpsbench::config::{GradientKind, KernelKind, RunConfig};
use mpsbench::kernel::Wendland;
use mpsbench::math::Real;
use mpsbench::neighbors::CellList;
use mpsbench::operators::MinPressure;
use mpsbench::particles::{Kind, PermuteScratch};
use mpsbench::scenes::{Scene, SceneVisitor};
use mpsbench::solver::Solver;
use mpsbench::timing::{process_cpu_seconds, Phase};

const CHUNK: usize = 10;

/// How one solver of the comparison renumbers.
#[derive(Clone, Copy)]
enum Setting {
    /// The solver's own renumbering every K steps (0 = never).
    Solver(usize),
    /// Fluid only, every K steps.
    Fluid(usize),
    /// All particles by cells of side F l0, every K steps.
    Cells(Real, usize),
}

fn parse(s: &str) -> Setting {
    if let Some(k) = s.strip_prefix('f') {
        Setting::Fluid(k.parse().expect("fK"))
    } else if let Some(rest) = s.strip_prefix('c') {
        let (f, k) = rest.split_once(':').expect("cF:K");
        Setting::Cells(f.parse().expect("F"), k.parse().expect("K"))
    } else {
        Setting::Solver(s.parse().expect("K"))
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let split = args.iter().position(|a| a == "--").unwrap_or(args.len());
    let scene = args.first().expect("a scene file");
    let mut sets: Vec<String> = args[1..split].to_vec();
    sets.push("reorder_interval=0".into());
    let names: Vec<String> = if split + 1 < args.len() {
        args[split + 1..].to_vec()
    } else {
        vec!["0".into(), "20".into()]
    };
    let cfg = RunConfig::load(Path::new(scene), None, &sets).unwrap_or_else(|e| panic!("{e}"));
    assert!(
        cfg.variant.kernel == KernelKind::Wendland
            && cfg.variant.gradient == GradientKind::MinPressure,
        "the example is built for the default kernel and gradient"
    );
    let settings: Vec<(String, Setting)> = names.iter().map(|n| (n.clone(), parse(n))).collect();
    let variant = |s: Setting| {
        let mut v = cfg.variant.clone();
        if let Setting::Solver(k) = s {
            v.reorder_interval = k;
        }
        v
    };
    type W = Wendland;
    type M = MinPressure;
    /// The comparison on the scene's own solver type.
    struct Compare<'a, F>(&'a [(String, Setting)], F);
    impl<F: Fn(Setting) -> mpsbench::config::Variant> SceneVisitor for Compare<'_, F> {
        type Output = ();
        fn visit<S: Scene>(self, c: &S) {
            compare(self.0, c.t_end(), |s| c.solver::<W, M>(&(self.1)(s)))
        }
    }
    cfg.scene.visit(Compare(&settings, variant));
    println!(
        "scene {scene}, sets {:?}, one thread, chunks of {CHUNK} steps round-robin",
        &sets
    );
}

fn compare<D: Domain>(
    settings: &[(String, Setting)],
    t_end: Real,
    make: impl Fn(Setting) -> Solver<Wendland, MinPressure, D>,
) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    // (name, setting, solver, CPU seconds, PPE iterations, running)
    let mut runs: Vec<_> = settings
        .iter()
        .map(|(n, s)| (n.clone(), *s, make(*s), 0.0, 0usize, true))
        .collect();
    let (mut cells, mut scratch, mut order) = (
        CellList::default(),
        PermuteScratch::default(),
        Vec::<u32>::new(),
    );
    pool.install(|| loop {
        let mut active = false;
        for (name, setting, s, cpu, iters, running) in runs.iter_mut() {
            if !*running {
                continue;
            }
            active = true;
            let c0 = process_cpu_seconds();
            for _ in 0..CHUNK {
                let due = |k: usize| k > 0 && s.step.is_multiple_of(k);
                match *setting {
                    Setting::Fluid(k) if due(k) => {
                        let p = &mut s.particles;
                        cells.build(&p.pos, s.params.radii.re_max());
                        order.clear();
                        let sorted = cells.sorted();
                        order.extend(
                            sorted
                                .iter()
                                .filter(|&&i| p.kind[i as usize] == Kind::Fluid),
                        );
                        order.extend(
                            (0..p.len() as u32).filter(|&i| p.kind[i as usize] != Kind::Fluid),
                        );
                        p.permute(&order, &mut scratch);
                    }
                    Setting::Cells(f, k) if due(k) => {
                        let p = &mut s.particles;
                        cells.build(&p.pos, f * s.params.l0);
                        p.permute(cells.sorted(), &mut scratch);
                    }
                    _ => {}
                }
                if let Some(d) = s.step() {
                    // Stop this one; its figures are per step up to here.
                    println!("{name}: diverged at t = {}: {}", s.t, d.reason);
                    *running = false;
                    break;
                }
                *iters += s.last.ppe_iterations;
                if s.t >= t_end - 1e-12 {
                    *running = false;
                    break;
                }
            }
            *cpu += process_cpu_seconds() - c0;
        }
        if !active {
            break;
        }
    });
    print!("| setting | particles | steps | CPU s | particle-steps/CPU-s | PPE it/step |");
    for p in Phase::ALL {
        print!(" {} ms/step |", p.name());
    }
    println!();
    for (name, _, s, cpu, iters, _) in &runs {
        let steps = s.step as f64;
        print!(
            "| {name} | {} | {} | {cpu:.2} | {:.1} k | {:.2} |",
            s.particles.len(),
            s.step,
            s.particles.len() as f64 * steps / cpu / 1e3,
            *iters as f64 / steps
        );
        for p in Phase::ALL {
            print!(" {:.3} |", 1e3 * s.times.cpu(p) / steps);
        }
        println!();
    }
}
