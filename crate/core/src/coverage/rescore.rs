//! Swath coverage of a changed track (the thinned autopilot mission) from
//! a full evaluation of the original, computed only where the two depart.
//!
//! Both tracks have the same legs in the same order with the same ends and
//! settings; only some legs' vertices differ. A leg whose vertices are the
//! same has the same fans in both (its fan positions depend only on its own
//! geometry, its headings are clamped to it), so its footprint is the same.
//! Hence:
//!
//! - a cell the original covered can be *lost* only inside the footprint of
//!   an original changed leg, which lies within the leg's reach
//!   ([`Coverage::reach_m`]) of its polyline: the **windows** are the tiles
//!   of the grid within the largest reach (plus a margin) of the changed
//!   legs as they were;
//! - a cell can be *gained* only by a changed leg's new footprint.
//!
//! The changed legs' fans are cast in full, the other legs' only where
//! their footprint (or the quad joining it to the next fan) can reach a
//! window; the footprints are filled as a union (swath coverage counts
//! cells with ≥ 1 pass, so no pass counting is needed) into a bitset, in
//! strips of up to `UNION_STRIP_FANS` fans (longer than the evaluation's:
//! with no pass gap to keep, a strip need only be the union of its
//! quads, which every strip is). Lost cells are counted in the windows,
//! gained cells wherever the new footprints swept, a run of the base's
//! run-length encoded passes and a word of the bitsets at a time; the
//! coverage is the original's covered cells minus lost plus gained. The
//! valid cells are the full evaluation's. The result is the one a full
//! evaluation of the changed track gives, up to how the fans are grouped
//! for filling (the same quads, the same cells either way) and rounding
//! in the fan positions of legs after a shortened one on the same run
//! (below a nanometre). With a tracking error the offsets depend on the
//! whole track's length before each fan, so nothing is local: then every
//! fan is cast and every cell compared (still without the valid cells, the
//! soundings and the pass count).

use super::swath::{swath_union_parallel, FanCast};
use super::track::{Track, TrackError};
use super::{check_config, Coverage, CoverageConfig, CoverageError, Stage};
use crate::geom::mask::GridSpec;
use crate::input::depth::DepthModel;
use crate::route::legs::Leg;
use crate::seabed::Caster;

/// Side of a window tile, cells.
const TILE: usize = 64;

/// What [`rescore_changed`] found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rescore {
    /// Swath coverage of the changed track, % of valid cells.
    pub coverage_pct: f64,
    /// Cells the original covered and the changed track does not.
    pub cells_lost: u64,
    /// Cells the changed track covers and the original did not.
    pub cells_gained: u64,
    /// Cells in the windows (all cells when not windowed).
    pub window_cells: u64,
    /// Fans cast (the full evaluation casts `Coverage::stats.swath_fans`).
    pub fans: u64,
    /// False when every fan was cast and every cell compared (tracking
    /// error, or legs that do not pair with the original's).
    pub windowed: bool,
}

