//! Adaptive swath-edge lines (`--planner adaptive`), pre-planned on the prior
//! DEM in the manner of NRL AutoSurvey and UNH CCOM's depth-adaptive USV
//! behaviour: each next line is placed so that its predicted seabed swath
//! edge overlaps the previous line's predicted edge by `overlap`.
//!
//! Owns: the planning target (a cell mask of what still needs a swath), the
//! line sweep, infill of slivers, the choice of the first line, the ordering
//! and the radius-respecting joins.
//!
//! # Method
//!
//! *Target.* A north-up grid of cells `c ≈ W/20` over the area; a cell needs
//! a swath when its centre is inside the area and over charted seabed (the
//! evaluator's valid cells). `swathplan infill` narrows it to the gaps of a
//! coverage raster ([`GapRaster`]).
//!
//! *Sweep.* In a frame whose `u` axis is the line direction, stations every
//! `W/8` along `u` carry a *frontier* `e(u)`: everything of the target below
//! `e` in `v` is already swept. The first frontier is the lower boundary of
//! the target, so the first line follows the area's boundary on that side.
//! At each station the next line's offset solves
//! `v − h⁻(v) = e − overlap·(h⁻(v) + h⁺(v))`, the half-swaths `h±` being
//! ray-cast on the bilinear seabed ([`EdgeCaster`], the evaluator's own
//! cast) with the aperture `θ(d) = 2·atan(W/2d)` clamped to the sonar's
//! limits — so in shallow water the swath is `2·d·tan(θmax/2)` and lines
//! close up. The line is the lower envelope of those offsets with its slope
//! limited to [`MAX_SLOPE_DEG`] and then smoothed without ever rising above
//! an offset (so the overlap rule still holds). Its final edges are cast
//! across its own local direction and raise the frontier.
//!
//! *Clipping.* A station is sailed when the vessel is on navigable water
//! (`Router::water`: charted, at least `min_depth` after tide) and its swath
//! still meets unswept target; runs of such stations become survey
//! segments, so lines stop at holes, land, no-go shallows and where the ROI
//! ends (plus the run-out needed for the swath to reach the boundary).
//!
//! *Apertures.* Each segment is cut into chunks of at least
//! [`CHUNK_FOOTPRINTS`]·W; a chunk takes the widest aperture its stations
//! need (rounded up to [`APERTURE_STEP_DEG`], within the limits; equal
//! neighbours merge), so the sonar is
//! not reconfigured every few metres and the swath is never narrower than
//! planned. Chunks become runs, so every export carries the aperture.
//!
//! *Infill.* The predicted swaths are rasterised on the target grid; the
//! cells left over (slivers between offset lines, corners behind islands)
//! are swept again as a smaller target, giving short infill lines, up to
//! [`INFILL_ROUNDS`] times: first across the main lines (the corners their
//! ends leave along a boundary line up across them), then along them.
//!
//! *First line.* Candidates are the direction of the ROI's longest boundary
//! edge (sweeping away from it), the dominant isobath (the structure
//! tensor of the depth gradient; both sweep senses) and the ROI's main axis
//! (both senses); `--heading` fixes it. The candidate with the best
//! predicted coverage (within 0.1 point) and then the shortest path wins.
//!
//! *Order and joins.* Segments are taken greedily, the cheapest next among
//! the nearest few ends by the length of the Dubins turn onto them (the
//! boustrophedon on simple areas, no loops for a line that starts behind
//! the vessel). Joins are the shortest Dubins CSC path
//! (LSL, RSR, LSR, RSL) of radius `turn_radius_m` whose samples all lie on
//! navigable water; when none does (a line ending at a quay), the join is a
//! routed transit (`transit::Router`, A* on navigable water) and is counted
//! in [`AdaptivePlan::routed_joins`]. Dubins words are a few lines of
//! circle-tangent geometry; no crate for them is in this workspace's
//! registries list, so they are written here.

use crate::config::sensor::SensorConfig;
use crate::coverage::EdgeCaster;
use crate::geom::mask::{components, for_each_span, GridSpec};
use crate::input::depth::DepthModel;
use crate::input::raster::Raster;
use crate::mesh::main_axis_heading_deg;
use crate::route::path::{polyline_length, Path, Run};
use crate::route::transit::Router;
use geo::MultiPolygon;
use std::f64::consts::PI;

/// Largest angle between a survey line and its sweep axis, degrees.
pub const MAX_SLOPE_DEG: f64 = 15.0;
/// Shortest aperture chunk along a line, in footprint widths.
pub const CHUNK_FOOTPRINTS: f64 = 2.0;
/// Apertures are set in steps of this many degrees (rounded up).
pub const APERTURE_STEP_DEG: f64 = 5.0;
/// Sweeps over the leftover cells after the main sweep.
pub const INFILL_ROUNDS: usize = 2;
/// Leftover components smaller than this many target cells get no infill
/// line (a turn costs more than they are worth).
const MIN_INFILL_CELLS: u64 = 4;
/// A line breaks where neighbouring stations' offsets differ by more than
/// this many footprints.
const PIECE_JUMP_FOOTPRINTS: f64 = 3.0;
/// Safety cap on lines per sweep.
const MAX_LINES: usize = 5000;

/// Settings of the adaptive planner.
#[derive(Clone, Debug, PartialEq)]
pub struct AdaptiveConfig {
    pub sensor: SensorConfig,
    /// Overlap of neighbouring predicted swath edges, as a fraction of the
    /// new line's swath (0.10 = 10 %).
    pub overlap: f64,
    /// Smallest turning radius of the vessel, metres.
    pub turn_radius_m: f64,
    pub draft_m: f64,
    pub tide_m: f64,
    pub min_depth_m: f64,
    /// Fixed line direction (degrees from grid north); default: best of the
    /// candidates (see the module documentation).
    pub heading_deg: Option<f64>,
    /// Launch point, local metres.
    pub start_local: Option<[f64; 2]>,
}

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
        let grid = GridSpec {
            x0: r.min().x + 0.5 * cell_m,
            y0: r.max().y - 0.5 * cell_m,
            cell_m,
            width: ((r.max().x - r.min().x) / cell_m).ceil().max(1.0) as usize,
            height: ((r.max().y - r.min().y) / cell_m).ceil().max(1.0) as usize,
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
    fn drop_specks(&mut self, min_cells: u64) {
        let comp = components(self.grid.width, self.grid.height, |i| self.need[i]);
        for &(row, a, b, l) in &comp.runs {
            if comp.sizes[l as usize] < min_cells {
                for c in a..b {
                    self.need[row * self.grid.width + c] = false;
                }
            }
        }
    }
}

/// The gaps of a logged or simulated coverage raster, in local metres.
#[derive(Clone, Debug, PartialEq)]
pub struct GapRaster {
    pub grid: GridSpec,
    /// True for cells inside the raster's survey area with fewer passes
    /// than wanted.
    pub gap: Vec<bool>,
    /// Cells with a pass count (not nodata).
    pub valid_cells: u64,
}

