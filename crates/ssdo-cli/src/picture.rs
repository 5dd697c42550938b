//! Pictures: tone mapping, PNG writing and the labelled contact sheet.
//!
//! Tone mapping (stated once, used everywhere): linear radiance times [`EXPOSURE`], clamped
//! to [0, 1], then the sRGB transfer function (IEC 61966-2-1). Visibility is written as a
//! linear grey value (it is a fraction, not radiance). The indirect bounce is multiplied by
//! [`INDIRECT_GAIN`] before tone mapping so a bounce a tenth of the direct light is visible.

use crate::failure::Failure;
use font8x8::UnicodeFonts;
use std::path::Path;

/// Exposure applied before clamping: 1, the G-buffer's radiance as it is.
pub const EXPOSURE: f32 = 1.0;
/// Gain of the indirect-only pictures.
pub const INDIRECT_GAIN: f32 = 4.0;
/// Pixel scale of the 8x8 label font.
const FONT_SCALE: u32 = 2;
/// Height of the label strip above each panel.
const LABEL_HEIGHT: u32 = 8 * FONT_SCALE + 8;
/// Gap between panels.
const GAP: u32 = 4;

/// An 8-bit RGB picture.
#[derive(Clone)]
pub struct Picture {
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
    /// Row-major RGB bytes.
    pub rgb: Vec<u8>,
}

/// The toolkit's one tone mapping (`ssdo_tune::metrics::srgb8`), which FLIP and SSIM see too.
fn srgb(v: f32) -> u8 {
    ssdo_tune::metrics::srgb8(v)
}

impl Picture {
    /// Tone-mapped linear colour (rgb of each texel, times `gain`).
    pub fn from_linear(width: u32, height: u32, texels: &[[f32; 4]], gain: f32) -> Self {
        let rgb = texels
            .iter()
            .flat_map(|t| [0, 1, 2].map(|k| srgb(t[k] * gain * EXPOSURE)))
            .collect();
        Picture { width, height, rgb }
    }

    /// A linear grey picture of channel `k` (visibility).
    pub fn grey(width: u32, height: u32, texels: &[[f32; 4]], k: usize) -> Self {
        let rgb = texels
            .iter()
            .flat_map(|t| {
                let v = if t[k].is_finite() {
                    t[k].clamp(0.0, 1.0)
                } else {
                    0.0
                };
                [(v * 255.0).round() as u8; 3]
            })
            .collect();
        Picture { width, height, rgb }
    }

    /// Writes a PNG, creating the folder.
    pub fn save(&self, path: &Path) -> Result<(), Failure> {
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(|e| Failure {
                code: 1,
                message: format!("cannot create {}: {e}", dir.display()),
            })?;
        }
        image::save_buffer(
            path,
            &self.rgb,
            self.width,
            self.height,
            image::ExtendedColorType::Rgb8,
        )
        .map_err(|e| Failure {
            code: 1,
            message: format!("cannot write {}: {e}", path.display()),
        })
    }

    fn put(&mut self, x: u32, y: u32, c: [u8; 3]) {
        if x < self.width && y < self.height {
            let i = ((y * self.width + x) * 3) as usize;
            self.rgb[i..i + 3].copy_from_slice(&c);
        }
    }

    fn text(&mut self, x0: u32, y0: u32, text: &str, c: [u8; 3]) {
        for (n, ch) in text.chars().enumerate() {
            let glyph = font8x8::BASIC_FONTS.get(ch).unwrap_or([0; 8]);
            for (row, bits) in glyph.iter().enumerate() {
                for col in 0..8 {
                    if bits >> col & 1 == 1 {
                        for dy in 0..FONT_SCALE {
                            for dx in 0..FONT_SCALE {
                                let x = x0 + (n as u32 * 8 + col) * FONT_SCALE + dx;
                                let y = y0 + row as u32 * FONT_SCALE + dy;
                                self.put(x, y, c);
                            }
                        }
                    }
                }
            }
        }
    }
}

/// Panels in rows, each with a label strip above it, on a dark background.
pub fn contact_sheet(rows: &[Vec<(String, Picture)>]) -> Picture {
    let (pw, ph) = rows
        .iter()
        .flatten()
        .map(|(_, p)| (p.width, p.height))
        .fold((0, 0), |a, b| (a.0.max(b.0), a.1.max(b.1)));
    let cols = rows.iter().map(Vec::len).max().unwrap_or(0) as u32;
    let width = cols * (pw + GAP) + GAP;
    let height = rows.len() as u32 * (ph + LABEL_HEIGHT + GAP) + GAP;
    let mut sheet = Picture {
        width,
        height,
        rgb: [24u8, 24, 28].repeat((width * height) as usize),
    };
    for (r, row) in rows.iter().enumerate() {
        for (c, (label, p)) in row.iter().enumerate() {
            let x0 = GAP + c as u32 * (pw + GAP);
            let y0 = GAP + r as u32 * (ph + LABEL_HEIGHT + GAP);
            // A label longer than its panel is cut (with a `~`) so it does not run into the next.
            let fits = ((pw.saturating_sub(8)) / (8 * FONT_SCALE)).max(1) as usize;
            let shown: String = if label.chars().count() > fits {
                label.chars().take(fits - 1).chain(['~']).collect()
            } else {
                label.clone()
            };
            sheet.text(x0 + 4, y0 + 4, &shown, [235, 235, 235]);
            for y in 0..p.height {
                for x in 0..p.width {
                    let i = ((y * p.width + x) * 3) as usize;
                    sheet.put(
                        x0 + x,
                        y0 + LABEL_HEIGHT + y,
                        [p.rgb[i], p.rgb[i + 1], p.rgb[i + 2]],
                    );
                }
            }
        }
    }
    sheet
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tone_map_clamps_and_follows_srgb() {
        assert_eq!(srgb(0.0), 0);
        assert_eq!(srgb(1.0), 255);
        assert_eq!(srgb(7.0), 255);
        assert_eq!(srgb(f32::NAN), 0);
        assert_eq!(srgb(0.2158605), 128); // linear value of sRGB 128/255
    }

    #[test]
    fn contact_sheet_places_panels_and_draws_labels() {
        let p = Picture {
            width: 10,
            height: 6,
            rgb: vec![200; 180],
        };
        let sheet = contact_sheet(&[vec![("A".into(), p.clone()), ("B".into(), p)]]);
        assert_eq!(sheet.width, 2 * (10 + GAP) + GAP);
        let at = |x: u32, y: u32| sheet.rgb[((y * sheet.width + x) * 3) as usize];
        assert_eq!(at(GAP, GAP + LABEL_HEIGHT), 200);
        assert_eq!(at(0, 0), 24);
        let lit = (0..LABEL_HEIGHT)
            .flat_map(|y| (0..sheet.width).map(move |x| (x, y)))
            .filter(|&(x, y)| at(x, y) == 235)
            .count();
        assert!(lit > 10, "labels drawn: {lit} pixels");
    }
}
