//! Bitmap text from the public-domain 8×8 font (`font8x8`), at integer
//! scales, with an optional halo (a dilated copy of the glyph mask drawn
//! underneath) so labels read on any background.
//!
//! Owns: glyph lookup, text measuring and drawing. No system fonts.

use super::canvas::{Canvas, Rgba};
use font8x8::{UnicodeFonts, BASIC_FONTS, GREEK_FONTS, LATIN_FONTS};

/// Glyph advance in font pixels (the font's cell width).
pub(crate) const ADVANCE: usize = 8;

/// Bitmap rows of `ch` (bit `i` of a row byte is column `i` from the left);
/// characters the font lacks draw as `?`.
pub(crate) fn glyph(ch: char) -> [u8; 8] {
    // Common typography the font lacks.
    let ch = match ch {
        '\u{2012}'..='\u{2015}' | '\u{2212}' => '-',
        '\u{2018}' | '\u{2019}' => '\'',
        '\u{201C}' | '\u{201D}' => '"',
        '\u{2026}' => '~',
        '\u{2248}' => '~',
        '\u{2009}' | '\u{202F}' | '\u{00A0}' => ' ',
        c => c,
    };
    BASIC_FONTS
        .get(ch)
        .or_else(|| LATIN_FONTS.get(ch))
        .or_else(|| GREEK_FONTS.get(ch))
        .or_else(|| BASIC_FONTS.get('?'))
        .unwrap_or([0; 8])
}

/// Width of `s` in pixels at `scale`.
pub(crate) fn text_width(s: &str, scale: usize) -> usize {
    s.chars().count() * ADVANCE * scale
}

/// Height of one line at `scale`.
pub(crate) fn text_height(scale: usize) -> usize {
    8 * scale
}

/// Draws `s` with its top-left corner at (x, y). With `halo`, a ring of
/// `scale` pixels around each glyph is painted first in that colour.
pub(crate) fn draw_text(
    c: &mut Canvas,
    x: i64,
    y: i64,
    s: &str,
    scale: usize,
    colour: Rgba,
    halo: Option<Rgba>,
) {
    let scale = scale.max(1);
    let n = s.chars().count();
    if n == 0 {
        return;
    }
    let r = if halo.is_some() { scale.max(1) } else { 0 };
    let (mw, mh) = (n * ADVANCE * scale + 2 * r, 8 * scale + 2 * r);
    let mut mask = vec![false; mw * mh];
    for (k, ch) in s.chars().enumerate() {
        let g = glyph(ch);
        for (row, bits) in g.iter().enumerate() {
            for col in 0..8 {
                if bits & (1 << col) != 0 {
                    for dy in 0..scale {
                        for dx in 0..scale {
                            let mx = r + (k * ADVANCE + col) * scale + dx;
                            let my = r + row * scale + dy;
                            mask[my * mw + mx] = true;
                        }
                    }
                }
            }
        }
    }
    let (ox, oy) = (x - r as i64, y - r as i64);
    if let Some(hc) = halo {
        // Dilate by a (2r+1)² square with rounded corners, separably: rows
        // then columns, via running counts.
        let mut horiz = vec![false; mw * mh];
        for j in 0..mh {
            for i in 0..mw {
                if mask[j * mw + i] {
                    for ii in i.saturating_sub(r)..(i + r + 1).min(mw) {
                        horiz[j * mw + ii] = true;
                    }
                }
            }
        }
        for i in 0..mw {
            for j in 0..mh {
                let hit = (j.saturating_sub(r)..(j + r + 1).min(mh)).any(|jj| horiz[jj * mw + i]);
                if hit && !mask[j * mw + i] {
                    c.blend(ox + i as i64, oy + j as i64, hc, 1.0);
                }
            }
        }
    }
    for j in 0..mh {
        for i in 0..mw {
            if mask[j * mw + i] {
                c.blend(ox + i as i64, oy + j as i64, colour, 1.0);
            }
        }
    }
}
