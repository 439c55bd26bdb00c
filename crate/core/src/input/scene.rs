//! Synthetic scenes (docs/algorithm.md §6): deterministic depth grids with known
//! answers, for tests, the built-in demo and the comparison table.
//!
//! Owns: the three scene generators and their survey areas. Each scene is
//! produced the way real survey grids arrive — a float32 *elevation* raster
//! (positive up, NaN on land) in ETRS89 / UTM 30N (EPSG:25830), placed off
//! Pasaia — so it exercises the same `Raster → DepthModel` path as a user's
//! GeoTIFF, including the depth/elevation detection and land holes.

use crate::input::raster::{GeoTransform, Raster};
use geo::{LineString, Polygon};
use std::fmt;
use std::str::FromStr;
use thiserror::Error;

/// CRS of every scene: ETRS89 / UTM zone 30N, the Spanish official grid there.
pub const SCENE_EPSG: u32 = 25830;
/// Scene anchor off Pasaia (Gipuzkoa), round numbers in EPSG:25830.
pub const SCENE_EASTING_M: f64 = 586_500.0;
pub const SCENE_NORTHING_M: f64 = 4_801_000.0;
/// Refuse grids above this many cells (about 200 MB of f32).
pub const MAX_SCENE_CELLS: u64 = 50_000_000;

/// Harbour depth range over the water, metres (positive down).
pub const HARBOUR_MIN_DEPTH_M: f64 = 3.26;
pub const HARBOUR_MAX_DEPTH_M: f64 = 25.96;

/// Which synthetic scene to build.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SceneKind {
    /// Hyperbolic paraboloid `35 − (x² − y²)/64`, 10–60 m: the public
    /// reference mesh of the MDNUC paper; smooth, every slope direction.
    Saddle,
    /// 5 m plain with a 30 m circular shaft: a near-vertical wall, the case
    /// where per-region apertures matter most.
    Shaft,
    /// A plausible small harbour (channel, banks, basin, quay, rock): the
    /// built-in demo.
    Harbour,
}

impl SceneKind {
    /// All scenes, in documentation order.
    pub const ALL: [SceneKind; 3] = [SceneKind::Saddle, SceneKind::Shaft, SceneKind::Harbour];

    /// The name used on the command line and in file names.
    pub fn as_str(self) -> &'static str {
        match self {
            SceneKind::Saddle => "saddle",
            SceneKind::Shaft => "shaft",
            SceneKind::Harbour => "harbour",
        }
    }

    /// Default cell size: fine enough to resolve each scene's features
    /// (the shaft's 2 m wall, the harbour's channel walls) at a modest size.
    pub fn default_cell_m(self) -> f64 {
        match self {
            SceneKind::Saddle => 0.25,
            SceneKind::Shaft => 1.0,
            SceneKind::Harbour => 0.5,
        }
    }
}

impl fmt::Display for SceneKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for SceneKind {
    type Err = SceneError;

    /// Case-insensitive; accepts the US spelling `harbor` too.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.trim().to_ascii_lowercase().as_str() {
            "saddle" => Ok(SceneKind::Saddle),
            "shaft" => Ok(SceneKind::Shaft),
            "harbour" | "harbor" => Ok(SceneKind::Harbour),
            _ => Err(SceneError::UnknownKind(s.to_string())),
        }
    }
}

/// Why a scene could not be built.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum SceneError {
    #[error("unknown scene {0:?}; choose saddle, shaft or harbour")]
    UnknownKind(String),
    #[error("scene scale {0} must be a finite number > 0; use e.g. --scale 1")]
    BadScale(f64),
    #[error("cell size {0} m must be a finite number > 0; use e.g. --cell 0.5")]
    BadCell(f64),
    #[error("scene grid would be {width}×{height} cells (max {max}); use a larger cell size or a smaller scale")]
    TooLarge { width: u64, height: u64, max: u64 },
    #[error(
        "scene grid would be {width}×{height} cells; use a smaller cell size (at least 2×2 cells)"
    )]
    TooCoarse { width: u64, height: u64 },
}

