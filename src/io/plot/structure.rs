//! The structure picture: every disc to scale, coloured by state, with the
//! contact line, a legend and a scale bar (PNG, SVG, panels and GIF frames).
//!
//! When the picture cannot resolve the discs (a disc would be smaller than
//! about 1.5 pixels: a million particles and more), it is a density map
//! instead: each pixel's colour is the mix of its particles' state colours,
//! its depth their area fraction. `final.png` then adds two zoomed insets with
//! every disc to scale, one at the ring's outer edge and one where the ring's
//! inner front gives way to the chains, both marked on the map.

use std::path::Path;

use glam::DVec2;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::title::TitleStrip;
use super::{PictureFiles, plot_error, register_font, state_colour};
use crate::model::components::ColourState;

/// What the structure picture shows.
pub struct Structure<'a> {
    /// Disc centres, um.
    pub positions: &'a [DVec2],
    /// States, same order.
    pub states: &'a [ColourState],
    /// Contact radius `R`, um.
    pub contact_radius_um: f64,
    /// Particle radius `r_p`, um (the smallest, with several sizes: the
    /// picture's scale is set so that it is a whole number of pixels).
    pub particle_radius_um: f64,
    /// Each disc's radius, um, same order as the positions (empty: every
    /// disc is `particle_radius_um`).
    pub radii: &'a [f64],
    /// Caption.
    pub title: String,
    /// Drawing size: pixels per contact radius `R` (about; the disc radius is
    /// rounded to whole pixels). 1200 for `final.png`.
    pub pixels_per_contact_radius: f64,
    /// Colours by category instead of by state (the morphology picture): each
    /// disc's category index, and the categories' names and colours.
    pub categories: Option<Categories<'a>>,
    /// Circles drawn over the discs: radius around the centre, um, and colour
    /// (the morphology's `r_in`).
    pub circles: Vec<(f64, RGBColor)>,
}

/// Discs coloured by category (e.g. the class of their component).
pub struct Categories<'a> {
    /// Category index of each disc, same order as the positions.
    pub of: &'a [u8],
    /// The colour of each category index.
    pub palette: Vec<RGBColor>,
    /// What the legend shows: names and colours.
    pub legend: Vec<(String, RGBColor)>,
}

impl<'a> Categories<'a> {
    /// Categories whose legend is their palette.
    pub fn named(of: &'a [u8], legend: Vec<(String, RGBColor)>) -> Self {
        Self {
            of,
            palette: legend.iter().map(|l| l.1).collect(),
            legend,
        }
    }
}

/// The fixed palette of `animation.gif`: white, the states' colours, and
/// greys for the contact line, the text and the edges.
fn gif_palette() -> Vec<RGBColor> {
    let mut palette = vec![WHITE, BLACK];
    palette.extend(ColourState::ALL.iter().map(|s| state_colour(*s)));
    palette.extend((1..12).map(|k| {
        let v = (k * 255 / 12) as u8;
        RGBColor(v, v, v)
    }));
    // Half-way mixes of each state with white: the edges of the discs.
    palette.extend(ColourState::ALL.iter().map(|s| {
        let RGBColor(r, g, b) = state_colour(*s);
        RGBColor(
            ((r as u16 + 255) / 2) as u8,
            ((g as u16 + 255) / 2) as u8,
            ((b as u16 + 255) / 2) as u8,
        )
    }));
    palette
}

/// The title in the strip above the drop: 24 px on one line.
const TITLE: TitleStrip = TitleStrip {
    height_px: 40,
    one_line_size_px: 24,
    one_line_top_px: 12,
};

/// Disc radius in pixels below which a picture is a density map.
const SMALLEST_DISC_PX: f64 = 1.5;

/// Side of a density map's drawing area, pixels (at most).
const MAP_SIDE_PX: f64 = 1600.0;

/// The most rings the inset windows' scan for the ring's front uses.
const INSET_RINGS: usize = 10_000;

