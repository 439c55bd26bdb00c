//! Load, the first stage: the depth raster and the ROI (bytes and text, read
//! by the readers in [`crate::input`]) turned into the typed values the
//! planner works on — a `DepthModel` in a projected CRS and the ROI in local
//! coordinates (docs/algorithm.md §2).
//!
//! A raster in a geographic CRS is resampled (bilinear) into the UTM zone of
//! its centre. Without an ROI the valid-data footprint is the ROI.
//!
//! Owns: `Inputs` and loading them from bytes.

use crate::error::Error;
use crate::input::avoid::{self, AvoidError, AvoidSummary, NoGo};
use crate::input::crs::{utm_epsg_for, Crs, Transformer};
use crate::input::depth::{DepthModel, ValueConvention};
use crate::input::raster::{read_raster, sample_bilinear, GeoTransform, Raster, RasterOptions};
use crate::input::roi;
use geo::MultiPolygon;

#[derive(Clone, Debug)]
pub struct Inputs {
    pub depth: DepthModel,
    pub crs: Crs,
    /// ROI in the plan's projected CRS.
    pub roi_proj: MultiPolygon<f64>,
    /// ROI in local coordinates (projected minus `depth.origin`).
    pub roi_local: MultiPolygon<f64>,
    /// True when no ROI was given and the data footprint is used.
    pub roi_is_footprint: bool,
    /// EPSG of the raster as read, when it was resampled from geographic.
    pub resampled_from: Option<u32>,
    pub notes: Vec<String>,
    /// No-go areas, local coordinates (already cut from the ROI).
    pub avoid: Vec<NoGo>,
    /// The no-go areas as the summary lists them.
    pub avoid_summary: Vec<AvoidSummary>,
}

impl Inputs {
    /// Reads the raster and optional ROI text (GeoJSON or WKT).
    pub fn load(
        dem: &[u8],
        raster_opts: &RasterOptions,
        convention: ValueConvention,
        roi_text: Option<&str>,
    ) -> Result<Inputs, Error> {
        let raster = read_raster(dem, raster_opts)?;
        Self::from_raster(raster, convention, roi_text)
    }

    pub fn from_raster(
        raster: Raster,
        convention: ValueConvention,
        roi_text: Option<&str>,
    ) -> Result<Inputs, Error> {
        let mut notes = Vec::new();
        let Some(epsg) = raster.epsg else {
            return Err(Error::Settings(
                "the depth raster has no EPSG code in its GeoKeys (or .prj); give it with --crs EPSG:n, or assign one with gdal_edit.py -a_srs EPSG:n".into(),
            ));
        };
        let src = Crs::from_epsg(epsg).map_err(Error::DemCrs)?;
        let (raster, crs, resampled_from) = if src.is_geographic() {
            let (r, c) = resample_to_utm(&raster, &src)?;
            notes.push(format!(
                "the raster is geographic (EPSG:{epsg}); resampled into EPSG:{} at {:.2} m",
                c.epsg(),
                r.transform.dx
            ));
            (r, c, Some(epsg))
        } else {
            (raster, src, None)
        };
        let depth = DepthModel::from_raster(&raster, convention)?;
        notes.push(format!(
            "raster values read as {} ({}); water depth {:.2}–{:.2} m",
            match depth.convention {
                ValueConvention::Elevation => "elevation, positive up",
                _ => "depth, positive down",
            },
            if convention == ValueConvention::Auto {
                "detected; override with --values"
            } else {
                "as given"
            },
            depth.stats.min_m,
            depth.stats.max_m
        ));
        let (roi_proj, roi_local, roi_is_footprint) = match roi_text {
            Some(text) => {
                let r = roi::parse_roi(text, &crs)?;
                outside_check(&r.area, &depth, crs.epsg())?;
                notes.extend(r.warnings.iter().cloned());
                let local = r.translated(-depth.origin[0], -depth.origin[1]);
                (r.area, local, false)
            }
            None => {
                let local = roi::footprint(&depth);
                let proj = translate(&local, depth.origin[0], depth.origin[1]);
                (proj, local, true)
            }
        };
        Ok(Inputs {
            depth,
            crs,
            roi_proj,
            roi_local,
            roi_is_footprint,
            resampled_from,
            notes,
            avoid: Vec::new(),
            avoid_summary: Vec::new(),
        })
    }

