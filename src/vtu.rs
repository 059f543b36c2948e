//! ParaView output: one VTU file (XML unstructured grid of vertex cells) per
//! frame and a `.pvd` collection that opens the time series.

use std::collections::HashMap;
use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use crate::particles::{Flag, Kind, Particles};

/// A copy of the particle state at one time.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Frame {
    pub t: f64,
    pub pos: Vec<[f64; 2]>,
    pub vel: Vec<[f64; 2]>,
    pub pressure: Vec<f64>,
    pub n: Vec<f64>,
    pub kind: Vec<Kind>,
    pub flag: Vec<Flag>,
}

impl Frame {
    pub fn capture(t: f64, p: &Particles) -> Self {
        Frame {
            t,
            pos: p.pos.clone(),
            vel: p.vel.clone(),
            pressure: p.pressure.clone(),
            n: p.n.clone(),
            kind: p.kind.clone(),
            flag: p.flag.clone(),
        }
    }
}

fn array(
    out: &mut String,
    name: &str,
    ty: &str,
    comps: usize,
    values: impl Iterator<Item = String>,
) {
    let _ = write!(out, "        <DataArray type=\"{ty}\" Name=\"{name}\" NumberOfComponents=\"{comps}\" format=\"ascii\">\n          ");
    for (k, v) in values.enumerate() {
        if k > 0 {
            out.push(' ');
        }
        out.push_str(&v);
    }
    out.push_str("\n        </DataArray>\n");
}

/// The VTU text of one frame: points with velocity, pressure, number
/// density, kind (0 fluid, 1 wall, 2 dummy, 3 inflow) and surface flag.
pub fn vtu(frame: &Frame) -> String {
    let n = frame.pos.len();
    let mut s = String::with_capacity(n * 120);
    let _ = write!(
        s,
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <UnstructuredGrid>\n    <Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">\n      <Points>\n"
    );
    array(
        &mut s,
        "position",
        "Float64",
        3,
        frame.pos.iter().map(|p| format!("{:e} {:e} 0", p[0], p[1])),
    );
    s.push_str("      </Points>\n      <Cells>\n");
    array(
        &mut s,
        "connectivity",
        "Int64",
        1,
        (0..n).map(|i| i.to_string()),
    );
    array(
        &mut s,
        "offsets",
        "Int64",
        1,
        (1..=n).map(|i| i.to_string()),
    );
    array(&mut s, "types", "UInt8", 1, (0..n).map(|_| "1".to_string()));
    s.push_str("      </Cells>\n      <PointData Scalars=\"pressure\" Vectors=\"velocity\">\n");
    array(
        &mut s,
        "velocity",
        "Float64",
        3,
        frame.vel.iter().map(|u| format!("{:e} {:e} 0", u[0], u[1])),
    );
    array(
        &mut s,
        "pressure",
        "Float64",
        1,
        frame.pressure.iter().map(|v| format!("{v:e}")),
    );
    array(
        &mut s,
        "number_density",
        "Float64",
        1,
        frame.n.iter().map(|v| format!("{v:e}")),
    );
    array(
        &mut s,
        "kind",
        "Int32",
        1,
        frame.kind.iter().map(|k| (*k as u8).to_string()),
    );
    array(
        &mut s,
        "surface",
        "Int32",
        1,
        frame
            .flag
            .iter()
            .map(|f| u8::from(*f == Flag::Surface).to_string()),
    );
    s.push_str("      </PointData>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n");
    s
}

/// The `.pvd` collection of (time, relative file path) entries.
pub fn pvd(entries: &[(f64, String)]) -> String {
    let mut s = String::from("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n");
    for (t, f) in entries {
        let _ = writeln!(
            s,
            "    <DataSet timestep=\"{t:e}\" group=\"\" part=\"0\" file=\"{f}\"/>"
        );
    }
    s.push_str("  </Collection>\n</VTKFile>\n");
    s
}

/// What [`read_vtu`] finds in a file written by [`vtu`].
#[derive(Debug, Default)]
pub struct VtuContent {
    pub points: usize,
    /// Data arrays by name, flattened (3 components for vectors).
    pub arrays: HashMap<String, Vec<f64>>,
}

/// Reads back the arrays of a VTU file in the ASCII layout [`vtu`] writes
/// (not a general VTU reader; for round-trip tests and quick checks).
pub fn read_vtu(text: &str) -> Option<VtuContent> {
    let after = |s: &str, key: &str| -> Option<String> {
        let i = s.find(key)? + key.len();
        Some(s[i..].split('"').next()?.to_string())
    };
    let mut c = VtuContent {
        points: after(text, "NumberOfPoints=\"")?.parse().ok()?,
        ..Default::default()
    };
    let mut rest = text;
    while let Some(i) = rest.find("<DataArray") {
        rest = &rest[i..];
        let head_end = rest.find('>')?;
        let name = after(&rest[..head_end], "Name=\"")?;
        let body_end = rest.find("</DataArray>")?;
        let values = rest[head_end + 1..body_end]
            .split_whitespace()
            .map(|v| v.parse::<f64>().ok())
            .collect::<Option<Vec<f64>>>()?;
        c.arrays.insert(name, values);
        rest = &rest[body_end..];
    }
    Some(c)
}
