//! Charts: density profiles, the fixing radius and ring front, and error
//! against cost (sweeps are in [`super::sweep`]).

use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::element::DashedPathElement;
use plotters::prelude::*;

use super::palette::series;
use super::{PictureFiles, draw_legend, plot_error};
use crate::analysis::ensemble::{FrontRow, Stat};

/// A chart on a canvas with two axes of the given coordinate types.
pub(super) type Chart<'a, DB, X, Y> = ChartContext<'a, DB, Cartesian2d<X, Y>>;

/// One point of a line: `(x, y)` and an optional vertical bar `[lo, hi]`.
pub(super) type BarredPoint = (f64, f64, Option<(f64, f64)>);

/// One axis of a chart: its range (linear or log) and its label.
pub(super) struct Axis<'a, R> {
    pub(super) range: R,
    pub(super) label: &'a str,
}

impl<'a, R> Axis<'a, R> {
    pub(super) fn new(range: R, label: &'a str) -> Self {
        Self { range, label }
    }
}

/// A chart on `root` with a caption `title`, `caption_px` high, and the
/// given axes, the y axis's labels `y_label_px` wide.
pub(super) fn axes<'a, DB, X, Y>(
    root: &'a DrawingArea<DB, Shift>,
    title: &str,
    caption_px: u32,
    y_label_px: u32,
    x: Axis<X>,
    y: Axis<Y>,
) -> anyhow::Result<Chart<'a, DB, X::CoordDescType, Y::CoordDescType>>
where
    DB: DrawingBackend + 'a,
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<X::Value>,
    Y::CoordDescType: ValueFormatter<Y::Value>,
{
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", caption_px))
        .margin(20)
        .x_label_area_size(50)
        .y_label_area_size(y_label_px)
        .build_cartesian_2d(x.range, y.range)
        .map_err(plot_error)?;
    chart
        .configure_mesh()
        .x_desc(x.label)
        .y_desc(y.label)
        .x_label_formatter(&|v| tick_label(*v))
        .y_label_formatter(&|v| tick_label(*v))
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 20))
        .draw()
        .map_err(plot_error)?;
    Ok(chart)
}

/// How a line's points are marked: bars `bar_px` wide, and dots.
#[derive(Clone, Copy)]
pub(super) struct Marks {
    pub(super) bar_px: u32,
    pub(super) dots: bool,
}

/// A named line through `(x, y)` points with vertical bars `[lo, hi]` where
/// given.
pub(super) fn line_with_bars<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    name: &str,
    colour: RGBAColor,
    points: &[BarredPoint],
    marks: Marks,
) -> anyhow::Result<()>
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate<From = (f64, f64)>,
{
    chart
        .draw_series(LineSeries::new(
            points.iter().map(|&(x, y, _)| (x, y)),
            colour.stroke_width(2),
        ))
        .map_err(plot_error)?
        .label(name)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
    chart
        .draw_series(points.iter().filter_map(|&(x, y, bar)| {
            bar.map(|(lo, hi)| ErrorBar::new_vertical(x, lo, y, hi, colour.filled(), marks.bar_px))
        }))
        .map_err(plot_error)?;
    if marks.dots {
        chart
            .draw_series(
                points
                    .iter()
                    .map(|&(x, y, _)| Circle::new((x, y), 4, colour.filled())),
            )
            .map_err(plot_error)?;
    }
    Ok(())
}

/// Draws the density profiles (mean with standard-deviation bars) at the
/// requested times into a PNG (and its SVG when asked).
pub fn write_profile_png(
    files: PictureFiles,
    title: &str,
    profiles: &[(String, Vec<Stat>)],
) -> anyhow::Result<()> {
    write_picture!(files, (1000, 700), |root| draw_profiles(
        &root, title, profiles
    ));
    Ok(())
}

/// [`write_profile_png`]'s drawing, on any backend (a file, or a buffer).
fn draw_profiles<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    profiles: &[(String, Vec<Stat>)],
) -> anyhow::Result<()> {
    root.fill(&WHITE).map_err(plot_error)?;
    let bins = profiles.first().map(|p| p.1.len()).unwrap_or(1);
    let top = profiles
        .iter()
        .flat_map(|p| &p.1)
        .map(|s| s.mean + s.sd_or_zero())
        .fold(0.0f64, f64::max)
        .max(1e-3)
        * 1.08;
    let mut chart = axes(
        root,
        title,
        26,
        70,
        Axis::new(0f64..1f64, "r / R"),
        Axis::new(0f64..top, "density / (N_p / R²)"),
    )?;
    for (k, (name, profile)) in profiles.iter().enumerate() {
        let points: Vec<_> = profile
            .iter()
            .enumerate()
            .map(|(b, s)| {
                let sd = s.sd_or_zero();
                (
                    (b as f64 + 0.5) / bins as f64,
                    s.mean,
                    Some((s.mean - sd, s.mean + sd)),
                )
            })
            .collect();
        profile_line(&mut chart, k, name, series(k).to_rgba(), &points)?;
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, 18)
}

