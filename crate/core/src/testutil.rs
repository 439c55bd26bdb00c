//! Test fixtures shared by the modules' unit tests: small synthetic depth
//! models, the ROI covering a whole model, a mesh configuration, and a
//! short plan of legs for the exporters.

use crate::config::Planner;
use crate::input::depth::{DepthModel, ValueConvention};
use crate::input::raster::{GeoTransform, Raster};
use crate::mesh::MeshConfig;
use crate::route::legs::Leg;
use geo::{polygon, MultiPolygon};

/// A depth model of `w`×`h` cells of `cell` metres from a depth function
/// of local-ish coordinates (cell centres, origin at the grid's corner).
pub fn model(w: usize, h: usize, cell: f64, f: impl Fn(f64, f64) -> f32) -> DepthModel {
    let mut values = Vec::with_capacity(w * h);
    for r in 0..h {
        for c in 0..w {
            values.push(f(
                (c as f64 + 0.5) * cell,
                (h as f64 - r as f64 - 0.5) * cell,
            ));
        }
    }
    let r = Raster {
        width: w,
        height: h,
        transform: GeoTransform {
            x0: 500_000.0,
            y0: 4_600_000.0 + h as f64 * cell,
            dx: cell,
            dy: cell,
        },
        epsg: Some(32631),
        values,
    };
    DepthModel::from_raster(&r, ValueConvention::Depth).unwrap()
}

/// The whole of `d`'s bounds as one rectangle (local coordinates).
pub fn full_area(d: &DepthModel) -> MultiPolygon<f64> {
    let b = d.bounds();
    MultiPolygon(vec![
        polygon![(x: b[0], y: b[1]), (x: b[2], y: b[1]), (x: b[2], y: b[3]), (x: b[0], y: b[3])],
    ])
}

/// A mesh of faces of side `a` metres at `heading` degrees, no depth
/// floor, no tide, whole faces only.
pub fn cfg(a: f64, heading: f64) -> MeshConfig {
    MeshConfig {
        face_side_m: a,
        heading_deg: heading,
        min_depth_m: 0.0,
        tide_m: 0.0,
        max_faces: 10_000_000,
        keep_partial: false,
    }
}

/// Three legs in EPSG:25830 near Cartagena: survey, transit, survey,
/// with an aperture change at leg 3.
pub fn legs() -> Vec<Leg> {
    let base = [680_000.0, 4_160_000.0];
    let mk = |id: u32, logging: bool, ap: f64, pts: &[[f64; 2]]| Leg {
        leg_id: id,
        planner: Planner::Mdnuc,
        region: logging.then_some(id),
        aperture_deg: ap,
        swath_m: 40.0,
        depth_min_m: 10.0,
        depth_mean_m: 12.5,
        depth_max_m: 15.0,
        length_m: crate::route::path::polyline_length(pts),
        heading_deg: 90.0,
        speed_ms: if logging { 2.0 } else { 3.0 },
        duration_s: 10.0,
        logging,
        kind: crate::route::path::LegKind::plain(logging),
        sortie: None,
        points_proj: pts
            .iter()
            .map(|p| [p[0] + base[0], p[1] + base[1]])
            .collect(),
    };
    vec![
        mk(1, true, 122.6, &[[0.0, 0.0], [100.0, 0.0], [100.0, 50.0]]),
        mk(2, false, 122.6, &[[100.0, 50.0], [150.0, 60.0]]),
        mk(
            3,
            true,
            131.25,
            &[[150.0, 60.0], [150.0, 160.0], [50.0, 160.0]],
        ),
    ]
}

/// The CRS of [`legs`].
pub fn crs() -> crate::input::crs::Crs {
    crate::input::crs::Crs::from_epsg(25830).unwrap()
}
