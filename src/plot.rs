//! SVG figures drawn with plotters (svg backend only: no system libraries).
//! The library returns SVG text; the caller decides where it goes.

use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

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

/// The chart type of the x-y figures.
type XyChart<'a, 'b> =
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The common frame of the x-y figures: a white canvas of `size`, the
/// caption, axes fitted to `points` and labelled; `draw` adds the series,
/// then the legend is drawn (in the upper left with `legend_upper_left`).
/// Drawing into a String cannot fail for I/O reasons; a plotting error
/// leaves an incomplete figure, never a panic.
fn xy_figure(
    size: (u32, u32),
    title: &str,
    (x_label, y_label): (&str, &str),
    y_area: u32,
    points: impl Iterator<Item = (f64, f64)> + Clone,
    legend_upper_left: bool,
    draw: impl FnOnce(&mut XyChart),
) -> String {
    let mut svg = String::new();
    {
        let (x0, x1) = range(points.clone().map(|p| p.0));
        let (y0, y1) = range(points.map(|p| p.1));
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        let _ = root.fill(&WHITE);
        if let Ok(mut chart) = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(y_area)
            .build_cartesian_2d(x0..x1, y0..y1)
        {
            let _ = chart
                .configure_mesh()
                .x_desc(x_label)
                .y_desc(y_label)
                .draw();
            draw(&mut chart);
            let mut legend = chart.configure_series_labels();
            if legend_upper_left {
                legend.position(SeriesLabelPosition::UpperLeft);
            }
            let _ = legend
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw();
        }
        let _ = root.present();
    }
    svg
}

/// A scatter plot of several point clouds with an optional reference line.
pub fn scatter_with_line(
    title: &str,
    x_label: &str,
    y_label: &str,
    clouds: &[Scatter],
    line: Option<(&str, &[(f64, f64)])>,
) -> String {
    let all = clouds
        .iter()
        .flat_map(|c| c.points.iter().copied())
        .chain(line.into_iter().flat_map(|(_, l)| l.iter().copied()));
    xy_figure(
        (800, 600),
        title,
        (x_label, y_label),
        60,
        all,
        false,
        |chart| {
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
        },
    )
}

/// Several lines over one set of reference points (for time series against
/// experiments).
pub fn lines_over_points(
    title: &str,
    x_label: &str,
    y_label: &str,
    lines: &[(String, Vec<(f64, f64)>)],
    reference: (&str, &[(f64, f64)]),
) -> String {
    let all = lines
        .iter()
        .flat_map(|l| l.1.iter().copied())
        .chain(reference.1.iter().copied());
    xy_figure(
        (800, 600),
        title,
        (x_label, y_label),
        60,
        all,
        true,
        |chart| {
            for (k, (label, pts)) in lines.iter().enumerate() {
                let colour = PALETTE[k % PALETTE.len()];
                if let Ok(s) =
                    chart.draw_series(LineSeries::new(pts.iter().copied(), colour.stroke_width(2)))
                {
                    s.label(label.as_str()).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                    });
                }
            }
            // No reference, no legend entry (an empty one is a blank box).
            if reference.1.is_empty() {
                return;
            }
            if let Ok(s) = chart.draw_series(
                reference
                    .1
                    .iter()
                    .map(|&p| Circle::new(p, 4, BLACK.filled())),
            ) {
                s.label(reference.0)
                    .legend(|(x, y)| Circle::new((x + 10, y), 4, BLACK.filled()));
            }
        },
    )
}

/// A colour from blue (0) through green to red (1).
fn colour_map(f: f64) -> RGBColor {
    let f = f.clamp(0.0, 1.0);
    let hue = (1.0 - f) * 240.0 / 360.0;
    let c = HSLColor(hue, 0.9, 0.45).to_rgba();
    RGBColor(c.0, c.1, c.2)
}