/// The dash pattern (dash, gap, pixels) of profile `k`: the first solid,
/// the next each different, so that profiles that coincide (a deposit
/// that stopped changing: t = 0.8 and 1.0) show both through the gaps.
const PROFILE_DASHES: [Option<(u32, u32)>; 5] = [
    None,
    Some((14, 5)),
    Some((6, 4)),
    Some((2, 4)),
    Some((18, 7)),
];

/// Runs `$body` with `$shape`, a closure from a colour and a pixel offset to
/// profile `$k`'s marker, drawn that far from its point: a shape of its own (filled disc,
/// square, triangle, cross, ring), so that coinciding points show both.
/// A macro because each shape is its own type.
macro_rules! with_profile_marker {
    ($k:expr, $shape:ident => $body:expr) => {
        match $k % 5 {
            0 => {
                let $shape = |c: RGBAColor, (x, y): (i32, i32)| Circle::new((x, y), 4, c.filled());
                $body
            }
            1 => {
                let $shape = |c: RGBAColor, (x, y): (i32, i32)| {
                    Rectangle::new([(x - 4, y - 4), (x + 4, y + 4)], c.filled())
                };
                $body
            }
            2 => {
                let $shape =
                    |c: RGBAColor, (x, y): (i32, i32)| TriangleMarker::new((x, y), 6, c.filled());
                $body
            }
            3 => {
                let $shape =
                    |c: RGBAColor, (x, y): (i32, i32)| Cross::new((x, y), 5, c.stroke_width(2));
                $body
            }
            _ => {
                let $shape =
                    |c: RGBAColor, (x, y): (i32, i32)| Circle::new((x, y), 7, c.stroke_width(2));
                $body
            }
        }
    };
}

/// Profile `k`, named `name`: its line in its dash pattern, its markers and
/// its standard-deviation bars; the legend shows the same dash and marker.
fn profile_line<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    k: usize,
    name: &str,
    colour: RGBAColor,
    points: &[BarredPoint],
) -> anyhow::Result<()>
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate<From = (f64, f64)>,
{
    let style = colour.stroke_width(2);
    let xy: Vec<(f64, f64)> = points.iter().map(|&(x, y, _)| (x, y)).collect();
    let pattern = PROFILE_DASHES[k % PROFILE_DASHES.len()];
    let anno = match pattern {
        None => chart.draw_series(LineSeries::new(xy.iter().copied(), style)),
        Some((dash, gap)) => {
            chart.draw_series(DashedLineSeries::new(xy.iter().copied(), dash, gap, style))
        }
    }
    .map_err(plot_error)?;
    anno.label(name);
    // A solid line in the legend: one dash longer than the sample.
    let (dash, gap) = pattern.unwrap_or((100, 1));
    with_profile_marker!(k, shape => {
        anno.legend(move |(x, y)| {
            EmptyElement::at((x, y))
                + DashedPathElement::new(vec![(0, 0), (24, 0)], dash, gap, style)
                + shape(colour, (12, 0))
        });
    });
    chart
        .draw_series(points.iter().filter_map(|&(x, y, bar)| {
            bar.map(|(lo, hi)| ErrorBar::new_vertical(x, lo, y, hi, colour.filled(), 6))
        }))
        .map_err(plot_error)?;
    with_profile_marker!(k, shape => {
        chart
            .draw_series(xy.iter().map(|&at| EmptyElement::at(at) + shape(colour, (0, 0))))
            .map_err(plot_error)?;
    });
    Ok(())
}

/// One line of a log-log chart: its name and `(x, y, y uncertainty)` points,
/// in the order the line joins them.
pub struct ErrorSeries {
    /// Legend name.
    pub name: String,
    /// The points.
    pub points: Vec<(f64, f64, Option<f64>)>,
    /// A label beside each point (its time step, or its repeats), or none.
    pub labels: Vec<String>,
}

