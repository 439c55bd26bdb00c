//! The planning target: a north-up grid of cells over the area, each
//! marked while it still needs a swath.

use crate::geom::mask::{components, for_each_span, Components, GridSpec};
use crate::input::depth::DepthModel;
use crate::input::gaps::GapRaster;
use geo::MultiPolygon;

/// Cells still to be swept.
///
/// `need` spans the whole grid (so masks of parts, cells and leftovers
/// line up cell for cell), but a part or a leftover is small against the
/// area: `win` bounds its needed cells, and every scan stays inside it.
#[derive(Clone, Debug)]
pub struct Target {
    pub grid: GridSpec,
    /// Read through [`Target::need`]; cells leave only through the methods,
    /// which keep `win` round them.
    need: Vec<bool>,
    win: Window,
}

/// Rows `r0..r1` and columns `c0..c1` holding every needed cell (a
/// superset: cells only ever leave a target).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Window {
    r0: usize,
    r1: usize,
    c0: usize,
    c1: usize,
}

impl Window {
    const EMPTY: Window = Window {
        r0: 0,
        r1: 0,
        c0: 0,
        c1: 0,
    };
}

impl Target {
    /// A target of the cells set in `need` (one per cell of `grid`).
    pub fn new(grid: GridSpec, need: Vec<bool>) -> Target {
        let mut t = Target {
            win: Window {
                r0: 0,
                r1: grid.height,
                c0: 0,
                c1: grid.width,
            },
            grid,
            need,
        };
        t.tighten();
        t
    }

    /// Whether each cell of `grid` still needs a swath (row by row).
    pub fn need(&self) -> &[bool] {
        &self.need
    }

    /// Shrinks the window to the needed cells.
    fn tighten(&mut self) {
        let w = self.grid.width;
        let Window { r0, r1, c0, c1 } = self.win;
        let (mut a, mut b, mut ca, mut cb) = (usize::MAX, 0, usize::MAX, 0);
        for r in r0..r1 {
            let row = &self.need[r * w + c0..r * w + c1];
            if let Some(first) = row.iter().position(|&n| n) {
                let last = row.iter().rposition(|&n| n).unwrap_or(first);
                a = a.min(r);
                b = r + 1;
                ca = ca.min(c0 + first);
                cb = cb.max(c0 + last + 1);
            }
        }
        self.win = if a == usize::MAX {
            Window::EMPTY
        } else {
            Window {
                r0: a,
                r1: b,
                c0: ca,
                c1: cb,
            }
        };
    }

    /// `(row, col)` of every needed cell, row by row.
    pub fn cells(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        let Window { r0, r1, c0, c1 } = self.win;
        let w = self.grid.width;
        (r0..r1).flat_map(move |r| {
            (c0..c1)
                .filter(move |&c| self.need[r * w + c])
                .map(move |c| (r, c))
        })
    }

    /// Takes the cells marked in `covered` (a mask on the same grid) out.
    pub(super) fn remove(&mut self, covered: &[bool]) {
        let Window { r0, r1, c0, c1 } = self.win;
        let w = self.grid.width;
        for r in r0..r1 {
            let (a, b) = (r * w + c0, r * w + c1);
            for (n, c) in self.need[a..b].iter_mut().zip(&covered[a..b]) {
                *n &= !*c;
            }
        }
        self.tighten();
    }

    /// The connected components of the needed cells (runs in grid rows and
    /// columns).
    fn components(&self) -> Components {
        let Window { r0, r1, c0, c1 } = self.win;
        let (w, ww) = (self.grid.width, c1 - c0);
        if ww == 0 {
            return Components::default();
        }
        let mut comp = components(ww, r1 - r0, |i| self.need[(r0 + i / ww) * w + c0 + i % ww]);
        for run in &mut comp.runs {
            run.0 += r0;
            run.1 += c0;
            run.2 += c0;
        }
        comp
    }

