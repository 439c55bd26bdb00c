//! Anti-aliased text in DejaVu Sans (an embedded subset, `fonts/`),
//! rasterised by `ab_glyph`, at integer size steps, with an optional halo
//! (the glyph coverage dilated underneath) so labels read on any background.
//!
//! Owns: the font, text measuring and drawing. No system fonts. The
//! rasteriser is plain `f32` arithmetic (no transcendental functions, no
//! fused multiply-add), so the same text gives the same pixels natively and
//! in wasm.

use super::canvas::{Canvas, Rgba};
use ab_glyph::{Font, FontRef, PxScale, ScaleFont};
use std::sync::OnceLock;

static FONT_TTF: &[u8] = include_bytes!("fonts/DejaVuSans-subset.ttf");

fn font() -> &'static FontRef<'static> {
    static FONT: OnceLock<FontRef<'static>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(FONT_TTF).expect("the embedded font parses"))
}

/// Pixel height (ascent − descent) of the font at size step `scale`:
/// 13, 19, 25 … px (capitals about 8, 12, 16 px tall).
fn px(scale: usize) -> f32 {
    (7 + 6 * scale.max(1)) as f32
}

/// Characters the font lacks, mapped to ones it has; the rest draw as `?`.
fn substitute(ch: char) -> char {
    match ch {
        '\u{2009}' | '\u{202F}' | '\u{00A0}' => ' ',
        c if font().glyph_id(c).0 != 0 => c,
        _ => '?',
    }
}

/// Width of `s` in pixels at `scale` (advances, rounded up).
pub(crate) fn text_width(s: &str, scale: usize) -> usize {
    let f = font().as_scaled(PxScale::from(px(scale)));
    let w: f32 = s
        .chars()
        .map(|ch| f.h_advance(f.glyph_id(substitute(ch))))
        .sum();
    w.ceil() as usize
}

/// Height of one line at `scale`.
pub(crate) fn text_height(scale: usize) -> usize {
    px(scale).ceil() as usize
}

/// Draws `s` with the top-left corner of its line box at (x, y). With
/// `halo`, the glyph coverage dilated by `scale` pixels is painted first in
/// that colour.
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
    if s.is_empty() {
        return;
    }
    let f = font().as_scaled(PxScale::from(px(scale)));
    let r = if halo.is_some() { scale } else { 0 };
    let (mw, mh) = (text_width(s, scale) + 2 * r + 2, text_height(scale) + 2 * r);
    // Coverage of the whole string in a window with an r-pixel margin;
    // glyphs start on whole pixels so every occurrence of a character looks
    // the same.
    let mut mask = vec![0.0f32; mw * mh];
    let mut pen = 0.0f32;
    for ch in s.chars() {
        let id = f.glyph_id(substitute(ch));
        let g = id.with_scale_and_position(
            f.scale(),
            ab_glyph::point(r as f32 + pen.round(), r as f32 + f.ascent()),
        );
        pen += f.h_advance(id);
        if let Some(o) = font().outline_glyph(g) {
            let b = o.px_bounds();
            o.draw(|gx, gy, v| {
                let (mx, my) = (b.min.x as i64 + gx as i64, b.min.y as i64 + gy as i64);
                if mx >= 0 && my >= 0 && (mx as usize) < mw && (my as usize) < mh {
                    let m = &mut mask[my as usize * mw + mx as usize];
                    *m = (*m + v).min(1.0);
                }
            });
        }
    }
    let (ox, oy) = (x - r as i64, y - r as i64);
    if let Some(hc) = halo {
        // Dilate by a (2r+1)² square, separably: rows, then columns; the
        // halo is opaque wherever the glyph is at least half covered.
        let mut horiz = vec![0.0f32; mw * mh];
        for j in 0..mh {
            for i in 0..mw {
                let row = &mask[j * mw..(j + 1) * mw];
                horiz[j * mw + i] = row[i.saturating_sub(r)..(i + r + 1).min(mw)]
                    .iter()
                    .fold(0.0, |a, &b| a.max(b));
            }
        }
        for i in 0..mw {
            for j in 0..mh {
                let v = (j.saturating_sub(r)..(j + r + 1).min(mh))
                    .map(|jj| horiz[jj * mw + i])
                    .fold(0.0, f32::max);
                if v > 0.0 {
                    c.blend(ox + i as i64, oy + j as i64, hc, (2.0 * v).min(1.0));
                }
            }
        }
    }
    for j in 0..mh {
        for i in 0..mw {
            let v = mask[j * mw + i];
            if v > 0.0 {
                c.blend(ox + i as i64, oy + j as i64, colour, v);
            }
        }
    }
}