/// Swath coverage of `legs`, a variant of `base_legs` (evaluated as `base`
/// with the same `cfg`), from `base` and the fans where they differ. See
/// the module documentation for the method.
pub fn rescore_changed(
    depth: &DepthModel,
    base: &Coverage,
    base_legs: &[Leg],
    legs: &[Leg],
    cfg: &CoverageConfig,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<Rescore, CoverageError> {
    check_config(cfg)?;
    let grid = &base.grid;
    let ds_max = cfg.resolution_m / 2.0;
    let windowed = cfg.track_error_m == 0.0 && pairs(base, base_legs, legs);
    let changed: Vec<bool> = legs
        .iter()
        .enumerate()
        .map(|(i, l)| !windowed || l.logging && l.points_proj != base_legs[i].points_proj)
        .collect();
    let covered_base = base.passes.count_at_least(1);
    let valid_cells = base.stats.valid_cells;
    if windowed && !changed.iter().any(|&c| c) {
        return Ok(Rescore {
            coverage_pct: pct(covered_base, valid_cells),
            cells_lost: 0,
            cells_gained: 0,
            window_cells: 0,
            fans: 0,
            windowed,
        });
    }
    let mut tiles = Tiles::new(grid);
    // Largest reach of any leg plus a margin for rounding: every footprint
    // of the original lies within it of its leg.
    let reach = base.reach_m.iter().fold(0.0f64, |a, &b| a.max(b)) + 3.0 * grid.cell_m;
    if windowed {
        for (l, _) in base_legs.iter().zip(&changed).filter(|(_, &c)| c) {
            let pts: Vec<[f64; 2]> = l
                .points_proj
                .iter()
                .map(|p| depth.to_local(p[0], p[1]))
                .collect();
            tiles.mark_tube(grid, &pts, reach);
        }
    } else {
        tiles.marked.fill(true);
    }
    let dist = tiles.distances();

    let track = Track::build(depth, legs)?;
    let caster = Caster::new(depth, cfg.draft_m, cfg.tide_m, cfg.resolution_m);
    let terr = TrackError::new(&track, cfg)?;
    let mut stage = Stage {
        progress,
        from: 0.0,
        span: 0.8,
        last: -1.0,
    };
    // A fan of an unchanged leg matters when its footprint, or the quad to
    // its neighbour (≤ ds_max away), can reach a window.
    let near = reach + ds_max;
    let want = |leg: usize, p: [f64; 2]| {
        changed[leg] || {
            let d = dist[tiles.of(grid, p)];
            (d.saturating_sub(1) as f64) * tiles.side_m <= near
        }
    };
    stage.report(0.0)?;
    let fc = FanCast {
        track: &track,
        legs,
        caster: &caster,
        terr: &terr,
        ds_max,
    };
    let (swept, cast, _) = swath_union_parallel(grid, &fc, &want)?;
    stage.report(0.8)?;
    stage.next(0.2);

    // The base passes are run-length encoded and the swept cells a bitset:
    // both are counted a run and a word at a time. A cell is lost where
    // the base has passes (only valid cells do) in a window and nothing
    // swept it, gained where the base has none and a footprint swept a
    // valid cell.
    let w = grid.width;
    let (mut lost, mut gained, mut window_cells) = (0u64, 0u64, 0u64);
    for tr in 0..tiles.rows {
        let windows = tiles.row_windows(grid, tr);
        let rows = tr * TILE..((tr + 1) * TILE).min(grid.height);
        window_cells += (windows.iter().map(|c| c.len()).sum::<usize>() * rows.len()) as u64;
        for r in rows {
            let at = r * w;
            let mut k = 0;
            for (cols, v) in base.passes.runs(r) {
                if v == 0 {
                    gained += swept.count_range(at + cols.start, at + cols.end, Some(&base.valid));
                    continue;
                }
                while k < windows.len() && windows[k].end <= cols.start {
                    k += 1;
                }
                for win in windows[k..].iter().take_while(|c| c.start < cols.end) {
                    let (a, b) = (cols.start.max(win.start), cols.end.min(win.end));
                    lost += (b - a) as u64 - swept.count_range(at + a, at + b, None);
                }
            }
        }
    }
    stage.report(1.0)?;
    Ok(Rescore {
        coverage_pct: pct(covered_base - lost + gained, valid_cells),
        cells_lost: lost,
        cells_gained: gained,
        window_cells,
        fans: cast,
        windowed,
    })
}

fn pct(n: u64, valid: u64) -> f64 {
    100.0 * n as f64 / valid as f64
}

/// Do `legs` pair one to one with `base_legs` (same count, same ends, same
/// settings; only the vertices between may differ) and was `base`
/// evaluated over them?
fn pairs(base: &Coverage, base_legs: &[Leg], legs: &[Leg]) -> bool {
    base_legs.len() == legs.len()
        && base.reach_m.len() == legs.len()
        && legs.iter().zip(base_legs).all(|(a, b)| {
            a.logging == b.logging
                && a.aperture_deg == b.aperture_deg
                && a.points_proj.first() == b.points_proj.first()
                && a.points_proj.last() == b.points_proj.last()
        })
}

/// A coarse mask over the coverage grid: tiles of `TILE` × `TILE` cells.
struct Tiles {
    cols: usize,
    rows: usize,
    side_m: f64,
    marked: Vec<bool>,
}

impl Tiles {
    fn new(grid: &GridSpec) -> Tiles {
        let (cols, rows) = (grid.width.div_ceil(TILE), grid.height.div_ceil(TILE));
        Tiles {
            cols,
            rows,
            side_m: TILE as f64 * grid.cell_m,
            marked: vec![false; cols * rows],
        }
    }

    /// The cell (column, row) nearest to a local point, clamped to the
    /// grid (a point outside is no nearer to any tile than its clamp).
    fn cell(grid: &GridSpec, p: [f64; 2]) -> (usize, usize) {
        let c = ((p[0] - grid.x0) / grid.cell_m + 0.5).floor();
        let r = ((grid.y0 - p[1]) / grid.cell_m + 0.5).floor();
        let clamp = |v: f64, n: usize| {
            if v.is_nan() {
                0
            } else {
                v.clamp(0.0, (n - 1) as f64) as usize
            }
        };
        (clamp(c, grid.width), clamp(r, grid.height))
    }

    fn of(&self, grid: &GridSpec, p: [f64; 2]) -> usize {
        let (c, r) = Self::cell(grid, p);
        (r / TILE) * self.cols + c / TILE
    }

    /// Marks every tile with a point within `r` of the polyline `pts`:
    /// samples at most a tile apart, each marking the square of half-side
    /// `r` + half a tile around it.
    fn mark_tube(&mut self, grid: &GridSpec, pts: &[[f64; 2]], r: f64) {
        let h = r + 0.5 * self.side_m;
        let mut mark = |q: [f64; 2]| {
            let (c0, r0) = Self::cell(grid, [q[0] - h, q[1] + h]);
            let (c1, r1) = Self::cell(grid, [q[0] + h, q[1] - h]);
            for tr in r0 / TILE..=r1 / TILE {
                for tc in c0 / TILE..=c1 / TILE {
                    self.marked[tr * self.cols + tc] = true;
                }
            }
        };
        if let [p] = pts {
            mark(*p);
        }
        for w in pts.windows(2) {
            let (a, b) = (w[0], w[1]);
            let n = ((b[0] - a[0]).hypot(b[1] - a[1]) / self.side_m)
                .ceil()
                .max(1.0) as usize;
            for k in 0..=n {
                let f = k as f64 / n as f64;
                mark([a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])]);
            }
        }
    }

    /// Chebyshev distance in tiles from every tile to the nearest marked
    /// one (`u32::MAX` when none is marked). Two points in tiles `d` apart
    /// are at least `(d − 1)` tile sides apart.
    fn distances(&self) -> Vec<u32> {
        let mut d: Vec<u32> = self
            .marked
            .iter()
            .map(|&m| if m { 0 } else { u32::MAX })
            .collect();
        let mut queue: std::collections::VecDeque<usize> =
            (0..d.len()).filter(|&t| d[t] == 0).collect();
        while let Some(t) = queue.pop_front() {
            let (tc, tr) = ((t % self.cols) as isize, (t / self.cols) as isize);
            for dr in -1..=1isize {
                for dc in -1..=1isize {
                    let (c, r) = (tc + dc, tr + dr);
                    if c < 0 || r < 0 || c >= self.cols as isize || r >= self.rows as isize {
                        continue;
                    }
                    let u = r as usize * self.cols + c as usize;
                    if d[u] == u32::MAX {
                        d[u] = d[t] + 1;
                        queue.push_back(u);
                    }
                }
            }
        }
        d
    }

    /// The columns of the marked tiles of tile row `tr`, neighbours
    /// merged, left to right.
    fn row_windows(&self, grid: &GridSpec, tr: usize) -> Vec<std::ops::Range<usize>> {
        let mut out: Vec<std::ops::Range<usize>> = Vec::new();
        for tc in (0..self.cols).filter(|&tc| self.marked[tr * self.cols + tc]) {
            let cols = tc * TILE..((tc + 1) * TILE).min(grid.width);
            match out.last_mut() {
                Some(last) if last.end == cols.start => last.end = cols.end,
                _ => out.push(cols),
            }
        }
        out
    }
}
