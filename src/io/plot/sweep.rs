//! Sweep pictures: summary numbers against a swept value, one panel per
//! quantity (each with its own y axis and label: a packing fraction and an
//! order parameter never share one), the legend in a column of its own
//! beside the panels, where it cannot cover a point.

use std::ops::Range;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;

use super::charts::{Axis, Marks, line_with_bars, tick_label};
use super::palette::series;
use super::{PictureFiles, plot_error};

/// One line of a sweep plot: its name and `(x, mean, sd)` points.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepLine {
    /// The legend's text (empty for the one line of a panel: its y label
    /// names it).
    pub name: String,
    /// `(x, mean, sd)`.
    pub points: Vec<(f64, f64, f64)>,
}

/// One panel of a sweep plot: one quantity, its y label and its lines.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPanel {
    /// What the lines show, with their unit.
    pub y_label: String,
    /// The lines; the k-th line of every panel has the k-th colour.
    pub lines: Vec<SweepLine>,
}

/// The axes of a sweep plot.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepAxes {
    /// The swept field, with its unit.
    pub x_label: String,
    /// The y label of a one-panel plot ([`write_sweep_png`]).
    pub y_label: String,
    /// Logarithmic x (points at x <= 0 are left out).
    pub log_x: bool,
    /// Logarithmic y (points at y <= 0 are left out).
    pub log_y: bool,
}

/// The range `[lo, hi]` of `values` with a margin: 5% of the span on a
/// linear axis, a factor on a logarithmic one.
fn padded_range(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
    if lo > hi {
        return if log { (0.1, 10.0) } else { (0.0, 1.0) };
    }
    match log {
        true if lo == hi => (lo / 2.0, hi * 2.0),
        true => {
            let pad = (hi / lo).powf(0.05);
            (lo / pad, hi * pad)
        }
        false if lo == hi => (lo - 0.5 * lo.abs().max(1e-3), hi + 0.5 * hi.abs().max(1e-3)),
        false => {
            let pad = 0.05 * (hi - lo);
            (lo - pad, hi + pad)
        }
    }
}

/// One panel's lines with what a log axis cannot show left out.
fn drawable(panel: &SweepPanel, axes_of: &SweepAxes) -> SweepPanel {
    let lines = panel
        .lines
        .iter()
        .map(|l| SweepLine {
            name: l.name.clone(),
            points: l
                .points
                .iter()
                .filter(|p| (!axes_of.log_x || p.0 > 0.0) && (!axes_of.log_y || p.1 > 0.0))
                .copied()
                .collect(),
        })
        .collect();
    SweepPanel {
        y_label: panel.y_label.clone(),
        lines,
    }
}

/// Summary numbers (mean ± sd) against a swept value, one line each, on one
/// y axis labelled `axes_of.y_label` (quantities of one kind, such as each
/// species' density), into a PNG (and its SVG when asked).
pub fn write_sweep_png(
    files: PictureFiles,
    title: &str,
    axes_of: &SweepAxes,
    lines: &[SweepLine],
) -> anyhow::Result<()> {
    let panel = SweepPanel {
        y_label: axes_of.y_label.clone(),
        lines: lines.to_vec(),
    };
    write_sweep_panels_png(files, title, axes_of, &[panel])
}

/// Pixel height of one panel of several.
const PANEL_PX: u32 = 330;

/// One panel per quantity, stacked over the shared x axis, and a legend
/// column when a panel has several lines, into a PNG (and its SVG when
/// asked).
pub fn write_sweep_panels_png(
    files: PictureFiles,
    title: &str,
    axes_of: &SweepAxes,
    panels: &[SweepPanel],
) -> anyhow::Result<()> {
    let panels: Vec<SweepPanel> = panels.iter().map(|p| drawable(p, axes_of)).collect();
    write_picture!(files, picture_size(&panels), |root| draw_sweep(
        &root, title, axes_of, &panels
    ));
    Ok(())
}

