//! Coverage: how much of the ROI a plan's legs actually survey.
//!
//! Owns: the coverage grid, the swath (footprint) and sounding (beam
//! density) metrics of `docs/algorithm.md` §5, and their statistics. One
//! entry, [`evaluate`]. The stages are the submodules: `grid` (the grid
//! over the ROI and its valid cells), `track` (legs joined into runs, the
//! tracking error), `swath` (edge-beam fans, strips, the passes fill) and
//! `soundings` (the real beams of every ping); the beam ray cast itself is
//! [`crate::seabed`].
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
//! marks its cell. A cell is sounded with ≥ 1 sounding. Natively the walk
//! runs on the machine's cores: it is cut only where it starts afresh (a
//! logging leg that does not continue the one before and whose first ping
//! is over water, so no ping depends on the pings before the cut), and
//! the sounded cells are bits that are only ever set, so the result does
//! not depend on the threads (tested against the single walk).
//!
//! *Tracking error.* An Ornstein–Uhlenbeck (AR(1)) cross-track offset with
//! standard deviation `track_error_m` and correlation length
//! [`TRACK_ERROR_CORRELATION_M`], sampled every metre of track from a
//! seeded splitmix64 generator and interpolated. splitmix64 is ten lines,
//! needs no dependency, and its output is pinned by this code, so a seed
//! reproduces a result across crate upgrades and on wasm. The offset moves
//! the transducer; the heading is taken from the planned track.

mod grid;
mod par;
mod passes;
mod rescore;
mod soundings;
mod swath;
mod track;

use crate::geom::mask::GridSpec;
use crate::input::depth::DepthModel;
use crate::route::legs::Leg;
use crate::seabed::Caster;
use geo::MultiPolygon;
use grid::{grid_over, valid_cells};
use serde::Serialize;
use soundings::sound;
use swath::{
    fill_passes, fill_threads, swath_strips, Fan, FanCast, SwathStrips, FULL_STRIP_BYTES,
    STRIP_FANS,
};
use thiserror::Error;
use track::{Track, TrackError};

pub use grid::Bitset;
pub use passes::PassRaster;
pub use rescore::{rescore_changed, Rescore};

/// Half-length of the path window whose chord gives a fan's heading, metres.
pub const HEADING_HALF_WINDOW_M: f64 = 2.5;
/// Correlation length of the cross-track tracking error, metres of track.
pub const TRACK_ERROR_CORRELATION_M: f64 = 20.0;
/// A cell hit again after more than this many resolutions of track since
/// its last hit counts as a new pass.
pub const PASS_GAP_RESOLUTIONS: f64 = 4.0;
/// Largest number of beams accepted.
pub const MAX_BEAMS: usize = 10_000;
/// Target size of one row band (tile) of the swath fill, cells (6 bytes
/// each per fill thread: the band's passes and its "last hit" buffer).
const BAND_TARGET_CELLS: usize = 1 << 21;
/// Working bytes per cell of a row band per fill thread.
const BAND_BYTES_PER_CELL: u64 = 6;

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
    /// Working memory the evaluation may use: the row bands of the swath
    /// fill are made small enough (and the fill threads few enough) to fit;
    /// refused only when even one row does not fit beside the fixed costs
    /// (bitsets, fans, strips, track). The run-length passes raster (the
    /// output, typically well under 2 bytes a cell) is not counted. Default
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
            sound_speed_ms: crate::config::sensor::SOUND_SPEED_MS,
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
    #[error("coverage grid of {width}×{height} cells at {resolution_m} m needs at least {} MB (fill one row at a time), over the {} MB limit; use a coarser --resolution, a smaller ROI or a --max-memory of at least {} MB", mb(*.estimate_bytes), mb(*.limit_bytes), mb(*.estimate_bytes))]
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
    /// Run-length encoded by row: the evaluation fills it a row band at a
    /// time and never holds the full `u16` raster.
    pub passes: PassRaster,
    /// Cells inside the ROI on valid depth.
    pub valid: Bitset,
    /// Valid cells with at least one sounding (empty when sounding coverage
    /// was not asked for).
    pub sounded: Bitset,
    pub stats: CoverageStats,
    /// Per leg (in the order given), the largest distance from the track
    /// to a swath edge, metres (0 for legs without fans): how far the
    /// leg's footprint reaches, for [`rescore_changed`].
    pub reach_m: Vec<f64>,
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
/// use swathplan_core::config::Planner;
/// use swathplan_core::coverage::{evaluate, CoverageConfig};
/// use swathplan_core::input::depth::{DepthModel, ValueConvention};
/// use swathplan_core::route::legs::{Leg, LegKind};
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
///     speed_ms: 2.0, duration_s: 45.0, logging: true, kind: LegKind::Survey,
///     sortie: None, points_proj: vec![[50.0, 5.0], [50.0, 95.0]],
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
    evaluate_banded(depth, roi_local, legs, cfg, None, progress)
}

