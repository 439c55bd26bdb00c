//! DepthModel: the raster interpreted as seabed depth (positive down, metres)
//! in *local* metric coordinates.
//!
//! Owns: value-convention detection (depth vs elevation), the local origin,
//! bilinear sampling and depth statistics. Local coordinates are projected
//! coordinates minus `origin`, so f64 maths stays exact and any f32 use
//! downstream (rendering, ray casting) does not lose half a metre at UTM
//! northings.

use crate::input::raster::Raster;
use serde::Serialize;
use thiserror::Error;

/// How raster values relate to depth.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum ValueConvention {
    /// Decide from the data: mostly negative values mean elevation.
    #[default]
    Auto,
    /// Values are depths, positive down.
    Depth,
    /// Values are elevations, positive up (depth = −value).
    Elevation,
}

#[derive(Debug, Error, PartialEq)]
pub enum DepthError {
    #[error("the raster has no valid water cells (all nodata, NaN or land); check the nodata value and --values depth|elevation")]
    NoWater,
    #[error("the raster is empty ({width}×{height} cells); give a grid of at least 2×2 cells")]
    Empty { width: usize, height: usize },
}

/// Seabed depth on a regular north-up grid, positive down, NaN where there is
/// no water (nodata, NaN, ±inf, land).
#[derive(Clone, Debug)]
pub struct DepthModel {
    pub width: usize,
    pub height: usize,
    /// Cell size in metres (x, y), both positive.
    pub dx: f64,
    pub dy: f64,
    /// Projected coordinates (raster CRS) of the local origin.
    pub origin: [f64; 2],
    /// Local coordinates of the centre of cell (0, 0) (north-west cell).
    pub first_centre: [f64; 2],
    pub depth: Vec<f32>,
    pub epsg: Option<u32>,
    /// The convention actually used (never `Auto`).
    pub convention: ValueConvention,
    pub stats: DepthStats,
}

#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct DepthStats {
    pub min_m: f64,
    pub mean_m: f64,
    pub max_m: f64,
    pub valid_cells: usize,
}

impl DepthModel {
    /// Interprets `raster` as depth. With `Auto`, values are elevations when
    /// most valid values are negative (a seabed below datum), depths otherwise.
    pub fn from_raster(raster: &Raster, convention: ValueConvention) -> Result<Self, DepthError> {
        if raster.width < 2 || raster.height < 2 {
            return Err(DepthError::Empty {
                width: raster.width,
                height: raster.height,
            });
        }
        let used = match convention {
            ValueConvention::Auto => {
                let (mut neg, mut pos) = (0usize, 0usize);
                for &v in &raster.values {
                    if v.is_finite() {
                        if v < 0.0 {
                            neg += 1
                        } else if v > 0.0 {
                            pos += 1
                        }
                    }
                }
                if neg > pos {
                    ValueConvention::Elevation
                } else {
                    ValueConvention::Depth
                }
            }
            c => c,
        };
        let sign = if used == ValueConvention::Elevation {
            -1.0f32
        } else {
            1.0
        };
        let depth: Vec<f32> = raster
            .values
            .iter()
            .map(|&v| {
                let d = v * sign;
                if d.is_finite() && d > 0.0 {
                    d
                } else {
                    f32::NAN
                }
            })
            .collect();
        let t = raster.transform;
        // Origin: the raster centre rounded to a whole cell, so local
        // coordinates stay small and cell centres keep simple values.
        let origin = [
            t.x0 + (raster.width / 2) as f64 * t.dx,
            t.y0 - (raster.height / 2) as f64 * t.dy,
        ];
        let (cx, cy) = t.centre(0, 0);
        let mut m = DepthModel {
            width: raster.width,
            height: raster.height,
            dx: t.dx,
            dy: t.dy,
            origin,
            first_centre: [cx - origin[0], cy - origin[1]],
            depth,
            epsg: raster.epsg,
            convention: used,
            stats: DepthStats {
                min_m: 0.0,
                mean_m: 0.0,
                max_m: 0.0,
                valid_cells: 0,
            },
        };
        m.stats = m.compute_stats().ok_or(DepthError::NoWater)?;
        Ok(m)
    }

