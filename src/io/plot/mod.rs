//! Pictures of a run: the final structure (every disc to scale, coloured by
//! state) and the density profiles. Drawn with `plotters`; text uses the
//! embedded DejaVu Sans font, so no system fonts are needed.

//!
//! * `structure`: the deposit itself, every disc to scale;
//! * `charts`: profiles, fronts and error-against-cost charts;
//! * `sweep`: summary numbers against a swept value, a panel per quantity;
//! * `side`: a vertical scene's drop in the r-z plane, with `streamlines`,
//!   the stream function's contours.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;

/// Draws `$draw` (a drawing generic over the backend, on `$root`: a canvas
/// of `$size` pixels, which the drawing fills first) into the PNG
/// `files.png` and, when `files.vector`, into the SVG beside it; `?` on the
/// first error. A macro because a closure cannot be generic over the
/// backend.
macro_rules! write_picture {
    ($files:expr, $size:expr, |$root:ident| $draw:expr) => {{
        let files: $crate::io::plot::PictureFiles = $files;
        let size: (u32, u32) = $size;
        $crate::io::plot::register_font();
        {
            let $root = BitMapBackend::new(&files.png, size).into_drawing_area();
            $draw?;
            $root.present().map_err($crate::io::plot::plot_error)?;
        }
        if files.vector {
            let svg = files.svg();
            let $root = SVGBackend::new(&svg, size).into_drawing_area();
            $draw?;
            $root.present().map_err($crate::io::plot::plot_error)?;
        }
    }};
}

mod charts;
pub mod deposit;
pub mod palette;
mod side;
pub mod streamlines;
mod structure;
mod sweep;
mod title;

pub use charts::*;
pub use palette::state_colour;
pub use side::{SidePanel, SideView};
pub use structure::{Categories, Structure};
pub use sweep::{SweepAxes, SweepLine, SweepPanel, write_sweep_panels_png, write_sweep_png};

/// Where a picture is written: its PNG and, when `vector` (the scene's
/// `outputs.vector`), the same drawing as SVG beside it, `<name>.svg`.
#[derive(Debug, Clone, PartialEq)]
pub struct PictureFiles {
    /// The PNG's path.
    pub png: PathBuf,
    /// Also write the SVG.
    pub vector: bool,
}

impl PictureFiles {
    /// The PNG at `png`, and its SVG when `vector`.
    pub fn new(png: impl Into<PathBuf>, vector: bool) -> Self {
        Self {
            png: png.into(),
            vector,
        }
    }

    /// The PNG at `png` alone.
    pub fn png_only(png: &Path) -> Self {
        Self::new(png, false)
    }

    /// The SVG's path: the PNG's with the extension `svg`.
    pub fn svg(&self) -> PathBuf {
        self.png.with_extension("svg")
    }
}

/// A unit as a picture shows it: micrometres as `µm`.
pub fn display_unit(unit: &str) -> String {
    unit.replace("um", "µm")
}

pub(crate) fn register_font() {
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

pub(crate) fn plot_error(e: impl std::fmt::Display) -> anyhow::Error {
    anyhow::anyhow!("drawing failed: {e}")
}

/// The legend every plot draws: a framed, translucent box at `position`.
pub(crate) fn draw_legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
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

/// An animated GIF of frames drawn by `plotters` on one fixed palette, so
/// that a colour keeps its index in every frame.
pub(crate) struct IndexedGif<'a> {
    /// Where it is written.
    pub path: &'a Path,
    /// Every frame's size, pixels.
    pub size: (u32, u32),
    /// The palette each pixel is put to the nearest colour of.
    pub palette: Vec<RGBColor>,
    /// Time per frame, ms (GIF counts in hundredths).
    pub delay_ms: u32,
}

impl IndexedGif<'_> {
    /// Writes `frames` frames, frame `k` drawn by `draw(k, root)` on a white
    /// bitmap it fills first.
    pub fn write(
        &self,
        frames: usize,
        mut draw: impl FnMut(usize, &DrawingArea<BitMapBackend<'_>, Shift>) -> anyhow::Result<()>,
    ) -> anyhow::Result<()> {
        register_font();
        let (w, h) = self.size;
        let path = self.path;
        let flat: Vec<u8> = self.palette.iter().flat_map(|c| [c.0, c.1, c.2]).collect();
        let file = std::fs::File::create(path)
            .map_err(|e| anyhow::anyhow!("cannot create {}: {e}", path.display()))?;
        let mut encoder =
            gif::Encoder::new(std::io::BufWriter::new(file), w as u16, h as u16, &flat)
                .map_err(plot_error)?;
        encoder
            .set_repeat(gif::Repeat::Infinite)
            .map_err(plot_error)?;
        let mut rgb = vec![0u8; (w * h * 3) as usize];
        let mut nearest = std::collections::HashMap::new();
        for k in 0..frames {
            {
                let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
                draw(k, &root)?;
                root.present().map_err(plot_error)?;
            }
            let indices: Vec<u8> = rgb
                .chunks_exact(3)
                .map(|p| {
                    *nearest
                        .entry([p[0], p[1], p[2]])
                        .or_insert_with(|| nearest_colour(&self.palette, p))
                })
                .collect();
            let mut gif_frame = gif::Frame::from_indexed_pixels(w as u16, h as u16, &indices, None);
            gif_frame.delay = (self.delay_ms / 10) as u16;
            encoder.write_frame(&gif_frame).map_err(plot_error)?;
        }
        Ok(())
    }
}

/// The index of the palette colour nearest to the pixel `p` (RGB).
fn nearest_colour(palette: &[RGBColor], p: &[u8]) -> u8 {
    let distance = |c: &RGBColor| {
        let d = |a: u8, b: u8| (a as i32 - b as i32).pow(2);
        d(c.0, p[0]) + d(c.1, p[1]) + d(c.2, p[2])
    };
    (0..palette.len())
        .min_by_key(|&k| distance(&palette[k]))
        .unwrap_or(0) as u8
}
