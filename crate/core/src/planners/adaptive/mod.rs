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
//! *Target.* A north-up grid of cells `c ≈ W/40` ([`TARGET_CELLS_PER_W`])
//! over the area; a cell needs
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
//! across its own local direction and raise the frontier. A station on
//! water that needs the line but lies in no sailed run (between stations
//! on land, or its steps to them cross land) can never be sailed by this
//! sweep: its frontier moves on to the swath it would have had, and its
//! target is left to the infill sweeps (held back, it pulled every next
//! line down to it and stopped the sweep).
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
//! *Design.* The target is decomposed into cells of one isobath direction
//! ([`cells`]); each cell is swept at the cheapest of its dominant isobath
//! and main axis (both senses), by survey length, turns and a penalty for
//! what it misses; the components left over are swept on their own. The
//! whole area at one heading (the ROI's longest boundary edge, the dominant
//! isobath, the main axis) competes, and the cheaper design is planned;
//! `--heading` fixes one heading for the whole area.
//!
//! *Order and joins.* The whole survey is one sequencing problem over
//! directed segments: greedy from the launch point (the cheapest Dubins
//! turn among the nearest few ends, a cell finished before the next), then
//! 2-opt and Or-opt ([`order`]). Joins are the shortest Dubins CSC path
//! (LSL, RSR, LSR, RSL) of radius `turn_radius_m` whose samples all lie on
//! navigable water; when none does (a line ending at a quay), the join is a
//! routed transit (`transit::Router`, A* on navigable water) and is counted
//! in [`AdaptivePlan::routed_joins`]. The Dubins words are
//! [`crate::geom::dubins`].

pub mod cells;
mod heading;
mod infill;
mod order;
mod sweep;
mod target;
#[cfg(test)]
mod tests;

pub use target::Target;

use super::{stage, PlanError, Planned, PlannerSpec, Setup};
use crate::config::sensor::SensorConfig;
use crate::config::PlanConfig;
use crate::geom::dubins::{sub, unit};
use crate::input::depth::DepthModel;
use crate::input::gaps::GapRaster;
use crate::progress::{Progress, Stage};
use crate::route::path::Path;
use crate::route::transit::Router;
use crate::seabed::EdgeCaster;
use geo::MultiPolygon;

/// Target cells per footprint width `W`. The cells must be small against
/// the swath in shallow water, not only against `W`: along a ragged shore
/// what the lines leave is notches between the shore's steps of a few tens
/// of m², and at `W/20` (3.2 m cells at 25 cm) a notch is a speck of under
/// `MIN_INFILL_CELLS` cells that gets no line. Medes cove, 25 cm: 99.09 %
/// at `W/20`, 99.49 % at `W/30`, 99.72 % at `W/40` (and 99.58 % at `W/20`
/// with no speck left out, for 12 % more path than at `W/40`).
pub const TARGET_CELLS_PER_W: f64 = 40.0;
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
/// A missed target cell costs this many times the shortest line that could
/// sweep it (its area / W) when headings are compared.
pub const MISSED_PENALTY: f64 = 3.0;
/// Sweeps over the components left after every cell is swept.
pub const LEFTOVER_ROUNDS: usize = 2;
/// Most leftover components swept per round (the largest first).
const MAX_LEFTOVERS: usize = 80;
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

impl From<&PlanConfig> for AdaptiveConfig {
    fn from(cfg: &PlanConfig) -> AdaptiveConfig {
        AdaptiveConfig {
            sensor: cfg.sensor.clone(),
            overlap: cfg.overlap,
            turn_radius_m: cfg.turn_radius_m,
            draft_m: cfg.draft_m,
            tide_m: cfg.tide_m,
            min_depth_m: cfg.min_depth_m,
            heading_deg: cfg.heading_deg,
            start_local: cfg.start_local,
        }
    }
}

pub const SPEC: PlannerSpec = PlannerSpec {
    path,
    multi_depth: false,
    depth_limited: false,
    edge_faces: false,
    sizes_for_clamp: true,
    infill: true,
};

