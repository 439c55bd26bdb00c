//! Coverage: how much of the ROI a plan's legs actually survey.
//!
//! Owns: the coverage grid, the swath (footprint) and sounding (beam
//! density) metrics of `ALGORITHM.md` §5, and their statistics. One entry,
//! [`evaluate`].
//!
//! # Method
//!
//! *Grid.* A north-up grid at `resolution_m` over the ROI's bounding box
//! (local metres). A cell is **valid** when its centre is inside the ROI
//! (scanline mask, [`crate::geom::mask`]) and on water (`DepthModel::sample`).
//!
//! *Track.* Logging legs are pinged; transit legs only carry the vessel
//! along. Consecutive legs whose ends meet form one continuous track, so the
//! heading (the chord over a ±[`HEADING_HALF_WINDOW_M`] window of the path,
//! which keeps a zig-zag vertex from spinning the fan) and the tracking
//! error run smoothly across aperture changes.
//!
//! *Geometry of a beam.* The transducer sits `draft − tide` below the depth
//! datum, so the range below it is `z = depth − draft + tide`. A beam at
//! angle `φ` from nadir, in the vertical plane across track, reaches
//! horizontal distance `t` at range `t / tan φ`; it meets the seabed at the
//! first `t` where `g(t) = t − z(t)·tan φ ≥ 0`, with `z(t)` sampled from the
//! bilinear surface. The march steps by `max(h, −g / (1 + tan φ · S))`,
//! where `h` is half a depth cell and `S` bounds the seabed slope over the
//! model, so it never jumps over the first intersection of a surface with
//! slope ≤ S and lands on the root at once on a flat bottom.
//!
//! *Swath coverage* (the paper's metric). Fans every ≤ `r/2` along track.
//! The two edge beams (±θ/2) are marched and refined by bisection. The quad
//! between consecutive fans' edge points is filled by centre rule. A cell
//! counts *passes*: a hit starts a new pass unless the same cell was hit
//! within the last [`PASS_GAP_RESOLUTIONS`]·r of track, so the consecutive
//! fans of one sweep (and the pivot side of a turn) count once, while a
//! later sweep by the same leg (after a U-turn) counts again. The grid is
//! filled in row bands so the per-cell "last hit" memory stays bounded.
//! When an edge beam meets no seabed (it leaves the depth grid or enters
//! nodata), the edge falls back to the **flat-bottom edge at the nadir
//! depth**, but never nearer than the distance the beam travelled in
//! water; cells beyond the grid or on nodata are invalid anyway.
//!
//! *Sounding coverage* (hydrographic density). The real `beams` beams,
//! equiangular (angles evenly spread over the aperture) or equidistant
//! (evenly spread across track on a flat bottom at the nadir depth). Pings
//! follow at `speed · 2R/c`, R the slant range to the outer beam. Each side
//! of a fan walks the across-track seabed profile once and assigns all its
//! beams in angle order (O(profile samples + beams) per ping); each sounding
//! marks its cell. A cell is sounded with ≥ 1 sounding.
//!
//! *Tracking error.* An Ornstein–Uhlenbeck (AR(1)) cross-track offset with
//! standard deviation `track_error_m` and correlation length
//! [`TRACK_ERROR_CORRELATION_M`], sampled every metre of track from a
//! seeded splitmix64 generator and interpolated. splitmix64 is ten lines,
//! needs no dependency, and its output is pinned by this code, so a seed
//! reproduces a result across crate upgrades and on wasm. The offset moves
//! the transducer; the heading is taken from the planned track.

use crate::geom::mask::{for_each_span, for_each_span_ring, GridSpec};
use crate::input::depth::DepthModel;
use crate::route::legs::Leg;
use crate::seabed::{Cast, Caster, Seabed};
use geo::{BoundingRect, MultiPolygon};
use serde::Serialize;
use thiserror::Error;

pub use crate::seabed::EdgeCaster; // merge shim

/// Half-length of the path window whose chord gives a fan's heading, metres.
pub const HEADING_HALF_WINDOW_M: f64 = 2.5;
/// Correlation length of the cross-track tracking error, metres of track.
pub const TRACK_ERROR_CORRELATION_M: f64 = 20.0;
/// A cell hit again after more than this many resolutions of track since
/// its last hit counts as a new pass.
pub const PASS_GAP_RESOLUTIONS: f64 = 4.0;
/// Largest number of beams accepted.
pub const MAX_BEAMS: usize = 10_000;
/// Target size of one row band's "last hit" buffer, cells (4 bytes each).
const BAND_TARGET_CELLS: usize = 1 << 21;

/// How the beams of a fan are spread.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum BeamMode {
    /// Beam angles evenly spaced over the aperture.
    #[default]
    Equiangular,
    /// Beams evenly spaced across track on a flat bottom at nadir depth.
    Equidistant,
}

/// Settings of the coverage evaluation.
#[derive(Clone, Debug, PartialEq)]
pub struct CoverageConfig {
    /// Grid cell size, metres. Default 0.25.
    pub resolution_m: f64,
    /// Beams per ping for sounding coverage, 1..=10000. Default 256.
    pub beams: usize,
    /// Beam spreading. Default equiangular.
    pub beam_mode: BeamMode,
    /// Transducer depth below the waterline, metres. Default 0.
    pub draft_m: f64,
    /// Water level above the depth datum, metres. Default 0.
    pub tide_m: f64,
    /// Sound speed for the two-way travel time, m/s. Default 1500.
    pub sound_speed_ms: f64,
    /// Standard deviation of the cross-track tracking error, metres; 0 turns
    /// it off. Default 0.
    pub track_error_m: f64,
    /// Seed of the tracking error. Default 0.
    pub seed: u64,
    /// Refuse grids whose estimated working memory exceeds this. Default
    /// `None` (no limit).
    pub max_memory_bytes: Option<u64>,
    /// Also compute sounding coverage. Default true.
    pub sounding: bool,
}

impl Default for CoverageConfig {
    fn default() -> Self {
        CoverageConfig {
            resolution_m: 0.25,
            beams: 256,
            beam_mode: BeamMode::Equiangular,
            draft_m: 0.0,
            tide_m: 0.0,
            sound_speed_ms: 1500.0,
            track_error_m: 0.0,
            seed: 0,
            max_memory_bytes: None,
            sounding: true,
        }
    }
}

#[derive(Debug, Error, Clone, PartialEq)]
pub enum CoverageError {
    #[error("coverage resolution {resolution_m} m is not a positive number; give --resolution in metres, e.g. 0.25")]
    BadResolution { resolution_m: f64 },
    #[error("{beams} beams per ping is out of range; give --beams between 1 and 10000")]
    BadBeams { beams: usize },
    #[error("coverage setting {name} = {value} is not valid; {fix}")]
    BadSetting {
        name: &'static str,
        value: f64,
        fix: &'static str,
    },
    #[error("the region of interest is empty or not finite; give a polygon with area inside the depth raster")]
    EmptyRoi,
    #[error("no coverage cell is both inside the ROI and on valid depth; check that the ROI overlaps the raster's water and is in the same CRS")]
    NoValidCells,
    #[error("leg {leg_id}: {reason}; fix the plan or mark the leg as not logging")]
    BadLeg { leg_id: u32, reason: String },
    #[error("coverage grid of {width}×{height} cells at {resolution_m} m needs about {} MB, over the {} MB limit; use a coarser --resolution, a smaller ROI or a larger --max-memory", mb(*.estimate_bytes), mb(*.limit_bytes))]
    TooLarge {
        estimate_bytes: u64,
        limit_bytes: u64,
        width: usize,
        height: usize,
        resolution_m: f64,
    },
    #[error("could not allocate about {} MB for the coverage grid; use a coarser --resolution or a smaller ROI", mb(*.estimate_bytes))]
    OutOfMemory { estimate_bytes: u64 },
    #[error("coverage evaluation cancelled")]
    Cancelled,
}

fn mb(b: u64) -> u64 {
    b.div_ceil(1 << 20)
}

/// A fixed-length set of bits (one per grid cell), 64 to a word.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Bitset {
    words: Vec<u64>,
    len: usize,
}