/// How the swath fill is cut: rows per band and fill threads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Banding {
    pub(crate) band_rows: usize,
    pub(crate) threads: usize,
}

/// Picks the row bands of the fill: [`BAND_TARGET_CELLS`] a band on
/// [`fill_threads`] threads, made smaller (then fewer threads) until
/// `fixed` plus the bands fit `limit`; `None` when not even one row on one
/// thread fits, with the smallest limit that would.
fn banding(width: usize, height: usize, fixed: u64, limit: Option<u64>) -> Result<Banding, u64> {
    let threads = fill_threads();
    let default_rows = (BAND_TARGET_CELLS / width.max(1)).clamp(1, height.max(1));
    let Some(limit) = limit else {
        return Ok(Banding {
            band_rows: default_rows,
            threads,
        });
    };
    let row = BAND_BYTES_PER_CELL * width as u64;
    let room = limit.saturating_sub(fixed);
    for t in (1..=threads).rev() {
        let rows = room / (row * t as u64);
        if rows >= 1 {
            return Ok(Banding {
                band_rows: default_rows.min(rows as usize),
                threads: t,
            });
        }
    }
    Err(fixed + row)
}

/// [`evaluate`] with the fill's row bands forced to `band_rows` (tests:
/// the result must not depend on them).
pub(crate) fn evaluate_banded(
    depth: &DepthModel,
    roi_local: &MultiPolygon<f64>,
    legs: &[Leg],
    cfg: &CoverageConfig,
    force: Option<Banding>,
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
    // Strips are built as the fans are cast (a few fans buffered); one
    // strip per STRIP_FANS − 1 fans on straight lines.
    let strips_est = (fans_est / (STRIP_FANS - 1) as f64) as usize;
    let track_bytes = track.memory_bytes() + TrackError::memory_bytes(&track, cfg);
    // The swath fill holds the valid cells, the fans and strips and its
    // bands; the sounding walk after it the valid cells, its two block
    // bitsets and the sounded cells.
    let sound_peak = if cfg.sounding {
        4 * bits + track_bytes
    } else {
        0
    };
    let fixed = bits * if cfg.sounding { 2 } else { 1 }
        + (STRIP_FANS * 4 * std::mem::size_of::<Fan>()) as u64
        + (strips_est * FULL_STRIP_BYTES) as u64
        + track_bytes;
    let too_large = |need: u64| CoverageError::TooLarge {
        estimate_bytes: need.max(sound_peak),
        limit_bytes: cfg.max_memory_bytes.unwrap_or(0),
        width: grid.width,
        height: grid.height,
        resolution_m: res,
    };
    let bands = match force {
        Some(b) => b,
        None => banding(grid.width, grid.height, fixed, cfg.max_memory_bytes).map_err(too_large)?,
    };
    if cfg.max_memory_bytes.is_some_and(|l| l < sound_peak) {
        return Err(too_large(sound_peak));
    }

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

    // Swath coverage: fans → strips (as they are cast) → row bands.
    let swath_share = 1.0 - sounding_share - stage.from - stage.span;
    stage.next(0.2 * swath_share);
    let SwathStrips {
        strips,
        fans: swath_fans,
        reach: reach_m,
    } = swath_strips(
        &FanCast {
            track: &track,
            legs,
            caster: &caster,
            terr: &terr,
            ds_max,
        },
        strips_est,
        bands.threads,
        &mut stage,
    )?;
    stage.next(0.8 * swath_share);
    let passes = fill_passes(
        &grid,
        &valid,
        &strips,
        bands.band_rows,
        bands.threads,
        res * PASS_GAP_RESOLUTIONS,
        &mut stage,
    )?;
    drop(strips);

    // Sounding coverage, after the fill: its working set (two block
    // bitsets and the sounded cells) is smaller than the strips and bands
    // freed by then, so it adds nothing to the peak.
    let (mut sounded, mut pings, mut soundings, mut in_valid) =
        (Bitset::default(), 0u64, 0u64, 0u64);
    if cfg.sounding {
        stage.next(sounding_share);
        let s = sound(
            &track,
            legs,
            &caster,
            &terr,
            cfg,
            &grid,
            &valid,
            bands.threads,
            &mut stage,
        )?;
        (sounded, pings, soundings, in_valid) = (s.sounded, s.pings, s.all, s.in_valid);
    }
    stage.report(1.0)?;

    // Integer counts, so the percentages do not depend on the banding.
    let covered = passes.count_at_least(1);
    let overlap = passes.count_at_least(2);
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
        swath_fans,
    };
    Ok(Coverage {
        grid,
        passes,
        valid,
        sounded,
        stats,
        reach_m,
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

#[cfg(test)]
mod tests;