/// Pixel width of the plots (the legend column, when there is one, is beside them).
const PLOTS_PX: u32 = 1000;

/// Width and height of a sweep picture: the plots, and the legend column
/// as wide as its longest name.
fn picture_size(panels: &[SweepPanel]) -> (u32, u32) {
    let names = legend_names(panels);
    let legend_px = match names.is_empty() {
        true => 0,
        false => {
            let longest = names.iter().map(|n| n.chars().count()).max().unwrap_or(0) as u32;
            (longest * 9 + 70).clamp(160, 460)
        }
    };
    let height = match panels.len() {
        0 | 1 => 700,
        n => 90 + n as u32 * PANEL_PX,
    };
    (PLOTS_PX + legend_px, height)
}

/// [`write_sweep_panels_png`]'s drawing, on any backend (a file, a buffer).
fn draw_sweep<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    axes_of: &SweepAxes,
    panels: &[SweepPanel],
) -> anyhow::Result<()> {
    let names = legend_names(panels);
    root.fill(&WHITE).map_err(plot_error)?;
    let body = root.titled(title, ("sans-serif", 24)).map_err(plot_error)?;
    let (plots, legend) = body.split_horizontally(PLOTS_PX);
    let all_x = || panels.iter().flat_map(|p| &p.lines).flat_map(|l| &l.points);
    let (x0, x1) = padded_range(all_x().map(|p| p.0), axes_of.log_x);
    let rows = plots.split_evenly((panels.len().max(1), 1));
    for (k, (panel, area)) in panels.iter().zip(&rows).enumerate() {
        let last = k + 1 == panels.len();
        let x_label = if last { axes_of.x_label.as_str() } else { "" };
        draw_panel(area, panel, axes_of, x0..x1, x_label)?;
    }
    if !names.is_empty() {
        draw_legend_column(&legend, &names)?;
    }
    Ok(())
}

/// The legend's names, in colour order, when any panel has several lines
/// (each panel's k-th line has the k-th colour and name).
fn legend_names(panels: &[SweepPanel]) -> Vec<&str> {
    let widest = panels.iter().max_by_key(|p| p.lines.len());
    match widest {
        Some(p) if p.lines.len() > 1 => p.lines.iter().map(|l| l.name.as_str()).collect(),
        _ => Vec::new(),
    }
}

/// The legend beside the panels: a coloured line and dot, then the name.
fn draw_legend_column<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    names: &[&str],
) -> anyhow::Result<()> {
    let font = ("sans-serif", 17).into_font();
    for (k, name) in names.iter().enumerate() {
        let colour = series(k).to_rgba();
        let y = 60 + 28 * k as i32;
        area.draw(&PathElement::new(
            vec![(10, y), (40, y)],
            colour.stroke_width(2),
        ))
        .map_err(plot_error)?;
        area.draw(&Circle::new((25, y), 4, colour.filled()))
            .map_err(plot_error)?;
        area.draw(&Text::new(name.to_string(), (50, y - 9), font.clone()))
            .map_err(plot_error)?;
    }
    Ok(())
}

