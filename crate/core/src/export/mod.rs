//! Export: one plan, every format. Each writer takes the plan (and the CRS)
//! and returns bytes, so the CLI writes files and the browser offers
//! downloads from the same code.

pub mod geojson;
pub mod picture;

use crate::coverage::Coverage;
use crate::depth::DepthModel;
use crate::raster::{write_geotiff, GeoTransform, RasterError};

/// The coverage grid as a GeoTIFF of swath passes per cell (0 = gap; cells
/// outside the ROI or on land are nodata 65535), in the plan's CRS.
pub fn coverage_geotiff(cov: &Coverage, depth: &DepthModel) -> Result<Vec<u8>, RasterError> {
    let g = &cov.grid;
    let t = GeoTransform {
        x0: g.x0 - g.cell_m / 2.0 + depth.origin[0],
        y0: g.y0 + g.cell_m / 2.0 + depth.origin[1],
        dx: g.cell_m,
        dy: g.cell_m,
    };
    let data: Vec<u16> = (0..g.width * g.height)
        .map(|i| {
            if cov.valid.get(i) {
                cov.passes[i].min(65534)
            } else {
                u16::MAX
            }
        })
        .collect();
    write_geotiff(g.width, g.height, &t, depth.epsg, &data, Some(65535.0))
}
