//! Raster input: the georeferenced grid of values read from a GeoTIFF or an
//! ESRI ASCII grid, before any interpretation as depth.
//!
//! Owns: the `Raster` type, its geotransform, and the readers/writers.
//! [`read_raster`] sniffs the content (TIFF/BigTIFF magic or an `ncols`
//! header) so callers — CLI, browser, QGIS — only pass bytes. Everything that
//! can go wrong with a user's file is a [`RasterError`] naming the fix; no
//! input makes these functions panic.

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

/// Bilinear value at continuous cell coordinates `(gx, gy)` of a row-major
/// grid ((0, 0) is the centre of the north-west cell). Where one of the four
/// surrounding cells is NaN, the nearest cell decides: its value if finite,
/// `None` otherwise. Outside the grid (beyond the outer cell centres by
/// more than half a cell): `None`. Shared by depth sampling and raster
/// resampling so both treat nodata edges alike.
#[inline]
pub fn sample_bilinear(
    values: &[f32],
    width: usize,
    height: usize,
    gx: f64,
    gy: f64,
) -> Option<f64> {
    if !(gx > -0.5 && gy > -0.5 && gx < width as f64 - 0.5 && gy < height as f64 - 0.5) {
        return None;
    }
    let c0 = (gx.floor().max(0.0) as usize).min(width.saturating_sub(2));
    let r0 = (gy.floor().max(0.0) as usize).min(height.saturating_sub(2));
    let (c1, r1) = ((c0 + 1).min(width - 1), (r0 + 1).min(height - 1));
    let fx = (gx - c0 as f64).clamp(0.0, 1.0);
    let fy = (gy - r0 as f64).clamp(0.0, 1.0);
    let at = |c: usize, r: usize| values[r * width + c];
    let (a, b, c, d) = (at(c0, r0), at(c1, r0), at(c0, r1), at(c1, r1));
    if a.is_finite() && b.is_finite() && c.is_finite() && d.is_finite() {
        let top = a as f64 * (1.0 - fx) + b as f64 * fx;
        let bot = c as f64 * (1.0 - fx) + d as f64 * fx;
        return Some(top * (1.0 - fy) + bot * fy);
    }
    let v = at(
        (gx.round().max(0.0) as usize).min(width - 1),
        (gy.round().max(0.0) as usize).min(height - 1),
    );
    v.is_finite().then_some(v as f64)
}

impl Raster {
    pub fn get(&self, col: usize, row: usize) -> f32 {
        self.values[row * self.width + col]
    }
}

mod ascii;
mod geotiff;

pub use ascii::epsg_from_prj;
pub use geotiff::{
    write_geotiff, write_geotiff_u16_tiled, write_raster_f32, GeoTiffSample, TILE_SIDE,
};

use thiserror::Error;

/// Largest grid we accept (cells). Checked against the *declared* size before
/// any allocation, so a corrupt header cannot make us reserve gigabytes.
pub const MAX_CELLS: u64 = 1 << 31;

/// How to read a raster: overrides for what the file does not say (or says
/// wrongly).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RasterOptions {
    /// EPSG code forcing the CRS. For an ASCII grid, which carries no CRS of
    /// its own, this is the usual way to give one; for a GeoTIFF it overrides
    /// the GeoKeys.
    pub epsg: Option<u32>,
    /// Text of the `.prj` beside an `.asc`; used when `epsg` is `None`.
    pub prj: Option<String>,
    /// Band to read, 1-based like GDAL.
    pub band: usize,
}

impl Default for RasterOptions {
    /// No CRS override, no `.prj`, band 1.
    fn default() -> Self {
        RasterOptions {
            epsg: None,
            prj: None,
            band: 1,
        }
    }
}

/// Why a raster could not be read or written. Each message is one line that
/// says what is wrong and how to fix the file.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum RasterError {
    #[error("not a GeoTIFF or ESRI ASCII grid (first bytes {first_bytes}); convert it with gdal_translate -of GTiff")]
    UnknownFormat { first_bytes: String },
    #[error("truncated or corrupt TIFF: {0}; re-export it with gdal_translate -of GTiff")]
    CorruptTiff(String),
    #[error("GeoTIFF has no georeferencing (no ModelPixelScale/ModelTiepoint or ModelTransformation); assign one with gdal_edit.py -a_ullr / -a_srs")]
    NoGeoreference,
    #[error("GeoTIFF georeferencing is rotated or sheared ({0}); make it north-up with gdalwarp")]
    Rotated(String),
    #[error("GeoTIFF georeferencing is unusable: {0}; fix it with gdal_edit.py -a_ullr or make it north-up with gdalwarp")]
    BadGeoreference(String),
    #[error("unsupported sample type {0} (supported: 8/16/32/64-bit integers, 16/32/64-bit floats); convert it with gdal_translate -ot Float32")]
    UnsupportedSampleType(String),
    #[error("unsupported compression {0} (supported: none, Deflate, LZW, PackBits); recompress with gdal_translate -co COMPRESS=DEFLATE")]
    UnsupportedCompression(String),
    #[error("unsupported TIFF layout: {0}; rewrite it with gdal_translate -of GTiff -co COMPRESS=DEFLATE")]
    UnsupportedLayout(String),
    #[error("band {band} requested but the raster has {bands} band(s); choose a band between 1 and {bands}")]
    BandOutOfRange { band: usize, bands: usize },
    #[error("raster is {width}×{height}; give a grid with at least one cell")]
    Empty { width: u64, height: u64 },
    #[error("raster is {width}×{height} cells, more than the {max} cells supported; crop or resample it with gdalwarp -tr")]
    TooLarge { width: u64, height: u64, max: u64 },
    #[error("GDAL_NODATA value {0:?} is not a number; fix it with gdal_edit.py -a_nodata")]
    BadNodata(String),
    #[error("ESRI ASCII grid header: {0}; expected ncols, nrows, xllcorner|xllcenter, yllcorner|yllcenter, cellsize (or dx, dy), optional NODATA_value")]
    AsciiHeader(String),
    #[error("ESRI ASCII grid row {row} (line {line}) has {found} values but ncols is {expected}; fix the row or regenerate it with gdal_translate -of AAIGrid")]
    RaggedRow {
        row: usize,
        line: usize,
        found: usize,
        expected: usize,
    },
    #[error("ESRI ASCII grid has {found} data rows but nrows is {expected}; fix nrows or regenerate it with gdal_translate -of AAIGrid")]
    RowCount { found: usize, expected: usize },
    #[error("ESRI ASCII grid line {line}: value {token:?} is not a number; use plain decimal numbers and NODATA_value for gaps")]
    BadValue { line: usize, token: String },
    #[error("cannot write GeoTIFF: {0}")]
    WriteInput(String),
    #[error("EPSG code {0} does not fit a GeoTIFF GeoKey (max 65535); write without a CRS and assign it with gdal_edit.py -a_srs")]
    EpsgNotEncodable(u32),
}