/// One panel on its area: its own y range (linear or log), the shared x.
fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &SweepPanel,
    axes_of: &SweepAxes,
    x_range: Range<f64>,
    x_label: &str,
) -> anyhow::Result<()> {
    let y_values = panel.lines.iter().flat_map(|l| &l.points).flat_map(|p| {
        let low = if axes_of.log_y && p.1 - p.2 <= 0.0 {
            p.1
        } else {
            p.1 - p.2
        };
        [low, p.1 + p.2]
    });
    let (mut y0, y1) = padded_range(y_values, axes_of.log_y);
    if !axes_of.log_y && y0 > 0.0 && y0 < 0.5 * y1 {
        y0 = 0.0; // show the zero when the data are not far from it
    }
    let (x0, x1) = (x_range.start, x_range.end);
    let (xl, yl) = (x_label, panel.y_label.as_str());
    let lines = &panel.lines;
    match (axes_of.log_x, axes_of.log_y) {
        (false, false) => panel_lines(area, Axis::new(x0..x1, xl), Axis::new(y0..y1, yl), lines),
        (true, false) => panel_lines(
            area,
            Axis::new((x0..x1).log_scale(), xl),
            Axis::new(y0..y1, yl),
            lines,
        ),
        (false, true) => panel_lines(
            area,
            Axis::new(x0..x1, xl),
            Axis::new((y0..y1).log_scale(), yl),
            lines,
        ),
        (true, true) => panel_lines(
            area,
            Axis::new((x0..x1).log_scale(), xl),
            Axis::new((y0..y1).log_scale(), yl),
            lines,
        ),
    }
}

/// Draws one panel's lines on axes of the given ranges (linear or log).
fn panel_lines<DB: DrawingBackend, X, Y>(
    area: &DrawingArea<DB, Shift>,
    x: Axis<X>,
    y: Axis<Y>,
    lines: &[SweepLine],
) -> anyhow::Result<()>
where
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    let mut chart = ChartBuilder::on(area)
        .margin(15)
        .x_label_area_size(if x.label.is_empty() { 30 } else { 50 })
        .y_label_area_size(90)
        .build_cartesian_2d(x.range, y.range)
        .map_err(plot_error)?;
    chart
        .configure_mesh()
        .x_desc(x.label)
        .y_desc(y.label)
        .x_label_formatter(&|v| tick_label(*v))
        .y_label_formatter(&|v| tick_label(*v))
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 18))
        .draw()
        .map_err(plot_error)?;
    for (k, line) in lines.iter().enumerate() {
        let mut points: Vec<_> = line
            .points
            .iter()
            .map(|&(x, mean, sd)| (x, mean, Some((mean - sd, mean + sd))))
            .collect();
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        let marks = Marks {
            bar_px: 8,
            dots: true,
        };
        line_with_bars(&mut chart, &line.name, series(k).to_rgba(), &points, marks)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_legend_stands_beside_the_panels_and_each_quantity_has_its_panel() {
        // Regression: the legend sat inside the plot (over the last point),
        // and two quantities shared one y axis labelled "value".
        let line = |name: &str, end: f64| SweepLine {
            name: name.into(),
            points: vec![(1.0, 0.9, 0.01), (5.0, 0.5, 0.01), (10.0, end, 0.01)],
        };
        let panels = vec![
            SweepPanel {
                y_label: "plateau_packing_fraction".into(),
                lines: vec![line("seed=1", 0.1), line("seed=2", 0.12)],
            },
            SweepPanel {
                y_label: "ring_hexatic_order".into(),
                lines: vec![line("seed=1", 0.2), line("seed=2", 0.22)],
            },
        ];
        let axes_of = SweepAxes {
            x_label: "droplet.drying_time_s (s)".into(),
            y_label: String::new(),
            log_x: false,
            log_y: false,
        };
        let (w, h) = picture_size(&panels);
        assert!(w > PLOTS_PX && h > 700, "{w} x {h}");
        super::super::register_font();
        let mut buffer = vec![0u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
            root.fill(&WHITE).unwrap();
            draw_sweep(&root, "t", &axes_of, &panels).unwrap();
            root.present().unwrap();
        }
        let colour = series(1);
        let in_columns = |from: u32, to: u32| {
            (0..h)
                .flat_map(|y| (from..to).map(move |x| ((y * w + x) * 3) as usize))
                .filter(|&i| buffer[i..i + 3] == [colour.0, colour.1, colour.2])
                .count()
        };
        assert!(
            in_columns(PLOTS_PX, w) > 0,
            "the legend is beside the plots"
        );
        assert!(in_columns(0, PLOTS_PX) > 0, "the lines are in the plots");
    }
}