impl Bitset {
    fn try_new(len: usize) -> Result<Self, CoverageError> {
        let n = len.div_ceil(64);
        Ok(Bitset {
            words: try_vec(n, 0u64)?,
            len,
        })
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Bit `i`; false past the end.
    #[inline]
    pub fn get(&self, i: usize) -> bool {
        i < self.len && (self.words[i >> 6] >> (i & 63)) & 1 == 1
    }

    #[inline]
    fn set(&mut self, i: usize) {
        self.words[i >> 6] |= 1 << (i & 63);
    }

    /// Sets bits `a..b`.
    fn set_range(&mut self, a: usize, b: usize) {
        for i in a..b {
            self.set(i);
        }
    }

    pub fn count_ones(&self) -> u64 {
        self.words.iter().map(|w| w.count_ones() as u64).sum()
    }

    /// The words, bit `i` at `words[i / 64] >> (i % 64)`.
    pub fn words(&self) -> &[u64] {
        &self.words
    }
}

fn try_vec<T: Clone>(n: usize, v: T) -> Result<Vec<T>, CoverageError> {
    let mut out = Vec::new();
    out.try_reserve_exact(n)
        .map_err(|_| CoverageError::OutOfMemory {
            estimate_bytes: (n * std::mem::size_of::<T>()) as u64,
        })?;
    out.resize(n, v);
    Ok(out)
}

/// The result of [`evaluate`]: rasters on `grid` (row-major, north row
/// first) and statistics.
#[derive(Clone, Debug)]
pub struct Coverage {
    pub grid: GridSpec,
    /// Swath passes per cell (saturating); 0 for gaps and invalid cells.
    pub passes: Vec<u16>,
    /// Cells inside the ROI on valid depth.
    pub valid: Bitset,
    /// Valid cells with at least one sounding (empty when sounding coverage
    /// was not asked for).
    pub sounded: Bitset,
    pub stats: CoverageStats,
}

/// Coverage statistics; percentages are of valid cells.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct CoverageStats {
    /// Valid cells swept by at least one swath, %.
    pub coverage_pct: f64,
    /// Valid cells with at least one sounding, % (0 when not computed).
    pub sounding_coverage_pct: f64,
    /// Valid cells swept by two or more passes, %.
    pub overlap_pct: f64,
    /// Soundings landing in valid cells / valid cells.
    pub soundings_per_cell: f64,
    pub valid_cells: u64,
    /// Area of valid cells no swath swept, m².
    pub gap_area_m2: f64,
    /// All soundings that reached the seabed (inside the ROI or not).
    pub soundings: u64,
    /// Pings of the sounding model (two-way-travel-time limited).
    pub pings: u64,
    /// Fans of the swath model (every ≤ r/2 along track).
    pub swath_fans: u64,
}

/// Evaluates the swath and sounding coverage of `legs` over `roi_local` (a
/// multipolygon in the depth model's *local* coordinates; leg vertices are
/// projected and converted with [`DepthModel::to_local`]).
///
/// `progress` receives the fraction done (0..=1) now and then; returning
/// `false` stops the evaluation with [`CoverageError::Cancelled`]. See the
/// module documentation for the method and its edge cases.
///
/// ```
/// use geo::{polygon, MultiPolygon};
/// use swathplan_core::coverage::{evaluate, CoverageConfig};
/// use swathplan_core::input::depth::{DepthModel, ValueConvention};
/// use swathplan_core::route::legs::Leg;
/// use swathplan_core::input::raster::{GeoTransform, Raster};
///
/// // A flat 20 m seabed, 100 m square, and one 90° line through it.
/// let t = GeoTransform { x0: 0.0, y0: 100.0, dx: 1.0, dy: 1.0 };
/// let raster = Raster { width: 100, height: 100, transform: t, epsg: None, values: vec![20.0; 10_000] };
/// let depth = DepthModel::from_raster(&raster, ValueConvention::Depth).unwrap();
/// let roi = MultiPolygon(vec![polygon![(x: -30.0, y: -30.0), (x: 30.0, y: -30.0), (x: 30.0, y: 30.0), (x: -30.0, y: 30.0)]]);
/// let leg = Leg {
///     leg_id: 1, planner: Planner::Bf, region: None, aperture_deg: 90.0, swath_m: 40.0,
///     depth_min_m: 20.0, depth_mean_m: 20.0, depth_max_m: 20.0, length_m: 90.0, heading_deg: 0.0,
///     speed_ms: 2.0, duration_s: 45.0, logging: true,
///     points_proj: vec![[50.0, 5.0], [50.0, 95.0]],
/// };
/// let cfg = CoverageConfig { resolution_m: 0.5, ..Default::default() };
/// let cov = evaluate(&depth, &roi, &[leg], &cfg, &mut |_| true).unwrap();
/// // The 40 m swath covers two thirds of the 60 m wide ROI.
/// assert!((cov.stats.coverage_pct - 66.7).abs() < 1.0);
/// ```
pub fn evaluate(
    depth: &DepthModel,
    roi_local: &MultiPolygon<f64>,
    legs: &[Leg],
    cfg: &CoverageConfig,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<Coverage, CoverageError> {
    check_config(cfg)?;
    let res = cfg.resolution_m;
    let grid = grid_over(roi_local, res)?;
    let track = Track::build(depth, legs)?;
    let ds_max = res / 2.0;
    let fans_est: f64 = track.logging_length_m / ds_max + 2.0 * legs.len() as f64;

    // Memory: estimate before allocating anything per cell.
    let cells = grid.cells().ok_or(CoverageError::OutOfMemory {
        estimate_bytes: u64::MAX,
    })?;
    let bits = (cells.div_ceil(64) * 8) as u64;
    let fixed = 2 * cells as u64
        + bits * if cfg.sounding { 2 } else { 1 }
        + (fans_est * std::mem::size_of::<Fan>() as f64) as u64
        + track.memory_bytes()
        + TrackError::memory_bytes(&track, cfg);
    let band_default = cells.min(BAND_TARGET_CELLS.max(grid.width));
    let band_cells = match cfg.max_memory_bytes {
        None => band_default,
        Some(limit) => {
            // One last-hit buffer (4 bytes a cell) per fill thread.
            let per_cell = 4 * fill_threads() as u64;
            let room = limit.saturating_sub(fixed) / per_cell;
            if room < grid.width as u64 {
                return Err(CoverageError::TooLarge {
                    estimate_bytes: fixed + per_cell * band_default as u64,
                    limit_bytes: limit,
                    width: grid.width,
                    height: grid.height,
                    resolution_m: res,
                });
            }
            band_default.min(room as usize)
        }
    };
    let band_rows = (band_cells / grid.width).max(1);

    let sounding_share = if cfg.sounding { 0.4 } else { 0.0 };
    let mut stage = Stage {
        progress,
        from: 0.0,
        span: 0.1,
        last: -1.0,
    };

    // Valid cells.
    let valid = valid_cells(depth, roi_local, &grid, &mut stage)?;
    let valid_cells = valid.count_ones();
    if valid_cells == 0 {
        return Err(CoverageError::NoValidCells);
    }

    let caster = Caster::new(depth, cfg.draft_m, cfg.tide_m, res);
    let terr = TrackError::new(&track, cfg)?;

    // Swath coverage.
    stage.next(0.15 * (1.0 - sounding_share) / 0.6);
    let fans = swath_fans(&track, legs, &caster, &terr, ds_max, &mut stage)?;
    stage.next(1.0 - sounding_share - stage.from);
    let passes = fill_passes(
        &grid,
        &valid,
        &fans,
        band_rows,
        res * PASS_GAP_RESOLUTIONS,
        &mut stage,
    )?;

    // Sounding coverage.
    let (mut sounded, mut pings, mut soundings, mut in_valid) =
        (Bitset::default(), 0u64, 0u64, 0u64);
    if cfg.sounding {
        stage.next(sounding_share);
        sounded = Bitset::try_new(cells)?;
        let mut sink = SoundingSink {
            grid: &grid,
            inv: 1.0 / grid.cell_m,
            valid: &valid,
            sounded: &mut sounded,
            all: 0,
            in_valid: 0,
        };
        pings = sound(&track, legs, &caster, &terr, cfg, &mut sink, &mut stage)?;
        soundings = sink.all;
        in_valid = sink.in_valid;
    }
    stage.report(1.0)?;

    let (mut covered, mut overlap) = (0u64, 0u64);
    for &p in &passes {
        covered += (p >= 1) as u64;
        overlap += (p >= 2) as u64;
    }
    let pct = |n: u64| 100.0 * n as f64 / valid_cells as f64;
    let stats = CoverageStats {
        coverage_pct: pct(covered),
        sounding_coverage_pct: pct(sounded.count_ones()),
        overlap_pct: pct(overlap),
        soundings_per_cell: in_valid as f64 / valid_cells as f64,
        valid_cells,
        gap_area_m2: (valid_cells - covered) as f64 * res * res,
        soundings,
        pings,
        swath_fans: fans.len() as u64,
    };
    Ok(Coverage {
        grid,
        passes,
        valid,
        sounded,
        stats,
    })
}

fn check_config(cfg: &CoverageConfig) -> Result<(), CoverageError> {
    if !(cfg.resolution_m > 0.0 && cfg.resolution_m.is_finite()) {
        return Err(CoverageError::BadResolution {
            resolution_m: cfg.resolution_m,
        });
    }
    if cfg.beams == 0 || cfg.beams > MAX_BEAMS {
        return Err(CoverageError::BadBeams { beams: cfg.beams });
    }
    let bad = |name, value, fix| Err(CoverageError::BadSetting { name, value, fix });
    if !(cfg.sound_speed_ms > 0.0 && cfg.sound_speed_ms.is_finite()) {
        return bad(
            "sound_speed_ms",
            cfg.sound_speed_ms,
            "give a sound speed in m/s, e.g. 1500",
        );
    }
    if !cfg.draft_m.is_finite() {
        return bad(
            "draft_m",
            cfg.draft_m,
            "give the transducer draft in metres",
        );
    }
    if !cfg.tide_m.is_finite() {
        return bad("tide_m", cfg.tide_m, "give the tide in metres");
    }
    if !(cfg.track_error_m >= 0.0 && cfg.track_error_m.is_finite()) {
        return bad(
            "track_error_m",
            cfg.track_error_m,
            "give a standard deviation ≥ 0 in metres (0 = off)",
        );
    }
    Ok(())
}

/// The grid over the ROI's bounding box, cells aligned to its north-west
/// corner.
fn grid_over(roi: &MultiPolygon<f64>, res: f64) -> Result<GridSpec, CoverageError> {
    let r = roi.bounding_rect().ok_or(CoverageError::EmptyRoi)?;
    let (min, max) = (r.min(), r.max());
    let (w, h) = ((max.x - min.x) / res, (max.y - min.y) / res);
    if !(w.is_finite() && h.is_finite() && w > 0.0 && h > 0.0) {
        return Err(CoverageError::EmptyRoi);
    }
    // Beyond 2^40 cells a side nothing could be allocated anyway.
    let lim = (1u64 << 40) as f64;
    if w.ceil() > lim || h.ceil() > lim {
        return Err(CoverageError::OutOfMemory {
            estimate_bytes: u64::MAX,
        });
    }
    Ok(GridSpec {
        x0: min.x + 0.5 * res,
        y0: max.y - 0.5 * res,
        cell_m: res,
        width: w.ceil() as usize,
        height: h.ceil() as usize,
    })
}

/// Reports progress within a stage that spans `[from, from + span]`.
struct Stage<'a> {
    progress: &'a mut dyn FnMut(f64) -> bool,
    from: f64,
    span: f64,
    last: f64,
}