/// Particles coloured by a value, wall particles in grey, with a colour bar:
/// the picture a reviewer compares across variants at a glance.
pub fn particles_coloured(
    title: &str,
    points: &[(f64, f64, f64)],
    walls: &[(f64, f64)],
    vmin: f64,
    vmax: f64,
    value_label: &str,
) -> String {
    let mut svg = String::new();
    {
        let xs = || points.iter().map(|p| p.0).chain(walls.iter().map(|w| w.0));
        let ys = || points.iter().map(|p| p.1).chain(walls.iter().map(|w| w.1));
        let (x0, x1) = range(xs());
        let (y0, y1) = range(ys());
        // Equal axis scales: the plot area's aspect follows the data.
        let plot_w = 760.0;
        let plot_h = (plot_w * (y1 - y0) / (x1 - x0)).clamp(200.0, 900.0);
        let root = SVGBackend::with_string(&mut svg, (900, plot_h as u32 + 90)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let (main, bar) = root.split_horizontally(790);
        if let Ok(mut chart) = ChartBuilder::on(&main)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(35)
            .y_label_area_size(50)
            .build_cartesian_2d(x0..x1, y0..y1)
        {
            let _ = chart
                .configure_mesh()
                .disable_mesh()
                .x_desc("x (m)")
                .y_desc("y (m)")
                .draw();
            let _ = chart.draw_series(
                walls
                    .iter()
                    .map(|&w| Circle::new(w, 1, RGBColor(150, 150, 150).filled())),
            );
            let span = (vmax - vmin).max(1e-12);
            let _ =
                chart.draw_series(points.iter().map(|&(x, y, v)| {
                    Circle::new((x, y), 2, colour_map((v - vmin) / span).filled())
                }));
        }
        if let Ok(mut cb) = ChartBuilder::on(&bar)
            .margin_top(40)
            .margin_bottom(45)
            .margin_right(10)
            .y_label_area_size(55)
            .caption(value_label, ("sans-serif", 14))
            .build_cartesian_2d(0.0..1.0, vmin..vmax)
        {
            // An explicit label size: the default scales with the narrow
            // bar's area and came out 4 px high.
            let _ = cb
                .configure_mesh()
                .disable_mesh()
                .disable_x_axis()
                .y_label_style(("sans-serif", 12))
                .draw();
            let steps = 64;
            let _ = cb.draw_series((0..steps).map(|k| {
                let (a, b) = (k as f64 / steps as f64, (k + 1) as f64 / steps as f64);
                Rectangle::new(
                    [
                        (0.0, vmin + a * (vmax - vmin)),
                        (1.0, vmin + b * (vmax - vmin)),
                    ],
                    colour_map(a).filled(),
                )
            }));
        }
        let _ = root.present();
    }
    svg
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
];

/// Error against cost: every run a point, the Pareto front joined by a line
/// and labelled.
pub fn pareto_scatter(
    title: &str,
    x_label: &str,
    y_label: &str,
    points: &[(f64, f64)],
    front: &[usize],
    labels: &[String],
) -> String {
    xy_figure(
        (900, 600),
        title,
        (x_label, y_label),
        70,
        points.iter().copied(),
        false,
        |chart| {
            let _ = chart.draw_series(
                points
                    .iter()
                    .map(|&p| Circle::new(p, 4, PALETTE[0].mix(0.6).filled())),
            );
            let mut f: Vec<(f64, f64)> = front.iter().map(|&i| points[i]).collect();
            f.sort_by(|a, b| a.0.total_cmp(&b.0));
            if let Ok(s) = chart.draw_series(LineSeries::new(
                f.iter().copied(),
                PALETTE[3].stroke_width(2),
            )) {
                s.label("Pareto front")
                    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], PALETTE[3]));
            }
            // Labels of points in the right half run to the left of them,
            // so none runs off the figure.
            let (x0, x1) = range(points.iter().map(|p| p.0));
            let _ = chart.draw_series(front.iter().map(|&i| {
                let right = points[i].0 > 0.5 * (x0 + x1);
                let (dx, h) = if right {
                    (-6, HPos::Right)
                } else {
                    (6, HPos::Left)
                };
                let style = ("sans-serif", 11)
                    .into_font()
                    .color(&BLACK)
                    .pos(Pos::new(h, VPos::Bottom));
                EmptyElement::at(points[i])
                    + Circle::new((0, 0), 5, PALETTE[3].filled())
                    + Text::new(labels[i].clone(), (dx, -4), style)
            }));
        },
    )
}

