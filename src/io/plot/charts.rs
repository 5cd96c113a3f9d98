//! Charts: density profiles, the fixing radius and ring front, sweeps, and
//! error against cost.

use std::path::Path;

use plotters::prelude::*;

use super::{SERIES_COLOURS, draw_legend, plot_error, register_font};
use crate::analysis::ensemble::{FrontRow, Stat};

/// Draws the density profiles (mean with standard-deviation bars) at the
/// requested times into a PNG.
pub fn write_profile_png(
    path: &Path,
    title: &str,
    time_fractions: &[f64],
    profiles: &[Vec<Stat>],
) -> anyhow::Result<()> {
    register_font();
    let root = BitMapBackend::new(path, (1000, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error)?;
    let bins = profiles.first().map(|p| p.len()).unwrap_or(1);
    let top = profiles
        .iter()
        .flatten()
        .map(|s| s.mean + s.sd_or_zero())
        .fold(0.0f64, f64::max)
        .max(1e-3)
        * 1.08;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 26))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(0f64..1f64, 0f64..top)
        .map_err(plot_error)?;
    chart
        .configure_mesh()
        .x_desc("r / R")
        .y_desc("density / (N_p / R^2)")
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 20))
        .draw()
        .map_err(plot_error)?;
    for (k, (fraction, profile)) in time_fractions.iter().zip(profiles).enumerate() {
        let colour = Palette99::pick(k).to_rgba();
        let points: Vec<(f64, f64)> = profile
            .iter()
            .enumerate()
            .map(|(b, s)| ((b as f64 + 0.5) / bins as f64, s.mean))
            .collect();
        chart
            .draw_series(LineSeries::new(points.clone(), colour.stroke_width(2)))
            .map_err(plot_error)?
            .label(format!("t = {fraction} t_max"))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        chart
            .draw_series(profile.iter().zip(&points).map(|(s, &(x, y))| {
                ErrorBar::new_vertical(
                    x,
                    y - s.sd_or_zero(),
                    y,
                    y + s.sd_or_zero(),
                    colour.filled(),
                    6,
                )
            }))
            .map_err(plot_error)?;
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, 18)?;
    root.present().map_err(plot_error)?;
    Ok(())
}

/// One line of a log-log chart: its name and `(x, y, y uncertainty)` points,
/// in the order the line joins them.
pub struct ErrorSeries {
    /// Legend name.
    pub name: String,
    /// The points.
    pub points: Vec<(f64, f64, Option<f64>)>,
}

/// Log-log chart of each series (error against cost: one line per measure,
/// error bars where the measure is statistical) into a PNG; points with a
/// non-positive coordinate are left out.
pub fn write_error_vs_cost_png(
    path: &Path,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    series: &[ErrorSeries],
) -> anyhow::Result<()> {
    register_font();
    let positive = |&(x, y, _): &(f64, f64, Option<f64>)| x > 0.0 && y > 0.0;
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y, u) in series
        .iter()
        .flat_map(|s| &s.points)
        .filter(|p| positive(p))
    {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min((y - u.unwrap_or(0.0)).max(y * 0.1));
        y1 = y1.max(y + u.unwrap_or(0.0));
    }
    if x0 > x1 {
        (x0, x1, y0, y1) = (1e-3, 1.0, 1e-3, 1.0);
    }
    let root = BitMapBackend::new(path, (1100, 750)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 24))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(
            (x0 / 1.5..x1 * 1.5).log_scale(),
            (y0 / 2.0..y1 * 2.0).log_scale(),
        )
        .map_err(plot_error)?;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 20))
        .draw()
        .map_err(plot_error)?;
    for (k, s) in series.iter().enumerate() {
        let colour = SERIES_COLOURS[k % SERIES_COLOURS.len()].to_rgba();
        let points: Vec<_> = s.points.iter().copied().filter(positive).collect();
        if points.is_empty() {
            continue;
        }
        chart
            .draw_series(LineSeries::new(
                points.iter().map(|&(x, y, _)| (x, y)),
                colour.stroke_width(2),
            ))
            .map_err(plot_error)?
            .label(s.name.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        chart
            .draw_series(
                points
                    .iter()
                    .map(|&(x, y, _)| Circle::new((x, y), 4, colour.filled())),
            )
            .map_err(plot_error)?;
        chart
            .draw_series(points.iter().filter_map(|&(x, y, u)| {
                u.map(|u| {
                    ErrorBar::new_vertical(x, (y - u).max(y * 0.1), y, y + u, colour.filled(), 6)
                })
            }))
            .map_err(plot_error)?;
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, 15)?;
    root.present().map_err(plot_error)?;
    Ok(())
}