/// Reads a raster from its bytes, whatever the format: a (Big)TIFF when the
/// bytes start with `II*\0`, `MM\0*`, `II+\0` or `MM\0+`, an ESRI ASCII grid
/// when the text starts with an `ncols`/`nrows` header. The result is always
/// north-up, pixel-edge georeferenced, nodata and ±inf as NaN.
///
/// Content sniffing (not the file name) because the browser and QGIS hand us
/// bytes whose name may be lost or wrong.
pub fn read_raster(bytes: &[u8], opts: &RasterOptions) -> Result<Raster, RasterError> {
    if opts.band == 0 {
        return Err(RasterError::BandOutOfRange { band: 0, bands: 1 });
    }
    let mut raster = if geotiff::is_tiff(bytes) {
        geotiff::read_geotiff(bytes, opts.band)?
    } else if ascii::is_ascii_grid(bytes) {
        if opts.band != 1 {
            return Err(RasterError::BandOutOfRange {
                band: opts.band,
                bands: 1,
            });
        }
        ascii::read_ascii_grid(bytes, opts.prj.as_deref())?
    } else {
        return Err(RasterError::UnknownFormat {
            first_bytes: describe_start(bytes),
        });
    };
    if opts.epsg.is_some() {
        raster.epsg = opts.epsg;
    }
    Ok(raster)
}

/// Refuses empty and oversized grids before anything is allocated.
fn check_size(width: u64, height: u64) -> Result<usize, RasterError> {
    if width == 0 || height == 0 {
        return Err(RasterError::Empty { width, height });
    }
    let cells = width.saturating_mul(height);
    if cells > MAX_CELLS || usize::try_from(cells).is_err() {
        return Err(RasterError::TooLarge {
            width,
            height,
            max: MAX_CELLS,
        });
    }
    Ok(cells as usize)
}

/// The first few bytes, printable, for the "unknown format" message.
fn describe_start(bytes: &[u8]) -> String {
    if bytes.is_empty() {
        return "none: the file is empty".to_string();
    }
    let head = &bytes[..bytes.len().min(8)];
    let hex: Vec<String> = head.iter().map(|b| format!("{b:02x}")).collect();
    let text: String = head
        .iter()
        .map(|&b| if b.is_ascii_graphic() { b as char } else { '.' })
        .collect();
    format!("{} \"{}\"", hex.join(" "), text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_format_names_the_bytes() {
        let e = read_raster(b"\x89PNG\r\n\x1a\n rest", &RasterOptions::default()).unwrap_err();
        assert!(matches!(e, RasterError::UnknownFormat { .. }));
        let msg = e.to_string();
        assert!(msg.contains("89 50 4e 47"), "{msg}");
        assert!(msg.contains("gdal_translate"), "{msg}");
        let e = read_raster(b"", &RasterOptions::default()).unwrap_err();
        assert!(e.to_string().contains("empty"));
    }

    #[test]
    fn band_zero_is_refused() {
        let opts = RasterOptions {
            band: 0,
            ..Default::default()
        };
        assert!(matches!(
            read_raster(b"ncols 1", &opts),
            Err(RasterError::BandOutOfRange { .. })
        ));
    }

    #[test]
    fn messages_are_one_line() {
        let errs = [
            RasterError::NoGeoreference,
            RasterError::Empty {
                width: 0,
                height: 0,
            },
            RasterError::TooLarge {
                width: 1 << 20,
                height: 1 << 20,
                max: MAX_CELLS,
            },
            RasterError::UnsupportedCompression("JPEG (7)".into()),
        ];
        for e in errs {
            assert!(!e.to_string().contains('\n'));
        }
    }

    #[test]
    fn size_limits() {
        assert!(matches!(check_size(0, 5), Err(RasterError::Empty { .. })));
        assert!(matches!(
            check_size(1 << 20, 1 << 20),
            Err(RasterError::TooLarge { .. })
        ));
        assert!(matches!(
            check_size(u64::MAX, u64::MAX),
            Err(RasterError::TooLarge { .. })
        ));
        assert_eq!(check_size(1, 1), Ok(1));
    }
}
