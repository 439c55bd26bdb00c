//! A small RGBA raster with "over" alpha compositing, anti-aliased thick
//! lines and anti-aliased even-odd polygon fill.
//!
//! Owns: pixel storage and the drawing primitives. Coordinates are pixels,
//! x right, y down; the centre of pixel (i, j) is (i + 0.5, j + 0.5).

/// Straight (non-premultiplied) RGBA colour.
pub(crate) type Rgba = [u8; 4];

/// Sub-scanlines per pixel row for polygon anti-aliasing.
const SUBROWS: usize = 4;

pub(crate) struct Canvas {
    pub w: usize,
    pub h: usize,
    pub px: Vec<Rgba>,
}

impl Canvas {
    pub fn new(w: usize, h: usize, bg: Rgba) -> Self {
        Canvas {
            w,
            h,
            px: vec![bg; w * h],
        }
    }

    #[inline]
    pub fn get(&self, x: usize, y: usize) -> Rgba {
        self.px[y * self.w + x]
    }

    #[inline]
    pub fn set(&mut self, x: usize, y: usize, c: Rgba) {
        self.px[y * self.w + x] = c;
    }

    /// Composites `c` (its alpha times `cov`) over pixel (x, y); outside the
    /// canvas nothing happens.
    #[inline]
    pub fn blend(&mut self, x: i64, y: i64, c: Rgba, cov: f32) {
        if x < 0 || y < 0 || x >= self.w as i64 || y >= self.h as i64 {
            return;
        }
        let i = y as usize * self.w + x as usize;
        self.px[i] = over(self.px[i], c, cov);
    }

    /// Fills an axis-aligned rectangle of whole pixels.
    pub fn fill_rect(&mut self, x0: i64, y0: i64, w: i64, h: i64, c: Rgba) {
        for y in y0.max(0)..(y0 + h).min(self.h as i64) {
            for x in x0.max(0)..(x0 + w).min(self.w as i64) {
                self.blend(x, y, c, 1.0);
            }
        }
    }

    /// A rectangle outline `t` pixels thick, inside the rectangle.
    pub fn stroke_rect(&mut self, x0: i64, y0: i64, w: i64, h: i64, t: i64, c: Rgba) {
        self.fill_rect(x0, y0, w, t, c);
        self.fill_rect(x0, y0 + h - t, w, t, c);
        self.fill_rect(x0, y0 + t, t, h - 2 * t, c);
        self.fill_rect(x0 + w - t, y0 + t, t, h - 2 * t, c);
    }