impl Structure<'_> {
    /// Whether the picture draws every disc (else a density map).
    pub fn resolves_discs(&self) -> bool {
        self.pixels_per_contact_radius * self.particle_radius_um / self.contact_radius_um
            >= SMALLEST_DISC_PX
    }

    /// Pixels per um: a disc radius of a whole number of pixels (at least 1)
    /// so that discs keep their size relations; for a density map, its side
    /// over the droplet's diameter.
    fn scale(&self) -> f64 {
        if !self.resolves_discs() {
            let side = (2.0 * self.pixels_per_contact_radius).min(MAP_SIDE_PX);
            return side / (2.0 * self.contact_radius_um);
        }
        let pixels = (self.pixels_per_contact_radius * self.particle_radius_um
            / self.contact_radius_um)
            .round()
            .clamp(1.0, 12.0);
        pixels / self.particle_radius_um
    }

    /// The radius of disc `k`, um.
    fn radius_of(&self, k: usize) -> f64 {
        self.radii
            .get(k)
            .copied()
            .unwrap_or(self.particle_radius_um)
    }

    /// The colour of disc `k`: its category's, or its state's.
    fn colour(&self, k: usize) -> RGBColor {
        match &self.categories {
            Some(c) => c.palette[c.of[k] as usize],
            None => state_colour(self.states[k]),
        }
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
        TITLE.draw(root, &self.title, side)?;
        let contact = (self.contact_radius_um * scale).round() as i32;
        root.draw(&Circle::new(
            to_px(DVec2::ZERO),
            contact,
            ShapeStyle::from(&super::palette::CONTACT_CIRCLE).stroke_width(2),
        ))
        .map_err(plot_error)?;
        if self.resolves_discs() {
            for (k, p) in self.positions.iter().enumerate() {
                let radius = (self.radius_of(k) * scale).round() as i32;
                root.draw(&Circle::new(to_px(*p), radius, self.colour(k).filled()))
                    .map_err(plot_error)?;
            }
        } else {
            self.draw_density(root, centre, scale)?;
        }
        for &(radius_um, colour) in &self.circles {
            root.draw(&Circle::new(
                to_px(DVec2::ZERO),
                (radius_um * scale).round() as i32,
                ShapeStyle::from(&colour).stroke_width(2),
            ))
            .map_err(plot_error)?;
        }
        self.draw_legend_and_scale_bar(root, side, scale)
    }

    /// The legend (states or categories) and a scale bar under the picture.
    fn draw_legend_and_scale_bar<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        side: u32,
        scale: f64,
    ) -> anyhow::Result<()> {
        let mut x = 20;
        let y = side as i32 + 20;
        let legend: Vec<(String, RGBColor)> = match &self.categories {
            Some(c) => c.legend.clone(),
            None => ColourState::ALL
                .iter()
                .map(|s| (s.name().to_string(), state_colour(*s)))
                .collect(),
        };
        for (name, colour) in legend {
            let width = 40 + 10 * name.chars().count() as i32;
            root.draw(&Circle::new((x, y), 8, colour.filled()))
                .map_err(plot_error)?;
            root.draw(&Text::new(
                name,
                (x + 14, y - 9),
                ("sans-serif", 18).into_font(),
            ))
            .map_err(plot_error)?;
            x += width.max(110);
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
            format!("{bar_um} µm"),
            (bar_x, y - 30),
            ("sans-serif", 18).into_font(),
        ))
        .map_err(plot_error)?;
        Ok(())
    }

    /// The density map: per pixel, the particles' state (or category) colours mixed by
    /// count, shaded from white by their area fraction (full at 0.7).
    fn draw_density<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        centre: (f64, f64),
        scale: f64,
    ) -> anyhow::Result<()> {
        let n = (2.0 * self.contact_radius_um * scale).ceil() as usize;
        // Per pixel: the sum of its discs' colours, their count and area (px^2).
        let mut pixels = vec![([0.0f32; 3], 0u32, 0.0f32); n * n];
        for (k, p) in self.positions.iter().enumerate() {
            let x = ((p.x + self.contact_radius_um) * scale) as usize;
            let y = ((self.contact_radius_um - p.y) * scale) as usize;
            if x < n && y < n {
                let RGBColor(r, g, b) = self.colour(k);
                let pixel = &mut pixels[y * n + x];
                pixel.0[0] += r as f32;
                pixel.0[1] += g as f32;
                pixel.0[2] += b as f32;
                pixel.1 += 1;
                pixel.2 += (std::f64::consts::PI * (self.radius_of(k) * scale).powi(2)) as f32;
            }
        }
        let x0 = (centre.0 - n as f64 / 2.0) as i32;
        let y0 = (centre.1 - n as f64 / 2.0) as i32;
        for (k, (rgb, count, area)) in pixels.iter().enumerate() {
            if *count == 0 {
                continue;
            }
            let shade = (*area as f64 / 0.7).min(1.0);
            let mix =
                |v: f32| (255.0 * (1.0 - shade) + (v / *count as f32) as f64 * shade).round() as u8;
            let colour = RGBColor(mix(rgb[0]), mix(rgb[1]), mix(rgb[2]));
            let (x, y) = ((k % n) as i32 + x0, (k / n) as i32 + y0);
            root.draw_pixel((x, y), &colour).map_err(plot_error)?;
        }
        Ok(())
    }

    /// Writes several pictures as panels of one PNG, three to a row, and as
    /// SVG when asked and every panel draws its discs (a density map's
    /// pixels have no vector form worth writing).
    pub fn write_panels_png(panels: &[Structure], files: PictureFiles) -> anyhow::Result<()> {
        let Some(first) = panels.first() else {
            return Ok(());
        };
        let (w, h) = first.size();
        let (columns, rows) = (panels.len().min(3), panels.len().div_ceil(3));
        let files = PictureFiles {
            vector: files.vector && panels.iter().all(Structure::resolves_discs),
            ..files
        };
        let size = (w * columns as u32, h * rows as u32);
        write_picture!(files, size, |root| Self::draw_panels(
            &root, panels, rows, columns
        ));
        Ok(())
    }

    /// The panels on `root`, `rows` by `columns`.
    fn draw_panels<DB: DrawingBackend>(
        root: &DrawingArea<DB, Shift>,
        panels: &[Structure],
        rows: usize,
        columns: usize,
    ) -> anyhow::Result<()> {
        root.fill(&WHITE).map_err(plot_error)?;
        let areas = root.split_evenly((rows, columns));
        for (panel, area) in panels.iter().zip(&areas) {
            panel.draw(area)?;
        }
        Ok(())
    }

    /// Writes the pictures as the frames of an animated GIF (`delay_ms` per frame).
    pub fn write_gif(frames: &[Structure], path: &Path, delay_ms: u32) -> anyhow::Result<()> {
        let Some(first) = frames.first() else {
            return Ok(());
        };
        let gif = super::IndexedGif {
            path,
            size: first.size(),
            palette: gif_palette(),
            delay_ms,
        };
        gif.write(frames.len(), |k, root| frames[k].draw(root))
    }

    /// Writes the picture as PNG, and as SVG when asked. When the discs
    /// cannot be resolved the PNG is a density map with zoomed insets, and
    /// there is no SVG: a map's pixels have no vector form worth writing.
    pub fn write(&self, files: PictureFiles) -> anyhow::Result<()> {
        if !self.resolves_discs() {
            register_font();
            return self.write_map_with_insets(&files.png);
        }
        write_picture!(files, self.size(), |root| self.draw(&root));
        Ok(())
    }

    /// The density map, and beside it two windows of 50 um with every disc
    /// to scale: at the ring's outer edge, and at its inner front.
    fn write_map_with_insets(&self, path: &Path) -> anyhow::Result<()> {
        let (w, h) = self.size();
        let inset = h / 2;
        let root = BitMapBackend::new(path, (w + inset, h)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        let (map, right) = root.split_horizontally(w);
        self.draw(&map)?;
        let (top, bottom) = right.split_vertically(inset);
        let window_um = 50.0;
        let windows = self.inset_centres(window_um);
        let scale = self.scale();
        let centre = (w as f64 / 2.0, w as f64 / 2.0 + 40.0);
        for ((area, c), label) in [top, bottom]
            .iter()
            .zip(windows)
            .zip(["ring edge", "inner front"])
        {
            // The window's outline on the map.
            let corner = |dx: f64, dy: f64| {
                (
                    (centre.0 + (c.x + dx) * scale).round() as i32,
                    (centre.1 - (c.y + dy) * scale).round() as i32,
                )
            };
            let half = window_um / 2.0;
            map.draw(&Rectangle::new(
                [corner(-half, half), corner(half, -half)],
                BLUE.stroke_width(2),
            ))
            .map_err(plot_error)?;
            self.draw_window(
                area,
                c,
                window_um,
                &format!("{label}: {window_um} µm around ({:.0}, {:.0}) µm", c.x, c.y),
            )?;
        }
        root.present().map_err(plot_error)?;
        Ok(())
    }

    /// Centres of the two inset windows, on the +x axis: half a window inside
    /// the outermost disc, and at the ring's inner front (scanning inwards
    /// from the densest 5-um ring of black and red particles to the first
    /// below 30% of it).
    fn inset_centres(&self, window_um: f64) -> [DVec2; 2] {
        let outer = self
            .positions
            .iter()
            .map(|p| p.length())
            .filter(|r| r.is_finite())
            .fold(0.0, f64::max);
        // 5-um rings, wider for a deposit of more than INSET_RINGS of them
        // (a kilometre-wide one must not take a ring per 5 um).
        let width = (outer / INSET_RINGS as f64).max(5.0);
        let bins = (outer / width).ceil() as usize + 1;
        let mut pinned = vec![0usize; bins];
        for (p, s) in self.positions.iter().zip(self.states) {
            if s.is_pinned() && p.length() <= outer {
                pinned[((p.length() / width) as usize).min(bins - 1)] += 1;
            }
        }
        // Per unit area: a ring of radius r holds 2 pi r dr.
        let density: Vec<f64> = pinned
            .iter()
            .enumerate()
            .map(|(k, &c)| c as f64 / (k as f64 + 0.5))
            .collect();
        let peak = (0..bins)
            .max_by(|&a, &b| density[a].total_cmp(&density[b]))
            .unwrap_or(0);
        let front = (0..=peak)
            .rev()
            .find(|&k| density[k] < 0.3 * density[peak])
            .unwrap_or(0);
        [
            DVec2::new(outer - window_um / 2.0, 0.0),
            DVec2::new((front as f64 * width).max(window_um / 2.0), 0.0),
        ]
    }

    /// Every disc within the square window of side `window_um` around
    /// `centre`, to scale, with a caption.
    fn draw_window<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        centre: DVec2,
        window_um: f64,
        caption: &str,
    ) -> anyhow::Result<()> {
        let (w, h) = area.dim_in_pixel();
        let side = w.min(h.saturating_sub(40)) as f64 - 20.0;
        let scale = side / window_um;
        let origin = (10.0 + side / 2.0, 40.0 + side / 2.0);
        area.draw(&Text::new(
            caption.to_string(),
            (10, 10),
            ("sans-serif", 18).into_font(),
        ))
        .map_err(plot_error)?;
        let largest = (0..self.positions.len())
            .map(|k| self.radius_of(k))
            .fold(self.particle_radius_um, f64::max);
        let half = window_um / 2.0 + largest;
        for (k, p) in self.positions.iter().enumerate() {
            let d = *p - centre;
            if d.x.abs() > half || d.y.abs() > half {
                continue;
            }
            let px = (
                (origin.0 + d.x * scale).round() as i32,
                (origin.1 - d.y * scale).round() as i32,
            );
            let radius = (self.radius_of(k) * scale).round().max(1.0) as i32;
            area.draw(&Circle::new(px, radius, self.colour(k).filled()))
                .map_err(plot_error)?;
        }
        let lo = (
            (origin.0 - side / 2.0) as i32,
            (origin.1 - side / 2.0) as i32,
        );
        let hi = (
            (origin.0 + side / 2.0) as i32,
            (origin.1 + side / 2.0) as i32,
        );
        area.draw(&Rectangle::new([lo, hi], BLUE.stroke_width(2)))
            .map_err(plot_error)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn structure<'a>(positions: &'a [DVec2], states: &'a [ColourState]) -> Structure<'a> {
        Structure {
            positions,
            states,
            contact_radius_um: 30.0,
            particle_radius_um: 0.35,
            radii: &[],
            title: String::new(),
            pixels_per_contact_radius: 100.0,
            categories: None,
            circles: Vec::new(),
        }
    }

    #[test]
    fn the_insets_are_found_for_far_and_non_finite_discs_without_a_panic() {
        // Discs 1e300 um off overflowed the distance to infinity, and the
        // ring count with it (a panic); 1e9 um took a 5-um ring each (1.6 GB).
        let states = [ColourState::Black; 3];
        for far in [1e300, 1e9, f64::NAN] {
            let positions = [DVec2::ZERO, DVec2::new(10.0, 0.0), DVec2::splat(far)];
            let [outer, front] = structure(&positions, &states).inset_centres(10.0);
            assert!(
                outer.is_finite() && front.is_finite(),
                "{far}: {outer} {front}"
            );
        }
        let ring: Vec<DVec2> = (0..100)
            .map(|k| DVec2::from_angle(k as f64 * 0.0628) * 25.0)
            .collect();
        let [outer, front] = structure(&ring, &[ColourState::Black; 100]).inset_centres(10.0);
        assert!((outer - DVec2::new(20.0, 0.0)).length() < 1e-9, "{outer}");
        assert!(front.x >= 5.0 && front.x <= 25.0, "{front}");
    }

    /// `final.png`'s title for a scene named `name` (io/outputs.rs).
    fn final_title(name: &str) -> String {
        format!("{name}: final deposit, repeat 0 (seed 6859927651321969518)")
    }

    /// The picture of the small drop (R = 20 um, 1452 px wide) titled
    /// `title`, drawn onto a canvas twice as wide (an overflowing title
    /// shows): the rightmost column and the lowest row with ink above the
    /// contact circle (y < 80), and the picture's width.
    fn title_ink(title: &str) -> (u32, u32, u32) {
        let mut picture = structure(&[], &[]);
        (picture.contact_radius_um, picture.pixels_per_contact_radius) = (20.0, 1200.0);
        picture.title = title.to_string();
        let (w, h) = picture.size();
        let mut pixels = vec![255u8; (2 * w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut pixels, (2 * w, h)).into_drawing_area();
            register_font();
            picture.draw(&root).unwrap();
            root.present().unwrap();
        }
        let inked = |x: u32, y: u32| pixels[((y * 2 * w + x) * 3) as usize] < 128;
        let strip = 0..70;
        let right = (0..2 * w)
            .rev()
            .find(|&x| strip.clone().any(|y| inked(x, y)));
        let bottom = strip
            .clone()
            .rev()
            .find(|&y| (0..2 * w).any(|x| inked(x, y)));
        (right.unwrap_or(0), bottom.unwrap_or(0), w)
    }

    #[test]
    fn a_long_name_stays_inside_final_png() {
        // A sweep point's name is at most 100 characters.
        let name = format!("final-title-{}", "x".repeat(88));
        assert_eq!(name.chars().count(), 100);
        let (right, bottom, width) = title_ink(&final_title(&name));
        assert_eq!(width, 1452);
        assert!(right < width - 10, "ink reaches x = {right} of {width}");
        assert!(bottom < 40, "ink reaches y = {bottom}");
        // A short title stays where and as large as it was.
        let (right, bottom, _) = title_ink(&final_title("adc-1s"));
        assert!(
            right < 700 && (25..40).contains(&bottom),
            "{right} {bottom}"
        );
    }

    #[test]
    fn a_title_that_fits_is_drawn_as_before_the_strip() {
        // The pixels of the one line at (20, 12), 24 px, that every
        // structure picture drew before its title could wrap (the committed
        // results' pictures), here for a title of 104 characters, one line
        // in 1452 px.
        let title = final_title(&"x".repeat(50));
        assert_eq!(TITLE.layout(&title, 1452).0.len(), 1);
        let (_, _, fitted) = crate::io::plot::title::tests::title_ink(TITLE, &title, 1452);
        let (w, h) = (2 * 1452, 2 * TITLE.height_px);
        let mut before = vec![255u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut before, (w, h)).into_drawing_area();
            register_font();
            root.draw(&Text::new(title, (20, 12), ("sans-serif", 24).into_font()))
                .unwrap();
            root.present().unwrap();
        }
        assert!(fitted == before);
    }
}
