//! The lower bound of path length (docs/algorithm.md §7):
//! `L_ideal = Σ_water cells A / w(d)`, with `w(d) = min(N·r, 2·d·tan(θmax/2))`
//! the widest swath the sonar paints at the cell's range `d` below the
//! transducer over a flat seabed. No plan can cover the area with a shorter
//! track (no turns, no overlap, every line as wide as the seabed allows), so
//! `path / L_ideal` says how far a plan is from ideal.
//!
//! Owns: [`path_lower_bound_m`].

use crate::config::sensor::{swath_width_m, SensorConfig};
use crate::geom::mask::{for_each_span, GridSpec};
use crate::input::depth::DepthModel;
use geo::{BoundingRect, MultiPolygon};

/// `L_ideal` in metres over the survey `area` (local coordinates), summed
/// over cells of the DEM's smaller cell side whose centre lies in the area
/// and has charted water below the transducer (range = depth − draft +
/// tide > 0). Cells with no water under the keel cannot be surveyed and do
/// not count. Zero for an area with no such cell.
pub fn path_lower_bound_m(
    depth: &DepthModel,
    area: &MultiPolygon<f64>,
    sensor: &SensorConfig,
    draft_m: f64,
    tide_m: f64,
) -> f64 {
    let Some(bb) = area.bounding_rect() else {
        return 0.0;
    };
    let cell = depth.dx.min(depth.dy);
    if !(cell > 0.0) {
        return 0.0;
    }
    let (w, h) = (
        (bb.width() / cell).ceil() as usize,
        (bb.height() / cell).ceil() as usize,
    );
    let grid = GridSpec {
        x0: bb.min().x + 0.5 * cell,
        y0: bb.max().y - 0.5 * cell,
        cell_m: cell,
        width: w,
        height: h,
    };
    let widest = sensor.footprint_width_m();
    let mut sum = 0.0;
    for_each_span(area, &grid, |row, a, b| {
        let y = grid.row_y(row);
        for col in a..b {
            let x = grid.col_x(col);
            if let Some(z) = depth.sample(x, y) {
                let range = z - draft_m + tide_m;
                if range > 0.0 {
                    sum +=
                        cell * cell / widest.min(swath_width_m(range, sensor.aperture.limits().1));
                }
            }
        }
    });
    sum
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::model;

    fn square(d: &DepthModel, side: f64) -> MultiPolygon<f64> {
        let o = d.to_local(500_000.0, 4_600_000.0);
        MultiPolygon(vec![geo::Rect::new(
            geo::coord! { x: o[0], y: o[1] },
            geo::coord! { x: o[0] + side, y: o[1] + side },
        )
        .to_polygon()])
    }

    /// Deep flat water: every line is W wide, so L = area / W.
    #[test]
    fn deep_flat_water_is_area_over_the_footprint() {
        let d = model(200, 200, 0.5, |_, _| 40.0);
        let s = SensorConfig::default(); // W = 64 m
        let l = path_lower_bound_m(&d, &square(&d, 100.0), &s, 0.0, 0.0);
        assert!((l - 10_000.0 / 64.0).abs() < 1e-6, "{l}");
    }

    /// Shallow flat water: the swath is 2·d·tan(θmax/2) (5 m deep, 150°:
    /// 37.32 m), draft and tide change the range.
    #[test]
    fn shallow_water_uses_the_aperture_limit_and_the_range() {
        let d = model(200, 200, 0.5, |_, _| 5.0);
        let s = SensorConfig::default();
        let sw = swath_width_m(5.0, 150.0);
        let l = path_lower_bound_m(&d, &square(&d, 100.0), &s, 0.0, 0.0);
        assert!((l - 10_000.0 / sw).abs() < 1e-6, "{l} vs {}", 10_000.0 / sw);
        let l2 = path_lower_bound_m(&d, &square(&d, 100.0), &s, 1.0, 0.5);
        let sw2 = swath_width_m(4.5, 150.0);
        assert!((l2 - 10_000.0 / sw2).abs() < 1e-6, "{l2}");
    }

    /// Land and no data count for nothing.
    #[test]
    fn land_does_not_count() {
        let d = model(200, 200, 0.5, |x, _| if x < 50.0 { f32::NAN } else { 40.0 });
        let s = SensorConfig::default();
        let l = path_lower_bound_m(&d, &square(&d, 100.0), &s, 0.0, 0.0);
        assert!((l - 5_000.0 / 64.0).abs() < 1e-6, "{l}");
    }
}
