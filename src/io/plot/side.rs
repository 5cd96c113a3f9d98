//! The side view of a vertical scene (MODEL.md "The vertical"): the drop
//! in the r-z plane, `r` from the axis to `R` and `z` exaggerated so that
//! the thin film is readable, with its free surface `h(r)`, the
//! streamlines of the resolved flow (contours of the Stokes stream
//! function, arrows along them) and every particle at `(sqrt(x^2 + y^2), z)`
//! coloured by state (`side.png`, a panel per time; `side.gif`, a frame per
//! animation frame).

use std::path::Path;

use glam::DVec2;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::streamlines::{Segment, streamlines};
use super::title::TitleStrip;
use super::{IndexedGif, PictureFiles, plot_error, state_colour};
use crate::model::components::ColourState;
use crate::model::lubrication::{Film, ResolvedFlow};

/// The liquid under the free surface.
const LIQUID: RGBColor = RGBColor(222, 236, 250);
/// The streamlines and their arrows.
const STREAMLINE: RGBColor = RGBColor(40, 95, 170);
/// The free surface `h(r)`.
const SURFACE: RGBColor = RGBColor(10, 40, 110);
/// The fixing radius's mark.
const FIXING_MARK: RGBColor = RGBColor(110, 110, 110);

/// Width of every picture, pixels.
const WIDTH_PX: u32 = 1400;
/// Height of one panel (its caption, plot and axes), pixels.
const PANEL_PX: u32 = 330;
/// The title's strip above the panels and the legend's below, pixels.
const TITLE_PX: u32 = 40;
const LEGEND_PX: u32 = 44;
/// The panel's margins and its axes' label areas, pixels (the plot's size,
/// which the exaggeration is chosen for, follows from them).
const MARGIN_PX: u32 = 14;
const CAPTION_PX: u32 = 30;
const X_LABELS_PX: u32 = 44;
const Y_LABELS_PX: u32 = 76;
/// Grid of the stream function: radii by heights (fractions of the film).
const GRID: (usize, usize) = (241, 41);
/// Contour levels of the stream function.
const LEVELS: usize = 14;
/// Radii of the arrows along the streamlines, as fractions of `R(t)`.
const ARROW_RADII: [f64; 5] = [0.12, 0.32, 0.52, 0.72, 0.9];
/// Least distance between two arrows, pixels.
const ARROW_GAP_PX: f64 = 16.0;

/// One instant of the side view.
pub struct SidePanel<'a> {
    /// Caption.
    pub caption: String,
    /// Disc centres in the plane, um.
    pub positions: &'a [DVec2],
    /// States, same order.
    pub states: &'a [ColourState],
    /// Heights `z`, um, same order.
    pub heights: &'a [f64],
    /// The film of the instant (none once the drop has dried).
    pub film: Option<Film>,
    /// The fixing radius `R_f(t)`, um.
    pub fixing_radius_um: f64,
    /// Each contour's segments, `(r, z)` um.
    pub streamlines: Vec<Vec<Segment>>,
    /// Arrows on the streamlines: where, `(r, z)` um, and the flow there,
    /// `(u_r, u_z)` um/s.
    pub arrows: Vec<((f64, f64), (f64, f64))>,
}