    /// Adds the no-go areas of one avoid file (`name` for messages): the
    /// vessel stays out of them and they are cut from the survey area.
    pub fn add_avoid(&mut self, text: &str, name: &str, buffer_m: f64) -> Result<(), Error> {
        use geo::{Area, BooleanOps, BoundingRect, Intersects};
        let bad = |e: AvoidError| Error::Avoid {
            file: name.to_string(),
            source: e,
        };
        let (areas, warnings) =
            avoid::parse_avoid(text, name, &self.crs, self.depth.origin, buffer_m).map_err(bad)?;
        let b = self.depth.bounds();
        let grid = geo::Rect::new(
            geo::coord! { x: b[0], y: b[1] },
            geo::coord! { x: b[2], y: b[3] },
        );
        for n in &areas {
            if !n.area.bounding_rect().is_some_and(|r| r.intersects(&grid)) {
                return Err(bad(AvoidError::OutsideRaster(n.name.clone())));
            }
            let before = self.roi_local.unsigned_area();
            let cut = self.roi_local.difference(&n.area);
            let after = cut.unsigned_area();
            if after < 1e-6 * before.max(1.0) {
                return Err(bad(AvoidError::CoversRoi(n.name.clone())));
            }
            self.roi_local = cut;
            self.avoid_summary.push(AvoidSummary {
                name: n.name.clone(),
                area_m2: (n.area.unsigned_area() * 10.0).round() / 10.0,
                removed_m2: ((before - after) * 10.0).round() / 10.0,
            });
        }
        self.roi_proj = translate(&self.roi_local, self.depth.origin[0], self.depth.origin[1]);
        self.notes
            .extend(warnings.into_iter().map(|w| format!("{name}: {w}")));
        self.avoid.extend(areas);
        Ok(())
    }

    /// A WGS 84 lon/lat point in local coordinates.
    pub fn lonlat_to_local(&self, lon: f64, lat: f64) -> Result<[f64; 2], Error> {
        let mut p = [[lon, lat]];
        crate::input::crs::from_wgs84(&self.crs, &mut p)
            .map_err(|e| Error::Start(e.to_string()))?;
        Ok(self.depth.to_local(p[0][0], p[0][1]))
    }
}

/// Refuses an ROI whose bounding box misses the raster's (both projected),
/// the usual sign of a CRS mix-up, with both extents in the message.
fn outside_check(area: &MultiPolygon<f64>, depth: &DepthModel, epsg: u32) -> Result<(), Error> {
    use geo::BoundingRect;
    let Some(b) = area.bounding_rect() else {
        return Ok(());
    };
    let l = depth.bounds();
    let (o0, o1) = (depth.origin[0], depth.origin[1]);
    let raster = [l[0] + o0, l[1] + o1, l[2] + o0, l[3] + o1];
    let roi = [b.min().x, b.min().y, b.max().x, b.max().y];
    if roi[2] < raster[0] || roi[0] > raster[2] || roi[3] < raster[1] || roi[1] > raster[3] {
        return Err(roi::RoiError::OutsideRaster { roi, raster, epsg }.into());
    }
    Ok(())
}

fn translate(mp: &MultiPolygon<f64>, dx: f64, dy: f64) -> MultiPolygon<f64> {
    use geo::Translate;
    mp.translate(dx, dy)
}

