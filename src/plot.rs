//! SVG figures drawn with plotters (svg backend only: no system libraries).
//! The library returns SVG text; the caller decides where it goes.

use plotters::prelude::*;

/// One point cloud of a scatter plot.
pub struct Scatter<'a> {
    pub label: &'a str,
    pub points: &'a [(f64, f64)],
    pub colour: (u8, u8, u8),
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::MAX, f64::MIN);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return (0.0, 1.0);
    }
    let pad = 0.05 * (hi - lo).max(1e-12);
    (lo - pad, hi + pad)
}

/// A scatter plot of several point clouds with an optional reference line.
pub fn scatter_with_line(
    title: &str,
    x_label: &str,
    y_label: &str,
    clouds: &[Scatter],
    line: Option<(&str, &[(f64, f64)])>,
) -> String {
    let mut svg = String::new();
    {
        let all = || {
            clouds
                .iter()
                .flat_map(|c| c.points.iter().copied())
                .chain(line.into_iter().flat_map(|(_, l)| l.iter().copied()))
        };
        let (x0, x1) = range(all().map(|p| p.0));
        let (y0, y1) = range(all().map(|p| p.1));
        let root = SVGBackend::with_string(&mut svg, (800, 600)).into_drawing_area();
        // Drawing into a String cannot fail for I/O reasons; a plotting error
        // leaves an incomplete figure, never a panic.
        let _ = root.fill(&WHITE);
        let chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1);
        if let Ok(mut chart) = chart {
            let _ = chart
                .configure_mesh()
                .x_desc(x_label)
                .y_desc(y_label)
                .draw();
            for c in clouds {
                let colour = RGBColor(c.colour.0, c.colour.1, c.colour.2);
                if let Ok(series) = chart.draw_series(
                    c.points
                        .iter()
                        .map(|&p| Circle::new(p, 2, colour.mix(0.7).filled())),
                ) {
                    series
                        .label(c.label)
                        .legend(move |(x, y)| Circle::new((x + 10, y), 4, colour.filled()));
                }
            }
            if let Some((label, pts)) = line {
                if let Ok(series) =
                    chart.draw_series(LineSeries::new(pts.iter().copied(), BLACK.stroke_width(2)))
                {
                    series
                        .label(label)
                        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
                }
            }
            let _ = chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw();
        }
        let _ = root.present();
    }
    svg
}