impl GapRaster {
    /// Reads a coverage raster as written by `export::coverage_geotiff`
    /// (passes per cell; 0 = not swept; nodata outside the survey area): a
    /// cell is a gap when it has fewer than `passes` passes. `depth` gives
    /// the local origin; the rasters must share a CRS.
    pub fn from_coverage(
        raster: &Raster,
        depth: &DepthModel,
        passes: u16,
    ) -> Result<GapRaster, String> {
        if let (Some(a), Some(b)) = (raster.epsg, depth.epsg) {
            if a != b {
                return Err(format!(
                    "the coverage raster is in EPSG:{a} but the depth raster in EPSG:{b}; give a coverage raster written for this depth raster (e.g. by 'swathplan plan' on it)"
                ));
            }
        }
        let t = raster.transform;
        if (t.dx - t.dy).abs() > 1e-9 * t.dx.abs().max(1.0) {
            return Err(format!(
                "the coverage raster has non-square cells ({} × {}); give a coverage.tif written by swathplan",
                t.dx, t.dy
            ));
        }
        let (cx, cy) = t.centre(0, 0);
        let grid = GridSpec {
            x0: cx - depth.origin[0],
            y0: cy - depth.origin[1],
            cell_m: t.dx,
            width: raster.width,
            height: raster.height,
        };
        let mut valid_cells = 0;
        let gap = raster
            .values
            .iter()
            .map(|&v| {
                if v.is_finite() && v >= 0.0 {
                    valid_cells += 1;
                    (v as f64) < passes as f64
                } else {
                    false
                }
            })
            .collect::<Vec<_>>();
        if valid_cells == 0 {
            return Err("the coverage raster has no cells with a pass count (all nodata); give the coverage.tif of a plan or a logged survey".into());
        }
        Ok(GapRaster {
            grid,
            gap,
            valid_cells,
        })
    }

    pub fn gap_cells(&self) -> u64 {
        self.gap.iter().filter(|&&g| g).count() as u64
    }

    /// Is the local point in a gap? (`None` outside the raster.)
    pub fn is_gap(&self, p: [f64; 2]) -> Option<bool> {
        self.grid
            .cell_of(p[0], p[1])
            .map(|(c, r)| self.gap[r * self.grid.width + c])
    }
}

/// The adaptive planner's result.
#[derive(Clone, Debug, Default)]
pub struct AdaptivePlan {
    pub path: Path,
    pub heading_deg: f64,
    /// Survey segments of the main sweep and of the infill sweeps.
    pub lines: usize,
    pub infill_lines: usize,
    /// Joins that could not keep the turn radius on safe water and were
    /// routed instead.
    pub routed_joins: usize,
    /// Share of the target cells inside the predicted swaths, %.
    pub predicted_coverage_pct: f64,
}

/// A survey segment: consecutive chunks of one aperture each.
#[derive(Clone, Debug)]
struct Segment {
    chunks: Vec<(Vec<[f64; 2]>, f64)>,
    infill: bool,
}

impl Segment {
    fn first(&self) -> [f64; 2] {
        self.chunks[0].0[0]
    }
    fn last(&self) -> [f64; 2] {
        *self.chunks.last().and_then(|c| c.0.last()).expect("chunk")
    }
    fn reversed(&self) -> Segment {
        Segment {
            chunks: self
                .chunks
                .iter()
                .rev()
                .map(|(p, a)| (p.iter().rev().copied().collect(), *a))
                .collect(),
            infill: self.infill,
        }
    }
    /// Unit direction at the start and at the end.
    fn dirs(&self) -> ([f64; 2], [f64; 2]) {
        let c0 = &self.chunks[0].0;
        let cl = &self.chunks.last().expect("chunk").0;
        (
            unit(sub(c0[1.min(c0.len() - 1)], c0[0])),
            unit(sub(cl[cl.len() - 1], cl[cl.len().saturating_sub(2)])),
        )
    }
}

/// Predicted swath of a segment: quads between consecutive stations.
type Swath = Vec<([f64; 2], [f64; 2])>;

/// Rotation of local metres into the sweep frame: `u` along the heading,
/// `v` to its left.
#[derive(Clone, Copy, Debug)]
struct Frame {
    a: [f64; 2],
    n: [f64; 2],
}

impl Frame {
    fn new(heading_deg: f64) -> Frame {
        let h = heading_deg.to_radians();
        let a = [h.sin(), h.cos()];
        Frame {
            a,
            n: [-a[1], a[0]],
        }
    }
    fn uv(&self, p: [f64; 2]) -> [f64; 2] {
        [
            p[0] * self.a[0] + p[1] * self.a[1],
            p[0] * self.n[0] + p[1] * self.n[1],
        ]
    }
    fn xy(&self, q: [f64; 2]) -> [f64; 2] {
        [
            q[0] * self.a[0] + q[1] * self.n[0],
            q[0] * self.a[1] + q[1] * self.n[1],
        ]
    }
    /// A direction given in (u, v) as a local direction.
    fn dir(&self, d: [f64; 2]) -> [f64; 2] {
        self.xy(d)
    }
}

fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}
fn unit(d: [f64; 2]) -> [f64; 2] {
    let l = d[0].hypot(d[1]);
    if l > 0.0 {
        [d[0] / l, d[1] / l]
    } else {
        [1.0, 0.0]
    }
}
fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

struct Ctx<'a> {
    cfg: &'a AdaptiveConfig,
    caster: EdgeCaster<'a>,
    router: &'a Router<'a>,
    w: f64,
}

impl Ctx<'_> {
    /// Aperture for the nadir range `z`.
    fn aperture(&self, z: f64) -> f64 {
        self.cfg.sensor.aperture_for_range(z).deg
    }

    /// Horizontal half-swath from `p` along `u` with `aperture`; `None` off
    /// water.
    fn half(&self, p: [f64; 2], u: [f64; 2], aperture: f64) -> Option<f64> {
        self.caster.edge(p, u, aperture / 2.0).map(|e| e.0)
    }
}

