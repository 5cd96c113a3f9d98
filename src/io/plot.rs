//! Pictures of a run: the final structure (every disc to scale, coloured by
//! state) and the density profiles. Drawn with `plotters`; text uses the
//! embedded DejaVu Sans font, so no system fonts are needed.

use std::path::Path;
use std::sync::Once;

use glam::DVec2;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::model::components::ColourState;
use crate::analysis::ensemble::Stat;

/// Colour of each state in every picture.
pub fn state_colour(state: ColourState) -> RGBColor {
    match state {
        ColourState::Green => RGBColor(46, 160, 67),
        ColourState::Yellow => RGBColor(230, 180, 0),
        ColourState::Black => RGBColor(0, 0, 0),
        ColourState::Red => RGBColor(200, 30, 30),
    }
}

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // DejaVu Sans is a valid font: registration cannot fail.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

fn plot_error(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow::anyhow!("drawing failed: {e}")
}

/// The legend every plot draws: a framed, translucent box at `position`.
fn draw_legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
    font_px: u32,
) -> anyhow::Result<()> {
    chart
        .configure_series_labels()
        .position(position)
        .label_font(("sans-serif", font_px))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(plot_error)?;
    Ok(())
}

/// What the structure picture shows.
pub struct Structure<'a> {
    /// Disc centres, um.
    pub positions: &'a [DVec2],
    /// States, same order.
    pub states: &'a [ColourState],
    /// Contact radius `R`, um.
    pub contact_radius_um: f64,
    /// Particle radius `r_p`, um.
    pub particle_radius_um: f64,
    /// Caption.
    pub title: String,
    /// Drawing size: pixels per contact radius `R` (about; the disc radius is
    /// rounded to whole pixels). 1200 for `final.png`.
    pub pixels_per_contact_radius: f64,
}

impl Structure<'_> {
    /// Pixels per um: a disc radius of a whole number of pixels (at least 1)
    /// so that discs keep their size relations.
    fn scale(&self) -> f64 {
        let pixels = (self.pixels_per_contact_radius * self.particle_radius_um
            / self.contact_radius_um)
            .round()
            .clamp(1.0, 12.0);
        pixels / self.particle_radius_um
    }

    fn size(&self) -> (u32, u32) {
        let side = (2.0 * self.contact_radius_um * self.scale()).ceil() as u32 + 80;
        (side, side + 40)
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        root.fill(&WHITE).map_err(plot_error)?;
        let scale = self.scale();
        let (side, _) = self.size();
        let centre = (side as f64 / 2.0, side as f64 / 2.0 + 40.0);
        let to_px = |p: DVec2| {
            (
                (centre.0 + p.x * scale).round() as i32,
                (centre.1 - p.y * scale).round() as i32,
            )
        };
        root.draw(&Text::new(
            self.title.clone(),
            (20, 12),
            ("sans-serif", 24).into_font(),
        ))
        .map_err(plot_error)?;
        let contact = (self.contact_radius_um * scale).round() as i32;
        root.draw(&Circle::new(
            to_px(DVec2::ZERO),
            contact,
            ShapeStyle::from(&RGBColor(150, 150, 150)).stroke_width(2),
        ))
        .map_err(plot_error)?;
        let radius = (self.particle_radius_um * scale).round() as i32;
        for (p, s) in self.positions.iter().zip(self.states) {
            root.draw(&Circle::new(to_px(*p), radius, state_colour(*s).filled()))
                .map_err(plot_error)?;
        }
        // Legend and scale bar.
        let mut x = 20;
        let y = side as i32 + 20;
        for s in ColourState::ALL {
            root.draw(&Circle::new((x, y), 8, state_colour(s).filled()))
                .map_err(plot_error)?;
            root.draw(&Text::new(
                s.name(),
                (x + 14, y - 9),
                ("sans-serif", 18).into_font(),
            ))
            .map_err(plot_error)?;
            x += 110;
        }
        let bar_um = (self.contact_radius_um / 6.0).round().max(1.0);
        let bar_px = (bar_um * scale).round() as i32;
        let bar_x = side as i32 - 40 - bar_px;
        root.draw(&PathElement::new(
            vec![(bar_x, y), (bar_x + bar_px, y)],
            BLACK.stroke_width(4),
        ))
        .map_err(plot_error)?;
        root.draw(&Text::new(
            format!("{bar_um} um"),
            (bar_x, y - 30),
            ("sans-serif", 18).into_font(),
        ))
        .map_err(plot_error)?;
        Ok(())
    }

    /// Writes several pictures as panels of one PNG, three to a row.
    pub fn write_panels_png(panels: &[Structure], path: &Path) -> anyhow::Result<()> {
        register_font();
        let Some(first) = panels.first() else {
            return Ok(());
        };
        let (w, h) = first.size();
        let columns = panels.len().min(3);
        let rows = panels.len().div_ceil(3);
        let root =
            BitMapBackend::new(path, (w * columns as u32, h * rows as u32)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        let areas = root.split_evenly((rows, columns));
        for (panel, area) in panels.iter().zip(&areas) {
            panel.draw(area)?;
        }
        root.present().map_err(plot_error)?;
        Ok(())
    }

    /// Writes the pictures as the frames of an animated GIF (`delay_ms` per frame).
    pub fn write_gif(frames: &[Structure], path: &Path, delay_ms: u32) -> anyhow::Result<()> {
        register_font();
        let Some(first) = frames.first() else {
            return Ok(());
        };
        let root = BitMapBackend::gif(path, first.size(), delay_ms)
            .map_err(plot_error)?
            .into_drawing_area();
        for frame in frames {
            frame.draw(&root)?;
            root.present().map_err(plot_error)?;
        }
        Ok(())
    }

    /// Writes the picture as PNG.
    pub fn write_png(&self, path: &Path) -> anyhow::Result<()> {
        register_font();
        let root = BitMapBackend::new(path, self.size()).into_drawing_area();
        self.draw(&root)?;
        root.present().map_err(plot_error)?;
        Ok(())
    }

    /// Writes the picture as SVG.
    pub fn write_svg(&self, path: &Path) -> anyhow::Result<()> {
        register_font();
        let root = SVGBackend::new(path, self.size()).into_drawing_area();
        self.draw(&root)?;
        root.present().map_err(plot_error)?;
        Ok(())
    }
}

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

