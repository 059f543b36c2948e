//! What a run will need before it starts: particles, memory, frame bytes
//! and a lower bound on its steps, from the configuration alone (nothing is
//! built), and what the machine has (available memory, free disk), so a
//! run that cannot fit is refused with the numbers instead of aborting
//! mid-allocation.
//!
//! The particle counts are geometric: the fluid area over l0^2 plus
//! `WALL_LAYERS` rows along every wall (measured: exact to 0.3 % for the
//! tank and the dam break, 16-18 % high for the ogee). The bytes per
//! particle and per frame particle are measured (see the constants); the
//! memory estimate comes out 1.3-1.6 times the measured peak, enough to
//! tell a run that fits from one that is a hundred times too big.

use std::path::Path;

use crate::config::RunConfig;
use crate::math::G;
use crate::scenes::SceneConfig;

/// Wall plus dummy rows along each wall (one wall row, three dummy rows at
/// the default radii, docs/method.md §3.2).
const WALL_LAYERS: f64 = 4.0;

/// Peak resident bytes per particle of a run: the scaling study measured
/// 528-931 bytes per particle above the process start at N >= 10^4
/// (reports/performance); whole-process peaks (`/usr/bin/time`) were 900
/// bytes per particle for a 4.3e4-particle tank and 870 for a 2.4e4
/// dam break, base included. 1 KiB keeps the estimate on the high side.
pub const BYTES_PER_PARTICLE: f64 = 1024.0;

/// Bytes of a process before it holds any particle (binary, pools, buffers;
/// about 5 MiB measured).
pub const BASE_BYTES: f64 = 8.0 * 1024.0 * 1024.0;

/// VTU bytes per particle of one frame (ASCII: position, velocity,
/// pressure, number density, kind, flag; measured 122-127 bytes on the
/// tank and the dam break).
pub const FRAME_BYTES_PER_PARTICLE: f64 = 160.0;

/// What a run will need.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// Particles at the start (fluid, wall, dummy).
    pub particles: f64,
    /// Peak resident memory (bytes).
    pub memory_bytes: f64,
    /// Disk for the frames asked for (bytes).
    pub frame_bytes: f64,
    /// A lower bound on the steps: t_end over the largest dt the CFL limit
    /// allows at the scene's reference speed (or t_end / dt when fixed).
    pub steps_at_least: f64,
}

/// The particles a scene starts with, from its geometry
/// ([`crate::scenes::Scene::particles_estimate`]).
pub fn particles(scene: &SceneConfig) -> f64 {
    scene.particles_estimate(WALL_LAYERS)
}

/// The estimate of a run with `frames` ParaView frames.
pub fn estimate(cfg: &RunConfig, frames: usize) -> Estimate {
    let n = particles(&cfg.scene);
    let l0 = cfg.scene.l0();
    let t_end = cfg.scene.t_end();
    let steps = match cfg.variant.dt {
        Some(dt) => t_end / dt,
        None => {
            // sqrt(g H), the smallest reference speed of the scenes (the
            // tank's; the dam break and the ogee use sqrt(2 g H)).
            let u_ref = (G * cfg.scene.water_height()).sqrt();
            t_end * u_ref / (cfg.variant.cfl * l0)
        }
    };
    Estimate {
        particles: n,
        memory_bytes: BASE_BYTES + n * BYTES_PER_PARTICLE,
        frame_bytes: frames as f64 * n * FRAME_BYTES_PER_PARTICLE,
        steps_at_least: steps.ceil(),
    }
}

/// `MemAvailable` of /proc/meminfo in bytes (None where there is none).
pub fn available_memory_bytes() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024.0)
}

/// Free bytes for an unprivileged user on the file system holding `path`
/// (the nearest existing ancestor of it).
pub fn free_disk_bytes(path: &Path) -> Option<f64> {
    let mut p = path;
    while !p.exists() {
        // A relative name's last parent is "": the working directory.
        p = p.parent().map(|q| {
            if q.as_os_str().is_empty() {
                Path::new(".")
            } else {
                q
            }
        })?;
    }
    let c = std::ffi::CString::new(p.as_os_str().as_encoded_bytes()).ok()?;
    // SAFETY: an all-zero statvfs is a valid value to be overwritten.
    let mut st: libc::statvfs = unsafe { std::mem::zeroed() };
    // SAFETY: `c` is a NUL-terminated path and `st` a valid, writable statvfs.
    let rc = unsafe { libc::statvfs(c.as_ptr(), &mut st) };
    (rc == 0).then_some(st.f_bavail as f64 * st.f_frsize as f64)
}

/// Bytes in human units (KiB, MiB, GiB).
pub fn human_bytes(b: f64) -> String {
    let units = ["B", "KiB", "MiB", "GiB", "TiB"];
    let mut v = b;
    let mut k = 0;
    while v >= 1024.0 && k + 1 < units.len() {
        v /= 1024.0;
        k += 1;
    }
    format!("{v:.1} {}", units[k])
}

/// Why the estimate does not fit what the machine has, or `Ok`.
pub fn check(est: &Estimate, memory: Option<f64>, disk: Option<f64>) -> Result<(), String> {
    let mut why = Vec::new();
    if let Some(m) = memory {
        if est.memory_bytes > m {
            why.push(format!(
                "about {} of memory for {:.3e} particles, {} available",
                human_bytes(est.memory_bytes),
                est.particles,
                human_bytes(m)
            ));
        }
    }
    if let Some(d) = disk {
        if est.frame_bytes > d {
            why.push(format!(
                "about {} of frames, {} free on disk",
                human_bytes(est.frame_bytes),
                human_bytes(d)
            ));
        }
    }
    if why.is_empty() {
        Ok(())
    } else {
        Err(why.join("; "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A relative target that does not exist yet is on the working
    /// directory's file system (its disk was not checked at all before).
    #[test]
    fn free_disk_of_a_new_relative_folder_is_the_working_directorys() {
        let new = free_disk_bytes(Path::new("no_such_folder_here/run1"));
        assert!(new.is_some_and(|b| b > 0.0));
        assert_eq!(new.is_some(), free_disk_bytes(Path::new(".")).is_some());
    }
}