/// Plans adaptive lines over `area` (local metres) on `depth`; with `gaps`,
/// only over the gaps of that coverage raster.
pub fn plan(
    depth: &DepthModel,
    area: &MultiPolygon<f64>,
    cfg: &AdaptiveConfig,
    router: &Router,
    gaps: Option<&GapRaster>,
) -> AdaptivePlan {
    let w = cfg.sensor.footprint_width_m();
    let ctx = Ctx {
        cfg,
        caster: EdgeCaster::new(depth, cfg.draft_m, cfg.tide_m, cfg.sensor.resolution_m),
        router,
        w,
    };
    let bbox = {
        use geo::BoundingRect;
        area.bounding_rect()
            .map(|r| (r.max().x - r.min().x) * (r.max().y - r.min().y))
            .unwrap_or(0.0)
    };
    let cell = (w / 20.0).max((bbox / 2.0e6).sqrt()).max(1e-3);
    let mut target = Target::over_area(depth, area, cell);
    if let Some(g) = gaps {
        target.restrict_to(g);
    }
    if target.count() == 0 {
        return AdaptivePlan {
            heading_deg: cfg.heading_deg.unwrap_or(0.0),
            predicted_coverage_pct: 100.0,
            ..Default::default()
        };
    }
    let candidates: Vec<f64> = match cfg.heading_deg {
        Some(h) => vec![h.rem_euclid(360.0)],
        None => candidate_headings(depth, area, &target),
    };
    let mut best: Option<(AdaptivePlan, f64)> = None;
    for h in candidates {
        let p = plan_heading(&ctx, &target, h);
        let len = p.path.length_m();
        let better = match &best {
            None => true,
            Some((b, blen)) => {
                p.predicted_coverage_pct > b.predicted_coverage_pct + 0.1
                    || (p.predicted_coverage_pct >= b.predicted_coverage_pct - 0.1 && len < *blen)
            }
        };
        if better {
            best = Some((p, len));
        }
    }
    best.map(|b| b.0).unwrap_or_default()
}

/// Candidate line directions: the longest boundary edge (swept away from
/// it), the dominant isobath and the main axis (both senses each).
fn candidate_headings(depth: &DepthModel, area: &MultiPolygon<f64>, target: &Target) -> Vec<f64> {
    let mut out = Vec::new();
    // Longest exterior edge of the largest polygon.
    let mut longest = (0.0, [0.0, 0.0], [0.0, 0.0]);
    for poly in &area.0 {
        for l in poly.exterior().lines() {
            let (a, b) = ([l.start.x, l.start.y], [l.end.x, l.end.y]);
            let len = dist(a, b);
            if len > longest.0 {
                longest = (len, a, b);
            }
        }
    }
    // Centre of the target.
    let (mut cx, mut cy, mut n) = (0.0, 0.0, 0.0);
    let g = &target.grid;
    for r in 0..g.height {
        for c in 0..g.width {
            if target.need[r * g.width + c] {
                let p = g.centre(c, r);
                cx += p[0];
                cy += p[1];
                n += 1.0;
            }
        }
    }
    if longest.0 > 0.0 && n > 0.0 {
        let d = sub(longest.2, longest.1);
        let h = d[0].atan2(d[1]).to_degrees().rem_euclid(360.0);
        // Sweep from the edge towards the centre: the centre must lie on
        // the +v side (left of the heading).
        let f = Frame::new(h);
        let mid = [
            (longest.1[0] + longest.2[0]) / 2.0,
            (longest.1[1] + longest.2[1]) / 2.0,
        ];
        let h = if f.uv([cx / n, cy / n])[1] >= f.uv(mid)[1] {
            h
        } else {
            (h + 180.0) % 360.0
        };
        out.push(h);
    }
    if let Some(iso) = dominant_isobath_deg(depth, target) {
        out.push(iso);
        out.push((iso + 180.0) % 360.0);
    }
    let m = main_axis_heading_deg(area);
    out.push(m);
    out.push((m + 180.0) % 360.0);
    let mut uniq: Vec<f64> = Vec::new();
    for h in out {
        if !uniq.iter().any(|&u| {
            let d = (u - h).rem_euclid(360.0);
            d.min(360.0 - d) < 2.0
        }) {
            uniq.push(h);
        }
    }
    uniq
}

/// Direction of the dominant isobath (perpendicular to the dominant depth
/// gradient, from the gradient's structure tensor over the target), when
/// the gradient has a clear direction (coherence ≥ 0.3).
fn dominant_isobath_deg(depth: &DepthModel, target: &Target) -> Option<f64> {
    let g = &target.grid;
    let h = g.cell_m.max(depth.dx);
    let (mut jxx, mut jxy, mut jyy) = (0.0, 0.0, 0.0);
    let step = ((g.width * g.height) as f64 / 250_000.0)
        .sqrt()
        .ceil()
        .max(1.0) as usize;
    for r in (0..g.height).step_by(step) {
        for c in (0..g.width).step_by(step) {
            if !target.need[r * g.width + c] {
                continue;
            }
            let p = g.centre(c, r);
            let s = |dx: f64, dy: f64| depth.sample(p[0] + dx, p[1] + dy);
            if let (Some(a), Some(b), Some(cc), Some(d)) =
                (s(h, 0.0), s(-h, 0.0), s(0.0, h), s(0.0, -h))
            {
                let (gx, gy) = ((a - b) / (2.0 * h), (cc - d) / (2.0 * h));
                jxx += gx * gx;
                jxy += gx * gy;
                jyy += gy * gy;
            }
        }
    }
    let tr = jxx + jyy;
    if tr <= 1e-12 {
        return None;
    }
    let coherence = ((jxx - jyy).powi(2) + 4.0 * jxy * jxy).sqrt() / tr;
    if coherence < 0.3 {
        return None;
    }
    // Gradient angle (math convention), then the isobath at +90°.
    let phi = 0.5 * (2.0 * jxy).atan2(jxx - jyy);
    let iso = phi + PI / 2.0;
    // Heading from grid north, clockwise.
    Some((iso.cos().atan2(iso.sin())).to_degrees().rem_euclid(360.0))
}

/// The main sweep, the infill sweeps, ordering and joins for one heading.
fn plan_heading(ctx: &Ctx, target: &Target, heading_deg: f64) -> AdaptivePlan {
    let mut covered = vec![false; target.need.len()];
    let mut segments: Vec<Segment> = Vec::new();
    let mut t = target.clone();
    let total = target.count().max(1);
    for round in 0..=INFILL_ROUNDS {
        if round > 0 {
            for (n, c) in t.need.iter_mut().zip(&covered) {
                *n &= !*c;
            }
            t.drop_specks(MIN_INFILL_CELLS);
            if t.count() == 0 {
                break;
            }
        }
        // The first infill sweep runs across the main lines: slivers at the
        // lines' ends (along a boundary or the grid's edge, where no line
        // can run on) lie across them.
        let h = if round == 1 {
            (heading_deg + 90.0) % 360.0
        } else {
            heading_deg
        };
        let (segs, swaths) = sweep(ctx, &t, h, round > 0);
        for s in &swaths {
            rasterise(&target.grid, s, &mut covered);
        }
        segments.extend(segs);
    }
    let hit = target
        .need
        .iter()
        .zip(&covered)
        .filter(|(n, c)| **n && **c)
        .count() as u64;
    let lines = segments.iter().filter(|s| !s.infill).count();
    let infill_lines = segments.len() - lines;
    let (path, routed_joins) = order_and_join(ctx, segments);
    AdaptivePlan {
        path,
        heading_deg,
        lines,
        infill_lines,
        routed_joins,
        predicted_coverage_pct: 100.0 * hit as f64 / total as f64,
    }
}

