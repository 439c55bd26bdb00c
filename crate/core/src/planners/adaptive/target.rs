//! The planning target: a north-up grid of cells over the area, each
//! marked while it still needs a swath.

use crate::geom::mask::{components, for_each_span, GridSpec};
use crate::input::depth::DepthModel;
use crate::input::gaps::GapRaster;
use geo::MultiPolygon;

/// Cells still to be swept.
#[derive(Clone, Debug)]
pub struct Target {
    pub grid: GridSpec,
    pub need: Vec<bool>,
}

impl Target {
    /// The valid cells (inside the area, on charted seabed) of a grid of
    /// `cell_m` over the area.
    pub fn over_area(depth: &DepthModel, area: &MultiPolygon<f64>, cell_m: f64) -> Target {
        use geo::BoundingRect;
        let Some(r) = area.bounding_rect() else {
            return Target {
                grid: GridSpec {
                    x0: 0.0,
                    y0: 0.0,
                    cell_m,
                    width: 0,
                    height: 0,
                },
                need: Vec::new(),
            };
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
        Target { grid, need }
    }

    pub fn count(&self) -> u64 {
        self.need.iter().filter(|&&n| n).count() as u64
    }

    /// Target cells not marked in `covered` (a mask on the same grid).
    pub(super) fn uncovered(&self, covered: &[bool]) -> u64 {
        self.need
            .iter()
            .zip(covered)
            .filter(|(n, c)| **n && !**c)
            .count() as u64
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
    }

    /// Drops components of fewer than `min_cells` cells.
    pub(super) fn drop_specks(&mut self, min_cells: u64) {
        let comp = components(self.grid.width, self.grid.height, |i| self.need[i]);
        for &(row, a, b, l) in &comp.runs {
            if comp.sizes[l as usize] < min_cells {
                for c in a..b {
                    self.need[row * self.grid.width + c] = false;
                }
            }
        }
    }

    /// The connected components as targets of their own, the largest
    /// first, at most `max` of them.
    pub(super) fn split(&self, max: usize) -> Vec<Target> {
        let w = self.grid.width;
        let comp = components(w, self.grid.height, |i| self.need[i]);
        let mut order: Vec<usize> = (0..comp.sizes.len()).collect();
        order.sort_by_key(|&l| (std::cmp::Reverse(comp.sizes[l]), l));
        order.truncate(max);
        let mut out: Vec<Target> = order
            .iter()
            .map(|_| Target {
                grid: self.grid,
                need: vec![false; self.need.len()],
            })
            .collect();
        for &(row, a, b, l) in &comp.runs {
            if let Some(k) = order.iter().position(|&o| o == l as usize) {
                for c in a..b {
                    out[k].need[row * w + c] = true;
                }
            }
        }
        out
    }

    /// A point to label the target at: the centre of its cell nearest the
    /// mean of its cells (so it lies on the target even when the target is
    /// not convex); `None` when the target is empty.
    pub fn label_point(&self) -> Option<[f64; 2]> {
        let g = &self.grid;
        let cells = || {
            (0..g.height).flat_map(move |r| {
                (0..g.width)
                    .filter(move |&c| self.need[r * g.width + c])
                    .map(move |c| g.centre(c, r))
            })
        };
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
        for r in 0..g.height {
            for c in 0..g.width {
                if self.need[r * g.width + c] {
                    let p = g.centre(c, r);
                    sx += p[0];
                    sy += p[1];
                    sxx += p[0] * p[0];
                    sxy += p[0] * p[1];
                    syy += p[1] * p[1];
                    n += 1.0;
                }
            }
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