/// Error against cost on log-log axes: one line per variant (points joined
/// in the order given), the Pareto front as open red circles, and runs
/// without an error value (diverged) as crosses along the top edge at
/// their cost.
pub fn loglog_lines(
    title: &str,
    x_label: &str,
    y_label: &str,
    lines: &[(String, Vec<(f64, f64)>)],
    front: &[(f64, f64)],
    marks: &[f64],
) -> String {
    // Drawn in log10 coordinates on linear axes labelled with the values
    // (plotters' log axes labelled only one decade of these ranges).
    let lg = |(x, y): (f64, f64)| {
        (x > 0.0 && y > 0.0 && x.is_finite() && y.is_finite()).then(|| (x.log10(), y.log10()))
    };
    let pts: Vec<Vec<(f64, f64)>> = lines
        .iter()
        .map(|l| l.1.iter().filter_map(|&p| lg(p)).collect())
        .collect();
    let marks: Vec<f64> = marks
        .iter()
        .filter(|x| **x > 0.0 && x.is_finite())
        .map(|x| x.log10())
        .collect();
    let xs = pts
        .iter()
        .flatten()
        .map(|p| p.0)
        .chain(marks.iter().copied());
    let (x0, x1) = range(xs);
    let (y0, y1) = range(pts.iter().flatten().map(|p| p.1));
    // Room above the curves for the row of diverged runs.
    let y_top = if marks.is_empty() { y1 } else { y1 + 0.3 };
    let value = |v: &f64| {
        let x = 10f64.powf(*v);
        if x >= 100.0 {
            format!("{x:.0}")
        } else if x >= 1.0 {
            format!("{x:.1}")
        } else {
            format!("{x:.3}")
        }
    };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 650)).into_drawing_area();
        let _ = root.fill(&WHITE);
        if let Ok(mut chart) = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y_top)
        {
            let _ = chart
                .configure_mesh()
                .x_desc(format!("{x_label} (log scale)"))
                .y_desc(format!("{y_label} (log scale)"))
                .x_label_formatter(&value)
                .y_label_formatter(&value)
                .draw();
            for (k, (label, _)) in lines.iter().enumerate() {
                let colour = PALETTE[k % PALETTE.len()];
                let p = pts[k].clone();
                if let Ok(s) = chart.draw_series(LineSeries::new(p.clone(), colour.stroke_width(2)))
                {
                    s.label(label.as_str()).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                    });
                }
                let _ = chart.draw_series(p.iter().map(|&q| Circle::new(q, 3, colour.filled())));
            }
            let front: Vec<(f64, f64)> = front.iter().filter_map(|&p| lg(p)).collect();
            if !front.is_empty() {
                if let Ok(s) = chart.draw_series(
                    front
                        .iter()
                        .map(|&p| Circle::new(p, 7, PALETTE[3].stroke_width(2))),
                ) {
                    s.label("Pareto front")
                        .legend(|(x, y)| Circle::new((x + 10, y), 5, PALETTE[3].stroke_width(2)));
                }
            }
            if !marks.is_empty() {
                let y = y1 + 0.2;
                if let Ok(s) = chart.draw_series(
                    marks
                        .iter()
                        .map(|&x| Cross::new((x, y), 5, BLACK.stroke_width(2))),
                ) {
                    s.label("diverged (at its CPU seconds)")
                        .legend(|(x, y)| Cross::new((x + 10, y), 5, BLACK.stroke_width(2)));
                }
            }
            let _ = chart
                .configure_series_labels()
                .position(SeriesLabelPosition::LowerLeft)
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .label_font(("sans-serif", 11))
                .draw();
        }
        let _ = root.present();
    }
    svg
}