/// One sweep over `target`: survey segments and their predicted swaths.
fn sweep(ctx: &Ctx, target: &Target, heading_deg: f64, infill: bool) -> (Vec<Segment>, Vec<Swath>) {
    let f = Frame::new(heading_deg);
    let g = &target.grid;
    let c = g.cell_m;
    let du = (ctx.w / 8.0).max(c);
    // Target cells in (u, v), binned by station.
    let mut cells: Vec<[f64; 2]> = Vec::new();
    for r in 0..g.height {
        for col in 0..g.width {
            if target.need[r * g.width + col] {
                cells.push(f.uv(g.centre(col, r)));
            }
        }
    }
    if cells.is_empty() {
        return (Vec::new(), Vec::new());
    }
    // Stations from just before the first cell to just after the last.
    let umin = cells.iter().map(|q| q[0]).fold(f64::MAX, f64::min) - c;
    let umax = cells.iter().map(|q| q[0]).fold(f64::MIN, f64::max) + c;
    let ns = (((umax - umin) / du).ceil() as usize + 1).max(2);
    let du = (umax - umin) / (ns - 1) as f64;
    let us: Vec<f64> = (0..ns).map(|k| umin + k as f64 * du).collect();
    let mut bins: Vec<Vec<f64>> = vec![Vec::new(); ns];
    for q in &cells {
        let k = (((q[0] - umin) / du).round() as usize).min(ns - 1);
        bins[k].push(q[1]);
    }
    for b in &mut bins {
        b.sort_by(f64::total_cmp);
    }
    let vmax: Vec<f64> = bins
        .iter()
        .map(|b| b.last().copied().unwrap_or(f64::MIN))
        .collect();
    // Frontier: everything below is swept. Start below the lowest cell.
    let mut e: Vec<f64> = bins
        .iter()
        .map(|b| b.first().map_or(f64::MAX, |v| v - c))
        .collect();
    let any_in = |k: usize, lo: f64, hi: f64| {
        let b = &bins[k];
        let i = b.partition_point(|&v| v < lo);
        i < b.len() && b[i] <= hi
    };
    let ovl = ctx.cfg.overlap;
    let up = f.dir([0.0, 1.0]);
    let down = f.dir([0.0, -1.0]);
    let mut segs = Vec::new();
    let mut swaths = Vec::new();
    let hugged: Vec<std::cell::Cell<bool>> = vec![std::cell::Cell::new(false); ns];
    for _ in 0..MAX_LINES {
        let open: Vec<bool> = (0..ns)
            .map(|k| !bins[k].is_empty() && e[k] < vmax[k])
            .collect();
        if !open.iter().any(|&o| o) {
            break;
        }
        // Offsets that put the lower predicted edge `overlap` below e.
        let req: Vec<f64> = (0..ns)
            .map(|k| {
                if !open[k] {
                    return f64::INFINITY;
                }
                let mut v = e[k] + 0.5 * ctx.w * (1.0 - 2.0 * ovl);
                let mut lowest = f64::INFINITY;
                for it in 0..6 {
                    let p = f.xy([us[k], v]);
                    let (hl, hu) = match ctx.caster.range(p).filter(|_| ctx.router.water(p)) {
                        Some(z) => {
                            let ap = ctx.aperture(z);
                            (
                                ctx.half(p, down, ap).unwrap_or(0.0),
                                ctx.half(p, up, ap).unwrap_or(0.0),
                            )
                        }
                        None => (0.5 * ctx.w, 0.5 * ctx.w),
                    };
                    let vn = (e[k] - ovl * (hl + hu) + hl).max(e[k] + c);
                    lowest = lowest.min(vn);
                    if (vn - v).abs() < 0.05 * c {
                        lowest = vn.min(lowest);
                        break;
                    }
                    v = if it < 2 { vn } else { 0.5 * (v + vn) };
                }
                // Off water (shore, grid edge, no-go shallows): the highest
                // water below it (down to half a footprint under the
                // frontier, once per station; then only above it), so the
                // line runs along the shore instead of over the land. With
                // none, the line crosses the land unsailed and the frontier
                // moves on over it.
                let on_water = |v: f64| {
                    let p = f.xy([us[k], v]);
                    ctx.caster.range(p).is_some() && ctx.router.water(p)
                };
                if !on_water(lowest) {
                    // Below the frontier only once per station: a second
                    // time the shore is already swept.
                    let floor = if hugged[k].get() {
                        e[k] + c
                    } else {
                        e[k] - 0.5 * ctx.w
                    };
                    let n = 16;
                    for i in 1..=n {
                        let v = lowest - (lowest - floor) * i as f64 / n as f64;
                        if on_water(v) {
                            // Refine towards the shore.
                            let (mut lo, mut hi) =
                                (v, lowest - (lowest - floor) * (i - 1) as f64 / n as f64);
                            for _ in 0..12 {
                                let m = 0.5 * (lo + hi);
                                if on_water(m) {
                                    lo = m;
                                } else {
                                    hi = m;
                                }
                            }
                            if lo <= e[k] + c {
                                hugged[k].set(true);
                            }
                            return lo;
                        }
                    }
                }
                lowest
            })
            .collect();
        // The line breaks where the offsets jump by more than half a
        // footprint (behind an island, across a wall): each piece follows
        // its own stretch instead of one low station dragging the rest.
        let mut piece = vec![0usize; ns];
        for k in 1..ns {
            let jump = req[k].is_finite()
                && req[k - 1].is_finite()
                && (req[k] - req[k - 1]).abs() > PIECE_JUMP_FOOTPRINTS * ctx.w;
            piece[k] = piece[k - 1] + usize::from(jump);
        }
        let mut vline = Vec::with_capacity(ns);
        let mut a = 0;
        while a < ns {
            let b = (a..ns).find(|&j| piece[j] != piece[a]).unwrap_or(ns);
            vline.extend(smooth_below(
                &req[a..b],
                du * MAX_SLOPE_DEG.to_radians().tan(),
            ));
            a = b;
        }
        if vline.iter().any(|v| !v.is_finite()) {
            // A piece with no open station: park it on the frontier (it is
            // neither needed nor sailed).
            if vline.iter().all(|v| !v.is_finite()) {
                break;
            }
            let mut last = None;
            for k in 0..ns {
                if vline[k].is_finite() {
                    last = Some(vline[k]);
                } else if let Some(v) = last {
                    vline[k] = v;
                }
            }
            for k in (0..ns).rev() {
                if vline[k].is_finite() {
                    last = Some(vline[k]);
                } else if let Some(v) = last {
                    vline[k] = v;
                }
            }
        }
        let pts: Vec<[f64; 2]> = (0..ns).map(|k| f.xy([us[k], vline[k]])).collect();
        // Stations' local normals (left of the line = +v side).
        let normals: Vec<[f64; 2]> = (0..ns)
            .map(|k| {
                let d = unit(sub(pts[(k + 1).min(ns - 1)], pts[k.saturating_sub(1)]));
                [-d[1], d[0]]
            })
            .collect();
        let water: Vec<Option<f64>> = pts
            .iter()
            .map(|&p| ctx.caster.range(p).filter(|_| ctx.router.water(p)))
            .collect();
        // Raw edges with the per-station aperture, to find what is needed.
        let edges_at = |p: [f64; 2], n: [f64; 2], ap: f64| -> ([f64; 2], [f64; 2]) {
            let lo = ctx.half(p, [-n[0], -n[1]], ap).unwrap_or(0.0);
            let hi = ctx.half(p, n, ap).unwrap_or(0.0);
            (
                [p[0] - n[0] * lo, p[1] - n[1] * lo],
                [p[0] + n[0] * hi, p[1] + n[1] * hi],
            )
        };
        let edges = |k: usize, ap: f64| edges_at(pts[k], normals[k], ap);
        // The last point on water from station `from` towards `to`.
        let shore = |from: usize, to: usize| -> Option<[f64; 2]> {
            let (a, b) = (pts[from], pts[to]);
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..20 {
                let m = 0.5 * (lo + hi);
                let q = [a[0] + m * (b[0] - a[0]), a[1] + m * (b[1] - a[1])];
                if ctx.caster.range(q).is_some() && ctx.router.water(q) {
                    lo = m;
                } else {
                    hi = m;
                }
            }
            (lo > 1e-3).then(|| [a[0] + lo * (b[0] - a[0]), a[1] + lo * (b[1] - a[1])])
        };
        let ideal: Vec<f64> = water
            .iter()
            .map(|z| z.map_or(0.0, |z| ctx.aperture(z)))
            .collect();
        let mut needed = vec![false; ns];
        let mut raw_hi = vec![f64::MIN; ns];
        for k in 0..ns {
            if water[k].is_some() {
                let (lo, hi) = edges(k, ideal[k]);
                let (lv, hv) = (f.uv(lo)[1], f.uv(hi)[1]);
                raw_hi[k] = hv;
                needed[k] = any_in(k, lv.max(e[k]) - 0.5 * c, hv + 0.5 * c);
            } else {
                raw_hi[k] = vline[k];
                needed[k] = any_in(k, e[k], f64::INFINITY);
            }
        }
        // Runs of needed stations, one station of run-in/run-out each side.
        let mut sailed: Vec<bool> = (0..ns).map(|k| needed[k] && water[k].is_some()).collect();
        for k in 0..ns {
            if needed[k] && water[k].is_some() {
                for j in [k.wrapping_sub(1), k + 1] {
                    if j < ns && water[j].is_some() {
                        sailed[j] = true;
                    }
                }
            }
        }
        let mut new_e = e.clone();
        for k in 0..ns {
            // Nothing unswept in this station's swath: the frontier moves to
            // its upper edge whether or not the line is sailed here.
            if !needed[k] {
                new_e[k] = new_e[k].max(raw_hi[k]);
            }
        }
        let mut k = 0;
        while k < ns {
            if !sailed[k] {
                k += 1;
                continue;
            }
            let a = k;
            // A run also ends where the step between stations crosses land.
            while k < ns
                && sailed[k]
                && (k == a || (piece[k] == piece[k - 1] && ctx.router.clear(pts[k - 1], pts[k])))
            {
                k += 1;
            }
            let run = a..k;
            if run.len() < 2 {
                continue;
            }
            let chunk_len = CHUNK_FOOTPRINTS * ctx.w;
            let per_chunk = ((chunk_len / du).round() as usize).max(1);
            let mut chunks: Vec<(Vec<[f64; 2]>, f64)> = Vec::new();
            let mut i = run.start;
            while i < run.end {
                let j = (i + per_chunk).min(run.end);
                // A last piece shorter than half a chunk joins this one.
                let j = if run.end - j < per_chunk / 2 {
                    run.end
                } else {
                    j
                };
                let ap = ideal[i..j].iter().copied().fold(0.0, f64::max);
                // Up to a multiple of APERTURE_STEP_DEG, within the limits.
                let ap = ((ap / APERTURE_STEP_DEG).ceil() * APERTURE_STEP_DEG).clamp(
                    ctx.cfg.sensor.aperture_min_deg,
                    ctx.cfg.sensor.aperture_max_deg,
                );
                let merge = chunks.last().is_some_and(|l| (l.1 - ap).abs() < 1e-9);
                if merge {
                    let last = chunks.last_mut().expect("chunk");
                    let m = last.1.max(ap);
                    last.1 = m;
                    last.0.extend_from_slice(&pts[i..j]);
                } else {
                    let mut p = chunks
                        .last()
                        .map(|l| vec![*l.0.last().expect("pt")])
                        .unwrap_or_default();
                    p.extend_from_slice(&pts[i..j]);
                    chunks.push((p, ap));
                }
                i = j;
            }
            // Re-read each station's aperture from its chunk (merging may
            // have widened earlier stations' chunks).
            let mut idx = run.start;
            let mut st_ap = vec![0.0; run.len()];
            for (ci, ch) in chunks.iter().enumerate() {
                let n = ch.0.len() - usize::from(ci > 0);
                for s in st_ap.iter_mut().skip(idx - run.start).take(n) {
                    *s = ch.1;
                }
                idx += n;
            }
            let mut sw: Swath = Vec::with_capacity(run.len() + 2);
            for (s, kk) in run.clone().enumerate() {
                sw.push(edges(kk, st_ap[s]));
            }
            // Where the run stops at the shore (or the grid's edge), sail
            // on to the last point on water.
            if run.start > 0 && water[run.start - 1].is_none() {
                if let Some(q) = shore(run.start, run.start - 1) {
                    chunks[0].0.insert(0, q);
                    sw.insert(0, edges_at(q, normals[run.start], chunks[0].1));
                }
            }
            if run.end < ns && water[run.end].is_none() {
                if let Some(q) = shore(run.end - 1, run.end) {
                    let last = chunks.last_mut().expect("chunk");
                    last.0.push(q);
                    sw.push(edges_at(q, normals[run.end - 1], last.1));
                }
            }
            let hi_uv: Vec<[f64; 2]> = sw.iter().map(|e| f.uv(e.1)).collect();
            // Frontier from the true upper edge, lower envelope where the
            // edge polyline folds.
            let mut raised = vec![f64::INFINITY; ns];
            for wv in hi_uv.windows(2) {
                let (p0, p1) = (wv[0], wv[1]);
                let (ua, ub) = (p0[0].min(p1[0]), p0[0].max(p1[0]));
                let ka = ((ua - umin) / du - 1e-9).ceil().max(0.0) as usize;
                let kb = (((ub - umin) / du + 1e-9).floor().max(0.0) as usize).min(ns - 1);
                for (kk, r) in raised.iter_mut().enumerate().take(kb + 1).skip(ka) {
                    let t = if ub > ua {
                        (us[kk] - p0[0]) / (p1[0] - p0[0])
                    } else {
                        0.0
                    };
                    *r = r.min(p0[1] + t.clamp(0.0, 1.0) * (p1[1] - p0[1]));
                }
            }
            for kk in run.clone() {
                let r = if raised[kk].is_finite() {
                    raised[kk]
                } else {
                    raw_hi[kk]
                };
                new_e[kk] = new_e[kk].max(r);
            }
            segs.push(Segment { chunks, infill });
            swaths.push(sw);
        }
        // Over land or no-go water the line claims nothing beyond itself.
        // Next to a sailed run (whose end reaches the shore), it takes the
        // neighbour's frontier.
        for k in 0..ns {
            if needed[k] && water[k].is_none() {
                let mut r = vline[k];
                if k > 0 && sailed[k - 1] {
                    r = r.max(new_e[k - 1]);
                }
                if k + 1 < ns && sailed[k + 1] {
                    r = r.max(new_e[k + 1]);
                }
                new_e[k] = new_e[k].max(r);
            }
        }
        let advanced = (0..ns).any(|k| open[k] && new_e[k] > e[k] + 0.5 * c);
        e = new_e;
        if !advanced {
            break;
        }
    }
    (segs, swaths)
}

