//! The aperture schedule: where the operator (or the sonar's automation)
//! must change the opening angle along the path.

use crate::crs::{to_wgs84, Crs, CrsError};
use crate::legs::Leg;
use crate::summary::ApertureStep;

/// One step at the first leg and one at every leg whose aperture differs
/// from the previous leg's (the same test as
/// [`crate::legs::aperture_changes`], so there are `aperture_changes + 1`
/// steps for a non-empty plan). Positions are the legs' first points in
/// WGS 84, degrees to 1e-8; apertures are rounded to 0.01°.
pub fn aperture_schedule(legs: &[Leg], crs: &Crs) -> Result<Vec<ApertureStep>, CrsError> {
    let mut steps = Vec::new();
    let mut prev: Option<f64> = None;
    for l in legs {
        if prev.is_some_and(|a| (a - l.aperture_deg).abs() <= 1e-9) {
            continue;
        }
        prev = Some(l.aperture_deg);
        let Some(&p) = l.points_proj.first() else {
            continue;
        };
        let mut p = [p];
        to_wgs84(crs, &mut p)?;
        steps.push(ApertureStep {
            leg_id: l.leg_id,
            aperture_deg: (l.aperture_deg * 100.0).round() / 100.0,
            at_lon: (p[0][0] * 1e8).round() / 1e8,
            at_lat: (p[0][1] * 1e8).round() / 1e8,
        });
    }
    Ok(steps)
}

#[cfg(test)]
mod tests {
    use super::super::testutil;
    use super::*;

    #[test]
    fn one_step_at_the_start_and_per_change() {
        let legs = testutil::legs();
        let s = aperture_schedule(&legs, &testutil::crs()).unwrap();
        assert_eq!(s.len(), crate::legs::aperture_changes(&legs) + 1);
        assert_eq!(
            (
                s[0].leg_id,
                s[0].aperture_deg,
                s[1].leg_id,
                s[1].aperture_deg
            ),
            (1, 122.6, 3, 131.25)
        );
        assert!((s[0].at_lon + 0.9).abs() < 0.5 && (s[0].at_lat - 37.5).abs() < 0.5);
        assert!(aperture_schedule(&[], &testutil::crs()).unwrap().is_empty());
    }
}
