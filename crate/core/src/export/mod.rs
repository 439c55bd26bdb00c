//! Export: one plan, every format. Each writer takes the plan (and the CRS)
//! and returns bytes, so the CLI writes files and the browser offers
//! downloads from the same code.
//!
//! Owns: one module per format (GeoJSON, shapefile, KML, HYPACK LNW, the
//! IEC 61174 RTZ route, the autopilot missions, the legs CSV), the zip container for browser
//! downloads, the aperture schedule, autopilot thinning, the whole set of
//! files of a plan ([`bundle`]) and [`ExportError`].

pub mod autopilot;
pub mod bundle;
pub mod csv;
pub mod geojson;
pub mod kml;
pub mod lnw;
pub mod picture;
pub mod rtz;
pub mod shapefile;
pub mod thin;
pub mod zip;

use crate::coverage::Coverage;
use crate::input::crs::CrsError;
use crate::input::depth::DepthModel;
use crate::input::raster::{write_geotiff_u16_tiled, GeoTransform, RasterError};
use thiserror::Error;

/// Why a plan could not be written in some format. Messages are one line.
#[derive(Debug, Error)]
pub enum ExportError {
    #[error("cannot convert the plan to WGS 84: {0}")]
    Crs(#[from] CrsError),
    #[error("EPSG:{0} has no WKT in the bundled EPSG table, so the shapefile .prj cannot be written; plan in a UTM or national grid CRS")]
    NoWkt(u32),
    #[error("the plan has no legs, so there is no {0} to write")]
    Empty(&'static str),
    #[error("the shapefile would exceed the 2 GB format limit; split the plan with a smaller ROI")]
    TooLarge,
    #[error("scoring the thinned autopilot path failed: {0}")]
    Score(String),
    #[error("thinning the autopilot mission: {0}")]
    Unsafe(#[from] crate::safety::SafetyError),
    #[error("{0}")]
    Raster(#[from] RasterError),
    #[error("encoding {format}: {reason}")]
    Encode {
        format: &'static str,
        reason: String,
    },
}

/// Non-finite values become empty text; others are written with `dec`
/// decimals.
pub(crate) fn fixed(x: f64, dec: usize) -> String {
    if x.is_finite() {
        format!("{x:.dec$}")
    } else {
        String::new()
    }
}

/// A heading to 0.1°, with 359.95..360 written as 0.0.
pub(crate) fn heading(deg: f64) -> String {
    let s = fixed(deg, 1);
    if s == "360.0" {
        "0.0".into()
    } else {
        s
    }
}

/// The legs' vertices in WGS 84 (lon, lat), one vector per leg.
pub(crate) fn legs_wgs84(
    legs: &[crate::route::legs::Leg],
    crs: &crate::input::crs::Crs,
) -> Result<Vec<Vec<[f64; 2]>>, CrsError> {
    legs.iter()
        .map(|l| {
            let mut p = l.points_proj.clone();
            crate::input::crs::to_wgs84(crs, &mut p)?;
            Ok(p)
        })
        .collect()
}

/// The coverage grid as a GeoTIFF of swath passes per cell (0 = gap; cells
/// outside the ROI or on land are nodata 65535), in the plan's CRS: tiled
/// (256 × 256) and Deflate-compressed, written a band of tiles at a time
/// from the run-length passes, so the full raster is never expanded.
pub fn coverage_geotiff(cov: &Coverage, depth: &DepthModel) -> Result<Vec<u8>, RasterError> {
    let g = &cov.grid;
    // The corner snapped to the micrometre: the grid follows the ROI, whose
    // projected coordinates can differ in the last bit between platforms
    // (native and wasm trigonometry), and the file should not.
    let um = |x: f64| (x * 1e6).round() / 1e6;
    let t = GeoTransform {
        x0: um(g.x0 - g.cell_m / 2.0 + depth.origin[0]),
        y0: um(g.y0 + g.cell_m / 2.0 + depth.origin[1]),
        dx: g.cell_m,
        dy: g.cell_m,
    };
    let w = g.width;
    write_geotiff_u16_tiled(w, g.height, &t, depth.epsg, u16::MAX, &mut |r0, band| {
        for (k, line) in band.chunks_exact_mut(w).enumerate() {
            let r = r0 + k;
            cov.passes.row(r, line);
            for (c, v) in line.iter_mut().enumerate() {
                *v = if cov.valid.get(r * w + c) {
                    (*v).min(65534)
                } else {
                    u16::MAX
                };
            }
        }
    })
}