/// The highest curve below `req` (∞ = free) whose slope per station is at
/// most `max_step`, then smoothed over ±2 stations and lowered by the
/// smoothed local violation so it still never rises above `req`.
fn smooth_below(req: &[f64], max_step: f64) -> Vec<f64> {
    let n = req.len();
    let mut v = req.to_vec();
    for k in 1..n {
        v[k] = v[k].min(v[k - 1] + max_step);
    }
    for k in (0..n.saturating_sub(1)).rev() {
        v[k] = v[k].min(v[k + 1] + max_step);
    }
    if v.iter().any(|x| !x.is_finite()) || n < 5 {
        return v;
    }
    let avg = |x: &[f64]| -> Vec<f64> {
        (0..n)
            .map(|k| {
                let (a, b) = (k.saturating_sub(2), (k + 3).min(n));
                x[a..b].iter().sum::<f64>() / (b - a) as f64
            })
            .collect()
    };
    let s = avg(&v);
    let viol: Vec<f64> = (0..n).map(|k| (s[k] - req[k]).max(0.0)).collect();
    let dil: Vec<f64> = (0..n)
        .map(|k| {
            let (a, b) = (k.saturating_sub(2), (k + 3).min(n));
            viol[a..b].iter().copied().fold(0.0, f64::max)
        })
        .collect();
    let corr = avg(&dil);
    (0..n).map(|k| (s[k] - corr[k]).min(req[k])).collect()
}