/// A metric against a categorical axis, one colour per group (the values of
/// another axis), points of a group slightly offset so they do not overlap.
pub fn categorical_scatter(
    title: &str,
    x_label: &str,
    y_label: &str,
    categories: &[String],
    groups: &[(String, Vec<(usize, f64)>)],
) -> String {
    let mut svg = String::new();
    {
        let (y0, y1) = range(groups.iter().flat_map(|g| g.1.iter().map(|p| p.1)));
        let n = categories.len().max(1);
        let root = SVGBackend::with_string(&mut svg, (800, 500)).into_drawing_area();
        let _ = root.fill(&WHITE);
        if let Ok(mut chart) = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(-0.5..(n as f64 - 0.5), y0..y1)
        {
            let cats = categories.to_vec();
            let _ = chart
                .configure_mesh()
                .x_desc(x_label)
                .y_desc(y_label)
                .x_labels(n)
                .x_label_formatter(&|x: &f64| {
                    let i = x.round();
                    if (x - i).abs() < 1e-6 && i >= 0.0 {
                        cats.get(i as usize).cloned().unwrap_or_default()
                    } else {
                        String::new()
                    }
                })
                .draw();
            let ng = groups.len().max(1) as f64;
            for (k, (name, pts)) in groups.iter().enumerate() {
                let colour = PALETTE[k % PALETTE.len()];
                let dx = 0.3 * ((k as f64 + 0.5) / ng - 0.5);
                if let Ok(s) = chart.draw_series(
                    pts.iter()
                        .map(|&(x, y)| Circle::new((x as f64 + dx, y), 5, colour.filled())),
                ) {
                    s.label(name.as_str())
                        .legend(move |(x, y)| Circle::new((x + 10, y), 5, colour.filled()));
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

/// One cell of a stability map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Stability {
    /// No run with these values.
    Missing,
    Stable,
    /// Diverged at this time (s).
    Diverged(f64),
}

/// A stability map: rows (variants) against columns (for example the
/// Courant number), each cell green when the run was stable, red with the
/// divergence time when it diverged.
pub fn stability_map(
    title: &str,
    col_label: &str,
    rows: &[String],
    cols: &[String],
    cells: &[Vec<Stability>],
) -> String {
    let mut svg = String::new();
    {
        let (nr, nc) = (rows.len().max(1), cols.len().max(1));
        let height = (80 + 34 * nr) as u32 + 60;
        let root = SVGBackend::with_string(&mut svg, (1000, height)).into_drawing_area();
        let _ = root.fill(&WHITE);
        if let Ok(mut chart) = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(330)
            .build_cartesian_2d(0.0..nc as f64, 0.0..nr as f64)
        {
            let (cl, rl) = (cols.to_vec(), rows.to_vec());
            let _ = chart
                .configure_mesh()
                .disable_mesh()
                .x_desc(col_label)
                .x_labels(2 * nc + 1)
                .y_labels(2 * nr + 1)
                .x_label_formatter(&|x: &f64| {
                    let k = x - 0.5;
                    if (k - k.round()).abs() < 1e-6 && k >= 0.0 {
                        cl.get(k.round() as usize).cloned().unwrap_or_default()
                    } else {
                        String::new()
                    }
                })
                .y_label_formatter(&|y: &f64| {
                    let k = y - 0.5;
                    if (k - k.round()).abs() < 1e-6 && k >= 0.0 {
                        rl.get(k.round() as usize).cloned().unwrap_or_default()
                    } else {
                        String::new()
                    }
                })
                .draw();
            for (r, row) in cells.iter().enumerate() {
                for (c, cell) in row.iter().enumerate() {
                    let (colour, text) = match cell {
                        Stability::Missing => (RGBColor(235, 235, 235), String::new()),
                        Stability::Stable => (RGBColor(120, 200, 120), "stable".to_string()),
                        Stability::Diverged(t) => {
                            (RGBColor(230, 110, 100), format!("t = {t:.3} s"))
                        }
                    };
                    let (x, y) = (c as f64, r as f64);
                    let _ = chart.draw_series(std::iter::once(Rectangle::new(
                        [(x + 0.03, y + 0.06), (x + 0.97, y + 0.94)],
                        colour.filled(),
                    )));
                    let _ = chart.draw_series(std::iter::once(Text::new(
                        text,
                        (x + 0.12, y + 0.62),
                        ("sans-serif", 12),
                    )));
                }
            }
        }
        let _ = root.present();
    }
    svg
}