    /// The valid cells (inside the area, on charted seabed) of a grid of
    /// `cell_m` over the area.
    pub fn over_area(depth: &DepthModel, area: &MultiPolygon<f64>, cell_m: f64) -> Target {
        use geo::BoundingRect;
        let Some(r) = area.bounding_rect() else {
            let grid = GridSpec {
                x0: 0.0,
                y0: 0.0,
                cell_m,
                width: 0,
                height: 0,
            };
            return Target::new(grid, Vec::new());
        };
        // Cell edges on multiples of the cell size (local metres), not on
        // the area's corner: moving the ROI by millimetres then changes only
        // the cells its boundary passes over, not every cell of the grid.
        let (west, north) = (
            (r.min().x / cell_m).floor() * cell_m,
            (r.max().y / cell_m).ceil() * cell_m,
        );
        let grid = GridSpec {
            x0: west + 0.5 * cell_m,
            y0: north - 0.5 * cell_m,
            cell_m,
            width: ((r.max().x - west) / cell_m).ceil().max(1.0) as usize,
            height: ((north - r.min().y) / cell_m).ceil().max(1.0) as usize,
        };
        let mut need = vec![false; grid.width * grid.height];
        for_each_span(area, &grid, |row, a, b| {
            for c in a..b {
                let p = grid.centre(c, row);
                need[row * grid.width + c] = depth.sample(p[0], p[1]).is_some();
            }
        });
        Target::new(grid, need)
    }

    pub fn count(&self) -> u64 {
        self.cells().count() as u64
    }

    /// Target cells not marked in `covered` (a mask on the same grid).
    pub(super) fn uncovered(&self, covered: &[bool]) -> u64 {
        let w = self.grid.width;
        self.cells().filter(|&(r, c)| !covered[r * w + c]).count() as u64
    }

    /// Keeps only the cells that hold at least one gap of `gaps`.
    pub fn restrict_to(&mut self, gaps: &GapRaster) {
        let mut keep = vec![false; self.need.len()];
        for row in 0..gaps.grid.height {
            for col in 0..gaps.grid.width {
                if gaps.gap[row * gaps.grid.width + col] {
                    let p = gaps.grid.centre(col, row);
                    if let Some((c, r)) = self.grid.cell_of(p[0], p[1]) {
                        keep[r * self.grid.width + c] = true;
                    }
                }
            }
        }
        for (n, k) in self.need.iter_mut().zip(keep) {
            *n &= k;
        }
        self.tighten();
    }

    /// Drops components of fewer than `min_cells` cells.
    pub(super) fn drop_specks(&mut self, min_cells: u64) {
        let comp = self.components();
        for &(row, a, b, l) in &comp.runs {
            if comp.sizes[l as usize] < min_cells {
                for c in a..b {
                    self.need[row * self.grid.width + c] = false;
                }
            }
        }
        self.tighten();
    }

    /// The connected components as targets of their own, the largest
    /// first, at most `max` of them.
    pub(super) fn split(&self, max: usize) -> Vec<Target> {
        let w = self.grid.width;
        let comp = self.components();
        let mut order: Vec<usize> = (0..comp.sizes.len()).collect();
        order.sort_by_key(|&l| (std::cmp::Reverse(comp.sizes[l]), l));
        order.truncate(max);
        let mut slot = vec![usize::MAX; comp.sizes.len()];
        for (k, &l) in order.iter().enumerate() {
            slot[l] = k;
        }
        let mut out: Vec<Target> = order
            .iter()
            .map(|_| Target {
                grid: self.grid,
                need: vec![false; self.need.len()],
                win: self.win,
            })
            .collect();
        for &(row, a, b, l) in &comp.runs {
            if let Some(t) = out.get_mut(slot[l as usize]) {
                t.need[row * w + a..row * w + b].fill(true);
            }
        }
        for t in &mut out {
            t.tighten();
        }
        out
    }