/// Marks the target cells inside the quads between consecutive stations.
fn rasterise(grid: &GridSpec, sw: &Swath, covered: &mut [bool]) {
    for w in sw.windows(2) {
        let (a, b, c, d) = (w[0].0, w[0].1, w[1].1, w[1].0);
        fill_triangle(grid, a, b, c, covered);
        fill_triangle(grid, a, c, d, covered);
    }
}

fn fill_triangle(grid: &GridSpec, a: [f64; 2], b: [f64; 2], c: [f64; 2], out: &mut [bool]) {
    let cross = |o: [f64; 2], p: [f64; 2], q: [f64; 2]| {
        (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0])
    };
    let area = cross(a, b, c);
    if area.abs() < 1e-12 {
        return;
    }
    let xs = [a[0], b[0], c[0]];
    let ys = [a[1], b[1], c[1]];
    let (x0, x1) = (
        xs.iter().copied().fold(f64::MAX, f64::min),
        xs.iter().copied().fold(f64::MIN, f64::max),
    );
    let (y0, y1) = (
        ys.iter().copied().fold(f64::MAX, f64::min),
        ys.iter().copied().fold(f64::MIN, f64::max),
    );
    let cm = grid.cell_m;
    let c0 = (((x0 - grid.x0) / cm).floor().max(0.0)) as usize;
    let c1 = (((x1 - grid.x0) / cm).ceil().max(0.0) as usize).min(grid.width.saturating_sub(1));
    let r0 = (((grid.y0 - y1) / cm).floor().max(0.0)) as usize;
    let r1 = (((grid.y0 - y0) / cm).ceil().max(0.0) as usize).min(grid.height.saturating_sub(1));
    for r in r0..=r1 {
        for col in c0..=c1 {
            let p = grid.centre(col, r);
            let (w0, w1, w2) = (cross(b, c, p), cross(c, a, p), cross(a, b, p));
            let inside = if area > 0.0 {
                w0 >= 0.0 && w1 >= 0.0 && w2 >= 0.0
            } else {
                w0 <= 0.0 && w1 <= 0.0 && w2 <= 0.0
            };
            if inside {
                out[r * grid.width + col] = true;
            }
        }
    }
}

/// Greedy nearest-end order from the launch point, joined by Dubins turns
/// on safe water (or routed transits). Returns the path and the number of
/// routed joins.
fn order_and_join(ctx: &Ctx, mut segs: Vec<Segment>) -> (Path, usize) {
    let mut path = Path::default();
    let mut routed = 0;
    if segs.is_empty() {
        return (path, 0);
    }
    let mut pos = ctx.cfg.start_local.unwrap_or(segs[0].first());
    let mut first = true;
    let mut done = vec![false; segs.len()];
    let r = ctx.cfg.turn_radius_m;
    let mut dir: Option<[f64; 2]> = None;
    for _ in 0..segs.len() {
        // The nearest few ends, then the cheapest turn onto them.
        let mut near: Vec<(f64, usize, bool)> = Vec::new();
        for (i, s) in segs.iter().enumerate() {
            if done[i] {
                continue;
            }
            for (flip, end) in [(false, s.first()), (true, s.last())] {
                near.push((dist(pos, end), i, flip));
            }
        }
        near.sort_by(|a, b| a.0.total_cmp(&b.0));
        near.truncate(6);
        let cost = |&(d, i, flip): &(f64, usize, bool)| -> f64 {
            let Some(da) = dir else { return d };
            let s = &segs[i];
            let (start, d0) = if flip {
                (s.last(), {
                    let e = s.dirs().1;
                    [-e[0], -e[1]]
                })
            } else {
                (s.first(), s.dirs().0)
            };
            dubins_csc(pos, da, start, d0, r)
                .iter()
                .map(|p| polyline_length(p))
                .fold(f64::MAX, f64::min)
                .min(d + PI * r * 2.0)
        };
        let (_, i, flip) = near
            .iter()
            .map(|c| (cost(c), c.1, c.2))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .expect("an unvisited segment");
        done[i] = true;
        if flip {
            segs[i] = segs[i].reversed();
        }
        let s = &segs[i];
        if !first {
            let prev_dir = dir.unwrap_or([1.0, 0.0]);
            let (d0, _) = s.dirs();
            match dubins_on_water(ctx, pos, prev_dir, s.first(), d0) {
                Some(points) => path.runs.push(Run {
                    points,
                    region: None,
                    aperture_deg: s.chunks[0].1,
                    logging: false,
                }),
                None => {
                    routed += 1;
                    path.transit_to(ctx.router, s.first(), s.chunks[0].1);
                }
            }
        }
        first = false;
        for (pts, ap) in &s.chunks {
            path.runs.push(Run {
                points: pts.clone(),
                region: None,
                aperture_deg: *ap,
                logging: true,
            });
        }
        pos = s.last();
        dir = Some(s.dirs().1);
    }
    (path, routed)
}