    fn compute_stats(&self) -> Option<DepthStats> {
        let (mut min, mut max, mut sum, mut n) = (f64::INFINITY, f64::NEG_INFINITY, 0.0, 0usize);
        for &d in &self.depth {
            if d.is_finite() {
                let d = d as f64;
                min = min.min(d);
                max = max.max(d);
                sum += d;
                n += 1;
            }
        }
        (n > 0).then(|| DepthStats {
            min_m: min,
            mean_m: sum / n as f64,
            max_m: max,
            valid_cells: n,
        })
    }

    /// Projected → local coordinates.
    pub fn to_local(&self, x: f64, y: f64) -> [f64; 2] {
        [x - self.origin[0], y - self.origin[1]]
    }

    /// Local → projected coordinates.
    pub fn to_projected(&self, p: [f64; 2]) -> [f64; 2] {
        [p[0] + self.origin[0], p[1] + self.origin[1]]
    }

    /// Depth of cell (col, row), NaN when not water.
    #[inline]
    pub fn cell(&self, col: usize, row: usize) -> f32 {
        self.depth[row * self.width + col]
    }

    /// Continuous cell coordinates of a local point: (0, 0) is the centre of
    /// the north-west cell, +1 per cell east / south.
    #[inline]
    pub fn grid_coords(&self, x: f64, y: f64) -> (f64, f64) {
        (
            (x - self.first_centre[0]) / self.dx,
            (self.first_centre[1] - y) / self.dy,
        )
    }

    /// Local coordinates of the centre of cell (col, row).
    #[inline]
    pub fn cell_centre(&self, col: usize, row: usize) -> [f64; 2] {
        [
            self.first_centre[0] + col as f64 * self.dx,
            self.first_centre[1] - row as f64 * self.dy,
        ]
    }

    /// Bilinear depth at a local point. Where one of the four surrounding
    /// cells has no water, the nearest cell decides: its depth if it is
    /// water, `None` otherwise. Outside the grid: `None`.
    #[inline]
    pub fn sample(&self, x: f64, y: f64) -> Option<f64> {
        let (gx, gy) = self.grid_coords(x, y);
        crate::input::raster::sample_bilinear(&self.depth, self.width, self.height, gx, gy)
    }

    /// Local bounding box of the grid (cell edges): [xmin, ymin, xmax, ymax].
    pub fn bounds(&self) -> [f64; 4] {
        let x0 = self.first_centre[0] - 0.5 * self.dx;
        let y1 = self.first_centre[1] + 0.5 * self.dy;
        [
            x0,
            y1 - self.height as f64 * self.dy,
            x0 + self.width as f64 * self.dx,
            y1,
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::raster::{GeoTransform, Raster};

    fn ramp(sign: f32) -> Raster {
        let (w, h) = (4, 3);
        let values = (0..w * h).map(|i| sign * (10.0 + (i % w) as f32)).collect();
        Raster {
            width: w,
            height: h,
            transform: GeoTransform {
                x0: 500_000.0,
                y0: 4_650_000.0,
                dx: 2.0,
                dy: 2.0,
            },
            epsg: Some(32631),
            values,
        }
    }

    #[test]
    fn detects_elevation_and_depth() {
        let e = DepthModel::from_raster(&ramp(-1.0), ValueConvention::Auto).unwrap();
        assert_eq!(e.convention, ValueConvention::Elevation);
        assert_eq!(e.stats.min_m, 10.0);
        let d = DepthModel::from_raster(&ramp(1.0), ValueConvention::Auto).unwrap();
        assert_eq!(d.convention, ValueConvention::Depth);
        // Forcing the wrong convention leaves no water at all.
        assert_eq!(
            DepthModel::from_raster(&ramp(1.0), ValueConvention::Elevation).unwrap_err(),
            DepthError::NoWater
        );
    }

    #[test]
    fn bilinear_is_exact_on_a_ramp() {
        let m = DepthModel::from_raster(&ramp(1.0), ValueConvention::Depth).unwrap();
        let c = m.cell_centre(1, 1);
        assert_eq!(m.sample(c[0], c[1]), Some(11.0));
        assert!((m.sample(c[0] + 1.0, c[1]).unwrap() - 11.5).abs() < 1e-12);
        let b = m.bounds();
        assert_eq!(m.sample(b[0] - 1.0, c[1]), None);
        let p = m.to_projected(c);
        assert_eq!(m.to_local(p[0], p[1]), c);
    }
}