impl Stage<'_> {
    fn next(&mut self, span: f64) {
        self.from += self.span;
        self.span = span;
    }

    /// `f` is the fraction of the current stage; calls through only every
    /// half per cent, so hot loops may call it freely.
    #[inline]
    fn at(&mut self, f: f64) -> Result<(), CoverageError> {
        let g = self.from + self.span * f.clamp(0.0, 1.0);
        if g - self.last >= 0.005 {
            self.report(g)?;
        }
        Ok(())
    }

    fn report(&mut self, g: f64) -> Result<(), CoverageError> {
        self.last = g;
        if (self.progress)(g.min(1.0)) {
            Ok(())
        } else {
            Err(CoverageError::Cancelled)
        }
    }
}

fn valid_cells(
    depth: &DepthModel,
    roi: &MultiPolygon<f64>,
    grid: &GridSpec,
    stage: &mut Stage,
) -> Result<Bitset, CoverageError> {
    let mut valid = Bitset::try_new(grid.cells().unwrap_or(0))?;
    let all_water = depth.stats.valid_cells == depth.width * depth.height;
    // Columns whose centres are strictly inside the depth model's sampling
    // domain; with no nodata at all, `sample` is Some for every one of them.
    let [bx0, by0, bx1, by1] = depth.bounds();
    let inside_x = |c: usize| {
        let x = grid.col_x(c);
        x > bx0 && x < bx1
    };
    let seabed = Seabed::new(depth);
    let mut cancelled = None;
    for_each_span(roi, grid, |row, a, b| {
        if cancelled.is_some() {
            return;
        }
        if let Err(e) = stage.at(row as f64 / grid.height as f64) {
            cancelled = Some(e);
            return;
        }
        let y = grid.row_y(row);
        let base = row * grid.width;
        if all_water && y > by0 && y < by1 && inside_x(a) && inside_x(b - 1) {
            valid.set_range(base + a, base + b);
        } else {
            for c in a..b {
                if seabed.sample(grid.col_x(c), y).is_some() {
                    valid.set(base + c);
                }
            }
        }
    });
    match cancelled {
        Some(e) => Err(e),
        None => Ok(valid),
    }
}

// ---------------------------------------------------------------------------
// Track: the legs in local coordinates, with arc length.

/// One leg's share of a continuous run of the track.
struct LegSpan {
    leg: usize,
    run: usize,
    /// Run-local arc length of the leg's start and end, metres.
    s0: f64,
    s1: f64,
}

/// A continuous polyline made of consecutive legs.
struct Run {
    pts: Vec<[f64; 2]>,
    /// Cumulative arc length at each point.
    cum: Vec<f64>,
    /// Global arc length (for the tracking error) of the run's start.
    offset: f64,
}

struct Track {
    runs: Vec<Run>,
    spans: Vec<LegSpan>,
    logging_length_m: f64,
    total_length_m: f64,
}

impl Track {
    fn build(depth: &DepthModel, legs: &[Leg]) -> Result<Track, CoverageError> {
        let mut runs: Vec<Run> = Vec::new();
        let mut spans = Vec::new();
        let (mut logging_length_m, mut global) = (0.0, 0.0);
        for (i, leg) in legs.iter().enumerate() {
            if leg.logging && !(leg.aperture_deg > 0.0 && leg.aperture_deg < 180.0) {
                return Err(CoverageError::BadLeg {
                    leg_id: leg.leg_id,
                    reason: format!("aperture {}° is not between 0° and 180°", leg.aperture_deg),
                });
            }
            let pts: Vec<[f64; 2]> = leg
                .points_proj
                .iter()
                .map(|p| depth.to_local(p[0], p[1]))
                .collect();
            if pts.iter().any(|p| !(p[0].is_finite() && p[1].is_finite())) {
                return Err(CoverageError::BadLeg {
                    leg_id: leg.leg_id,
                    reason: "a vertex is not finite".into(),
                });
            }
            if pts.len() < 2 {
                continue;
            }
            // Join the previous run when this leg starts where it ended.
            let joins = runs.last().is_some_and(|r| {
                let e = r.pts[r.pts.len() - 1];
                (e[0] - pts[0][0]).hypot(e[1] - pts[0][1]) < 1e-6
            });
            if !joins {
                if let Some(r) = runs.last() {
                    let e = r.pts[r.pts.len() - 1];
                    global += (e[0] - pts[0][0]).hypot(e[1] - pts[0][1]);
                }
                runs.push(Run {
                    pts: vec![pts[0]],
                    cum: vec![0.0],
                    offset: global,
                });
            }
            let run = runs.len() - 1;
            let r = &mut runs[run];
            let s0 = r.cum[r.cum.len() - 1];
            for p in &pts[1..] {
                let q = r.pts[r.pts.len() - 1];
                let d = (p[0] - q[0]).hypot(p[1] - q[1]);
                if d > 0.0 {
                    let s = r.cum[r.cum.len() - 1] + d;
                    r.pts.push(*p);
                    r.cum.push(s);
                }
            }
            let s1 = r.cum[r.cum.len() - 1];
            global += s1 - s0;
            if leg.logging {
                logging_length_m += s1 - s0;
            }
            spans.push(LegSpan {
                leg: i,
                run,
                s0,
                s1,
            });
        }
        Ok(Track {
            runs,
            spans,
            logging_length_m,
            total_length_m: global,
        })
    }

    fn memory_bytes(&self) -> u64 {
        self.runs
            .iter()
            .map(|r| r.pts.len() as u64 * 24)
            .sum::<u64>()
            + self.spans.len() as u64 * 32
    }
}

impl Run {
    /// Position at run-local arc length `s` (clamped to the run).
    fn at(&self, s: f64) -> [f64; 2] {
        let n = self.cum.len();
        let i = self.cum.partition_point(|&c| c <= s).clamp(1, n - 1);
        let (a, b) = (self.pts[i - 1], self.pts[i]);
        let l = self.cum[i] - self.cum[i - 1];
        let f = if l > 0.0 {
            ((s - self.cum[i - 1]) / l).clamp(0.0, 1.0)
        } else {
            0.0
        };
        [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])]
    }

    /// Unit heading at `s`: the chord over ±`HEADING_HALF_WINDOW_M`.
    fn heading(&self, s: f64) -> [f64; 2] {
        let len = self.cum[self.cum.len() - 1];
        let a = self.at((s - HEADING_HALF_WINDOW_M).max(0.0));
        let b = self.at((s + HEADING_HALF_WINDOW_M).min(len));
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let n = dx.hypot(dy);
        if n > 1e-9 {
            [dx / n, dy / n]
        } else {
            // A window folded onto itself (a full reversal): local segment.
            let i = self
                .cum
                .partition_point(|&c| c <= s)
                .clamp(1, self.cum.len() - 1);
            let (p, q) = (self.pts[i - 1], self.pts[i]);
            let n = (q[0] - p[0]).hypot(q[1] - p[1]).max(1e-300);
            [(q[0] - p[0]) / n, (q[1] - p[1]) / n]
        }
    }
}

// ---------------------------------------------------------------------------
// Tracking error.

/// splitmix64 (Steele, Lea & Flood 2014): tiny, fast, fully determined here.
pub(crate) struct SplitMix64(pub u64);