/// The shortest Dubins CSC path from `(a, da)` to `(b, db)` whose samples
/// all lie on navigable water.
fn dubins_on_water(
    ctx: &Ctx,
    a: [f64; 2],
    da: [f64; 2],
    b: [f64; 2],
    db: [f64; 2],
) -> Option<Vec<[f64; 2]>> {
    let r = ctx.cfg.turn_radius_m;
    let mut cands = dubins_csc(a, da, b, db, r);
    cands.sort_by(|x, y| polyline_length(x).total_cmp(&polyline_length(y)));
    cands
        .into_iter()
        .find(|p| p.windows(2).all(|w| ctx.router.clear(w[0], w[1])))
}

/// The four CSC Dubins words (LSL, RSR, LSR, RSL) from pose `(a, da)` to
/// `(b, db)` with radius `r`, each as a polyline (arcs sampled every ≤ 10°).
/// Words that do not exist (inner tangents of overlapping circles) are
/// left out.
pub fn dubins_csc(
    a: [f64; 2],
    da: [f64; 2],
    b: [f64; 2],
    db: [f64; 2],
    r: f64,
) -> Vec<Vec<[f64; 2]>> {
    let left = |d: [f64; 2]| [-d[1], d[0]];
    let right = |d: [f64; 2]| [d[1], -d[0]];
    let add = |p: [f64; 2], d: [f64; 2], s: f64| [p[0] + d[0] * s, p[1] + d[1] * s];
    let (da, db) = (unit(da), unit(db));
    let mut out = Vec::new();
    // (first turn is left?, second turn is left?)
    for (l1, l2) in [(true, true), (false, false), (true, false), (false, true)] {
        let c1 = add(a, if l1 { left(da) } else { right(da) }, r);
        let c2 = add(b, if l2 { left(db) } else { right(db) }, r);
        let d = sub(c2, c1);
        let dd = d[0].hypot(d[1]);
        let s = if l1 == l2 {
            if dd < 1e-9 {
                None
            } else {
                Some(unit(d))
            }
        } else if dd < 2.0 * r {
            None
        } else {
            // Inner tangent: d = L·s ± 2r·right(s).
            let beta = (2.0 * r / dd).asin();
            let th = d[1].atan2(d[0]) + if l1 { beta } else { -beta };
            Some([th.cos(), th.sin()])
        };
        let Some(s) = s else { continue };
        // Tangent points: the circle's centre lies on the turning side of s.
        let t1 = add(c1, if l1 { right(s) } else { left(s) }, r);
        let t2 = add(c2, if l2 { right(s) } else { left(s) }, r);
        let mut p = arc(c1, r, a, t1, l1);
        p.extend(arc(c2, r, t2, b, l2));
        out.push(p);
    }
    out
}