/// A tick label as a person writes it: `0.001`, `1e-5`, `250`, never
/// `99999999e-5` (a log axis's ticks land on values like 9.9999999e-5).
pub fn tick_label(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    // Three significant figures, then the shortest form.
    let rounded: f64 = format!("{v:.2e}").parse().unwrap_or(v);
    if (1e-3..1e5).contains(&rounded.abs()) {
        let text = format!("{rounded:.6}");
        text.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        let text = format!("{rounded:e}");
        text.replace("e0", "").to_string()
    }
}

/// Whether a point of an error series can be drawn on log axes.
fn positive(&(x, y, _): &(f64, f64, Option<f64>)) -> bool {
    x > 0.0 && y > 0.0
}

/// An error bar's foot and head on a log axis: the foot kept above a tenth
/// of the value, where the axis can show it.
fn bar(y: f64, u: f64) -> (f64, f64) {
    ((y - u).max(y * 0.1), y + u)
}

/// `(x0, x1, y0, y1)` spanned by the drawable points and their bars (a
/// default decade when there is none).
fn log_extent(series: &[ErrorSeries]) -> (f64, f64, f64, f64) {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y, u) in series
        .iter()
        .flat_map(|s| &s.points)
        .filter(|p| positive(p))
    {
        let (lo, hi) = bar(y, u.unwrap_or(0.0));
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(lo), y1.max(hi));
    }
    if x0 > x1 {
        return (1e-3, 1.0, 1e-3, 1.0);
    }
    (x0, x1, y0, y1)
}

/// Log-log chart of each series (error against cost: one line per measure,
/// error bars where the measure is statistical) into a PNG (and its SVG
/// when asked); points with a non-positive coordinate are left out.
pub fn write_error_vs_cost_png(
    files: PictureFiles,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[ErrorSeries],
) -> anyhow::Result<()> {
    write_picture!(files, (1100, 750), |root| draw_error_vs_cost(
        &root, title, x_label, y_label, series
    ));
    Ok(())
}

/// [`write_error_vs_cost_png`]'s drawing, on any backend.
fn draw_error_vs_cost<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[ErrorSeries],
) -> anyhow::Result<()> {
    root.fill(&WHITE).map_err(plot_error)?;
    let (x0, x1, y0, y1) = log_extent(series);
    let mut chart = axes(
        root,
        title,
        24,
        80,
        Axis::new((x0 / 1.5..x1 * 1.5).log_scale(), x_label),
        Axis::new((y0 / 2.0..y1 * 2.0).log_scale(), y_label),
    )?;
    for (k, s) in series.iter().enumerate() {
        let points: Vec<_> = s
            .points
            .iter()
            .filter(|p| positive(p))
            .map(|&(x, y, u)| (x, y, u.map(|u| bar(y, u))))
            .collect();
        if !points.is_empty() {
            let colour = super::palette::series(k).to_rgba();
            let marks = Marks {
                bar_px: 6,
                dots: true,
            };
            line_with_bars(&mut chart, &s.name, colour, &points, marks)?;
            let labelled = s.points.iter().zip(&s.labels).filter(|(p, _)| positive(p));
            chart
                .draw_series(labelled.map(|(&(x, y, _), label)| {
                    // Beside the dot, a few pixels up and right.
                    EmptyElement::at((x, y))
                        + Text::new(
                            label.clone(),
                            (5, -14),
                            ("sans-serif", 12).into_font().color(&colour),
                        )
                }))
                .map_err(plot_error)?;
        }
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperLeft, 15)
}

/// `R_f(t)`, the measured inner front `r_in(t)` (mean, with a +- sd band) and
/// Deegan's prediction against `t / t_max`, with `t_cri` marked, into a PNG
/// (and its SVG when asked).
pub fn write_front_png(
    files: PictureFiles,
    title: &str,
    drying_time_s: f64,
    front: &[FrontRow],
    critical_time_fraction: Option<f64>,
    contact_line: &[(f64, f64)],
) -> anyhow::Result<()> {
    let front = FrontChart {
        title,
        drying_time_s,
        front,
        critical_time_fraction,
        contact_line,
    };
    write_picture!(files, (1000, 700), |root| front.draw(&root));
    Ok(())
}

/// What the front chart shows (the arguments of [`write_front_png`]).
struct FrontChart<'a> {
    title: &'a str,
    drying_time_s: f64,
    front: &'a [FrontRow],
    critical_time_fraction: Option<f64>,
    contact_line: &'a [(f64, f64)],
}