/// Log-log plot of each error measure against wall seconds (one line per
/// measure, error bars where the measure is statistical) into a PNG.
pub fn write_convergence_png(
    path: &Path,
    title: &str,
    rows: &[crate::studies::convergence::Row],
) -> anyhow::Result<()> {
    register_font();
    let positive: Vec<_> = rows
        .iter()
        .filter(|r| r.error > 0.0 && r.wall_s > 0.0)
        .collect();
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for r in &positive {
        x0 = x0.min(r.wall_s);
        x1 = x1.max(r.wall_s);
        let lo = (r.error - r.uncertainty.unwrap_or(0.0)).max(r.error * 0.1);
        y0 = y0.min(lo);
        y1 = y1.max(r.error + r.uncertainty.unwrap_or(0.0));
    }
    if positive.is_empty() {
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
        .x_desc("wall time, s")
        .y_desc("error")
        .label_style(("sans-serif", 16))
        .axis_desc_style(("sans-serif", 20))
        .draw()
        .map_err(plot_error)?;
    let mut measures: Vec<&str> = Vec::new();
    for r in &positive {
        if !measures.contains(&r.measure.as_str()) {
            measures.push(&r.measure);
        }
    }
    const COLOURS: [RGBColor; 10] = [
        RGBColor(31, 119, 180),
        RGBColor(255, 127, 14),
        RGBColor(44, 160, 44),
        RGBColor(214, 39, 40),
        RGBColor(148, 103, 189),
        RGBColor(140, 86, 75),
        RGBColor(227, 119, 194),
        RGBColor(127, 127, 127),
        RGBColor(188, 189, 34),
        RGBColor(23, 190, 207),
    ];
    for (k, measure) in measures.iter().enumerate() {
        let colour = COLOURS[k % COLOURS.len()].to_rgba();
        let mut points: Vec<&&crate::studies::convergence::Row> =
            positive.iter().filter(|r| r.measure == *measure).collect();
        // Along the ladder: coarse to fine time step, then more repeats.
        points.sort_by(|a, b| {
            b.time_step_s
                .total_cmp(&a.time_step_s)
                .then(a.repeats.cmp(&b.repeats))
        });
        chart
            .draw_series(LineSeries::new(
                points.iter().map(|r| (r.wall_s, r.error)),
                colour.stroke_width(2),
            ))
            .map_err(plot_error)?
            .label(*measure)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        chart
            .draw_series(
                points
                    .iter()
                    .map(|r| Circle::new((r.wall_s, r.error), 4, colour.filled())),
            )
            .map_err(plot_error)?;
        chart
            .draw_series(points.iter().filter_map(|r| {
                r.uncertainty.map(|u| {
                    ErrorBar::new_vertical(
                        r.wall_s,
                        (r.error - u).max(r.error * 0.1),
                        r.error,
                        r.error + u,
                        colour.filled(),
                        6,
                    )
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
    front: &[crate::analysis::ensemble::FrontRow],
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
    let t = |f: &crate::analysis::ensemble::FrontRow| f.time_s / drying_time_s;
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