impl<'a> SidePanel<'a> {
    /// The panel of a configuration under `flow` (its streamlines and
    /// arrows), or without a film.
    pub fn new<F: Fn(f64) -> f64>(
        caption: String,
        (positions, states, heights): (&'a [DVec2], &'a [ColourState], &'a [f64]),
        flow: Option<&ResolvedFlow<F>>,
        fixing_radius_um: f64,
    ) -> Self {
        let lines: Vec<Vec<Segment>> = flow.map_or_else(Vec::new, |flow| {
            streamlines(flow, GRID.0, GRID.1, LEVELS)
                .into_iter()
                .map(|(_, segments)| segments)
                .collect()
        });
        let arrows = flow.map_or_else(Vec::new, |flow| arrows_along(flow, &lines));
        Self {
            caption,
            positions,
            states,
            heights,
            film: flow.map(|f| f.film),
            fixing_radius_um,
            streamlines: lines,
            arrows,
        }
    }
}

/// An arrow where each streamline crosses each of [`ARROW_RADII`],
/// with the flow's velocity there.
fn arrows_along<F: Fn(f64) -> f64>(
    flow: &ResolvedFlow<F>,
    lines: &[Vec<Segment>],
) -> Vec<((f64, f64), (f64, f64))> {
    let radius = flow.film.contact_radius_um;
    let mut arrows = Vec::new();
    for segments in lines {
        for fraction in ARROW_RADII {
            let at = fraction * radius;
            for [p, q] in segments {
                if (p.0 - at) * (q.0 - at) < 0.0 {
                    let f = (at - p.0) / (q.0 - p.0);
                    let z = p.1 + f * (q.1 - p.1);
                    arrows.push(((at, z), (flow.radial(at, z), flow.vertical(at * at, z))));
                }
            }
        }
    }
    arrows
}

/// The title in the strip above the panels: 22 px on one line.
const TITLE: TitleStrip = TitleStrip {
    height_px: TITLE_PX,
    one_line_size_px: 22,
    one_line_top_px: 10,
};

/// The side view: panels over the run, one above the other.
pub struct SideView<'a> {
    /// The title above the panels.
    pub title: String,
    /// The drop's initial contact radius, um: the end of the `r` axis.
    pub contact_radius_um: f64,
    /// The particle radius, um (the smallest).
    pub particle_radius_um: f64,
    /// The panels, from the earliest.
    pub panels: Vec<SidePanel<'a>>,
    /// One scale for every panel, set by the tallest film (an animation's
    /// frames, where the surface is seen to descend), or each panel's own.
    pub one_scale: bool,
}

/// A round number at most `x` (1, 1.2, 1.5, 2, 2.5, 3, 4, 5, 6 or 8 times
/// a power of ten).
fn nice_at_most(x: f64) -> f64 {
    // Divided by a whole power of ten below 1, so that 0.6 reads 0.6.
    let exponent = x.log10().floor() as i32;
    let scaled = |m: f64| match exponent >= 0 {
        true => m * 10f64.powi(exponent),
        false => m / 10f64.powi(-exponent),
    };
    [10.0, 8.0, 6.0, 5.0, 4.0, 3.0, 2.5, 2.0, 1.5, 1.2, 1.0]
        .into_iter()
        .map(scaled)
        .find(|&v| v <= x)
        .unwrap_or_else(|| scaled(1.0))
}

/// The plot's size inside a panel of `(width, height)` pixels.
fn plot_size((width, height): (u32, u32)) -> (f64, f64) {
    (
        (width - 2 * MARGIN_PX - Y_LABELS_PX) as f64,
        (height - CAPTION_PX - 2 * MARGIN_PX - X_LABELS_PX) as f64,
    )
}