/// Bilinear resampling of a geographic raster into the UTM zone of its
/// centre, at the metric size of its smaller cell side.
fn resample_to_utm(r: &Raster, src: &Crs) -> Result<(Raster, Crs), Error> {
    let t = r.transform;
    let (lon_c, lat_c) = (
        t.x0 + t.dx * r.width as f64 / 2.0,
        t.y0 - t.dy * r.height as f64 / 2.0,
    );
    let dst = Crs::from_epsg(utm_epsg_for(lon_c, lat_c)).map_err(Error::DemCrs)?;
    let fwd = Transformer::new(src, &dst);
    // Bounds from the densified outline.
    let mut edge = Vec::new();
    let n = 32;
    for i in 0..=n {
        let f = i as f64 / n as f64;
        let (x, y) = (
            t.x0 + f * t.dx * r.width as f64,
            t.y0 - f * t.dy * r.height as f64,
        );
        edge.extend([
            [x, t.y0],
            [x, t.y0 - t.dy * r.height as f64],
            [t.x0, y],
            [t.x0 + t.dx * r.width as f64, y],
        ]);
    }
    fwd.transform(&mut edge).map_err(Error::DemCrs)?;
    let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    for p in &edge {
        x0 = x0.min(p[0]);
        x1 = x1.max(p[0]);
        y0 = y0.min(p[1]);
        y1 = y1.max(p[1]);
    }
    let cell = (t.dx.to_radians() * 6_371_000.0 * lat_c.to_radians().cos())
        .min(t.dy.to_radians() * 6_371_000.0);
    let cell = if cell > 1.0 {
        (cell * 10.0).round() / 10.0
    } else {
        cell
    };
    let (w, h) = (
        ((x1 - x0) / cell).ceil() as usize,
        ((y1 - y0) / cell).ceil() as usize,
    );
    if w * h > 400_000_000 || w == 0 || h == 0 {
        return Err(Error::Settings(format!("resampling the geographic raster to UTM would give {w}×{h} cells; reproject it first with gdalwarp -t_srs EPSG:{}", dst.epsg())));
    }
    let out_t = GeoTransform {
        x0,
        y0: y1,
        dx: cell,
        dy: cell,
    };
    let inv = fwd.inverse();
    let mut values = vec![f32::NAN; w * h];
    let mut row_pts = vec![[0.0; 2]; w];
    for row in 0..h {
        for (c, p) in row_pts.iter_mut().enumerate() {
            let (x, y) = out_t.centre(c, row);
            *p = [x, y];
        }
        inv.transform(&mut row_pts).map_err(Error::DemCrs)?;
        for (c, p) in row_pts.iter().enumerate() {
            let gx = (p[0] - t.x0) / t.dx - 0.5;
            let gy = (t.y0 - p[1]) / t.dy - 0.5;
            values[row * w + c] = sample_bilinear(&r.values, r.width, r.height, gx, gy)
                .map_or(f32::NAN, |v| v as f32);
        }
    }
    Ok((
        Raster {
            width: w,
            height: h,
            transform: out_t,
            epsg: Some(dst.epsg()),
            values,
        },
        dst,
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A lon/lat grid near the Medes Islands (3.22 E, 42.05 N), depth
    /// growing eastward, is resampled into UTM 31N with the same depths.
    #[test]
    fn geographic_raster_is_resampled_to_utm() {
        let (w, h) = (60, 40);
        let values = (0..w * h).map(|i| -(10.0 + (i % w) as f32 * 0.5)).collect();
        let r = Raster {
            width: w,
            height: h,
            transform: GeoTransform {
                x0: 3.20,
                y0: 42.06,
                dx: 0.0001,
                dy: 0.0001,
            },
            epsg: Some(4326),
            values,
        };
        let inp = Inputs::from_raster(r, ValueConvention::Auto, None).unwrap();
        assert_eq!(inp.crs.epsg(), 32631);
        assert_eq!(inp.resampled_from, Some(4326));
        assert_eq!(inp.depth.convention, ValueConvention::Elevation);
        // 0.0001° of latitude ≈ 11.1 m; of longitude at 42° ≈ 8.3 m.
        assert!((inp.depth.dx - 8.3).abs() < 0.3, "cell {}", inp.depth.dx);
        assert!(
            (inp.depth.stats.min_m - 10.0).abs() < 0.6
                && (inp.depth.stats.max_m - 39.5).abs() < 0.6,
            "{:?}",
            inp.depth.stats
        );
        // The footprint ROI covers about the source area (660 m × 444 m).
        use geo::Area;
        let area = inp.roi_proj.unsigned_area();
        let expect =
            60.0 * 0.0001 * 111_320.0 * 42.05f64.to_radians().cos() * 40.0 * 0.0001 * 111_000.0;
        assert!((area / expect - 1.0).abs() < 0.05, "{area} vs {expect}");
    }

    #[test]
    fn raster_without_crs_is_refused_with_the_fix() {
        let r = Raster {
            width: 3,
            height: 3,
            transform: GeoTransform {
                x0: 0.0,
                y0: 3.0,
                dx: 1.0,
                dy: 1.0,
            },
            epsg: None,
            values: vec![-5.0; 9],
        };
        let e = Inputs::from_raster(r, ValueConvention::Auto, None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("--crs"), "{e}");
    }
}
