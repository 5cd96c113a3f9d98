//! A picture's title in the strip above it, fitted to the picture's width
//! (`side.png`, and the structure pictures: `final.png`, the evolution's
//! panels, the animation's frames): one line at the picture's own size when
//! it fits, else two lines at a smaller size, so that a sweep point's long
//! name stays inside the picture. A title that fits is drawn as it always
//! was.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::plot_error;

/// The title's left margin, pixels (the right one is the same).
pub(super) const TITLE_X_PX: i32 = 20;

/// Where and how large a picture draws its title.
#[derive(Debug, Clone, Copy)]
pub(super) struct TitleStrip {
    /// The strip's height, pixels: two lines share it.
    pub height_px: u32,
    /// The font size of a title on one line, pixels.
    pub one_line_size_px: u32,
    /// The top of a title on one line, pixels.
    pub one_line_top_px: i32,
}

impl TitleStrip {
    /// The title's lines and font size, pixels, within `width_px` less its
    /// margins: one line at the full size when it fits, else (a sweep
    /// point's name is up to 100 characters) at most two lines, broken
    /// between words, at the largest size from 16 px down to 8 px at which
    /// they fit (each line within half the strip).
    pub fn layout(&self, title: &str, width_px: u32) -> (Vec<String>, u32) {
        let room = width_px.saturating_sub(2 * TITLE_X_PX as u32);
        let width = |text: &str, size: u32| {
            ("sans-serif", size)
                .into_font()
                .box_size(text)
                .map_or(u32::MAX, |(w, _)| w)
        };
        if width(title, self.one_line_size_px) <= room {
            return (vec![title.to_string()], self.one_line_size_px);
        }
        let mut layout = (Vec::new(), 8);
        for size in (8..=16).rev() {
            layout = (wrapped(title, room, |t| width(t, size)), size);
            if layout.0.len() <= 2 {
                break;
            }
        }
        layout
    }

    /// `title` in the strip at the top of `root`, fitted to `width_px`.
    pub fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        title: &str,
        width_px: u32,
    ) -> anyhow::Result<()> {
        let (lines, size) = self.layout(title, width_px);
        let top = match lines.len() {
            1 => self.one_line_top_px,
            _ => 2,
        };
        let step = (self.height_px as i32 - 2) / 2;
        for (k, line) in lines.iter().enumerate() {
            let y = top + step * k as i32;
            root.draw(&Text::new(
                line.clone(),
                (TITLE_X_PX, y),
                ("sans-serif", size).into_font(),
            ))
            .map_err(plot_error)?;
        }
        Ok(())
    }
}

/// `text` in lines of at most `room` pixels as `width` measures them,
/// filled word by word (a word wider than a line is cut between characters).
fn wrapped(text: &str, room: u32, width: impl Fn(&str) -> u32) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in text.split(' ') {
        let joined = match line.is_empty() {
            true => word.to_string(),
            false => format!("{line} {word}"),
        };
        if width(&joined) <= room {
            line = joined;
            continue;
        }
        if !line.is_empty() {
            lines.push(std::mem::take(&mut line));
        }
        for c in word.chars() {
            line.push(c);
            if width(&line) > room && line.chars().count() > 1 {
                let last = line.pop().unwrap_or(c);
                lines.push(std::mem::replace(&mut line, last.to_string()));
            }
        }
    }
    lines.push(line);
    lines
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    /// The rightmost column holding ink in the strip of `strip` when `title`
    /// is drawn for a picture `width_px` wide onto a canvas twice as wide
    /// (so that an overflowing title shows), the lowest row with ink, and
    /// the canvas's pixels.
    pub fn title_ink(strip: TitleStrip, title: &str, width_px: u32) -> (u32, u32, Vec<u8>) {
        let (w, h) = (2 * width_px, 2 * strip.height_px);
        let mut pixels = vec![255u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut pixels, (w, h)).into_drawing_area();
            super::super::register_font();
            strip.draw(&root, title, width_px).unwrap();
            root.present().unwrap();
        }
        let inked = |x: u32, y: u32| pixels[((y * w + x) * 3) as usize] < 128;
        let right = (0..w).rev().find(|&x| (0..h).any(|y| inked(x, y)));
        let bottom = (0..h).rev().find(|&y| (0..w).any(|x| inked(x, y)));
        (right.unwrap_or(0), bottom.unwrap_or(0), pixels)
    }
}
