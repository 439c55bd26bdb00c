//! Raster input: the georeferenced grid of values read from a GeoTIFF or an
//! ESRI ASCII grid, before any interpretation as depth.
//!
//! Owns: the `Raster` type, its geotransform, and the readers/writers.

/// North-up affine georeferencing of a grid, in the raster's CRS units.
///
/// `x = x0 + col·dx`, `y = y0 − row·dy`, where `(col, row)` are pixel-*edge*
/// coordinates: the centre of pixel (c, r) is at `(c + 0.5, r + 0.5)`.
/// `dx` and `dy` are positive.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GeoTransform {
    pub x0: f64,
    pub y0: f64,
    pub dx: f64,
    pub dy: f64,
}

impl GeoTransform {
    /// Projected coordinates of the centre of pixel `(col, row)`.
    pub fn centre(&self, col: usize, row: usize) -> (f64, f64) {
        (
            self.x0 + (col as f64 + 0.5) * self.dx,
            self.y0 - (row as f64 + 0.5) * self.dy,
        )
    }
}

/// A single-band grid of values. `values` is row-major, north row first;
/// nodata is already turned into NaN.
#[derive(Clone, Debug)]
pub struct Raster {
    pub width: usize,
    pub height: usize,
    pub transform: GeoTransform,
    /// EPSG code of the CRS, when known.
    pub epsg: Option<u32>,
    pub values: Vec<f32>,
}

impl Raster {
    pub fn get(&self, col: usize, row: usize) -> f32 {
        self.values[row * self.width + col]
    }
}
