//! Reference data of `reference_data/`, compiled into the binary so a run
//! does not depend on the working directory. The files themselves (with
//! their provenance) are the source; nothing here edits a number. The
//! compiled-in files are checked by the tests, so their parse cannot fail.

/// Martin & Moyce (1952) surge fronts (Z against T).
pub const MM52_FRONT: &str = include_str!("../reference_data/martin_moyce_1952_front.csv");
/// Martin & Moyce (1952) residual columns (H against tau).
pub const MM52_COLUMN: &str = include_str!("../reference_data/martin_moyce_1952_column.csv");
/// Koshizuka & Oka (1996) front (Z against T), a re-plot of MM52 n^2 = 2.
pub const KO96_FRONT: &str = include_str!("../reference_data/koshizuka_oka_1996_front.csv");

/// Buchner (2002) pressure on the downstream wall at 0.2 H (p* against t*).
pub const BUCHNER02_PRESSURE: &str =
    include_str!("../reference_data/buchner_2002_wall_pressure_y0.2H.csv");

/// The primary n^2 = 2 front series (MM52 Table 2).
pub const MM52_FRONT_TABLE2: &str = "MM52_n2-2_a2.25in_table2";
/// The n^2 = 2 residual-column series (MM52 Table 6).
pub const MM52_COLUMN_TABLE6: &str = "MM52_n2-2_a2.25in_table6";

/// A malformed reference file.
#[derive(Debug, thiserror::Error)]
#[error("reference data: {0}")]
pub struct ReferenceError(pub String);

/// The (x, y) pairs of one `series` of a reference CSV (every row when
/// `name` is empty, for a file of one series), with `x` and `y` naming the
/// columns. Comment lines (`#`) are skipped. A missing column or
/// a field that is not a number is an error naming the column and the line.
pub fn series(
    csv_text: &str,
    name: &str,
    x: &str,
    y: &str,
) -> Result<Vec<(f64, f64)>, ReferenceError> {
    let mut rd = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .from_reader(csv_text.as_bytes());
    let header = rd
        .headers()
        .map_err(|e| ReferenceError(format!("no header: {e}")))?
        .clone();
    let col = |c: &str| {
        header.iter().position(|h| h == c).ok_or_else(|| {
            ReferenceError(format!(
                "missing column `{c}`; columns: {}",
                header.iter().collect::<Vec<_>>().join(", ")
            ))
        })
    };
    // An empty `name`: a file without a `series` column, every row.
    let is = if name.is_empty() {
        None
    } else {
        Some(col("series")?)
    };
    let (ix, iy) = (col(x)?, col(y)?);
    let mut out = Vec::new();
    for rec in rd.records() {
        let rec = rec.map_err(|e| ReferenceError(e.to_string()))?;
        if is.is_some_and(|is| rec.get(is) != Some(name)) {
            continue;
        }
        let line = rec.position().map(|p| p.line()).unwrap_or(0);
        let num = |i: usize, c: &str| -> Result<f64, ReferenceError> {
            let v = rec.get(i).unwrap_or("");
            v.trim().parse().map_err(|_| {
                ReferenceError(format!("line {line}, column `{c}`: `{v}` is not a number"))
            })
        };
        out.push((num(ix, x)?, num(iy, y)?));
    }
    Ok(out)
}

/// A two-column profile (x/Hd, y/Hd) given by a user: `#` comments, an
/// optional header line, at least 2 points. Errors name the line.
pub fn profile_csv(text: &str) -> Result<Vec<(f64, f64)>, ReferenceError> {
    let mut out = Vec::new();
    let mut first = true;
    let mut rd = csv::ReaderBuilder::new()
        .has_headers(false)
        .comment(Some(b'#'))
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    for record in rd.records() {
        let record = record.map_err(|e| ReferenceError(format!("not CSV: {e}")))?;
        let header_allowed = std::mem::replace(&mut first, false);
        let mut fields = record.iter().map(|f| f.parse::<f64>());
        match (fields.next(), fields.next()) {
            (Some(Ok(x)), Some(Ok(y))) if x.is_finite() && y.is_finite() => out.push((x, y)),
            // The first line that is not a comment may be a header.
            (Some(Err(_)), _) | (_, Some(Err(_))) if header_allowed => {}
            _ => {
                let line = record.position().map_or(0, |p| p.line());
                let text = record.iter().collect::<Vec<_>>().join(",");
                return Err(ReferenceError(format!(
                    "line {line}: `{text}`: expected two numbers x/Hd, y/Hd"
                )));
            }
        }
    }
    if out.len() < 2 {
        return Err(ReferenceError(
            "fewer than 2 points (x/Hd, y/Hd) in the reference profile".into(),
        ));
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(out)
}

#[cfg(test)]
mod profile_tests {
    use super::profile_csv;

    /// Comments, blank lines, a header and spaces are skipped; the points
    /// come back sorted by x; a bad line is named by its line in the file
    /// (comments and blank lines counted).
    #[test]
    fn profile_csv_reads_points_and_names_the_bad_line() {
        let ok = "# a profile\nx_over_hd, y_over_hd\n\n 1.0, 0.5\n-1.0,1.0\n# end\n";
        assert_eq!(profile_csv(ok).unwrap(), vec![(-1.0, 1.0), (1.0, 0.5)]);
        let bad = "# a profile\nx,y\n\n0.0,1.0\n0.5\n1.0,2.0\n";
        let e = profile_csv(bad).unwrap_err().to_string();
        assert!(e.contains("line 5: `0.5`"), "{e}");
        let one = "x,y\n0.0,1.0\n";
        assert!(profile_csv(one).is_err());
    }
}
