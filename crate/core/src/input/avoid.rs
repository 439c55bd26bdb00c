//! No-go areas (docs/algorithm.md §9): polygons the vessel must stay out of
//! that the DEM does not show — cables, pipelines, moorings, fish farms,
//! restricted zones. Read like the ROI (GeoJSON in WGS 84 or with a legacy
//! `crs` member, or WKT in the raster's CRS), grown by an optional buffer,
//! in local coordinates.
//!
//! Owns: `NoGo` and [`parse_avoid`].

use crate::input::crs::Crs;
use crate::input::roi::{parse_roi, RoiError};
use geo::{Area, Buffer, MapCoords, MultiPolygon};
use serde::Serialize;

/// A no-go area in local coordinates (already buffered).
#[derive(Clone, Debug, PartialEq)]
pub struct NoGo {
    /// Name shown in messages and the summary (file name, and the index
    /// when a file holds several areas).
    pub name: String,
    pub area: MultiPolygon<f64>,
}

/// An avoid file that cannot be used.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum AvoidError {
    /// The file does not read as polygons (the ROI reader's message, about
    /// the avoid file).
    #[error("{}", .0.to_string().replacen("the ROI", "the avoid file", 1).replacen("The ROI", "The avoid file", 1))]
    Read(RoiError),
    #[error("the avoid file holds no polygon with an area; give the no-go areas as Polygon/MultiPolygon features")]
    Empty,
    #[error("the no-go area '{0}' lies outside the depth raster; check its coordinates and CRS (GeoJSON is read as WGS 84 lon/lat unless it has a crs member)")]
    OutsideRaster(String),
    #[error("the no-go area '{0}' covers the whole survey area, so nothing is left to survey; check the file or leave it out")]
    CoversRoi(String),
    #[error("avoid buffer {0} m is not a finite number ≥ 0; give it in metres, e.g. 10")]
    Buffer(f64),
}

/// A no-go area as the summary lists it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct AvoidSummary {
    pub name: String,
    /// Area of the no-go polygon after its buffer, m².
    pub area_m2: f64,
    /// Survey area it removed from the ROI, m².
    pub removed_m2: f64,
}

/// Reads one avoid file (`name`: for messages) into its no-go areas, each
/// polygon of the file one area, buffered by `buffer_m` metres, in local
/// coordinates (projected minus `origin`).
pub fn parse_avoid(
    text: &str,
    name: &str,
    crs: &Crs,
    origin: [f64; 2],
    buffer_m: f64,
) -> Result<(Vec<NoGo>, Vec<String>), AvoidError> {
    if !(buffer_m.is_finite() && buffer_m >= 0.0) {
        return Err(AvoidError::Buffer(buffer_m));
    }
    let roi = parse_roi(text, crs).map_err(|e| match e {
        RoiError::NoPolygon(_) => AvoidError::Empty,
        e => AvoidError::Read(e),
    })?;
    let n = roi.area.0.len();
    let mut out = Vec::with_capacity(n);
    for (i, poly) in roi.area.0.into_iter().enumerate() {
        let local = poly.map_coords(|c| geo::coord! { x: c.x - origin[0], y: c.y - origin[1] });
        let area = if buffer_m > 0.0 {
            local.buffer(buffer_m)
        } else {
            MultiPolygon(vec![local])
        };
        if area.unsigned_area() <= 0.0 {
            continue;
        }
        out.push(NoGo {
            name: if n == 1 {
                name.to_string()
            } else {
                format!("{name} #{}", i + 1)
            },
            area,
        });
    }
    if out.is_empty() {
        return Err(AvoidError::Empty);
    }
    Ok((out, roi.warnings))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_polygon_is_an_area_grown_by_the_buffer() {
        let crs = Crs::from_epsg(25830).unwrap();
        let wkt = "MULTIPOLYGON(((500000 4800000,500100 4800000,500100 4800100,500000 4800100,500000 4800000)),((500200 4800000,500210 4800000,500210 4800010,500200 4800010,500200 4800000)))";
        let (areas, _) =
            parse_avoid(wkt, "cables.wkt", &crs, [500_000.0, 4_800_000.0], 5.0).unwrap();
        assert_eq!(areas.len(), 2);
        assert_eq!(areas[0].name, "cables.wkt #1");
        // 100 m square grown by 5 m with round corners: 110² − (4 − π)·5².
        let a = areas[0].area.unsigned_area();
        assert!(
            (a - (110.0f64.powi(2) - (4.0 - std::f64::consts::PI) * 25.0)).abs() < 30.0,
            "{a}"
        );
        use geo::Contains;
        assert!(areas[0].area.contains(&geo::Point::new(-3.0, 50.0)));
        assert!(!areas[0].area.contains(&geo::Point::new(-6.0, 50.0)));
        let (one, _) = parse_avoid(wkt, "x", &crs, [500_000.0, 4_800_000.0], 0.0).unwrap();
        assert!((one[1].area.unsigned_area() - 100.0).abs() < 1e-6);
    }
}