impl FrontChart<'_> {
    /// The chart, on any backend.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        let FrontChart {
            title,
            drying_time_s,
            front,
            critical_time_fraction,
            contact_line,
        } = *self;
        root.fill(&WHITE).map_err(plot_error)?;
        let top = front
            .iter()
            .map(|f| f.fixing_radius_um.max(f.inner_front_um.mean))
            .chain(contact_line.iter().map(|p| p.1))
            .fold(1.0f64, f64::max)
            * 1.05;
        let mut chart = axes(
            root,
            title,
            24,
            70,
            Axis::new(0f64..1f64, "t / t_max"),
            Axis::new(0f64..top, "radius, µm"),
        )?;
        let t = |f: &FrontRow| f.time_s / drying_time_s;
        let red = super::palette::RING_FRONT;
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
            .draw_series(std::iter::once(Polygon::new(band, red.mix(0.2))))
            .map_err(plot_error)?;
        let line = |value: fn(&FrontRow) -> f64| -> Vec<_> {
            front.iter().map(|f| (t(f), value(f), None)).collect()
        };
        let blue = super::palette::FIXING_RADIUS.to_rgba();
        let plain = Marks {
            bar_px: 0,
            dots: false,
        };
        let rf = line(|f| f.fixing_radius_um);
        line_with_bars(&mut chart, "fixing radius R_f(t)", blue, &rf, plain)?;
        if !contact_line.is_empty() {
            let green = super::palette::MOVING_LINE.to_rgba();
            let r: Vec<_> = contact_line.iter().map(|&(x, y)| (x, y, None)).collect();
            line_with_bars(&mut chart, "contact line R(t) (moving)", green, &r, plain)?;
        }
        let name = "ring front r_in(t), mean +- sd";
        let r_in = line(|f| f.inner_front_um.mean);
        line_with_bars(&mut chart, name, red.to_rgba(), &r_in, plain)?;
        deegan_and_critical(&mut chart, front, t, critical_time_fraction, top)?;
        draw_legend(&mut chart, SeriesLabelPosition::LowerLeft, 17)
    }
}

/// Deegan's inner front (dashed, where a ring formed) and the critical time.
fn deegan_and_critical<'a, DB: DrawingBackend + 'a, CT: CoordTranslate<From = (f64, f64)>>(
    chart: &mut ChartContext<'a, DB, CT>,
    front: &[FrontRow],
    t: impl Fn(&FrontRow) -> f64,
    critical_time_fraction: Option<f64>,
    top: f64,
) -> anyhow::Result<()> {
    let deegan: Vec<(f64, f64)> = front
        .iter()
        .filter_map(|f| f.deegan_inner_front_um.map(|d| (t(f), d.max(0.0))))
        .collect();
    if !deegan.is_empty() {
        let grey = super::palette::PREDICTION;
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
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Pixels of `colour` in an RGB buffer.
    pub(crate) fn pixels_of(buffer: &[u8], colour: RGBColor) -> usize {
        buffer
            .chunks(3)
            .filter(|p| p == &[colour.0, colour.1, colour.2])
            .count()
    }

    #[test]
    fn coinciding_profiles_both_show() {
        // Regression: profile.png drew t = 0.8 under an identical t = 1.0,
        // which hid it but for its legend entry.
        let stat = |mean: f64| Stat {
            mean,
            sd: Some(0.0),
            n: 2,
        };
        let shape: Vec<Stat> = (0..20).map(|b| stat(0.1 + 0.04 * b as f64)).collect();
        let profiles: Vec<(String, Vec<Stat>)> = (0..5)
            .map(|k| {
                (
                    format!("t = {k}"),
                    match k < 3 {
                        true => (0..20).map(|b| stat(0.2 + 0.01 * (b + k) as f64)).collect(),
                        false => shape.clone(),
                    },
                )
            })
            .collect();
        super::super::register_font();
        let mut buffer = vec![0u8; 1000 * 700 * 3];
        {
            let root = BitMapBackend::with_buffer(&mut buffer, (1000, 700)).into_drawing_area();
            root.fill(&WHITE).unwrap();
            draw_profiles(&root, "t", &profiles).unwrap();
            root.present().unwrap();
        }
        let (under, over) = (pixels_of(&buffer, series(3)), pixels_of(&buffer, series(4)));
        assert!(
            under * 8 > over,
            "the profile drawn first shows {under} pixels against {over}"
        );
    }
}