impl SplitMix64 {
    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in (0, 1].
    fn next_open01(&mut self) -> f64 {
        ((self.next_u64() >> 11) + 1) as f64 / (1u64 << 53) as f64
    }

    /// Standard normal (Box–Muller, one of the pair).
    fn normal(&mut self) -> f64 {
        let (u, v) = (self.next_open01(), self.next_open01());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// Cross-track offset as a function of global arc length.
struct TrackError {
    step: f64,
    vals: Vec<f64>,
}

impl TrackError {
    const STEP_M: f64 = 1.0;

    fn memory_bytes(track: &Track, cfg: &CoverageConfig) -> u64 {
        if cfg.track_error_m > 0.0 {
            8 * (track.total_length_m / Self::STEP_M + 2.0) as u64
        } else {
            0
        }
    }

    fn new(track: &Track, cfg: &CoverageConfig) -> Result<TrackError, CoverageError> {
        let sigma = cfg.track_error_m;
        if sigma <= 0.0 {
            return Ok(TrackError {
                step: Self::STEP_M,
                vals: Vec::new(),
            });
        }
        let n = (track.total_length_m / Self::STEP_M).ceil() as usize + 2;
        let mut vals = try_vec(n, 0.0)?;
        let mut rng = SplitMix64(cfg.seed);
        let rho = (-Self::STEP_M / TRACK_ERROR_CORRELATION_M).exp();
        let innov = sigma * (1.0 - rho * rho).sqrt();
        let mut e = sigma * rng.normal();
        for v in &mut vals {
            *v = e;
            e = rho * e + innov * rng.normal();
        }
        Ok(TrackError {
            step: Self::STEP_M,
            vals,
        })
    }

    #[inline]
    fn at(&self, s: f64) -> f64 {
        if self.vals.is_empty() {
            return 0.0;
        }
        let f = (s / self.step).max(0.0);
        let i = (f as usize).min(self.vals.len() - 2);
        let w = (f - i as f64).clamp(0.0, 1.0);
        self.vals[i] * (1.0 - w) + self.vals[i + 1] * w
    }
}

// ---------------------------------------------------------------------------
// Swath coverage.

/// The two edge points of one fan of the swath model.
#[derive(Clone, Copy, Debug)]
struct Fan {
    port: [f64; 2],
    stbd: [f64; 2],
    /// Global arc length, metres.
    s: f64,
    /// Consecutive fans with the same stretch id are joined by a footprint;
    /// `u32::MAX` marks a fan without seabed at nadir.
    stretch: u32,
}

/// Edge points of every fan, in track order.
fn swath_fans(
    track: &Track,
    legs: &[Leg],
    caster: &Caster,
    terr: &TrackError,
    ds_max: f64,
    stage: &mut Stage,
) -> Result<Vec<Fan>, CoverageError> {
    let mut fans = Vec::new();
    let mut stretch = 0u32;
    let mut prev: Option<(usize, f64)> = None; // (run, s1) of the previous logging leg
    let total = track.logging_length_m.max(1e-9);
    let mut done = 0.0;
    for sp in &track.spans {
        let leg = &legs[sp.leg];
        if !leg.logging {
            continue;
        }
        let len = sp.s1 - sp.s0;
        if !prev.is_some_and(|(run, s1)| run == sp.run && s1 == sp.s0) {
            stretch += 1;
        }
        prev = Some((sp.run, sp.s1));
        let run = &track.runs[sp.run];
        let n = (len / ds_max).ceil().max(1.0) as usize;
        let tan = (0.5 * leg.aperture_deg.to_radians()).tan();
        for i in 0..=n {
            let s = sp.s0 + len * i as f64 / n as f64;
            let sg = run.offset + s;
            let hd = run.heading(s);
            let stbd_u = [hd[1], -hd[0]];
            let port_u = [-hd[1], hd[0]];
            let e = terr.at(sg);
            let c = run.at(s);
            let p = [c[0] + e * stbd_u[0], c[1] + e * stbd_u[1]];
            let mut fan = Fan {
                port: p,
                stbd: p,
                s: sg,
                stretch: u32::MAX,
            };
            if let Some(z0) = caster.z(p[0], p[1]).filter(|&z| z > 0.0) {
                let flat = z0 * tan;
                let edge = |u: [f64; 2]| {
                    let t = match caster.cast(p, u, tan, z0) {
                        Cast::Hit { t, .. } => t,
                        Cast::Lost { t } => t.max(flat),
                    };
                    [p[0] + u[0] * t, p[1] + u[1] * t]
                };
                fan.port = edge(port_u);
                fan.stbd = edge(stbd_u);
                fan.stretch = stretch;
            }
            fans.push(fan);
            if fans.len() % 1024 == 0 {
                stage.at((done + len * i as f64 / n as f64) / total)?;
            }
        }
        done += len;
    }
    Ok(fans)
}

/// Fills the footprints between consecutive fans into a passes raster,
/// band by band. Bands are independent (each owns its rows of `passes` and
/// its own last-hit buffer), so natively they run on up to
/// [`fill_threads`] threads in rounds, with progress and cancellation
/// between rounds; in wasm there is one thread.
fn fill_passes(
    grid: &GridSpec,
    valid: &Bitset,
    fans: &[Fan],
    band_rows: usize,
    gap_m: f64,
    stage: &mut Stage,
) -> Result<Vec<u16>, CoverageError> {
    let w = grid.width;
    let mut passes = try_vec(grid.cells().unwrap_or(0), 0u16)?;
    let band_len = band_rows * w;
    let threads = fill_threads().min(grid.height.div_ceil(band_rows)).max(1);
    let mut lasts = Vec::with_capacity(threads);
    for _ in 0..threads {
        lasts.push(try_vec(band_len, f32::NEG_INFINITY)?);
    }
    let strips = strips(fans);
    let strips = &strips[..];
    let mut bands: Vec<(usize, &mut [u16])> = passes.chunks_mut(band_len).enumerate().collect();
    let nbands = bands.len();
    let mut done = 0;
    for round in bands.chunks_mut(threads) {
        if threads == 1 {
            for (bi, chunk) in round.iter_mut() {
                fill_band(
                    grid,
                    valid,
                    strips,
                    *bi * band_rows,
                    gap_m,
                    chunk,
                    &mut lasts[0],
                );
            }
        } else {
            std::thread::scope(|sc| {
                for ((bi, chunk), last) in round.iter_mut().zip(lasts.iter_mut()) {
                    let r0 = *bi * band_rows;
                    sc.spawn(move || fill_band(grid, valid, strips, r0, gap_m, chunk, last));
                }
            });
        }
        done += round.len();
        stage.at(done as f64 / nbands as f64)?;
    }
    drop(bands);
    Ok(passes)
}

/// Worker threads for the swath fill: the machine's parallelism natively
/// (at most 8), one in wasm.
fn fill_threads() -> usize {
    if cfg!(target_arch = "wasm32") {
        1
    } else {
        std::thread::available_parallelism()
            .map_or(1, |n| n.get())
            .min(8)
    }
}

/// Fans per strip at most (a strip of `STRIP_FANS` fans has
/// `STRIP_FANS − 1` quads and `2·STRIP_FANS` vertices).
const STRIP_FANS: usize = 8;

/// The footprint of a run of consecutive fans as one polygon:
/// `port_0 … port_k, stbd_k … stbd_0` (padded by repeating the last fan,
/// which adds only zero-length edges). Filling one strip instead of its
/// quads touches each row once instead of once per quad — the fill is
/// dominated by per-row work on quads thinner than a cell.
struct Strip {
    ring: [[f64; 2]; 2 * STRIP_FANS],
    ymin: f64,
    ymax: f64,
    /// Track distance of the first and last fan.
    s0: f64,
    s1: f64,
}

/// Groups consecutive fans into strips. A strip is only formed where it is
/// exactly the union of its quads: both edge chains strictly advance along
/// the strip's direction and stay on their own side (a monotone, simple
/// polygon), and the fan turns by less than ~10°; elsewhere (turns, folds
/// on rough seabed) strips hold a single quad, filled as before.
fn strips(fans: &[Fan]) -> Vec<Strip> {
    let mut out = Vec::with_capacity(fans.len() / (STRIP_FANS - 1) + 16);
    let mut i = 0;
    while i + 1 < fans.len() {
        let (a, b) = (&fans[i], &fans[i + 1]);
        if a.stretch != b.stretch || a.stretch == u32::MAX {
            i += 1;
            continue;
        }
        // Extend from fan i while the strip stays simple.
        let mut j = i + 1;
        while j + 1 < fans.len()
            && j + 1 - i < STRIP_FANS
            && fans[j + 1].stretch == a.stretch
            && strip_ok(&fans[i..=j + 1])
        {
            j += 1;
        }
        if j > i + 1 && !strip_ok(&fans[i..=j]) {
            j = i + 1;
        }
        let run = &fans[i..=j];
        let mut ring = [[0.0; 2]; 2 * STRIP_FANS];
        for k in 0..STRIP_FANS {
            let f = &run[k.min(run.len() - 1)];
            ring[k] = f.port;
            ring[2 * STRIP_FANS - 1 - k] = f.stbd;
        }
        let (mut ymin, mut ymax) = (f64::INFINITY, f64::NEG_INFINITY);
        for p in &ring {
            ymin = ymin.min(p[1]);
            ymax = ymax.max(p[1]);
        }
        out.push(Strip {
            ring,
            ymin,
            ymax,
            s0: run[0].s,
            s1: run[run.len() - 1].s,
        });
        i = j;
    }
    out
}

/// Is the polygon over `run` (≥ 2 fans) monotone and simple?
fn strip_ok(run: &[Fan]) -> bool {
    if run.len() == 2 {
        return true; // a single quad: filled even-odd as always
    }
    let (f, l) = (&run[0], &run[run.len() - 1]);
    let c0 = [(f.port[0] + f.stbd[0]) / 2.0, (f.port[1] + f.stbd[1]) / 2.0];
    let c1 = [(l.port[0] + l.stbd[0]) / 2.0, (l.port[1] + l.stbd[1]) / 2.0];
    let (dx, dy) = (c1[0] - c0[0], c1[1] - c0[1]);
    let len = dx.hypot(dy);
    if len <= 0.0 {
        return false;
    }
    let h = [dx / len, dy / len];
    let along = |p: [f64; 2]| p[0] * h[0] + p[1] * h[1];
    // Port lies to the left of the direction of travel: cross > 0.
    let left = |p: [f64; 2], q: [f64; 2]| h[0] * (p[1] - q[1]) - h[1] * (p[0] - q[0]);
    let (w0, w1) = (
        [f.port[0] - f.stbd[0], f.port[1] - f.stbd[1]],
        [l.port[0] - l.stbd[0], l.port[1] - l.stbd[1]],
    );
    let cos_turn =
        (w0[0] * w1[0] + w0[1] * w1[1]) / (w0[0].hypot(w0[1]) * w1[0].hypot(w1[1])).max(1e-300);
    if cos_turn < 0.985 {
        return false;
    }
    for w in run.windows(2) {
        if along(w[1].port) <= along(w[0].port) || along(w[1].stbd) <= along(w[0].stbd) {
            return false;
        }
    }
    run.iter().all(|fan| left(fan.port, fan.stbd) > 0.0)
}

/// One band of rows starting at `r0`; `out` holds exactly its rows.
fn fill_band(
    grid: &GridSpec,
    valid: &Bitset,
    strips: &[Strip],
    r0: usize,
    gap_m: f64,
    out: &mut [u16],
    last: &mut [f32],
) {
    let w = grid.width;
    let r1 = r0 + out.len() / w;
    // Band in y, with a cell of margin (the exact test is per row).
    let y_top = grid.row_y(r0) + grid.cell_m;
    let y_bot = grid.row_y(r1 - 1) - grid.cell_m;
    // Track distance at which each cell of this band was last swept (the
    // end of the strip that swept it). A strip starting within `gap_m` of
    // that continues the same pass. With strips the effective gap lies
    // between `gap_m` and `gap_m` + 2 strip lengths (≤ 3.5·r each), which
    // changes overlap figures only where the track folds back on itself. Storing the distance itself keeps the
    // inner loop free of random loads; f32 resolves centimetres up to
    // ~100 km of track, far below the pass gap.
    last.fill(f32::NEG_INFINITY);
    let gap = gap_m as f32;
    let base = r0 * w;
    for st in strips {
        if st.ymax < y_bot || st.ymin > y_top {
            continue;
        }
        let (s0, s1) = (st.s0 as f32, st.s1 as f32);
        for_each_span_ring(&st.ring, grid, r0..r1, |row, c0, c1| {
            let off = row * w;
            for i in off + c0..off + c1 {
                if !valid.get(i) {
                    continue;
                }
                let l = &mut last[i - base];
                if s0 - *l > gap {
                    out[i - base] = out[i - base].saturating_add(1);
                }
                *l = s1;
            }
        });
    }
}

// ---------------------------------------------------------------------------
// Sounding coverage.

/// Positive beam tangents of one side of a symmetric fan, ascending, and
/// whether there is a nadir beam (odd beam count).
fn fan_tans(beams: usize, aperture_deg: f64, mode: BeamMode) -> (Vec<f64>, bool) {
    let half = 0.5 * aperture_deg.to_radians();
    if beams == 1 {
        return (Vec::new(), true);
    }
    let m = (beams - 1) as f64;
    let tans = (0..beams)
        .map(|i| {
            let f = 2.0 * i as f64 / m - 1.0; // −1 ..= 1
            match mode {
                BeamMode::Equiangular => (f * half).tan(),
                BeamMode::Equidistant => f * half.tan(),
            }
        })
        .filter(|&t| t > 1e-12)
        .collect();
    (tans, beams % 2 == 1)
}

struct SoundingSink<'a> {
    grid: &'a GridSpec,
    /// 1 / cell size.
    inv: f64,
    valid: &'a Bitset,
    sounded: &'a mut Bitset,
    all: u64,
    in_valid: u64,
}

impl SoundingSink<'_> {
    #[inline]
    fn add(&mut self, x: f64, y: f64) {
        self.all += 1;
        // Truncation is floor for the non-negative values let through.
        let c = (x - self.grid.x0) * self.inv + 0.5;
        let r = (self.grid.y0 - y) * self.inv + 0.5;
        if c >= 0.0 && r >= 0.0 && c < self.grid.width as f64 && r < self.grid.height as f64 {
            let i = r as usize * self.grid.width + c as usize;
            if self.valid.get(i) {
                self.in_valid += 1;
                self.sounded.set(i);
            }
        }
    }
}