/// Points on the circle `(c, r)` from `p` to `q`, counter-clockwise when
/// `ccw`, every ≤ 10°.
fn arc(c: [f64; 2], r: f64, p: [f64; 2], q: [f64; 2], ccw: bool) -> Vec<[f64; 2]> {
    let a0 = (p[1] - c[1]).atan2(p[0] - c[0]);
    let a1 = (q[1] - c[1]).atan2(q[0] - c[0]);
    let mut sweep = if ccw {
        (a1 - a0).rem_euclid(2.0 * PI)
    } else {
        -(a0 - a1).rem_euclid(2.0 * PI)
    };
    if sweep.abs() > 2.0 * PI - 1e-9 {
        sweep = 0.0;
    }
    let n = ((sweep.abs() / 10f64.to_radians()).ceil() as usize).max(1);
    let mut out = vec![p];
    for i in 1..n {
        let a = a0 + sweep * i as f64 / n as f64;
        out.push([c[0] + r * a.cos(), c[1] + r * a.sin()]);
    }
    out.push(q);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::tests::{full_area, model};
    use geo::polygon;

    fn cfg(r: f64) -> AdaptiveConfig {
        AdaptiveConfig {
            sensor: SensorConfig {
                resolution_m: r,
                ..SensorConfig::default()
            },
            overlap: 0.1,
            turn_radius_m: 10.0,
            draft_m: 0.0,
            tide_m: 0.0,
            min_depth_m: 0.0,
            heading_deg: Some(90.0),
            start_local: None,
        }
    }

    fn inset(d: &DepthModel, m: f64) -> MultiPolygon<f64> {
        let b = d.bounds();
        MultiPolygon(vec![
            polygon![(x: b[0] + m, y: b[1] + m), (x: b[2] - m, y: b[1] + m), (x: b[2] - m, y: b[3] - m), (x: b[0] + m, y: b[3] - m)],
        ])
    }

    fn turn_radius_of(p: &[[f64; 2]]) -> f64 {
        // Radius of the circle through three consecutive points, smallest.
        p.windows(3)
            .filter_map(|w| {
                let (a, b, c) = (dist(w[0], w[1]), dist(w[1], w[2]), dist(w[0], w[2]));
                let cr = (w[1][0] - w[0][0]) * (w[2][1] - w[0][1])
                    - (w[1][1] - w[0][1]) * (w[2][0] - w[0][0]);
                (cr.abs() > 1e-9).then(|| a * b * c / (2.0 * cr.abs()))
            })
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn dubins_words_join_poses_with_the_radius() {
        // A U-turn between two lines 30 m apart, and a cramped one 8 m apart.
        for gap in [30.0, 8.0] {
            let (a, b) = ([0.0, 0.0], [0.0, gap]);
            let words = dubins_csc(a, [1.0, 0.0], b, [-1.0, 0.0], 10.0);
            assert!(!words.is_empty());
            for w in &words {
                assert!(dist(w[0], a) < 1e-9 && dist(*w.last().unwrap(), b) < 1e-9);
                // Start and end tangent to the poses.
                assert!(unit(sub(w[1], w[0]))[0] > 0.9, "{gap}: {:?}", &w[..2]);
                let n = w.len();
                assert!(unit(sub(w[n - 1], w[n - 2]))[0] < -0.9);
                assert!(
                    turn_radius_of(w) > 10.0 - 1e-6,
                    "radius {}",
                    turn_radius_of(w)
                );
            }
            let best = words
                .iter()
                .map(|w| polyline_length(w))
                .fold(f64::MAX, f64::min);
            // The shortest U-turn is a semicircle of 10 m plus the straight.
            let expect = if gap >= 20.0 {
                PI * 10.0 + (gap - 20.0)
            } else {
                0.0
            };
            if gap >= 20.0 {
                assert!((best - expect).abs() < 0.5, "{best} vs {expect}");
            } else {
                assert!(best > PI * 10.0, "a cramped turn cannot be shorter");
            }
        }
    }

    #[test]
    fn lines_keep_the_overlap_on_a_flat_bottom() {
        // Flat 20 m, an area of 400 m × 300 m inside 500 m × 400 m of water
        // (room to turn). W = 64 m at 25 cm; θ = 2·atan(64/40).
        let d = model(500, 400, 1.0, |_, _| 20.0);
        let area = inset(&d, 50.0);
        let router = Router::new(&d, 0.0, 0.0);
        let p = plan(&d, &area, &cfg(0.25), &router, None);
        let ys: Vec<f64> = p
            .path
            .runs
            .iter()
            .filter(|r| r.logging && (r.points[0][1] - r.points[r.points.len() - 1][1]).abs() < 1.0)
            .map(|r| r.points[r.points.len() / 2][1])
            .collect();
        let mut ys2 = ys.clone();
        ys2.sort_by(f64::total_cmp);
        ys2.dedup_by(|a, b| (*a - *b).abs() < 1.0);
        // Each line is placed for the ideal 116° (swath 64 m, 10 % = 6.4 m
        // overlap) but flown at 120° (rounded up to 5°), whose upper edge is
        // 20·tan 60° = 34.64 m out: spacing 34.64 + 32 − 6.4 = 60.24 m (the
        // last line may run closer, along the far boundary).
        let expect = 20.0 * 60f64.to_radians().tan() + 32.0 - 6.4;
        let n = ys2.len();
        for (i, w) in ys2.windows(2).enumerate() {
            let s = w[1] - w[0];
            assert!(s < expect + 1.5, "spacing {s}");
            assert!(i + 2 == n || (s - expect).abs() < 1.5, "spacing {s}");
        }
        // The first line's lower edge overlaps the boundary by 10 % of the
        // swath: 32 − 6.4 m above it, less a planning cell.
        let b = d.bounds();
        let b = [b[0] + 50.0, b[1] + 50.0];
        assert!(
            (ys2[0] - b[1] - 25.6).abs() < 4.0,
            "first line at {}",
            ys2[0] - b[1]
        );
        assert!(
            p.predicted_coverage_pct > 99.5,
            "{}",
            p.predicted_coverage_pct
        );
        assert_eq!(p.routed_joins, 0);
    }

    #[test]
    fn shallow_water_closes_the_lines_up() {
        // 5 m deep: θ clamps at 150°, swath 2·5·tan 75° = 37.3 m < W = 64 m.
        let d = model(300, 300, 1.0, |_, _| 5.0);
        let router = Router::new(&d, 0.0, 0.0);
        let p = plan(&d, &full_area(&d), &cfg(0.25), &router, None);
        let mut ys: Vec<f64> = p
            .path
            .runs
            .iter()
            .filter(|r| r.logging)
            .map(|r| r.points[r.points.len() / 2][1])
            .collect();
        ys.sort_by(f64::total_cmp);
        ys.dedup_by(|a, b| (*a - *b).abs() < 1.0);
        let s = 2.0 * 5.0 * 75f64.to_radians().tan();
        let n = ys.len();
        for (i, w) in ys.windows(2).enumerate() {
            let g = w[1] - w[0];
            assert!(g < 0.9 * s + 1.5, "spacing {g}");
            assert!(i + 2 == n || (g - 0.9 * s).abs() < 1.5, "spacing {g}");
        }
        assert!(p
            .path
            .runs
            .iter()
            .filter(|r| r.logging)
            .all(|r| r.aperture_deg == 150.0));
    }

    #[test]
    fn lines_are_clipped_at_an_island_and_joins_stay_on_water() {
        let d = model(400, 300, 1.0, |x, y| {
            if (x - 200.0).abs() < 40.0 && (y - 150.0).abs() < 40.0 {
                f32::NAN
            } else {
                15.0
            }
        });
        let router = Router::new(&d, 0.0, 0.0);
        let p = plan(&d, &full_area(&d), &cfg(0.25), &router, None);
        for run in &p.path.runs {
            for w in run.points.windows(2) {
                assert!(router.clear(w[0], w[1]), "run crosses the island: {w:?}");
            }
        }
        assert!(
            p.predicted_coverage_pct > 99.0,
            "{}",
            p.predicted_coverage_pct
        );
        // Joins are Dubins turns that keep the radius, except the routed
        // ones the plan counts.
        let joins: Vec<&Run> = p.path.runs.iter().filter(|r| !r.logging).collect();
        let keep = joins
            .iter()
            .filter(|r| turn_radius_of(&r.points) > 10.0 - 1e-6)
            .count();
        assert!(
            keep + p.routed_joins >= joins.len(),
            "{keep} + {} < {}",
            p.routed_joins,
            joins.len()
        );
        assert!(keep > 0);
    }

    #[test]
    fn smoothing_never_rises_above_the_requirement() {
        let req: Vec<f64> = (0..60)
            .map(|k| {
                if (20..25).contains(&k) {
                    5.0
                } else {
                    30.0 + (k as f64 * 0.7).sin() * 4.0
                }
            })
            .collect();
        let v = smooth_below(&req, 1.0);
        for k in 0..60 {
            assert!(v[k] <= req[k] + 1e-9);
        }
        for w in v.windows(2) {
            assert!((w[1] - w[0]).abs() <= 1.5, "{w:?}");
        }
    }

    #[test]
    fn infill_target_is_the_gaps_only() {
        let d = model(200, 200, 1.0, |_, _| 20.0);
        let area = full_area(&d);
        let mut t = Target::over_area(&d, &area, 2.0);
        let all = t.count();
        let g = &t.grid;
        let gaps = GapRaster {
            grid: GridSpec {
                cell_m: 1.0,
                width: 10,
                height: 10,
                ..*g
            },
            gap: vec![true; 100],
            valid_cells: 100,
        };
        t.restrict_to(&gaps);
        assert!(
            t.count() > 0 && t.count() < all / 50,
            "{} of {all}",
            t.count()
        );
    }
}
