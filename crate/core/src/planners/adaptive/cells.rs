//! Area decomposition: the target split into cells whose isobaths run one
//! way, so that each cell can be swept along its own depth contours.
//!
//! Method. The target grid is tiled in square *blocks* of one footprint
//! width `W`. Each block carries the structure tensor of the depth
//! gradient over its target cells (`Σ g gᵀ`), smoothed over its 3 × 3
//! neighbourhood. Its isobath direction (`½·atan2(2·Jxy, Jxx − Jyy)` + 90°)
//! is binned into [`BINS`] sectors of 180°/[`BINS`]; blocks whose gradient
//! has no clear direction (coherence below [`MIN_COHERENCE`]) or hardly any
//! slope (below [`FLAT_SLOPE`]) take the bin most of their neighbours have,
//! so a flat channel floor joins the banks that bound it. Cells are the
//! 4-connected components of blocks of one bin; a cell smaller than
//! [`MIN_CELL_FOOTPRINTS`]·W² merges into the neighbour it shares the
//! longest boundary with, smallest first, and at most [`MAX_CELLS`] are
//! kept. A channel that bends gives one cell per reach, an island gives
//! sectors around it; a featureless or uniformly sloping area is one cell.
//!
//! Each cell reports its own isobath (the tensor summed over the cell) and
//! its main axis (principal axis of its cells), the heading candidates of
//! its sweep.

use super::Target;
use crate::geom::mask::GridSpec;
use crate::input::depth::DepthModel;
use std::f64::consts::PI;

/// Isobath sectors over 180°.
pub const BINS: usize = 6;
/// Below this coherence of the smoothed tensor a block's isobath direction
/// is taken from its neighbours.
pub const MIN_COHERENCE: f64 = 0.3;
/// Below this mean slope (rise over run) a block counts as flat.
pub const FLAT_SLOPE: f64 = 0.01;
/// Smallest cell, in squared footprint widths.
pub const MIN_CELL_FOOTPRINTS: f64 = 4.0;
/// Most cells kept (the smallest merge first).
pub const MAX_CELLS: usize = 40;

/// One cell of the decomposition.
#[derive(Clone, Debug)]
pub struct Cell {
    /// The target restricted to the cell.
    pub target: Target,
    /// Direction of the cell's dominant isobath, degrees from grid north in
    /// [0, 180), when its gradient has one.
    pub isobath_deg: Option<f64>,
    /// Principal axis of the cell's target cells, degrees in [0, 180).
    pub axis_deg: f64,
    /// Target cells in the cell.
    pub cells: u64,
}

/// Structure tensor `(Jxx, Jxy, Jyy)` and the number of samples.
#[derive(Clone, Copy, Debug, Default)]
struct Tensor {
    xx: f64,
    xy: f64,
    yy: f64,
    n: f64,
}

impl Tensor {
    fn add(&mut self, o: &Tensor) {
        self.xx += o.xx;
        self.xy += o.xy;
        self.yy += o.yy;
        self.n += o.n;
    }
    /// Isobath heading in [0, 180) and coherence, `None` without slope.
    fn isobath(&self) -> Option<(f64, f64)> {
        let tr = self.xx + self.yy;
        if self.n == 0.0 || tr / self.n < FLAT_SLOPE * FLAT_SLOPE {
            return None;
        }
        let coherence = ((self.xx - self.yy).powi(2) + 4.0 * self.xy * self.xy).sqrt() / tr;
        let phi = 0.5 * (2.0 * self.xy).atan2(self.xx - self.yy);
        let iso = phi + PI / 2.0;
        let h = iso.cos().atan2(iso.sin()).to_degrees().rem_euclid(180.0);
        Some((if h >= 180.0 - 1e-9 { 0.0 } else { h }, coherence))
    }
}

