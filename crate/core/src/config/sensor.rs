//! Sensor physics (docs/algorithm.md §1): footprint width, aperture per depth,
//! flat-bottom swath width and the shallow-water limit.

use serde::Serialize;

/// Multibeam settings that fix the footprint.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SensorConfig {
    /// Number of beams across the fan.
    pub beams: u32,
    /// Target sounding spacing on the seabed, metres.
    pub resolution_m: f64,
    pub aperture_min_deg: f64,
    pub aperture_max_deg: f64,
}

impl Default for SensorConfig {
    /// A Norbit iWBMS-like head: 256 beams at 25 cm, aperture 10°–150°.
    fn default() -> Self {
        SensorConfig {
            beams: 256,
            resolution_m: 0.25,
            aperture_min_deg: 10.0,
            aperture_max_deg: 150.0,
        }
    }
}

/// The opening angle chosen for one range, and whether it hit a limit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aperture {
    pub deg: f64,
    /// True when the angle was clamped at `aperture_max_deg`: the real swath
    /// is then narrower than the footprint width (shallow-water limit).
    pub clamped_max: bool,
}

impl SensorConfig {
    /// Footprint width `W = N·r`, metres: beam spacing on the seabed equals `r`.
    pub fn footprint_width_m(&self) -> f64 {
        self.beams as f64 * self.resolution_m
    }

    /// `θ(d) = 2·atan(W / 2d)` clamped to the aperture limits, for the range
    /// `d` below the transducer (metres).
    pub fn aperture_for_range(&self, range_m: f64) -> Aperture {
        let w = self.footprint_width_m();
        let raw = if range_m > 0.0 {
            2.0 * (w / (2.0 * range_m)).atan().to_degrees()
        } else {
            180.0
        };
        if raw >= self.aperture_max_deg {
            Aperture {
                deg: self.aperture_max_deg,
                clamped_max: raw > self.aperture_max_deg + 1e-9,
            }
        } else {
            Aperture {
                deg: raw.max(self.aperture_min_deg),
                clamped_max: false,
            }
        }
    }
}

/// Flat-bottom swath width `S(d, θ) = 2·d·tan(θ/2)`, metres.
pub fn swath_width_m(range_m: f64, aperture_deg: f64) -> f64 {
    2.0 * range_m.max(0.0) * (aperture_deg.to_radians() / 2.0).tan()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sensor(beams: u32, r: f64) -> SensorConfig {
        SensorConfig {
            beams,
            resolution_m: r,
            aperture_min_deg: 10.0,
            aperture_max_deg: 160.0,
        }
    }

    /// The paper's table of opening angles (W = 25.6 m and 64 m, i.e. 256
    /// beams at 10 and 25 cm) at the band depths 7.0, 14.6 and 22.0 m, with
    /// the limit raised to 160° so the 25 cm shallow band is not clamped.
    #[test]
    fn matches_paper_opening_angles() {
        let cases = [
            (0.10, 14.6, 82.5),
            (0.25, 14.6, 130.9),
            (0.10, 7.0, 122.65),
            (0.25, 7.0, 155.3),
            (0.10, 22.0, 60.4),
            (0.25, 22.0, 111.0),
        ];
        for (r, d, expect) in cases {
            let a = sensor(256, r).aperture_for_range(d);
            assert!(
                (a.deg - expect).abs() < 0.1,
                "r={r} d={d}: {} vs {expect}",
                a.deg
            );
            assert!(!a.clamped_max);
        }
        // d ≈ 14.61 m reproduces the paper's printed 82.44°.
        assert!((sensor(256, 0.10).aperture_for_range(14.61).deg - 82.44).abs() < 0.05);
    }

    #[test]
    fn clamps_in_shallow_water_and_reports_it() {
        let s = SensorConfig {
            aperture_max_deg: 150.0,
            ..sensor(256, 0.25)
        };
        let a = s.aperture_for_range(7.0);
        assert_eq!(a.deg, 150.0);
        assert!(a.clamped_max);
        assert!(swath_width_m(7.0, a.deg) < s.footprint_width_m());
        // Deep water clamps at the minimum, which is not a coverage loss.
        let deep = s.aperture_for_range(5000.0);
        assert_eq!(deep.deg, 10.0);
        assert!(!deep.clamped_max);
    }

    #[test]
    fn swath_inverts_aperture() {
        let s = sensor(256, 0.25);
        for d in [10.0, 14.6, 40.0] {
            let a = s.aperture_for_range(d);
            assert!((swath_width_m(d, a.deg) - 64.0).abs() < 1e-9);
        }
    }
}