impl SideView<'_> {
    /// The picture's size with `panels` panels.
    fn size(panels: usize) -> (u32, u32) {
        (WIDTH_PX, TITLE_PX + PANEL_PX * panels as u32 + LEGEND_PX)
    }

    /// The end of the `r` axis, um.
    fn r_end(&self) -> f64 {
        1.02 * self.contact_radius_um
    }

    /// The vertical exaggeration of `panel` (a round number, so that its
    /// film, or with [`Self::one_scale`] the tallest, or four particle radii
    /// once dried, fills most of the plot) and the top of its `z` axis, um.
    fn exaggeration(&self, panel: &SidePanel, area: (u32, u32)) -> (f64, f64) {
        let (w, h) = plot_size(area);
        let film_top = |p: &SidePanel| p.film.map_or(0.0, |f| f.height_at_squared(0.0));
        let top = match self.one_scale {
            true => self.panels.iter().map(film_top).fold(0.0, f64::max),
            false => film_top(panel),
        };
        let tallest = (1.1 * top).max(4.0 * self.particle_radius_um);
        let natural = (h / tallest) / (w / self.r_end());
        let exaggeration = nice_at_most(natural);
        (exaggeration, (h / exaggeration) / (w / self.r_end()))
    }

    /// Writes `side.png` (and `side.svg` when asked).
    pub fn write(&self, files: PictureFiles) -> anyhow::Result<()> {
        let size = Self::size(self.panels.len());
        write_picture!(files, size, |root| self.draw(&root));
        Ok(())
    }

    /// Writes the panels as the frames of `side.gif` (`delay_ms` each).
    pub fn write_gif(&self, path: &Path, delay_ms: u32) -> anyhow::Result<()> {
        let mut palette = vec![WHITE, BLACK, LIQUID, STREAMLINE, SURFACE, FIXING_MARK];
        palette.extend(ColourState::ALL.iter().map(|s| state_colour(*s)));
        palette.extend((1..12).map(|k| {
            let v = (k * 255 / 12) as u8;
            RGBColor(v, v, v)
        }));
        palette.push(RGBColor(130, 165, 210));
        let gif = IndexedGif {
            path,
            size: Self::size(1),
            palette,
            delay_ms,
        };
        gif.write(self.panels.len(), |k, root| {
            self.draw_frame(root, &self.panels[k])
        })
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        root.fill(&WHITE).map_err(plot_error)?;
        let body = root.margin(TITLE_PX, LEGEND_PX, 0, 0);
        for (panel, area) in self
            .panels
            .iter()
            .zip(body.split_evenly((self.panels.len(), 1)))
        {
            self.draw_panel(&area, panel)?;
        }
        self.draw_title_and_legend(root)
    }

    fn draw_frame<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        panel: &SidePanel,
    ) -> anyhow::Result<()> {
        root.fill(&WHITE).map_err(plot_error)?;
        self.draw_panel(&root.margin(TITLE_PX, LEGEND_PX, 0, 0), panel)?;
        self.draw_title_and_legend(root)
    }

    /// The title above and the legend below: the states, the streamlines,
    /// the surface.
    fn draw_title_and_legend<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> anyhow::Result<()> {
        let font = ("sans-serif", 18).into_font();
        TITLE.draw(root, &self.title, WIDTH_PX)?;
        let y = root.dim_in_pixel().1 as i32 - LEGEND_PX as i32 / 2;
        let mut x = 30;
        for state in ColourState::ALL {
            root.draw(&Circle::new((x, y), 6, state_colour(state).filled()))
                .map_err(plot_error)?;
            root.draw(&Text::new(state.name(), (x + 12, y - 9), font.clone()))
                .map_err(plot_error)?;
            x += 100;
        }
        let lines = [
            (
                STREAMLINE,
                1,
                "streamlines (contours of ψ, arrows: the flow)",
            ),
            (SURFACE, 3, "free surface h(r)"),
            (FIXING_MARK, 2, "fixing radius R_f"),
        ];
        for (colour, width, name) in lines {
            root.draw(&PathElement::new(
                vec![(x, y), (x + 30, y)],
                colour.stroke_width(width),
            ))
            .map_err(plot_error)?;
            root.draw(&Text::new(name, (x + 38, y - 9), font.clone()))
                .map_err(plot_error)?;
            x += 48 + 9 * name.chars().count() as i32;
        }
        Ok(())
    }

    /// One panel: axes, the liquid, the streamlines and their arrows, the
    /// particles, the surface and the fixing radius.
    fn draw_panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        panel: &SidePanel,
    ) -> anyhow::Result<()> {
        let (exaggeration, z_top) = self.exaggeration(panel, area.dim_in_pixel());
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.caption, ("sans-serif", 20))
            .margin(MARGIN_PX)
            .x_label_area_size(X_LABELS_PX)
            .y_label_area_size(Y_LABELS_PX)
            .build_cartesian_2d(0.0..self.r_end(), 0.0..z_top)
            .map_err(plot_error)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("r (µm)")
            .y_desc(format!("z (µm, ×{exaggeration} vertically)"))
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 16))
            .draw()
            .map_err(plot_error)?;
        let plot = chart.plotting_area();
        if let Some(film) = panel.film {
            draw_film(plot, film, panel)?;
        }
        self.draw_particles(plot, panel)?;
        if let Some(film) = panel.film {
            let surface = film_outline(film);
            plot.draw(&PathElement::new(surface, SURFACE.stroke_width(3)))
                .map_err(plot_error)?;
        }
        let rf = panel.fixing_radius_um;
        plot.draw(&PathElement::new(
            vec![(rf, 0.0), (rf, 0.25 * z_top)],
            FIXING_MARK.stroke_width(2),
        ))
        .map_err(plot_error)?;
        Ok(())
    }

    /// Every particle at `(r, z)`, a dot by state: the free ones (green,
    /// yellow) over the deposit (black, red), which lies at the substrate.
    fn draw_particles<DB: DrawingBackend>(
        &self,
        plot: &DrawingArea<
            DB,
            plotters::coord::cartesian::Cartesian2d<
                plotters::coord::types::RangedCoordf64,
                plotters::coord::types::RangedCoordf64,
            >,
        >,
        panel: &SidePanel,
    ) -> anyhow::Result<()> {
        let (w, _) = plot.dim_in_pixel();
        let dot = (self.particle_radius_um * w as f64 / self.r_end())
            .round()
            .clamp(1.0, 3.0) as i32;
        let order = [
            ColourState::Black,
            ColourState::Red,
            ColourState::Green,
            ColourState::Yellow,
        ];
        for state in order {
            let style = state_colour(state).filled();
            for ((p, s), z) in panel.positions.iter().zip(panel.states).zip(panel.heights) {
                if *s == state {
                    plot.draw(&Circle::new((p.length(), *z), dot, style))
                        .map_err(plot_error)?;
                }
            }
        }
        Ok(())
    }
}