/// Splits `target` into cells of one isobath direction each (see the
/// module documentation); `w` is the footprint width.
pub fn decompose(depth: &DepthModel, target: &Target, w: f64) -> Vec<Cell> {
    let g = &target.grid;
    let c = g.cell_m;
    let bs = ((w / c).round() as usize).max(1);
    let (bw, bh) = (g.width.div_ceil(bs), g.height.div_ceil(bs));
    let nb = bw * bh;
    let block = |col: usize, row: usize| (row / bs) * bw + col / bs;
    // Gradient tensor and target cells per block.
    let h = c.max(depth.dx);
    let mut tens = vec![Tensor::default(); nb];
    let mut count = vec![0u64; nb];
    for row in 0..g.height {
        for col in 0..g.width {
            if !target.need()[row * g.width + col] {
                continue;
            }
            let b = block(col, row);
            count[b] += 1;
            let p = g.centre(col, row);
            let s = |dx: f64, dy: f64| depth.sample(p[0] + dx, p[1] + dy);
            if let (Some(a), Some(bb), Some(cc), Some(d)) =
                (s(h, 0.0), s(-h, 0.0), s(0.0, h), s(0.0, -h))
            {
                let (gx, gy) = ((a - bb) / (2.0 * h), (cc - d) / (2.0 * h));
                let t = &mut tens[b];
                t.xx += gx * gx;
                t.xy += gx * gy;
                t.yy += gy * gy;
                t.n += 1.0;
            }
        }
    }
    // Bin per block from the 3 × 3 smoothed tensor; NONE where undecided.
    const NONE: usize = usize::MAX;
    let mut bin = vec![NONE; nb];
    for by in 0..bh {
        for bx in 0..bw {
            let b = by * bw + bx;
            if count[b] == 0 {
                continue;
            }
            let mut t = Tensor::default();
            for dy in -1i64..=1 {
                for dx in -1i64..=1 {
                    let (x, y) = (bx as i64 + dx, by as i64 + dy);
                    if x >= 0 && y >= 0 && (x as usize) < bw && (y as usize) < bh {
                        t.add(&tens[y as usize * bw + x as usize]);
                    }
                }
            }
            if let Some((hd, coh)) = t.isobath() {
                if coh >= MIN_COHERENCE {
                    let sector = 180.0 / BINS as f64;
                    bin[b] = ((hd + sector / 2.0) / sector).floor() as usize % BINS;
                }
            }
        }
    }
    let neighbours = |b: usize| {
        let (bx, by) = (b % bw, b / bw);
        let mut v = Vec::with_capacity(4);
        if bx > 0 {
            v.push(b - 1);
        }
        if bx + 1 < bw {
            v.push(b + 1);
        }
        if by > 0 {
            v.push(b - bw);
        }
        if by + 1 < bh {
            v.push(b + bw);
        }
        v
    };
    // Undecided blocks take their neighbours' majority bin, in waves.
    loop {
        let mut changed = Vec::new();
        for b in 0..nb {
            if count[b] == 0 || bin[b] != NONE {
                continue;
            }
            let mut votes = [0usize; BINS];
            for n in neighbours(b) {
                if count[n] > 0 && bin[n] != NONE {
                    votes[bin[n]] += 1;
                }
            }
            let (best, &v) = votes
                .iter()
                .enumerate()
                .max_by_key(|&(i, v)| (*v, usize::MAX - i))
                .expect("bins");
            if v > 0 {
                changed.push((b, best));
            }
        }
        if changed.is_empty() {
            break;
        }
        for (b, v) in changed {
            bin[b] = v;
        }
    }
    for b in 0..nb {
        if count[b] > 0 && bin[b] == NONE {
            bin[b] = 0; // no slope anywhere: one cell
        }
    }
    // Components of blocks of one bin.
    let mut label = vec![usize::MAX; nb];
    let mut sizes: Vec<u64> = Vec::new();
    for s in 0..nb {
        if count[s] == 0 || label[s] != usize::MAX {
            continue;
        }
        let id = sizes.len();
        sizes.push(0);
        let mut stack = vec![s];
        label[s] = id;
        while let Some(b) = stack.pop() {
            sizes[id] += count[b];
            for n in neighbours(b) {
                if count[n] > 0 && label[n] == usize::MAX && bin[n] == bin[s] {
                    label[n] = id;
                    stack.push(n);
                }
            }
        }
    }
    // Merge small cells into the neighbour with the longest shared edge.
    let min_cells = (MIN_CELL_FOOTPRINTS * w * w / (c * c)).ceil() as u64;
    loop {
        let alive: Vec<usize> = (0..sizes.len()).filter(|&i| sizes[i] > 0).collect();
        let Some(&small) = alive
            .iter()
            .filter(|&&i| sizes[i] < min_cells || alive.len() > MAX_CELLS)
            .min_by_key(|&&i| (sizes[i], i))
        else {
            break;
        };
        if alive.len() <= 1 {
            break;
        }
        let mut shared: Vec<(usize, u64)> = Vec::new();
        for b in 0..nb {
            if label[b] != small {
                continue;
            }
            for n in neighbours(b) {
                let l = label[n];
                if count[n] > 0 && l != small {
                    match shared.iter_mut().find(|e| e.0 == l) {
                        Some(e) => e.1 += 1,
                        None => shared.push((l, 1)),
                    }
                }
            }
        }
        // An isolated small cell (water cut off by land) stays on its own.
        let Some(&(into, _)) = shared.iter().max_by_key(|&&(l, k)| (k, usize::MAX - l)) else {
            if alive.len() <= MAX_CELLS {
                // Mark it final by letting it pass the size test.
                sizes[small] = sizes[small].max(min_cells);
                continue;
            }
            break;
        };
        for l in label.iter_mut() {
            if *l == small {
                *l = into;
            }
        }
        sizes[into] += sizes[small];
        sizes[small] = 0;
    }
    // The cells, largest first.
    let mut ids: Vec<usize> = (0..sizes.len()).filter(|&i| sizes[i] > 0).collect();
    ids.sort_by_key(|&i| (std::cmp::Reverse(sizes[i]), i));
    ids.into_iter()
        .map(|id| {
            let mut need = vec![false; target.need().len()];
            let mut n = 0u64;
            for row in 0..g.height {
                for col in 0..g.width {
                    let i = row * g.width + col;
                    if target.need()[i] && label[block(col, row)] == id {
                        need[i] = true;
                        n += 1;
                    }
                }
            }
            let mut t = Tensor::default();
            for b in 0..nb {
                if label[b] == id {
                    t.add(&tens[b]);
                }
            }
            let target = Target::new(*g, need);
            Cell {
                axis_deg: target.axis_deg(),
                target,
                isobath_deg: t
                    .isobath()
                    .filter(|&(_, coh)| coh >= MIN_COHERENCE)
                    .map(|(h, _)| h),
                cells: n,
            }
        })
        .collect()
}