/// `R_f(t)`, the measured inner front `r_in(t)` (mean, with a +- sd band) and
/// Deegan's prediction against `t / t_max`, with `t_cri` marked, into a PNG.
pub fn write_front_png(
    path: &Path,
    title: &str,
    drying_time_s: f64,
    front: &[FrontRow],
    critical_time_fraction: Option<f64>,
) -> anyhow::Result<()> {
    register_font();
    let root = BitMapBackend::new(path, (1000, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error)?;
    let top = front
        .iter()
        .map(|f| f.fixing_radius_um.max(f.inner_front_um.mean))
        .fold(1.0f64, f64::max)
        * 1.05;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 24))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(0f64..1f64, 0f64..top)
        .map_err(plot_error)?;
    chart
        .configure_mesh()
        .x_desc("t / t_max")
        .y_desc("radius, um")
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 20))
        .draw()
        .map_err(plot_error)?;
    let t = |f: &FrontRow| f.time_s / drying_time_s;
    let band: Vec<(f64, f64)> = front
        .iter()
        .map(|f| (t(f), f.inner_front_um.mean + f.inner_front_um.sd_or_zero()))
        .chain(
            front
                .iter()
                .rev()
                .map(|f| (t(f), f.inner_front_um.mean - f.inner_front_um.sd_or_zero())),
        )
        .collect();
    chart
        .draw_series(std::iter::once(Polygon::new(
            band,
            RGBColor(200, 30, 30).mix(0.2),
        )))
        .map_err(plot_error)?;
    let blue = RGBColor(30, 80, 200);
    chart
        .draw_series(LineSeries::new(
            front.iter().map(|f| (t(f), f.fixing_radius_um)),
            blue.stroke_width(2),
        ))
        .map_err(plot_error)?
        .label("fixing radius R_f(t)")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], blue.stroke_width(2)));
    let red = RGBColor(200, 30, 30);
    chart
        .draw_series(LineSeries::new(
            front.iter().map(|f| (t(f), f.inner_front_um.mean)),
            red.stroke_width(2),
        ))
        .map_err(plot_error)?
        .label("ring front r_in(t), mean +- sd")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], red.stroke_width(2)));
    let deegan: Vec<(f64, f64)> = front
        .iter()
        .filter_map(|f| f.deegan_inner_front_um.map(|d| (t(f), d.max(0.0))))
        .collect();
    if !deegan.is_empty() {
        let grey = RGBColor(90, 90, 90);
        chart
            .draw_series(DashedLineSeries::new(deegan, 8, 5, grey.stroke_width(2)))
            .map_err(plot_error)?
            .label("Deegan: R_f(0) - w(t)")
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], grey.stroke_width(2))
            });
    }
    if let Some(tc) = critical_time_fraction {
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![(tc, 0.0), (tc, top)],
                BLACK.stroke_width(1),
            )))
            .map_err(plot_error)?
            .label(format!("t_cri = {tc:.3} t_max"))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(1)));
    }
    draw_legend(&mut chart, SeriesLabelPosition::LowerLeft, 17)?;
    root.present().map_err(plot_error)?;
    Ok(())
}

/// One line of a sweep plot: its name and `(x, mean, sd)` points.
pub type Series = (String, Vec<(f64, f64, f64)>);

/// Summary numbers (mean +- sd) against a swept value, one line per number.
pub fn write_sweep_png(
    path: &Path,
    title: &str,
    x_label: &str,
    series: &[Series],
) -> anyhow::Result<()> {
    register_font();
    let all: Vec<&(f64, f64, f64)> = series.iter().flat_map(|(_, p)| p).collect();
    let (x0, x1) = all
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let top = all
        .iter()
        .map(|p| p.1 + p.2)
        .fold(0.0f64, f64::max)
        .max(1e-3)
        * 1.1;
    let (x0, x1) = if all.is_empty() {
        (0.0, 1.0)
    } else if x0 == x1 {
        (x0 - 1.0, x1 + 1.0)
    } else {
        (x0, x1)
    };
    let pad = 0.05 * (x1 - x0);
    let root = BitMapBackend::new(path, (1000, 700)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 24))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(70)
        .build_cartesian_2d(x0 - pad..x1 + pad, 0f64..top)
        .map_err(plot_error)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc("value (mean +- sd over repeats)")
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 20))
        .draw()
        .map_err(plot_error)?;
    for (k, (name, points)) in series.iter().enumerate() {
        let colour = Palette99::pick(k).to_rgba();
        let mut points = points.clone();
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart
            .draw_series(LineSeries::new(
                points.iter().map(|p| (p.0, p.1)),
                colour.stroke_width(2),
            ))
            .map_err(plot_error)?
            .label(name.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        chart
            .draw_series(points.iter().map(|p| {
                ErrorBar::new_vertical(p.0, p.1 - p.2, p.1, p.1 + p.2, colour.filled(), 8)
            }))
            .map_err(plot_error)?;
        chart
            .draw_series(
                points
                    .iter()
                    .map(|p| Circle::new((p.0, p.1), 4, colour.filled())),
            )
            .map_err(plot_error)?;
    }
    draw_legend(&mut chart, SeriesLabelPosition::LowerRight, 18)?;
    root.present().map_err(plot_error)?;
    Ok(())
}