/// Runs the sounding model over every logging leg; returns the ping count.
fn sound(
    track: &Track,
    legs: &[Leg],
    caster: &Caster,
    terr: &TrackError,
    cfg: &CoverageConfig,
    sink: &mut SoundingSink,
    stage: &mut Stage,
) -> Result<u64, CoverageError> {
    let c = cfg.sound_speed_ms;
    let mut pings = 0u64;
    let mut carry: Option<(usize, f64)> = None; // (run, next s) across joined legs
    let mut interval = 2.0 * caster.depth.stats.mean_m.max(1.0) / c;
    let total = track.logging_length_m.max(1e-9);
    let mut done = 0.0;
    for sp in &track.spans {
        let leg = &legs[sp.leg];
        if !leg.logging {
            carry = None;
            continue;
        }
        let (tans, nadir) = fan_tans(cfg.beams, leg.aperture_deg, cfg.beam_mode);
        let tan_out = tans.last().copied().unwrap_or(0.0);
        let speed = leg.speed_ms.max(0.1);
        let run = &track.runs[sp.run];
        let mut s = match carry {
            Some((r, s)) if r == sp.run && s >= sp.s0 => s,
            _ => sp.s0,
        };
        while s <= sp.s1 {
            let sg = run.offset + s;
            let hd = run.heading(s);
            let stbd_u = [hd[1], -hd[0]];
            let port_u = [-hd[1], hd[0]];
            let e = terr.at(sg);
            let cen = run.at(s);
            let p = [cen[0] + e * stbd_u[0], cen[1] + e * stbd_u[1]];
            pings += 1;
            if let Some(z0) = caster.z(p[0], p[1]).filter(|&z| z > 0.0) {
                if nadir {
                    sink.add(p[0], p[1]);
                }
                let flat = z0 * (1.0 + tan_out * tan_out).sqrt();
                let mut r_out = 0.0f64;
                for u in [port_u, stbd_u] {
                    let outer = caster.fan_side(p, u, &tans, z0, |t, _| {
                        sink.add(p[0] + u[0] * t, p[1] + u[1] * t)
                    });
                    r_out = r_out.max(outer.map_or(flat, |(t, z)| t.hypot(z)));
                }
                if tans.is_empty() {
                    r_out = z0;
                }
                interval = 2.0 * r_out / c;
            }
            s += (speed * interval).max(1e-6);
            if pings % 256 == 0 {
                stage.at((done + s - sp.s0) / total)?;
            }
        }
        carry = Some((sp.run, s));
        done += sp.s1 - sp.s0;
    }
    Ok(pings)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Planner;
    use crate::input::depth::ValueConvention;
    use crate::input::raster::{GeoTransform, Raster};
    use geo::{LineString, Polygon};

    /// A 1 m grid, 240 × 240 cells, depth `f(x, y)` in local coordinates
    /// (the local origin is the raster centre, so local x, y ∈ [−120, 120]).
    fn model(f: impl Fn(f64, f64) -> f64) -> DepthModel {
        let (w, h) = (240, 240);
        let t = GeoTransform {
            x0: 500_000.0,
            y0: 4_600_000.0,
            dx: 1.0,
            dy: 1.0,
        };
        let values = (0..w * h)
            .map(|i| {
                let (c, r) = (i % w, i / w);
                let (x, y) = ((c as f64 + 0.5) - 120.0, 120.0 - (r as f64 + 0.5));
                f(x, y) as f32
            })
            .collect();
        let raster = Raster {
            width: w,
            height: h,
            transform: t,
            epsg: Some(32631),
            values,
        };
        DepthModel::from_raster(&raster, ValueConvention::Depth).unwrap()
    }

    fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> MultiPolygon<f64> {
        let ring = LineString::from(vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1)]);
        MultiPolygon(vec![Polygon::new(ring, vec![])])
    }

    fn leg(depth: &DepthModel, id: u32, aperture_deg: f64, pts_local: &[[f64; 2]]) -> Leg {
        Leg {
            leg_id: id,
            planner: Planner::Bf,
            region: None,
            aperture_deg,
            swath_m: 0.0,
            depth_min_m: 0.0,
            depth_mean_m: 0.0,
            depth_max_m: 0.0,
            length_m: 0.0,
            heading_deg: 0.0,
            speed_ms: 2.0,
            duration_s: 0.0,
            logging: true,
            points_proj: pts_local.iter().map(|&p| depth.to_projected(p)).collect(),
        }
    }

    fn cfg(res: f64) -> CoverageConfig {
        CoverageConfig {
            resolution_m: res,
            sounding: false,
            ..Default::default()
        }
    }

    fn run(
        depth: &DepthModel,
        roi: &MultiPolygon<f64>,
        legs: &[Leg],
        cfg: &CoverageConfig,
    ) -> Coverage {
        let cov = evaluate(depth, roi, legs, cfg, &mut |f| {
            assert!((0.0..=1.0).contains(&f));
            true
        })
        .unwrap();
        sanity_check(&cov);
        cov
    }

    /// Invariants of a result: passes only on valid cells, stats agree.
    fn sanity_check(cov: &Coverage) {
        let n = cov.grid.cells().unwrap();
        assert_eq!(cov.passes.len(), n);
        assert_eq!(cov.valid.len(), n);
        let mut covered = 0;
        for (i, &p) in cov.passes.iter().enumerate() {
            assert!(p == 0 || cov.valid.get(i), "passes on invalid cell {i}");
            covered += (p > 0) as u64;
            assert!(!cov.sounded.get(i) || cov.valid.get(i));
        }
        let st = cov.stats;
        assert_eq!(st.valid_cells, cov.valid.count_ones());
        assert!((st.coverage_pct - 100.0 * covered as f64 / st.valid_cells as f64).abs() < 1e-9);
        assert!(st.overlap_pct <= st.coverage_pct && st.coverage_pct <= 100.0);
    }

    /// Columns covered in row `row`, as local x of the first and last centre.
    fn covered_x(cov: &Coverage, row: usize) -> (f64, f64, usize) {
        let w = cov.grid.width;
        let cols: Vec<usize> = (0..w).filter(|&c| cov.passes[row * w + c] > 0).collect();
        (
            cov.grid.col_x(cols[0]),
            cov.grid.col_x(*cols.last().unwrap()),
            cols.len(),
        )
    }

    #[test]
    fn flat_straight_line_strip_width() {
        let d = model(|_, _| 20.0);
        let roi = rect(-60.0, -50.0, 60.0, 50.0);
        for (ap, res) in [(90.0, 0.5), (120.0, 0.25), (60.0, 0.3)] {
            let cov = run(
                &d,
                &roi,
                &[leg(&d, 1, ap, &[[0.0, -90.0], [0.0, 90.0]])],
                &cfg(res),
            );
            let want = 2.0 * 20.0 * (0.5f64 * ap).to_radians().tan();
            let (_, _, n) = covered_x(&cov, cov.grid.height / 2);
            assert!(
                (n as f64 * res - want).abs() <= res,
                "aperture {ap}: {} vs {want}",
                n as f64 * res
            );
            assert_eq!(cov.stats.overlap_pct, 0.0);
        }
    }

    #[test]
    fn draft_and_tide_change_the_range() {
        let d = model(|_, _| 22.0);
        let roi = rect(-60.0, -50.0, 60.0, 50.0);
        let c = CoverageConfig {
            draft_m: 3.0,
            tide_m: 1.0,
            ..cfg(0.25)
        };
        let cov = run(
            &d,
            &roi,
            &[leg(&d, 1, 90.0, &[[0.0, -90.0], [0.0, 90.0]])],
            &c,
        );
        let (_, _, n) = covered_x(&cov, cov.grid.height / 2);
        assert!((n as f64 * 0.25 - 40.0).abs() <= 0.25);
    }

    #[test]
    fn lines_at_swath_spacing_leave_no_gap_and_no_overlap() {
        let d = model(|_, _| 20.0);
        let roi = rect(-40.0, -50.0, 40.0, 50.0);
        let legs = [
            leg(&d, 1, 90.0, &[[-20.0, -90.0], [-20.0, 90.0]]),
            leg(&d, 2, 90.0, &[[20.0, 90.0], [20.0, -90.0]]),
        ];
        let res = 0.5;
        let cov = run(&d, &roi, &legs, &cfg(res));
        let one_col = 100.0 * res / 80.0;
        assert!(cov.stats.coverage_pct >= 100.0 - one_col, "{:?}", cov.stats);
        assert!(cov.stats.overlap_pct <= one_col, "{:?}", cov.stats);
    }

    #[test]
    fn narrow_aperture_leaves_the_predicted_gap() {
        let d = model(|_, _| 20.0);
        let roi = rect(-40.0, -50.0, 40.0, 50.0);
        let legs = [
            leg(&d, 1, 60.0, &[[-20.0, -90.0], [-20.0, 90.0]]),
            leg(&d, 2, 60.0, &[[20.0, 90.0], [20.0, -90.0]]),
        ];
        let res = 0.25;
        let cov = run(&d, &roi, &legs, &cfg(res));
        let swath = 40.0 * 30f64.to_radians().tan();
        let gap_m2 = (80.0 - 2.0 * swath) * 100.0;
        // Four strip edges, each within one cell column.
        assert!(
            (cov.stats.gap_area_m2 - gap_m2).abs() <= 4.0 * res * 100.0,
            "{} vs {gap_m2}",
            cov.stats.gap_area_m2
        );
        // The gap between the lines is where geometry puts it.
        let row = cov.grid.height / 2;
        let w = cov.grid.width;
        for c in 0..w {
            let x = cov.grid.col_x(c);
            let inside =
                (x + 20.0).abs() < swath / 2.0 - res || (x - 20.0).abs() < swath / 2.0 - res;
            let outside =
                (x + 20.0).abs() > swath / 2.0 + res && (x - 20.0).abs() > swath / 2.0 + res;
            if inside {
                assert_eq!(cov.passes[row * w + c], 1, "x = {x}");
            }
            if outside {
                assert_eq!(cov.passes[row * w + c], 0, "x = {x}");
            }
        }
    }

    #[test]
    fn a_u_turn_within_one_leg_counts_two_passes() {
        let d = model(|_, _| 20.0);
        let roi = rect(-30.0, -50.0, 30.0, 50.0);
        // North at x = −10, a U-turn outside the ROI, south at x = +10.
        let pts = [
            [-10.0, -90.0],
            [-10.0, 80.0],
            [-5.0, 88.0],
            [5.0, 88.0],
            [10.0, 80.0],
            [10.0, -90.0],
        ];
        let cov = run(&d, &roi, &[leg(&d, 1, 90.0, &pts)], &cfg(0.5));
        // Strips [−30, 10] and [−10, 30] overlap on [−10, 10]: a third.
        assert!(
            (cov.stats.overlap_pct - 100.0 / 3.0).abs() < 1.0,
            "{:?}",
            cov.stats
        );
        assert!(cov.stats.coverage_pct > 99.0);
        assert!(cov.passes.iter().all(|&p| p <= 2));
    }

    #[test]
    fn a_zigzag_vertex_does_not_spin_the_fan() {
        let d = model(|_, _| 20.0);
        let roi = rect(-40.0, -50.0, 40.0, 50.0);
        // A straight line drawn with a tiny zig-zag every 10 m.
        let pts: Vec<[f64; 2]> = (0..19)
            .map(|i| [if i % 2 == 0 { 0.0 } else { 0.3 }, -90.0 + 10.0 * i as f64])
            .collect();
        let cov = run(&d, &roi, &[leg(&d, 1, 90.0, &pts)], &cfg(0.5));
        assert!(
            (cov.stats.coverage_pct - 50.0).abs() < 2.0,
            "{:?}",
            cov.stats
        );
        assert!(cov.stats.overlap_pct == 0.0);
    }

    #[test]
    fn up_slope_edge_is_nearer_than_flat_bottom() {
        // Deeper to the east: 30 m under the line, slope 0.2.
        let d = model(|x, _| 30.0 + 0.2 * x);
        let roi = rect(-80.0, -50.0, 80.0, 50.0);
        let res = 0.25;
        let cov = run(
            &d,
            &roi,
            &[leg(&d, 1, 90.0, &[[0.0, -90.0], [0.0, 90.0]])],
            &cfg(res),
        );
        let (west, east, _) = covered_x(&cov, cov.grid.height / 2);
        // At 45°: up slope t = 30 − 0.2 t → 25 m; down slope t = 30 + 0.2 t → 37.5 m
        // (flat-bottom would say 30 m both sides).
        assert!((west + 25.0).abs() <= res, "west edge {west}");
        assert!((east - 37.5).abs() <= res, "east edge {east}");
    }

    #[test]
    fn edge_beyond_the_depth_grid_falls_back_to_flat_bottom() {
        let d = model(|_, _| 20.0);
        // The line runs 10 m inside the grid's west edge (x = −120).
        let roi = rect(-119.0, -50.0, -80.0, 50.0);
        let cov = run(
            &d,
            &roi,
            &[leg(&d, 1, 90.0, &[[-110.0, -90.0], [-110.0, 90.0]])],
            &cfg(0.5),
        );
        let (west, east, _) = covered_x(&cov, cov.grid.height / 2);
        assert!(west < -118.5 && (east + 90.0).abs() <= 0.5, "{west} {east}");
    }

    #[test]
    fn fast_sampler_matches_depth_model_sample() {
        // Nodata patches exercise the nearest-cell fallback.
        let d = model(|x, y| {
            if (x - 30.0).hypot(y + 10.0) < 9.0 || x > 100.0 {
                f64::NAN
            } else {
                20.0 + 0.1 * x - 0.05 * y
            }
        });
        let fast = Seabed::new(&d);
        let mut rng = SplitMix64(3);
        for i in 0..200_000 {
            let mut u = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
            let (x, y) = if i % 10 == 0 {
                // Cell centres and edges exactly.
                (
                    (u() * 260.0).round() / 2.0 - 130.0,
                    (u() * 260.0).round() / 2.0 - 130.0,
                )
            } else {
                (u() * 260.0 - 130.0, u() * 260.0 - 130.0)
            };
            assert_eq!(fast.sample(x, y), d.sample(x, y), "({x}, {y})");
        }
    }

    #[test]
    fn sounding_spacing_matches_geometry() {
        let d = model(|_, _| 20.0);
        let c = Caster::new(&d, 0.0, 0.0, 0.25);
        let (p, u) = ([3.3, -7.1], [0.6, -0.8]);
        for mode in [BeamMode::Equiangular, BeamMode::Equidistant] {
            let (tans, nadir) = fan_tans(11, 120.0, mode);
            assert!(nadir && tans.len() == 5);
            let mut ts = Vec::new();
            let outer = c.fan_side(p, u, &tans, 20.0, |t, z| {
                assert!((z - 20.0).abs() < 1e-9);
                ts.push(t)
            });
            assert_eq!(ts.len(), 5);
            let half = 60f64.to_radians();
            for (i, t) in ts.iter().enumerate() {
                let f = (i + 1) as f64 / 5.0;
                let want = match mode {
                    BeamMode::Equiangular => 20.0 * (f * half).tan(),
                    BeamMode::Equidistant => 20.0 * f * half.tan(),
                };
                assert!((t - want).abs() < 1e-6, "{mode:?} beam {i}: {t} vs {want}");
            }
            assert!((outer.unwrap().0 - 20.0 * half.tan()).abs() < 1e-6);
        }
        // Equidistant spacing is uniform, equiangular widens outward.
        let (ea, _) = fan_tans(64, 120.0, BeamMode::Equiangular);
        let (ed, _) = fan_tans(64, 120.0, BeamMode::Equidistant);
        assert!(ea[31] - ea[30] > 3.0 * (ea[1] - ea[0]));
        assert!(((ed[31] - ed[30]) - (ed[1] - ed[0])).abs() < 1e-12);
    }

    #[test]
    fn sounding_fan_on_a_slope_matches_the_ray_cast() {
        let d = model(|x, _| 30.0 + 0.2 * x);
        let c = Caster::new(&d, 0.0, 0.0, 0.25);
        let (tans, _) = fan_tans(2, 90.0, BeamMode::Equiangular);
        let west = c
            .fan_side([0.0, 0.0], [-1.0, 0.0], &tans, 30.0, |_, _| ())
            .unwrap();
        assert!((west.0 - 25.0).abs() < 1e-6);
        let Cast::Hit { t, .. } = c.cast([0.0, 0.0], [1.0, 0.0], 1.0, 30.0) else {
            panic!()
        };
        assert!((t - 37.5).abs() < 0.01);
    }

    #[test]
    fn ping_rate_follows_two_way_travel_time() {
        let d = model(|_, _| 20.0);
        let roi = rect(-60.0, -50.0, 60.0, 50.0);
        let c = CoverageConfig {
            resolution_m: 0.5,
            beams: 101,
            ..Default::default()
        };
        let cov = run(
            &d,
            &roi,
            &[leg(&d, 1, 120.0, &[[0.0, -90.0], [0.0, 90.0]])],
            &c,
        );
        // Outer slant range 20 / cos 60° = 40 m: 2·40/1500 s at 2 m/s.
        let spacing: f64 = 2.0 * 2.0 * 40.0 / 1500.0;
        let want = (180.0 / spacing).floor() + 1.0;
        assert!(
            (cov.stats.pings as f64 - want).abs() <= 1.0,
            "{} vs {want}",
            cov.stats.pings
        );
        assert_eq!(cov.stats.soundings, cov.stats.pings * 101);
        // Beams 0.8 m apart at nadir, 1.6 m at 60°, on a 0.5 m grid: far
        // from every cell, but a sounding per ~10 cm along track.
        assert!(cov.stats.sounding_coverage_pct < cov.stats.coverage_pct);
        assert!(cov.stats.sounding_coverage_pct > 10.0);
        let dense = CoverageConfig { beams: 2000, ..c };
        let cov2 = run(
            &d,
            &roi,
            &[leg(&d, 1, 120.0, &[[0.0, -90.0], [0.0, 90.0]])],
            &dense,
        );
        assert!(
            (cov2.stats.sounding_coverage_pct - cov2.stats.coverage_pct).abs() < 1.0,
            "{:?}",
            cov2.stats
        );
        assert!(cov2.stats.soundings_per_cell > cov.stats.soundings_per_cell);
    }

    #[test]
    fn tracking_error_is_seeded() {
        let d = model(|_, _| 20.0);
        let roi = rect(-60.0, -50.0, 60.0, 50.0);
        let legs = [
            leg(&d, 1, 90.0, &[[-20.0, -90.0], [-20.0, 90.0]]),
            leg(&d, 2, 90.0, &[[20.0, 90.0], [20.0, -90.0]]),
        ];
        let c = |seed| CoverageConfig {
            track_error_m: 1.0,
            seed,
            beams: 64,
            sounding: true,
            ..cfg(0.5)
        };
        let a = run(&d, &roi, &legs, &c(1));
        let b = run(&d, &roi, &legs, &c(1));
        let o = run(&d, &roi, &legs, &c(2));
        let none = run(
            &d,
            &roi,
            &legs,
            &CoverageConfig {
                track_error_m: 0.0,
                ..c(1)
            },
        );
        assert_eq!(a.passes, b.passes);
        assert_eq!(a.sounded, b.sounded);
        assert_eq!(a.stats, b.stats);
        assert_ne!(a.passes, o.passes);
        assert_ne!(a.passes, none.passes);
    }

    #[test]
    fn tracking_error_has_the_asked_spread() {
        let track = Track {
            runs: Vec::new(),
            spans: Vec::new(),
            logging_length_m: 0.0,
            total_length_m: 200_000.0,
        };
        let e = TrackError::new(
            &track,
            &CoverageConfig {
                track_error_m: 1.5,
                seed: 9,
                ..Default::default()
            },
        )
        .unwrap();
        let n = e.vals.len() as f64;
        let var = e.vals.iter().map(|v| v * v).sum::<f64>() / n;
        assert!((var.sqrt() - 1.5).abs() < 0.1, "{}", var.sqrt());
        // Correlated over ~20 m: neighbours 1 m apart nearly equal.
        let lag1 = e.vals.windows(2).map(|w| w[0] * w[1]).sum::<f64>() / (n - 1.0) / var;
        assert!((lag1 - (-1.0f64 / 20.0).exp()).abs() < 0.02, "{lag1}");
    }

    #[test]
    fn non_logging_legs_are_ignored() {
        let d = model(|_, _| 20.0);
        let roi = rect(-60.0, -50.0, 60.0, 50.0);
        let survey = leg(&d, 1, 90.0, &[[-20.0, -90.0], [-20.0, 90.0]]);
        let mut transit = leg(&d, 2, 90.0, &[[-20.0, 90.0], [30.0, -90.0]]);
        transit.logging = false;
        let c = CoverageConfig {
            sounding: true,
            beams: 32,
            ..cfg(0.5)
        };
        let a = run(&d, &roi, &[survey.clone()], &c);
        let b = run(&d, &roi, &[survey, transit.clone()], &c);
        assert_eq!(a.passes, b.passes);
        assert_eq!(a.stats, b.stats);
        let only = run(&d, &roi, &[transit], &c);
        assert_eq!(only.stats.coverage_pct, 0.0);
        assert_eq!(only.stats.pings, 0);
    }

    #[test]
    fn cancel_stops_with_cancelled() {
        let d = model(|_, _| 20.0);
        let roi = rect(-60.0, -50.0, 60.0, 50.0);
        let legs = [leg(&d, 1, 90.0, &[[0.0, -90.0], [0.0, 90.0]])];
        let c = CoverageConfig {
            resolution_m: 0.1,
            ..Default::default()
        };
        let mut calls = 0;
        let r = evaluate(&d, &roi, &legs, &c, &mut |_| {
            calls += 1;
            calls < 5
        });
        assert_eq!(r.unwrap_err(), CoverageError::Cancelled);
        let mut seen = Vec::new();
        evaluate(&d, &roi, &legs, &cfg(0.5), &mut |f| {
            seen.push(f);
            true
        })
        .unwrap();
        assert!(seen.windows(2).all(|w| w[0] <= w[1]) && seen.last() == Some(&1.0));
    }

    #[test]
    fn bad_inputs_give_one_line_errors() {
        let d = model(|_, _| 20.0);
        let roi = rect(-60.0, -50.0, 60.0, 50.0);
        let legs = [leg(&d, 1, 90.0, &[[0.0, -90.0], [0.0, 90.0]])];
        let err = |c: CoverageConfig, roi: &MultiPolygon<f64>, legs: &[Leg]| {
            let e = evaluate(&d, roi, legs, &c, &mut |_| true).unwrap_err();
            assert!(!e.to_string().contains('\n'));
            e
        };
        for r in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                err(cfg(r), &roi, &legs),
                CoverageError::BadResolution { .. }
            ));
        }
        for b in [0, 10_001] {
            let e = err(
                CoverageConfig {
                    beams: b,
                    ..cfg(1.0)
                },
                &roi,
                &legs,
            );
            assert!(
                matches!(e, CoverageError::BadBeams { .. }) && e.to_string().contains("--beams")
            );
        }
        assert!(matches!(
            err(
                CoverageConfig {
                    sound_speed_ms: 0.0,
                    ..cfg(1.0)
                },
                &roi,
                &legs
            ),
            CoverageError::BadSetting { .. }
        ));
        assert_eq!(
            err(cfg(1.0), &MultiPolygon(vec![]), &legs),
            CoverageError::EmptyRoi
        );
        assert_eq!(
            err(cfg(1.0), &rect(500.0, 500.0, 600.0, 600.0), &legs),
            CoverageError::NoValidCells
        );
        let e = err(
            CoverageConfig {
                max_memory_bytes: Some(1 << 20),
                ..cfg(0.05)
            },
            &roi,
            &legs,
        );
        let msg = e.to_string();
        assert!(matches!(e, CoverageError::TooLarge { .. }));
        assert!(
            msg.contains("--resolution") && msg.contains("--max-memory") && msg.contains("MB"),
            "{msg}"
        );
        let mut bad = legs[0].clone();
        bad.aperture_deg = 180.0;
        assert!(matches!(
            err(cfg(1.0), &roi, &[bad.clone()]),
            CoverageError::BadLeg { leg_id: 1, .. }
        ));
        bad.aperture_deg = 90.0;
        bad.points_proj[1][0] = f64::NAN;
        assert!(matches!(
            err(cfg(1.0), &roi, &[bad]),
            CoverageError::BadLeg { .. }
        ));
    }

    #[test]
    fn banding_does_not_change_the_result() {
        let d = model(|x, y| 25.0 + 0.1 * x + 3.0 * (y / 15.0).sin());
        let roi = rect(-60.0, -50.0, 60.0, 50.0);
        let pts = [
            [-15.0, -90.0],
            [-15.0, 80.0],
            [-5.0, 88.0],
            [5.0, 88.0],
            [15.0, 80.0],
            [15.0, -90.0],
        ];
        let legs = [leg(&d, 1, 100.0, &pts)];
        let c = cfg(0.25);
        let grid = grid_over(&roi, 0.25).unwrap();
        let mut noop = |_: f64| true;
        let mut stage = Stage {
            progress: &mut noop,
            from: 0.0,
            span: 1.0,
            last: -1.0,
        };
        let valid = valid_cells(&d, &roi, &grid, &mut stage).unwrap();
        let track = Track::build(&d, &legs).unwrap();
        let caster = Caster::new(&d, c.draft_m, c.tide_m, 0.25);
        let terr = TrackError::new(&track, &c).unwrap();
        let fans = swath_fans(&track, &legs, &caster, &terr, 0.125, &mut stage).unwrap();
        let whole = fill_passes(&grid, &valid, &fans, grid.height, 1.0, &mut stage).unwrap();
        for rows in [1, 3, 77] {
            assert_eq!(
                whole,
                fill_passes(&grid, &valid, &fans, rows, 1.0, &mut stage).unwrap()
            );
        }
        // And through `evaluate` with a memory limit that forces bands.
        let full = run(&d, &roi, &legs, &c);
        assert_eq!(full.passes, whole);
        let tight = CoverageConfig {
            max_memory_bytes: Some(2 * whole.len() as u64 + 600_000),
            ..c
        };
        assert_eq!(run(&d, &roi, &legs, &tight).passes, whole);
    }

    /// Strips are exactly the union of their quads: filling strips and
    /// filling one quad at a time give the same passes on a curved track
    /// with a fold (a sharp zig-zag) in it.
    #[test]
    fn strips_fill_exactly_like_single_quads() {
        let mut fans = Vec::new();
        let mut s = 0.0;
        for i in 0..3000 {
            let t = i as f64 * 0.05;
            // A gentle arc, then a sharp zig-zag that folds the footprint.
            let (c, h) = if t < 100.0 {
                let a = t / 200.0;
                (
                    [200.0 * a.sin(), 200.0 * (1.0 - a.cos())],
                    [a.cos(), a.sin()],
                )
            } else {
                let k = ((t - 100.0) / 3.0).floor() as i64;
                let dir = if k % 2 == 0 {
                    [0.7071, 0.7071]
                } else {
                    [0.7071, -0.7071]
                };
                (
                    [
                        100.0 + (t - 100.0) * 0.7,
                        25.0 + if k % 2 == 0 {
                            (t - 100.0) % 3.0
                        } else {
                            3.0 - (t - 100.0) % 3.0
                        },
                    ],
                    dir,
                )
            };
            let n = [-h[1], h[0]];
            fans.push(Fan {
                port: [c[0] + 10.0 * n[0], c[1] + 10.0 * n[1]],
                stbd: [c[0] - 10.0 * n[0], c[1] - 10.0 * n[1]],
                s,
                stretch: 1,
            });
            s += 0.05;
        }
        let grid = GridSpec {
            x0: -20.0,
            y0: 80.0,
            cell_m: 0.1,
            width: 1800,
            height: 1100,
        };
        let mut valid = Bitset::try_new(grid.width * grid.height).unwrap();
        valid.set_range(0, grid.width * grid.height);
        let fill = |strips: &[Strip]| {
            let mut out = vec![0u16; grid.width * grid.height];
            let mut last = vec![f32::NEG_INFINITY; grid.width * grid.height];
            fill_band(&grid, &valid, strips, 0, 0.4, &mut out, &mut last);
            out
        };
        let grouped = strips(&fans);
        assert!(
            grouped.len() < fans.len() / 3,
            "strips should group most fans: {}",
            grouped.len()
        );
        let singles: Vec<Strip> = fans
            .windows(2)
            .map(|w| {
                let mut ring = [[0.0; 2]; 2 * STRIP_FANS];
                for k in 0..STRIP_FANS {
                    let f = &w[k.min(1)];
                    ring[k] = f.port;
                    ring[2 * STRIP_FANS - 1 - k] = f.stbd;
                }
                let ys = ring.iter().map(|p| p[1]);
                Strip {
                    ring,
                    ymin: ys.clone().fold(f64::MAX, f64::min),
                    ymax: ys.fold(f64::MIN, f64::max),
                    s0: w[0].s,
                    s1: w[1].s,
                }
            })
            .collect();
        let (a, b) = (fill(&grouped), fill(&singles));
        let covered = |v: &[u16]| v.iter().filter(|&&p| p > 0).count();
        assert!(covered(&a) > 100_000);
        let differ = a
            .iter()
            .zip(&b)
            .filter(|(x, y)| (**x > 0) != (**y > 0))
            .count();
        assert_eq!(differ, 0, "covered cells differ");
        let pass_differ = a.iter().zip(&b).filter(|(x, y)| x != y).count();
        // Pass counting differs only where the track folds back within a
        // strip length (here a zig-zag of 3 m legs): the effective pass gap
        // is gap … gap + 2·strip length. Measured: 2.1 % of covered cells.
        assert!(
            pass_differ * 100 < 3 * covered(&a),
            "{pass_differ} of {} cells differ in pass count",
            covered(&a)
        );
    }
}