/// The adaptive planner behind the common interface: [`plan`] on the
/// setup's area and gaps, with its heading and warnings.
fn path(s: &Setup, progress: &mut dyn Progress) -> Result<Planned, PlanError> {
    stage(progress, Stage::Lines, 0.0)?;
    let ap = plan(
        s.depth,
        s.area,
        &AdaptiveConfig::from(s.cfg),
        &s.router,
        s.gaps,
    );
    let heading_deg = match ap.heading_deg.rem_euclid(360.0) {
        h if h >= 360.0 - 1e-9 => 0.0,
        h => h,
    };
    let mut warnings = Vec::new();
    if ap.routed_joins > 0 {
        warnings.push(format!(
            "{} of the joins between adaptive lines had no room for a {:.0} m turn on safe water and follow a routed transit with sharper corners",
            ap.routed_joins, s.cfg.turn_radius_m
        ));
    }
    if ap.unreachable.0 > 0 {
        warnings.push(format!(
            "{} adaptive line(s) ({:.0} m) lie in water no safe route reaches from where the survey starts and were left out",
            ap.unreachable.0, ap.unreachable.1
        ));
    }
    if ap.path.runs.is_empty() {
        warnings.push(
            "nothing to survey: the target has no cells (no gaps, or no water in the ROI)".into(),
        );
    }
    Ok(Planned {
        path: ap.path,
        gates: Vec::new(),
        heading_deg,
        warnings,
        cells: ap.cells,
    })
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
    /// Segments (and their length, m) left out because no safe water
    /// reaches them from where the survey starts.
    pub unreachable: (usize, f64),
    /// The cells of the decomposition with the heading each was swept at
    /// (the leftover sweeps not included).
    pub cells: CellLayout,
}

/// One cell of the decomposition as planned.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CellReport {
    /// Line direction, degrees from grid north.
    pub heading_deg: f64,
    /// Target area of the cell, m².
    pub area_m2: f64,
    /// Survey segments of the cell (its infill included).
    pub lines: usize,
    /// Where to label the cell (a point on it), local metres.
    #[serde(skip)]
    pub label_at: [f64; 2],
}

/// The decomposition as planned: its cells and the lines between them.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CellLayout {
    pub cells: Vec<CellReport>,
    /// Boundaries between neighbouring cells, local metres (empty for one
    /// cell).
    pub dividers: Vec<[[f64; 2]; 2]>,
}

/// A survey segment: consecutive chunks of one aperture each.
#[derive(Clone, Debug)]
struct Segment {
    chunks: Vec<(Vec<[f64; 2]>, f64)>,
    infill: bool,
    /// The cell (or leftover part) the segment was swept in.
    group: usize,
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
            group: self.group,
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
    let cell = (w / TARGET_CELLS_PER_W)
        .max((bbox / 2.0e6).sqrt())
        .max(1e-3);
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
    if let Some(h) = cfg.heading_deg {
        return infill::plan_heading(&ctx, &target, h.rem_euclid(360.0));
    }
    // Two designs, the cheaper wins: the whole area at one heading (the best
    // of the area's candidates), and the decomposition, each cell at its own.
    let whole = vec![Part {
        target: target.clone(),
        headings: Headings::Fixed(heading::candidate_headings(depth, area, &target)),
        cells: target.count(),
    }];
    let mut best = survey(&ctx, &target, &whole);
    let cells = cells::decompose(depth, &target, w);
    if cells.len() > 1 {
        let parts = cell_parts(&cells);
        let d = survey(&ctx, &target, &parts);
        if d.cost < best.cost {
            best = d;
        }
    }
    let lines = best.segments.iter().filter(|s| !s.infill).count();
    let infill_lines = best.segments.len() - lines;
    let o = order::order_and_join(&ctx, best.segments);
    AdaptivePlan {
        path: o.path,
        heading_deg: best.cells.cells.first().map_or(0.0, |r| r.heading_deg),
        lines,
        infill_lines,
        routed_joins: o.routed,
        unreachable: (o.unreachable, o.unreachable_m),
        predicted_coverage_pct: best.predicted_coverage_pct,
        cells: best.cells,
    }
}

/// A design before ordering: its segments, its cells and its cost (the
/// survey and the greedy order's joins, estimated by Dubins lengths, plus
/// the missed area's penalty as in [`infill::cell_cost`]).
struct Design {
    segments: Vec<Segment>,
    cells: CellLayout,
    predicted_coverage_pct: f64,
    cost: f64,
}

