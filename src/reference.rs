//! Reference data of `reference_data/`, compiled into the binary so a run
//! does not depend on the working directory. The files themselves (with
//! their provenance) are the source; nothing here edits a number.

/// Martin & Moyce (1952) surge fronts (Z against T).
pub const MM52_FRONT: &str = include_str!("../reference_data/martin_moyce_1952_front.csv");
/// Martin & Moyce (1952) residual columns (H against tau).
pub const MM52_COLUMN: &str = include_str!("../reference_data/martin_moyce_1952_column.csv");
/// Koshizuka & Oka (1996) front (Z against T), a re-plot of MM52 n^2 = 2.
pub const KO96_FRONT: &str = include_str!("../reference_data/koshizuka_oka_1996_front.csv");

/// The primary n^2 = 2 front series (MM52 Table 2).
pub const MM52_FRONT_TABLE2: &str = "MM52_n2-2_a2.25in_table2";
/// The n^2 = 2 residual-column series (MM52 Table 6).
pub const MM52_COLUMN_TABLE6: &str = "MM52_n2-2_a2.25in_table6";

/// The (x, y) pairs of one `series` of a reference CSV, with `x` and `y`
/// naming the columns. Comment lines (`#`) are skipped. Panics only if a
/// compiled-in file is malformed, which the tests rule out.
pub fn series(csv_text: &str, name: &str, x: &str, y: &str) -> Vec<(f64, f64)> {
    let mut rd = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .from_reader(csv_text.as_bytes());
    let header = rd.headers().expect("reference CSV has a header").clone();
    let col = |c: &str| {
        header
            .iter()
            .position(|h| h == c)
            .unwrap_or_else(|| panic!("column {c}"))
    };
    let (is, ix, iy) = (col("series"), col(x), col(y));
    rd.records()
        .map(|r| r.expect("reference CSV record"))
        .filter(|r| &r[is] == name)
        .map(|r| {
            (
                r[ix].parse().expect("number"),
                r[iy].parse().expect("number"),
            )
        })
        .collect()
}
