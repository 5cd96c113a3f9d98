//! The structure picture: every disc to scale, coloured by state, with the
//! contact line, a legend and a scale bar (PNG, SVG, panels and GIF frames).

use std::path::Path;

use glam::DVec2;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::{plot_error, register_font, state_colour};
use crate::model::components::ColourState;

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
