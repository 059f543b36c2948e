//! The cost section of a sweep report: CPU time, throughput and the share of
//! each phase of the step (from `phase_cpu_seconds` in `metrics.json`).

use super::report::RunRecord;
use crate::timing::Phase;

fn num(r: &RunRecord, k: &str) -> Option<f64> {
    r.metrics.get(k).and_then(|v| v.as_f64())
}

/// A markdown section: per run, CPU seconds, particle-steps per CPU-second,
/// the Courant number and the CPU share of every phase. Runs written before
/// the phase timers existed are left out.
pub fn cost_section(runs: &[&RunRecord], label: impl Fn(&RunRecord) -> String) -> String {
    let timed: Vec<&RunRecord> = runs
        .iter()
        .copied()
        .filter(|r| num(r, "cpu_seconds").is_some())
        .collect();
    if timed.is_empty() {
        return String::new();
    }
    let mut md = String::from(
        "\nCost (CPU time of all threads; the machine may have been shared, see `provenance`). \
         Phase columns are percent of the run's CPU time:\n\n| run | threads | CPU s | particle-steps / CPU-s | Courant max |",
    );
    for ph in Phase::ALL {
        md.push_str(&format!(" {} % |", ph.name()));
    }
    md.push_str("\n|---|---|---|---|---|");
    md.push_str(&"---|".repeat(Phase::ALL.len()));
    md.push('\n');
    for r in timed {
        let cpu = num(r, "cpu_seconds").unwrap_or(0.0);
        md.push_str(&format!(
            "| {} | {} | {:.2} | {:.3e} | {:.3} |",
            label(r),
            num(r, "threads").unwrap_or(0.0),
            cpu,
            num(r, "particle_steps_per_cpu_second").unwrap_or(0.0),
            num(r, "courant_max").unwrap_or(0.0),
        ));
        for ph in Phase::ALL {
            let s = num(r, &format!("phase_cpu_seconds.{}", ph.name())).unwrap_or(0.0);
            md.push_str(&format!(" {:.1} |", 100.0 * s / cpu.max(1e-12)));
        }
        md.push('\n');
    }
    md
}