    /// Anti-aliased segment `width` pixels wide with round caps. Pixel
    /// coverage is `width/2 + 0.5 − distance` clamped to [0, 1], evaluated
    /// only in a band around the segment (walked along its major axis), so
    /// the cost is O(length × width).
    pub fn line(&mut self, a: [f64; 2], b: [f64; 2], width: f64, c: Rgba) {
        if !(a[0].is_finite() && a[1].is_finite() && b[0].is_finite() && b[1].is_finite()) {
            return;
        }
        let hw = (width * 0.5).max(0.5);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len2 = dx * dx + dy * dy;
        // Cull segments entirely off the canvas.
        let m = hw + 2.0;
        if a[0].max(b[0]) < -m
            || a[1].max(b[1]) < -m
            || a[0].min(b[0]) > self.w as f64 + m
            || a[1].min(b[1]) > self.h as f64 + m
        {
            return;
        }
        let cov_at = |px: f64, py: f64| -> f32 {
            let t = if len2 > 0.0 {
                (((px - a[0]) * dx + (py - a[1]) * dy) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let (qx, qy) = (a[0] + t * dx - px, a[1] + t * dy - py);
            (hw + 0.5 - (qx * qx + qy * qy).sqrt()).clamp(0.0, 1.0) as f32
        };
        let len = len2.sqrt();
        let x_major = dx.abs() >= dy.abs();
        let (lo, hi) = if x_major {
            (a[0].min(b[0]), a[0].max(b[0]))
        } else {
            (a[1].min(b[1]), a[1].max(b[1]))
        };
        let lim = if x_major { self.w } else { self.h } as f64;
        let start = (lo - hw - 1.0).floor().max(0.0) as i64;
        let end = (hi + hw + 1.0).ceil().min(lim) as i64;
        let (major_d, minor_d) = if x_major { (dx, dy) } else { (dy, dx) };
        let (major_a, minor_a) = if x_major { (a[0], a[1]) } else { (a[1], a[0]) };
        // Within the segment's major range the band around the line is
        // (hw + 1)/cos wide; beyond it only the round caps remain.
        let band = if major_d.abs() > 1e-12 {
            (hw + 1.0) * len / major_d.abs()
        } else {
            hw + 1.0
        };
        let minor_lim = if x_major { self.h } else { self.w } as f64;
        for i in start..end {
            let u = i as f64 + 0.5;
            let tc = if major_d.abs() > 1e-12 {
                ((u - major_a) / major_d).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let vc = minor_a + tc * minor_d;
            let extent = if u >= lo && u <= hi { band } else { hw + 1.0 };
            let j0 = (vc - extent).floor().max(0.0) as i64;
            let j1 = (vc + extent).ceil().min(minor_lim) as i64;
            for j in j0..j1 {
                let v = j as f64 + 0.5;
                let (px, py, x, y) = if x_major { (u, v, i, j) } else { (v, u, j, i) };
                let cv = cov_at(px, py);
                if cv > 0.0 {
                    self.blend(x, y, c, cv);
                }
            }
        }
    }

    /// Draws the segments of `pts`, skipping vertices closer than half a
    /// pixel to the last one drawn (dense paths cost per segment, and such
    /// vertices cannot be seen).
    pub fn polyline(&mut self, pts: &[[f64; 2]], width: f64, c: Rgba) {
        for w in decimate(pts, 0.5).windows(2) {
            self.line(w[0], w[1], width, c);
        }
    }

    /// A dashed polyline; the dash pattern runs on across vertices.
    pub fn dashed_polyline(&mut self, pts: &[[f64; 2]], width: f64, dash: f64, gap: f64, c: Rgba) {
        let period = dash + gap;
        let mut phase = 0.0f64; // distance into the current period
        for w in pts.windows(2) {
            let (a, b) = (w[0], w[1]);
            let len = (b[0] - a[0]).hypot(b[1] - a[1]);
            if len <= 0.0 {
                continue;
            }
            let at = |s: f64| {
                [
                    a[0] + (b[0] - a[0]) * s / len,
                    a[1] + (b[1] - a[1]) * s / len,
                ]
            };
            let mut s = 0.0;
            while s < len {
                // The margin keeps a phase a rounding error short of the
                // dash's end from adding nothing forever.
                if phase < dash - 1e-9 {
                    let e = (s + dash - phase).min(len);
                    self.line(at(s), at(e), width, c);
                    phase += e - s;
                    s = e;
                } else {
                    let e = (s + period - phase).min(len);
                    phase += e - s;
                    s = e;
                }
                if phase >= period - 1e-9 {
                    phase = 0.0;
                }
            }
        }
    }

    /// Fills the even-odd interior of `rings` (pixel coordinates), anti-aliased.
    pub fn fill_polygon(&mut self, rings: &[Vec<[f64; 2]>], c: Rgba) {
        let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for p in rings.iter().flatten() {
            x0 = x0.min(p[0]);
            y0 = y0.min(p[1]);
            x1 = x1.max(p[0]);
            y1 = y1.max(p[1]);
        }
        if x0 > x1 {
            return;
        }
        let wx0 = (x0.floor().max(0.0) as usize).min(self.w);
        let wy0 = (y0.floor().max(0.0) as usize).min(self.h);
        let wx1 = (x1.ceil().max(0.0) as usize).min(self.w);
        let wy1 = (y1.ceil().max(0.0) as usize).min(self.h);
        let (ww, wh) = (wx1 - wx0, wy1 - wy0);
        let cov = coverage_mask(rings, wx0, wy0, ww, wh);
        for j in 0..wh {
            for i in 0..ww {
                let v = cov[j * ww + i];
                if v > 0.0 {
                    self.blend((wx0 + i) as i64, (wy0 + j) as i64, c, v);
                }
            }
        }
    }

    /// Copies `src` with its top-left corner at (x, y) (clipped).
    pub fn blit(&mut self, src: &Canvas, x: usize, y: usize) {
        for j in 0..src.h.min(self.h.saturating_sub(y)) {
            for i in 0..src.w.min(self.w.saturating_sub(x)) {
                self.set(x + i, y + j, src.get(i, j));
            }
        }
    }
}

/// `pts` without the vertices within `tol` of the previous kept one; the
/// last vertex is always kept.
pub(crate) fn decimate(pts: &[[f64; 2]], tol: f64) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = Vec::with_capacity(pts.len().min(4096));
    for (k, &p) in pts.iter().enumerate() {
        let keep = match out.last() {
            None => true,
            Some(q) => k + 1 == pts.len() || (p[0] - q[0]).hypot(p[1] - q[1]) >= tol,
        };
        if keep {
            out.push(p);
        }
    }
    out
}

/// `src` with alpha scaled by `cov` composited over `dst`.
#[inline]
pub(crate) fn over(dst: Rgba, src: Rgba, cov: f32) -> Rgba {
    let sa = src[3] as f32 / 255.0 * cov.clamp(0.0, 1.0);
    if sa <= 0.0 {
        return dst;
    }
    let da = dst[3] as f32 / 255.0;
    let oa = sa + da * (1.0 - sa);
    let mut out = [0u8; 4];
    for k in 0..3 {
        let v = (src[k] as f32 * sa + dst[k] as f32 * da * (1.0 - sa)) / oa;
        out[k] = (v + 0.5).min(255.0) as u8;
    }
    out[3] = (oa * 255.0 + 0.5) as u8;
    out
}

/// Per-pixel coverage in [0, 1] of the even-odd interior of `rings` over the
/// window `[x0, x0+w) × [y0, y0+h)` (row-major, window-local): `SUBROWS`
/// sub-scanlines per row, exact fractional coverage along x. Edges are kept
/// in an active list sorted by their top, so the cost is
/// O((rows + edges) · log + covered span).
pub(crate) fn coverage_mask(
    rings: &[Vec<[f64; 2]>],
    x0: usize,
    y0: usize,
    w: usize,
    h: usize,
) -> Vec<f32> {
    let mut cov = vec![0.0f32; w * h];
    if w == 0 || h == 0 {
        return cov;
    }
    // Edges as (ytop, ybot, x at ytop, dx/dy), window-local.
    let mut edges: Vec<(f64, f64, f64, f64)> = Vec::new();
    for ring in rings {
        let n = ring.len();
        if n < 3 {
            continue;
        }
        for k in 0..n {
            let p = ring[k];
            let q = ring[(k + 1) % n];
            if p == q || p[1] == q[1] {
                continue;
            }
            let (t, b) = if p[1] < q[1] { (p, q) } else { (q, p) };
            let slope = (b[0] - t[0]) / (b[1] - t[1]);
            edges.push((t[1] - y0 as f64, b[1] - y0 as f64, t[0] - x0 as f64, slope));
        }
    }
    edges.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut next = 0;
    let mut active: Vec<usize> = Vec::new();
    let mut xs: Vec<f64> = Vec::new();
    let wgt = 1.0 / SUBROWS as f32;
    for j in 0..h {
        let row = &mut cov[j * w..(j + 1) * w];
        for s in 0..SUBROWS {
            let sy = j as f64 + (s as f64 + 0.5) / SUBROWS as f64;
            while next < edges.len() && edges[next].0 <= sy {
                active.push(next);
                next += 1;
            }
            active.retain(|&e| edges[e].1 > sy);
            xs.clear();
            for &e in &active {
                let (t, _, xt, sl) = edges[e];
                if sy >= t {
                    xs.push(xt + (sy - t) * sl);
                }
            }
            xs.sort_by(|a, b| a.total_cmp(b));
            for pair in xs.chunks_exact(2) {
                let (xa, xb) = (pair[0].max(0.0), pair[1].min(w as f64));
                if xb <= xa {
                    continue;
                }
                let (ia, ib) = (xa.floor() as usize, (xb.floor() as usize).min(w - 1));
                if ia == ib {
                    row[ia] += (xb - xa) as f32 * wgt;
                } else {
                    row[ia] += (ia as f64 + 1.0 - xa) as f32 * wgt;
                    for v in &mut row[ia + 1..ib] {
                        *v += wgt;
                    }
                    row[ib] += (xb - ib as f64) as f32 * wgt;
                }
            }
        }
        for v in row.iter_mut() {
            *v = v.min(1.0);
        }
    }
    cov
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_coverage_is_exact_inside_and_fractional_on_the_edge() {
        let ring = vec![[1.0, 1.0], [3.5, 1.0], [3.5, 3.0], [1.0, 3.0]];
        let cov = coverage_mask(&[ring], 0, 0, 5, 4);
        assert_eq!(cov[5 + 1], 1.0);
        assert_eq!(cov[2 * 5 + 2], 1.0);
        assert!((cov[5 + 3] - 0.5).abs() < 1e-6);
        assert_eq!(cov[0], 0.0);
        assert_eq!(cov[3 * 5 + 4], 0.0);
    }

    #[test]
    fn thick_line_covers_its_core_only() {
        let mut c = Canvas::new(20, 20, [255; 4]);
        c.line([2.0, 10.0], [18.0, 10.0], 2.0, [0, 0, 0, 255]);
        assert_eq!(c.get(10, 9), [0, 0, 0, 255]);
        assert_eq!(c.get(10, 10), [0, 0, 0, 255]);
        assert_eq!(c.get(10, 13), [255; 4]);
    }
}