/// A part of a design: its target and where its heading candidates come
/// from.
struct Part<'a> {
    target: Target,
    headings: Headings<'a>,
    /// Target cells of the part before earlier parts took their share.
    cells: u64,
}

/// The decomposition's cells as parts, each swept at its own headings.
fn cell_parts(cells: &[cells::Cell]) -> Vec<Part<'_>> {
    cells
        .iter()
        .map(|c| Part {
            target: c.target.clone(),
            headings: Headings::Cell(c),
            cells: c.cells,
        })
        .collect()
}

enum Headings<'a> {
    Fixed(Vec<f64>),
    /// The cell's isobath and axis (of what is left of it).
    Cell(&'a cells::Cell),
}

/// One design: each part swept at the cheapest of its candidate headings
/// (what earlier parts covered taken out), then the leftover components,
/// then the whole survey ordered and joined. Returns the plan and its cost
/// (path length plus the missed area's penalty, as [`infill::cell_cost`]).
fn survey(ctx: &Ctx, target: &Target, parts: &[Part]) -> Design {
    let mut covered = vec![false; target.need().len()];
    let mut segments: Vec<Segment> = Vec::new();
    let mut reports = Vec::new();
    let mut label = vec![usize::MAX; target.need().len()];
    let take = |t: &Target, cands: &[f64], covered: &mut Vec<bool>, segs: &mut Vec<Segment>| {
        let best = cands
            .iter()
            .map(|&h| (h, infill::sweep_cell(ctx, t, h)))
            .min_by(|a, b| a.1.cost.total_cmp(&b.1.cost).then(a.0.total_cmp(&b.0)))?;
        for (c, n) in covered.iter_mut().zip(&best.1.covered) {
            *c |= *n;
        }
        let n = best.1.segments.len();
        let group = segs.last().map_or(0, |s: &Segment| s.group + 1);
        segs.extend(best.1.segments.into_iter().map(|mut s| {
            s.group = group;
            s
        }));
        Some((best.0, n))
    };
    for part in parts {
        let mut t = part.target.clone();
        t.remove(&covered);
        t.drop_specks(MIN_INFILL_CELLS);
        if t.count() == 0 {
            continue;
        }
        let cands = match &part.headings {
            Headings::Fixed(h) => h.clone(),
            Headings::Cell(c) => heading::cell_headings(c, &t),
        };
        if let Some((h, lines)) = take(&t, &cands, &mut covered, &mut segments) {
            let gw = target.grid.width;
            for (r, c) in part.target.cells() {
                label[r * gw + c] = reports.len();
            }
            reports.push(CellReport {
                heading_deg: h,
                area_m2: part.cells as f64 * cell_area(target),
                lines,
                label_at: part.target.label_point().unwrap_or_default(),
            });
        }
    }
    // What the parts' sweeps left: each component on its own.
    for _ in 0..LEFTOVER_ROUNDS {
        let mut rest = target.clone();
        rest.remove(&covered);
        rest.drop_specks(MIN_INFILL_CELLS);
        let pieces = rest.split(MAX_LEFTOVERS);
        if pieces.is_empty() {
            break;
        }
        for t in pieces {
            let axis = t.axis_deg();
            let cands = [
                axis,
                (axis + 90.0) % 360.0,
                (axis + 180.0) % 360.0,
                (axis + 270.0) % 360.0,
            ];
            take(&t, &cands, &mut covered, &mut segments);
        }
    }
    let predicted_coverage_pct = infill::coverage_pct(target, &covered);
    let missed = target.uncovered(&covered) as f64;
    let cost =
        order::estimate(ctx, &segments) + MISSED_PENALTY * missed * cell_area(target) / ctx.w;
    let dividers = if reports.len() > 1 {
        cells::dividers(&target.grid, &label)
    } else {
        Vec::new()
    };
    Design {
        segments,
        cells: CellLayout {
            cells: reports,
            dividers,
        },
        predicted_coverage_pct,
        cost,
    }
}

fn cell_area(t: &Target) -> f64 {
    t.grid.cell_m * t.grid.cell_m
}