    /// A point to label the target at: the centre of its cell nearest the
    /// mean of its cells (so it lies on the target even when the target is
    /// not convex); `None` when the target is empty.
    pub fn label_point(&self) -> Option<[f64; 2]> {
        let g = &self.grid;
        let cells = || self.cells().map(|(r, c)| g.centre(c, r));
        let (mut sx, mut sy, mut n) = (0.0, 0.0, 0.0);
        for p in cells() {
            sx += p[0];
            sy += p[1];
            n += 1.0;
        }
        let m = [sx / n, sy / n];
        cells().min_by(|a, b| {
            let d = |p: &[f64; 2]| (p[0] - m[0]).hypot(p[1] - m[1]);
            d(a).total_cmp(&d(b))
        })
    }

    /// Principal axis of the target cells, degrees from grid north in
    /// [0, 180).
    pub fn axis_deg(&self) -> f64 {
        let g = &self.grid;
        let (mut sx, mut sy, mut n) = (0.0, 0.0, 0.0);
        let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
        for (r, c) in self.cells() {
            let p = g.centre(c, r);
            sx += p[0];
            sy += p[1];
            sxx += p[0] * p[0];
            sxy += p[0] * p[1];
            syy += p[1] * p[1];
            n += 1.0;
        }
        if n < 2.0 {
            return 0.0;
        }
        let (mx, my) = (sx / n, sy / n);
        let (cxx, cxy, cyy) = (sxx / n - mx * mx, sxy / n - mx * my, syy / n - my * my);
        let phi = 0.5 * (2.0 * cxy).atan2(cxx - cyy);
        let h = phi.cos().atan2(phi.sin()).to_degrees().rem_euclid(180.0);
        if h >= 180.0 - 1e-9 {
            0.0
        } else {
            h
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cells seen through the window are the needed cells of the whole
    /// grid, after every operation that takes cells out.
    #[test]
    fn the_window_holds_every_needed_cell() {
        let grid = GridSpec {
            x0: 0.5,
            y0: 59.5,
            cell_m: 1.0,
            width: 80,
            height: 60,
        };
        // Blobs and specks from a fixed hash.
        let need: Vec<bool> = (0..grid.width * grid.height)
            .map(|i| {
                let (r, c) = (i / grid.width, i % grid.width);
                let blob = (r as i64 - 20).pow(2) + (c as i64 - 30).pow(2) < 90
                    || (r as i64 - 45).pow(2) + (c as i64 - 65).pow(2) < 40;
                blob || (i.wrapping_mul(2654435761) >> 7) % 97 == 0
            })
            .collect();
        let all = |t: &Target| -> Vec<(usize, usize)> {
            (0..t.need.len())
                .filter(|&i| t.need[i])
                .map(|i| (i / t.grid.width, i % t.grid.width))
                .collect()
        };
        let mut t = Target::new(grid, need);
        assert_eq!(t.cells().collect::<Vec<_>>(), all(&t));
        // Take the left half out: the window shrinks, no cell is lost.
        let left: Vec<bool> = (0..t.need.len()).map(|i| i % grid.width < 40).collect();
        t.remove(&left);
        assert!(t.win.c0 >= 40);
        assert_eq!(t.cells().collect::<Vec<_>>(), all(&t));
        let mut specks = t.clone();
        specks.drop_specks(4);
        assert_eq!(specks.cells().collect::<Vec<_>>(), all(&specks));
        assert!(specks.count() < t.count());
        let pieces = t.split(100);
        assert!(pieces.len() > 1);
        let mut union: Vec<(usize, usize)> = pieces.iter().flat_map(all).collect();
        union.sort();
        assert_eq!(union, all(&t));
        for p in &pieces {
            assert_eq!(p.cells().collect::<Vec<_>>(), all(p));
        }
        // Nothing left: an empty window.
        t.remove(&vec![true; t.need.len()]);
        assert_eq!(t.count(), 0);
        assert_eq!(t.cells().count(), 0);
        assert!(t.split(10).is_empty());
    }
}