/// The film's outline `(r, h(r))` from the axis to the line, um.
fn film_outline(film: Film) -> Vec<(f64, f64)> {
    let radius = film.contact_radius_um;
    (0..=200)
        .map(|k| {
            let r = radius * k as f64 / 200.0;
            (r, film.height_at_squared(r * r).max(0.0))
        })
        .collect()
}

/// The liquid, the streamlines and the arrows along them.
fn draw_film<DB: DrawingBackend>(
    plot: &DrawingArea<
        DB,
        plotters::coord::cartesian::Cartesian2d<
            plotters::coord::types::RangedCoordf64,
            plotters::coord::types::RangedCoordf64,
        >,
    >,
    film: Film,
    panel: &SidePanel,
) -> anyhow::Result<()> {
    let mut liquid = film_outline(film);
    liquid.push((0.0, 0.0));
    plot.draw(&Polygon::new(liquid, LIQUID.filled()))
        .map_err(plot_error)?;
    for segments in &panel.streamlines {
        for [p, q] in segments {
            plot.draw(&PathElement::new(vec![*p, *q], STREAMLINE.stroke_width(1)))
                .map_err(plot_error)?;
        }
    }
    // Arrowheads in pixels: the flow's direction as drawn (z exaggerated).
    let (range_x, range_y) = (plot.get_x_range(), plot.get_y_range());
    let (w, h) = plot.dim_in_pixel();
    let px_per_r = w as f64 / (range_x.end - range_x.start);
    let px_per_z = h as f64 / (range_y.end - range_y.start);
    let mut drawn: Vec<(f64, f64)> = Vec::new();
    for &((r, z), (u_r, u_z)) in &panel.arrows {
        let (dx, dy) = (u_r * px_per_r, u_z * px_per_z);
        let length = dx.hypot(dy);
        // One arrow per crowd of lines: none within ARROW_GAP_PX of another.
        let px = (r * px_per_r, z * px_per_z);
        let crowded = drawn
            .iter()
            .any(|q| (q.0 - px.0).hypot(q.1 - px.1) < ARROW_GAP_PX);
        if length.is_nan() || length <= 0.0 || crowded {
            continue;
        }
        drawn.push(px);
        let (ux, uy) = (dx / length, dy / length);
        // Tip 6 px ahead, the base 4 px behind, 3.5 px to each side.
        let at = |along: f64, across: f64| {
            (
                r + (along * ux - across * uy) / px_per_r,
                z + (along * uy + across * ux) / px_per_z,
            )
        };
        plot.draw(&Polygon::new(
            vec![at(6.0, 0.0), at(-4.0, 3.5), at(-4.0, -3.5)],
            STREAMLINE.filled(),
        ))
        .map_err(plot_error)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::io::plot::title::TITLE_X_PX;
    use crate::io::plot::title::tests::title_ink;

    #[test]
    fn a_long_sweep_point_title_stays_inside_the_picture() {
        // A sweep point's name is at most 100 characters; the title adds
        // about 90 more (io/outputs.rs's side view).
        let name = format!("vertical-marangoni-adsorption-{}", "x".repeat(70));
        assert_eq!(name.chars().count(), 100);
        let title = format!(
            "{name}: side view (r-z), repeat 0 at its profile times; Ma = 3000, every particle at (sqrt(x² + y²), z)"
        );
        let (right, bottom, _) = title_ink(TITLE, &title, WIDTH_PX);
        assert!(
            right < WIDTH_PX - TITLE_X_PX as u32 / 2,
            "ink reaches x = {right}"
        );
        assert!(bottom < TITLE_PX, "ink reaches y = {bottom}");
        // A short title stays one line at the full size.
        let (lines, size) = TITLE.layout("small: side view (r-z)", WIDTH_PX);
        assert_eq!((lines.len(), size), (1, 22));
        let (lines, size) = TITLE.layout(&title, WIDTH_PX);
        assert_eq!(lines.len(), 2, "{lines:?} at {size} px");
        assert_eq!(lines.concat().replace(' ', ""), title.replace(' ', ""));
    }

    #[test]
    fn nice_exaggerations() {
        assert_eq!(nice_at_most(2.7), 2.5);
        assert_eq!(nice_at_most(19.0), 15.0);
        assert_eq!(nice_at_most(11.0), 10.0);
        assert_eq!(nice_at_most(20.0), 20.0);
        assert_eq!(nice_at_most(0.7), 0.6);
        assert_eq!(format!("{}", nice_at_most(0.07)), "0.06");
    }

    #[test]
    fn the_exaggeration_is_the_plots_aspect() {
        // A panel's drawn plot has the size plot_size says, so that its
        // pixels per um in z over those in r are the label's exaggeration.
        let view = SideView {
            title: String::new(),
            contact_radius_um: 60.0,
            particle_radius_um: 0.35,
            panels: Vec::new(),
            one_scale: false,
        };
        let film = Film {
            contact_radius_um: 60.0,
            angle_rad: 0.14,
        };
        let panel = SidePanel {
            caption: "t".into(),
            positions: &[],
            states: &[],
            heights: &[],
            film: Some(film),
            fixing_radius_um: 59.0,
            streamlines: Vec::new(),
            arrows: Vec::new(),
        };
        let mut pixels = vec![0u8; (WIDTH_PX * PANEL_PX * 3) as usize];
        let root =
            BitMapBackend::with_buffer(&mut pixels, (WIDTH_PX, PANEL_PX)).into_drawing_area();
        super::super::register_font();
        let (exaggeration, z_top) = view.exaggeration(&panel, root.dim_in_pixel());
        let chart = ChartBuilder::on(&root)
            .caption(&panel.caption, ("sans-serif", 20))
            .margin(MARGIN_PX)
            .x_label_area_size(X_LABELS_PX)
            .y_label_area_size(Y_LABELS_PX)
            .build_cartesian_2d(0.0..view.r_end(), 0.0..z_top)
            .unwrap();
        let (w, h) = chart.plotting_area().dim_in_pixel();
        let drawn = (h as f64 / z_top) / (w as f64 / view.r_end());
        assert!(
            (drawn - exaggeration).abs() < 0.02 * exaggeration,
            "{drawn} vs {exaggeration}"
        );
        assert!(z_top >= 1.1 * film.height_at_squared(0.0));
    }
}