/// A synthetic survey: the grid, the area to survey and how to band it.
#[derive(Clone, Debug)]
pub struct Scene {
    pub kind: SceneKind,
    /// Elevation (positive up, = −depth), float32, NaN on land, EPSG:25830.
    pub raster: Raster,
    /// Survey area in EPSG:25830 coordinates.
    pub roi: Polygon<f64>,
    /// Explicit depth band boundaries (metres, positive down); empty when
    /// `bands` asks for equal bands instead.
    pub depth_breaks_m: Vec<f64>,
    /// Number of equal-width depth bands over the depth range, when the scene
    /// is defined that way (saddle) rather than by `depth_breaks_m`.
    pub bands: Option<usize>,
}

/// Builds a scene. `scale` multiplies horizontal sizes (depths unchanged;
/// for the saddle the divisor goes with `scale²`, so depths stay 10–60 m);
/// `cell_m` defaults to [`SceneKind::default_cell_m`].
pub fn scene(kind: SceneKind, scale: f64, cell_m: Option<f64>) -> Result<Scene, SceneError> {
    if !(scale.is_finite() && scale > 0.0) {
        return Err(SceneError::BadScale(scale));
    }
    let cell = cell_m.unwrap_or(kind.default_cell_m());
    if !(cell.is_finite() && cell > 0.0) {
        return Err(SceneError::BadCell(cell));
    }
    match kind {
        SceneKind::Saddle => {
            let half = 40.0 * scale;
            let divisor = 64.0 * scale * scale;
            let grid = Grid::centred(half, cell)?;
            let raster = grid.raster(|x, y| Some(35.0 - (x * x - y * y) / divisor));
            Ok(Scene {
                kind,
                roi: grid.inset_roi(grid.width_m()),
                raster,
                depth_breaks_m: Vec::new(),
                bands: Some(4),
            })
        }
        SceneKind::Shaft => {
            let half = 200.0 * scale;
            let radius = 0.5 * half;
            // 2 m wall centred on the radius (narrower only if the shaft is).
            let wall = 2.0f64.min(radius);
            let grid = Grid::centred(half, cell)?;
            let raster = grid.raster(|x, y| {
                let t = ((radius + 0.5 * wall - x.hypot(y)) / wall).clamp(0.0, 1.0);
                Some(5.0 + 25.0 * smoothstep(t))
            });
            Ok(Scene {
                kind,
                roi: grid.inset_roi(grid.width_m()),
                raster,
                depth_breaks_m: vec![17.5],
                bands: None,
            })
        }
        SceneKind::Harbour => harbour(scale, cell),
    }
}