/// The lines between cells: the edges between neighbouring grid cells
/// labelled differently in `label` (`usize::MAX` = in no cell), as
/// segments in local coordinates, collinear edges merged.
pub fn dividers(grid: &GridSpec, label: &[usize]) -> Vec<[[f64; 2]; 2]> {
    let (w, h, c) = (grid.width, grid.height, grid.cell_m);
    let split = |a: usize, b: usize| {
        label[a] != label[b] && label[a] != usize::MAX && label[b] != usize::MAX
    };
    let x = |col: usize| grid.x0 - 0.5 * c + col as f64 * c; // west edge of col
    let y = |row: usize| grid.y0 + 0.5 * c - row as f64 * c; // north edge of row
    let mut out = Vec::new();
    // Horizontal edges: between row r−1 and r, runs along the columns.
    for r in 1..h {
        let mut start = None;
        for col in 0..=w {
            let on = col < w && split((r - 1) * w + col, r * w + col);
            match (on, start) {
                (true, None) => start = Some(col),
                (false, Some(s)) => {
                    out.push([[x(s), y(r)], [x(col), y(r)]]);
                    start = None;
                }
                _ => {}
            }
        }
    }
    // Vertical edges: between column k−1 and k, runs along the rows.
    for k in 1..w {
        let mut start = None;
        for r in 0..=h {
            let on = r < h && split(r * w + k - 1, r * w + k);
            match (on, start) {
                (true, None) => start = Some(r),
                (false, Some(s)) => {
                    out.push([[x(k), y(s)], [x(k), y(r)]]);
                    start = None;
                }
                _ => {}
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::{full_area, model};

    #[test]
    fn a_uniform_slope_is_one_cell_along_its_isobaths() {
        // Depth grows eastwards: isobaths run north–south (heading 0).
        let d = model(400, 400, 1.0, |x, _| (10.0 + x * 0.05) as f32);
        let t = Target::over_area(&d, &full_area(&d), 3.2);
        let cells = decompose(&d, &t, 64.0);
        assert_eq!(cells.len(), 1);
        let iso = cells[0].isobath_deg.expect("an isobath");
        assert!(iso.min(180.0 - iso) < 1.0, "isobath {iso}");
        assert_eq!(cells[0].cells, t.count());
    }

    #[test]
    fn a_bend_gives_one_cell_per_reach() {
        // Two reaches: the western half slopes north–south (isobaths
        // east–west), the eastern half east–west (isobaths north–south).
        let d = model(600, 400, 1.0, |x, y| {
            (if x < 300.0 {
                10.0 + (200.0 - (y - 200.0).abs()) * 0.1
            } else {
                10.0 + (150.0 - (x - 450.0).abs()) * 0.1
            }) as f32
        });
        let t = Target::over_area(&d, &full_area(&d), 3.2);
        let cells = decompose(&d, &t, 25.6);
        assert!(cells.len() >= 2, "{} cells", cells.len());
        let heads: Vec<f64> = cells.iter().filter_map(|c| c.isobath_deg).collect();
        assert!(heads.iter().any(|h| (h - 90.0).abs() < 10.0), "{heads:?}");
        assert!(heads.iter().any(|h| h.min(180.0 - h) < 10.0), "{heads:?}");
        let total: u64 = cells.iter().map(|c| c.cells).sum();
        assert_eq!(total, t.count(), "every target cell in exactly one cell");
    }

    #[test]
    fn dividers_run_between_cells_only() {
        // 4 × 3 grid of 1 m cells at x ∈ [0, 4], y ∈ [0, 3]: columns 0–1
        // cell 0, columns 2–3 cell 1, the bottom-right cell in none.
        let g = GridSpec {
            x0: 0.5,
            y0: 2.5,
            cell_m: 1.0,
            width: 4,
            height: 3,
        };
        let n = usize::MAX;
        #[rustfmt::skip]
        let label = vec![
            0, 0, 1, 1,
            0, 0, 1, 1,
            0, 0, 1, n,
        ];
        let d = dividers(&g, &label);
        assert_eq!(
            d,
            vec![[[2.0, 3.0], [2.0, 0.0]]],
            "one merged line at x = 2"
        );
        let none = dividers(&g, &[0; 12]);
        assert!(none.is_empty());
    }
}
