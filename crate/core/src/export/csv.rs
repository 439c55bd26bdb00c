//! `legs.csv`: every leg attribute, the aperture to set at the start of the
//! leg, and the leg's end points in the projected CRS and in WGS 84 — the
//! sidecar for formats without attributes (line files, autopilot missions).

use super::{fixed, legs_wgs84, ExportError};
use crate::input::crs::Crs;
use crate::route::legs::Leg;

/// The header row of `legs.csv`.
pub const COLUMNS: &str = "leg_id,planner,region,logging,set_aperture_deg,aperture_deg,swath_m,depth_min_m,depth_mean_m,depth_max_m,length_m,heading_deg,speed_ms,duration_s,vertices,start_x,start_y,end_x,end_y,start_lon,start_lat,end_lon,end_lat,kind";

/// The columns a plan split into sorties adds after [`COLUMNS`].
pub const SORTIE_COLUMNS: &str = "vessel,sortie";

/// The legs as CSV (RFC 4180, `,` separator, `.` decimal point, LF line
/// ends). Projected coordinates to 1 mm, geographic to 1e-8°, missing
/// depths as empty fields; with sorties, [`SORTIE_COLUMNS`] last.
pub fn legs_csv(legs: &[Leg], crs: &Crs) -> Result<Vec<u8>, ExportError> {
    let geo = legs_wgs84(legs, crs)?;
    let sorties = legs.iter().any(|l| l.sortie.is_some());
    let mut s = String::with_capacity(200 * (legs.len() + 1));
    s.push_str(COLUMNS);
    if sorties {
        s.push(',');
        s.push_str(SORTIE_COLUMNS);
    }
    s.push('\n');
    for (l, g) in legs.iter().zip(&geo) {
        let (Some(a), Some(b), Some(ga), Some(gb)) = (
            l.points_proj.first(),
            l.points_proj.last(),
            g.first(),
            g.last(),
        ) else {
            continue;
        };
        let mut row = vec![
            l.leg_id.to_string(),
            l.planner.as_str().to_string(),
            l.region.map_or(String::new(), |r| r.to_string()),
            l.logging.to_string(),
            fixed(l.aperture_deg, 2),
            fixed(l.aperture_deg, 2),
            fixed(l.swath_m, 2),
            fixed(l.depth_min_m, 2),
            fixed(l.depth_mean_m, 2),
            fixed(l.depth_max_m, 2),
            fixed(l.length_m, 2),
            super::heading(l.heading_deg),
            fixed(l.speed_ms, 2),
            fixed(l.duration_s, 1),
            l.points_proj.len().to_string(),
            fixed(a[0], 3),
            fixed(a[1], 3),
            fixed(b[0], 3),
            fixed(b[1], 3),
            fixed(ga[0], 8),
            fixed(ga[1], 8),
            fixed(gb[0], 8),
            fixed(gb[1], 8),
            l.kind.name().to_string(),
        ];
        if sorties {
            let t = l.sortie;
            row.push(t.map_or(String::new(), |t| t.vessel.to_string()));
            row.push(t.map_or(String::new(), |t| t.sortie.to_string()));
        }
        s.push_str(&row.join(","));
        s.push('\n');
    }
    Ok(s.into_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil;

    #[test]
    fn one_row_per_leg_with_both_crs() {
        let legs = testutil::legs();
        let text = String::from_utf8(legs_csv(&legs, &testutil::crs()).unwrap()).unwrap();
        let rows: Vec<Vec<&str>> = text.lines().map(|l| l.split(',').collect()).collect();
        let ncol = COLUMNS.split(',').count();
        assert_eq!(rows.len(), 4);
        assert!(rows.iter().all(|r| r.len() == ncol));
        let col = |name: &str| rows[0].iter().position(|c| *c == name).unwrap();
        assert_eq!(rows[3][col("set_aperture_deg")], "131.25");
        assert_eq!(rows[2][col("region")], "");
        assert_eq!(rows[2][col("logging")], "false");
        assert_eq!(rows[1][col("start_x")], "680000.000");
        assert_eq!(rows[1][col("end_y")], "4160050.000");
        let lat: f64 = rows[1][col("start_lat")].parse().unwrap();
        assert!((lat - 37.5).abs() < 0.5);
    }
}