/// `3t² − 2t³`: zero slope at both ends, so walls have no kinks.
fn smoothstep(t: f64) -> f64 {
    let t = t.clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// The scene's cell grid: `cols × rows` cells of `cell` metres, local
/// coordinates relative to `(origin_e, origin_n)` (projected).
struct Grid {
    cols: usize,
    rows: usize,
    cell: f64,
    /// Projected coordinates of the local origin.
    origin_e: f64,
    origin_n: f64,
    /// Local coordinates of the grid's west and south edges.
    west: f64,
    south: f64,
}

impl Grid {
    fn checked(cols_f: f64, rows_f: f64) -> Result<(usize, usize), SceneError> {
        let (w, h) = (cols_f.max(0.0) as u64, rows_f.max(0.0) as u64);
        if !(cols_f.is_finite() && rows_f.is_finite())
            || w.saturating_mul(h) > MAX_SCENE_CELLS
            || cols_f > MAX_SCENE_CELLS as f64
            || rows_f > MAX_SCENE_CELLS as f64
        {
            return Err(SceneError::TooLarge {
                width: w,
                height: h,
                max: MAX_SCENE_CELLS,
            });
        }
        if w < 2 || h < 2 {
            return Err(SceneError::TooCoarse {
                width: w,
                height: h,
            });
        }
        Ok((w as usize, h as usize))
    }

    /// A square of half-side `half` around the anchor, an even number of
    /// cells across so the anchor is a cell corner; the anchor is snapped to
    /// the cell lattice so every edge is a multiple of the cell size.
    fn centred(half: f64, cell: f64) -> Result<Self, SceneError> {
        let n_half = (half / cell).round();
        let (cols, rows) = Self::checked(2.0 * n_half, 2.0 * n_half)?;
        let snapped = |v: f64| (v / cell).round() * cell;
        Ok(Grid {
            cols,
            rows,
            cell,
            origin_e: snapped(SCENE_EASTING_M),
            origin_n: snapped(SCENE_NORTHING_M),
            west: -n_half * cell,
            south: -n_half * cell,
        })
    }

    /// `w × h` metres with the local origin at the south-west corner.
    fn corner(origin_e: f64, origin_n: f64, w: f64, h: f64, cell: f64) -> Result<Self, SceneError> {
        let (cols, rows) = Self::checked((w / cell).round(), (h / cell).round())?;
        let snapped = |v: f64| (v / cell).round() * cell;
        Ok(Grid {
            cols,
            rows,
            cell,
            origin_e: snapped(origin_e),
            origin_n: snapped(origin_n),
            west: 0.0,
            south: 0.0,
        })
    }

    fn width_m(&self) -> f64 {
        self.cols as f64 * self.cell
    }

    fn height_m(&self) -> f64 {
        self.rows as f64 * self.cell
    }

    /// Evaluates `depth(x, y)` (local metres, positive down; `None` = land)
    /// at cell centres into an elevation raster.
    fn raster(&self, depth: impl Fn(f64, f64) -> Option<f64>) -> Raster {
        let north = self.south + self.height_m();
        let mut values = Vec::with_capacity(self.cols * self.rows);
        for r in 0..self.rows {
            let y = north - (r as f64 + 0.5) * self.cell;
            for c in 0..self.cols {
                let x = self.west + (c as f64 + 0.5) * self.cell;
                values.push(depth(x, y).map_or(f32::NAN, |d| -d as f32));
            }
        }
        Raster {
            width: self.cols,
            height: self.rows,
            transform: GeoTransform {
                x0: self.origin_e + self.west,
                y0: self.origin_n + north,
                dx: self.cell,
                dy: self.cell,
            },
            epsg: Some(SCENE_EPSG),
            values,
        }
    }

    /// The grid rectangle inset by one cell, cut at local `east_limit` (for
    /// a land strip along the east side), in projected coordinates.
    fn inset_roi(&self, east_limit: f64) -> Polygon<f64> {
        let c = self.cell;
        let (w, s) = (
            self.origin_e + self.west + c,
            self.origin_n + self.south + c,
        );
        let e = self.origin_e + (self.west + self.width_m() - c).min(self.west + east_limit);
        let n = self.origin_n + self.south + self.height_m() - c;
        Polygon::new(
            LineString::from(vec![(w, s), (e, s), (e, n), (w, n), (w, s)]),
            vec![],
        )
    }
}

/// Deterministic value noise in [−1, 1]: a fixed hash of the lattice point,
/// smoothly interpolated, so the harbour floor has a little roughness without
/// an RNG (the same bytes on every platform and run).
fn value_noise(x: f64, y: f64) -> f64 {
    fn hash(i: i64, j: i64) -> f64 {
        let mut h = (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ (j as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F)
            ^ 0x1656_67B1_9E37_79F9;
        h ^= h >> 33;
        h = h.wrapping_mul(0xFF51_AFD7_ED55_8CCD);
        h ^= h >> 33;
        (h >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
    let (fx, fy) = (x.floor(), y.floor());
    let (i, j) = (fx as i64, fy as i64);
    let (u, v) = (smoothstep(x - fx), smoothstep(y - fy));
    let a = hash(i, j) + (hash(i + 1, j) - hash(i, j)) * u;
    let b = hash(i, j + 1) + (hash(i + 1, j + 1) - hash(i, j + 1)) * u;
    a + (b - a) * v
}

/// The harbour, in local metres with the origin at the south-west corner
/// (350 × 350 at scale 1), open sea to the north like Pasaia's mouth:
///
/// - banks: 3.5 m along the west beach deepening to ~9 m at the sea edge;
/// - a dredged channel (~22–26 m) from the north edge curving south into
///   the basin, with near-vertical side walls (3 m smoothstep) and a 20 m
///   ramp up to the basin floor at its inner end;
/// - a basin (~13 m) in the south, against the quay;
/// - land (NaN): the quay strip along the east side and a pier jutting into
///   the basin (an edge notch of the ROI), and a rock inside the ROI (a hole).
///
/// Depths are finally rescaled so the water spans exactly
/// [`HARBOUR_MIN_DEPTH_M`]–[`HARBOUR_MAX_DEPTH_M`].
fn harbour(scale: f64, cell: f64) -> Result<Scene, SceneError> {
    let s = scale;
    let side = 350.0 * s;
    let grid = Grid::corner(
        SCENE_EASTING_M - 200.0,
        SCENE_NORTHING_M - 200.0,
        side,
        side,
        cell,
    )?;
    let quay_x = 315.0 * s;
    let land = |x: f64, y: f64| {
        let quay = x >= quay_x;
        let pier = (255.0 * s..quay_x).contains(&x) && (150.0 * s..168.0 * s).contains(&y);
        let rock = (x - 95.0 * s).hypot(y - 235.0 * s) <= 7.0 * s;
        quay || pier || rock
    };
    let raw = |x: f64, y: f64| -> Option<f64> {
        if land(x, y) {
            return None;
        }
        let (u, v) = (x / s, y / s); // scale-1 coordinates
        let bank = 3.5 + 5.5 * (v / 350.0).powf(1.5) + 1.5 * (u / 350.0);
        // Channel: centreline curving from x≈175 at the sea to x≈200 at the
        // basin; narrower where it enters the basin.
        let centre = 175.0 + 25.0 * (1.0 - v / 350.0).powi(2);
        let half_width = 28.0 + 10.0 * (v / 350.0);
        let floor = 22.0 + 4.0 * (v / 350.0);
        let in_channel =
            smoothstep((half_width - (u - centre).abs()) / 3.0) * smoothstep((v - 80.0) / 20.0);
        // Basin: rounded rectangle x 60..quay, y 25..135, 6 m side slopes.
        let dx = (60.0 - u).max(u - 330.0).max(0.0);
        let dy = (25.0 - v).max(v - 135.0).max(0.0);
        let outside = dx.hypot(dy);
        let in_basin = smoothstep(1.0 - outside / 6.0);
        let basin_floor = 12.5 + 1.5 * (u / 350.0);
        let mut d = bank;
        d += (basin_floor - d).max(0.0) * in_basin;
        d += (floor - d).max(0.0) * in_channel;
        // Roughness: ±0.25 m on ~8 m features, less on the dredged floors.
        let rough = 0.25 * value_noise(u / 8.0, v / 8.0) + 0.08 * value_noise(u / 2.0, v / 2.0);
        Some(d + rough * (1.0 - 0.6 * in_channel.max(in_basin)))
    };
    let mut raster = grid.raster(raw);
    // Rescale the water so its range is exactly the specified one.
    let (lo, hi) = raster.values.iter().filter(|v| v.is_finite()).fold(
        (f64::INFINITY, f64::NEG_INFINITY),
        |(lo, hi), &v| {
            let d = -f64::from(v);
            (lo.min(d), hi.max(d))
        },
    );
    if hi > lo {
        let k = (HARBOUR_MAX_DEPTH_M - HARBOUR_MIN_DEPTH_M) / (hi - lo);
        for v in raster.values.iter_mut().filter(|v| v.is_finite()) {
            let d = HARBOUR_MIN_DEPTH_M + (-f64::from(*v) - lo) * k;
            *v = -d as f32;
        }
    }
    Ok(Scene {
        kind: SceneKind::Harbour,
        roi: grid.inset_roi(quay_x),
        raster,
        depth_breaks_m: vec![15.0],
        bands: None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use geo::{Area, BoundingRect, Contains, Point};

    /// Depth range (positive down) over the finite cells.
    fn depth_range(r: &Raster) -> (f64, f64) {
        r.values
            .iter()
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(-f64::from(v)), hi.max(-f64::from(v)))
            })
    }

    fn assert_georef(s: &Scene) {
        let r = &s.raster;
        assert_eq!(r.epsg, Some(SCENE_EPSG));
        assert_eq!(r.values.len(), r.width * r.height);
        let t = r.transform;
        assert_eq!(t.dx, t.dy);
        // Pixel-edge aligned on the cell lattice, near Pasaia.
        assert!(((t.x0 / t.dx).round() * t.dx - t.x0).abs() < 1e-6, "{t:?}");
        assert!(((t.y0 / t.dy).round() * t.dy - t.y0).abs() < 1e-6, "{t:?}");
        assert!((t.x0 - SCENE_EASTING_M).abs() < 2_000.0);
        assert!((t.y0 - SCENE_NORTHING_M).abs() < 2_000.0);
        // ROI inside the raster.
        let b = s.roi.bounding_rect().unwrap();
        assert!(b.min().x >= t.x0 && b.max().x <= t.x0 + r.width as f64 * t.dx);
        assert!(b.max().y <= t.y0 && b.min().y >= t.y0 - r.height as f64 * t.dy);
    }

    #[test]
    fn saddle_spans_10_to_60() {
        for scale in [1.0, 0.5, 2.0] {
            let s = scene(SceneKind::Saddle, scale, None).unwrap();
            assert_georef(&s);
            let (lo, hi) = depth_range(&s.raster);
            // Max slope 1.25/scale m/m at the edges; centres are half a cell in.
            let tol = 1.25 / scale * 0.25;
            assert!(
                (lo - 10.0).abs() < tol && (hi - 60.0).abs() < tol,
                "{scale}: {lo}..{hi}"
            );
            assert_eq!(s.raster.width, (320.0 * scale).round() as usize);
            assert_eq!(s.bands, Some(4));
            assert!(s.raster.values.iter().all(|v| v.is_finite() && *v < 0.0));
        }
        let s = scene(SceneKind::Saddle, 1.0, None).unwrap();
        assert_eq!(s.raster.transform.x0, SCENE_EASTING_M - 40.0);
        assert_eq!(s.raster.transform.y0, SCENE_NORTHING_M + 40.0);
        assert!((s.roi.unsigned_area() - 79.5f64.powi(2)).abs() < 1e-6);
    }

    #[test]
    fn shaft_spans_5_to_30() {
        let s = scene(SceneKind::Shaft, 1.0, None).unwrap();
        assert_georef(&s);
        assert_eq!((s.raster.width, s.raster.height), (400, 400));
        let (lo, hi) = depth_range(&s.raster);
        assert!(
            (lo - 5.0).abs() < 1e-5 && (hi - 30.0).abs() < 1e-5,
            "{lo}..{hi}"
        );
        assert_eq!(s.depth_breaks_m, vec![17.5]);
        // Centre is 30 m, the wall crosses 17.5 m at radius 100 m.
        assert_eq!(s.raster.get(200, 200), -30.0);
        assert_eq!(s.raster.get(0, 0), -5.0);
        let r = &s.raster;
        let at = |col| -r.get(col, 200);
        assert!(at(299) > 17.5 && at(300) < 17.5, "{} {}", at(299), at(300));
        let s2 = scene(SceneKind::Shaft, 0.5, Some(0.5)).unwrap();
        assert_eq!(s2.raster.width, 400);
        let (lo, hi) = depth_range(&s2.raster);
        assert!((lo - 5.0).abs() < 1e-5 && (hi - 30.0).abs() < 1e-5);
    }

    #[test]
    fn harbour_spans_its_range_with_land() {
        let s = scene(SceneKind::Harbour, 1.0, None).unwrap();
        assert_georef(&s);
        assert_eq!((s.raster.width, s.raster.height), (700, 700));
        let (lo, hi) = depth_range(&s.raster);
        assert!((lo - HARBOUR_MIN_DEPTH_M).abs() < 1e-5, "{lo}");
        assert!((hi - HARBOUR_MAX_DEPTH_M).abs() < 1e-5, "{hi}");
        assert_eq!(s.depth_breaks_m, vec![15.0]);
        let r = &s.raster;
        let land = r.values.iter().filter(|v| v.is_nan()).count();
        let water = r.values.len() - land;
        assert!(land > 0 && water > land * 5, "land {land}, water {water}");
        // Both bands are substantial.
        let deep = r
            .values
            .iter()
            .filter(|v| v.is_finite() && -**v > 15.0)
            .count();
        assert!(
            deep > water / 10 && deep < water / 2,
            "deep {deep} of {water}"
        );
        // The rock is a NaN hole inside the ROI; the quay is outside it.
        let t = r.transform;
        let y_top = t.y0;
        let rock = Point::new(t.x0 + 95.0, y_top - (350.0 - 235.0));
        assert!(s.roi.contains(&rock));
        let (col, row) = (190, (115.0 / 0.5) as usize);
        assert!(r.get(col, row).is_nan());
        assert!(!s.roi.contains(&Point::new(t.x0 + 330.0, y_top - 100.0)));
        // Deterministic.
        let again = scene(SceneKind::Harbour, 1.0, None).unwrap();
        assert!(r
            .values
            .iter()
            .zip(&again.raster.values)
            .all(|(a, b)| a.to_bits() == b.to_bits()));
    }

    #[test]
    fn harbour_scales() {
        let s = scene(SceneKind::Harbour, 0.5, None).unwrap();
        assert_eq!(s.raster.width, 350);
        let (lo, hi) = depth_range(&s.raster);
        assert!((lo - HARBOUR_MIN_DEPTH_M).abs() < 1e-5 && (hi - HARBOUR_MAX_DEPTH_M).abs() < 1e-5);
    }

    #[test]
    fn bad_inputs_are_refused() {
        for scale in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                scene(SceneKind::Saddle, scale, None),
                Err(SceneError::BadScale(_))
            ));
        }
        assert!(matches!(
            scene(SceneKind::Shaft, 1.0, Some(0.0)),
            Err(SceneError::BadCell(_))
        ));
        assert!(matches!(
            scene(SceneKind::Shaft, 1.0, Some(0.01)),
            Err(SceneError::TooLarge { .. })
        ));
        assert!(matches!(
            scene(SceneKind::Harbour, 1e12, None),
            Err(SceneError::TooLarge { .. })
        ));
        assert!(matches!(
            scene(SceneKind::Saddle, 1.0, Some(1000.0)),
            Err(SceneError::TooCoarse { .. })
        ));
    }

    #[test]
    fn names_round_trip() {
        for k in SceneKind::ALL {
            assert_eq!(k.as_str().parse::<SceneKind>().unwrap(), k);
            assert_eq!(k.to_string(), k.as_str());
        }
        assert_eq!("Harbor".parse::<SceneKind>().unwrap(), SceneKind::Harbour);
        assert!("reef"
            .parse::<SceneKind>()
            .unwrap_err()
            .to_string()
            .contains("saddle"));
    }

    #[test]
    fn noise_is_bounded() {
        for i in -50..50 {
            let v = value_noise(i as f64 * 0.37, i as f64 * -1.13);
            assert!((-1.0..=1.0).contains(&v));
        }
    }
}
