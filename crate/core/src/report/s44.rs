//! IHO S-44 (ed. 6) survey orders: presets for the coverage target and the
//! compliance report of a scored plan (`--order`).
//!
//! Owns: the order table (FORMATS.md), the sensor uncertainty model and the
//! compliance figures.
//!
//! *Coverage.* Exclusive order asks for 200 % bathymetric coverage (two
//! independent passes over every cell), Special and 1a for 100 %, 1b and 2
//! for 5 %. A cell meets the target when its swath pass count (the
//! evaluator's `passes`) reaches the passes the order needs; the gaps are
//! the valid cells that do not, and the largest gap is their largest
//! 4-connected component.
//!
//! *TVU.* The order allows `TVU_max(d) = sqrt(a² + (b·d)²)` at the 95 %
//! level. The sensor model gives the 95 % vertical uncertainty of a
//! sounding at range `z` below the transducer and horizontal offset `t`:
//! `1.96 · sqrt(σ₀² + (k·z)² + (t·δφ)²)` — a fixed part σ₀ (heave,
//! draft, tide), a range part `k·z` (sound speed and timing, proportional
//! to the vertical range) and a pointing part `t·δφ` (roll and beam
//! steering: an angle error δφ moves a sounding `t` metres out by `t·δφ`
//! vertically). It is a deliberately simple angle- and depth-dependent
//! model, not a full TPU budget. The outer beams are the worst soundings
//! of a ping, so the check casts both edge beams every metre of survey line
//! (the evaluator's ray cast) and reports the share of them inside the
//! order's TVU at the seabed depth they hit.

use crate::coverage::Coverage;
use crate::geom::mask::components;
use crate::input::depth::DepthModel;
use crate::route::legs::Leg;
use crate::seabed::EdgeCaster;
use serde::Serialize;

/// An S-44 order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Order {
    #[serde(rename = "exclusive")]
    Exclusive,
    #[serde(rename = "special")]
    Special,
    #[serde(rename = "1a")]
    Order1a,
    #[serde(rename = "1b")]
    Order1b,
    #[serde(rename = "2")]
    Order2,
}

impl Order {
    pub const ALL: [Order; 5] = [
        Order::Exclusive,
        Order::Special,
        Order::Order1a,
        Order::Order1b,
        Order::Order2,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            Order::Exclusive => "exclusive",
            Order::Special => "special",
            Order::Order1a => "1a",
            Order::Order1b => "1b",
            Order::Order2 => "2",
        }
    }

    /// Bathymetric coverage the order asks for, % (FORMATS.md).
    pub fn coverage_target_pct(self) -> f64 {
        match self {
            Order::Exclusive => 200.0,
            Order::Special | Order::Order1a => 100.0,
            Order::Order1b | Order::Order2 => 5.0,
        }
    }

    /// Swath passes a cell needs to count as covered.
    pub fn passes(self) -> u16 {
        if self == Order::Exclusive {
            2
        } else {
            1
        }
    }

    /// TVU coefficients `(a, b)`, metres and fraction of depth.
    pub fn tvu_ab(self) -> (f64, f64) {
        match self {
            Order::Exclusive => (0.15, 0.0075),
            Order::Special => (0.25, 0.0075),
            Order::Order1a | Order::Order1b => (0.5, 0.013),
            Order::Order2 => (1.0, 0.023),
        }
    }

    /// Largest allowed vertical uncertainty (95 %) at depth `d`, metres.
    pub fn tvu_max_m(self, d: f64) -> f64 {
        let (a, b) = self.tvu_ab();
        (a * a + (b * d).powi(2)).sqrt()
    }
}

impl std::str::FromStr for Order {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let t = s.trim().to_ascii_lowercase();
        Order::ALL
            .into_iter()
            .find(|o| o.as_str() == t)
            .ok_or_else(|| {
                format!(
                    "unknown S-44 order '{s}'; use one of {}",
                    Order::ALL.map(Order::as_str).join(", ")
                )
            })
    }
}

/// The sensor's vertical uncertainty model (1σ parts, see the module
/// documentation).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TvuModel {
    /// Fixed part σ₀, metres.
    pub fixed_m: f64,
    /// Range part k: σ grows by k metres per metre of vertical range.
    pub range_fraction: f64,
    /// Pointing error δφ (roll, beam steering), degrees.
    pub angle_deg: f64,
}

impl Default for TvuModel {
    /// A survey-grade shallow-water MBES with a good motion sensor:
    /// σ₀ = 5 cm, 0.2 % of range, 0.1° pointing.
    fn default() -> Self {
        TvuModel {
            fixed_m: 0.05,
            range_fraction: 0.002,
            angle_deg: 0.1,
        }
    }
}

impl TvuModel {
    /// 95 % vertical uncertainty of a sounding at vertical range `z` and
    /// horizontal offset `t` from the transducer, metres.
    pub fn tvu95_m(&self, z: f64, t: f64) -> f64 {
        let s0 = self.fixed_m;
        let sr = self.range_fraction * z;
        let sa = t * self.angle_deg.to_radians();
        1.96 * (s0 * s0 + sr * sr + sa * sa).sqrt()
    }

    pub fn validate(&self) -> Result<(), crate::config::ConfigError> {
        use crate::config::Setting;
        for (setting, value) in [
            (Setting::TvuFixed, self.fixed_m),
            (Setting::TvuRange, self.range_fraction),
            (Setting::TvuAngle, self.angle_deg),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(crate::config::ConfigError::Tvu { setting, value });
            }
        }
        Ok(())
    }
}

/// Compliance keys of `summary.json` (under `compliance`).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Compliance {
    pub order: Order,
    /// Coverage the order asks for, % (200 = two passes everywhere).
    pub coverage_target_pct: f64,
    /// Passes a cell needs.
    pub passes_required: u16,
    /// Achieved coverage in the order's terms, %: for a one-pass order the
    /// swath coverage, for Exclusive 100 + the share with ≥ 2 passes (so
    /// 200 means two passes everywhere).
    pub coverage_achieved_pct: f64,
    /// Share of valid cells with the required passes, %.
    pub cells_meeting_pct: f64,
    pub meets_coverage: bool,
    /// Valid cells short of the required passes, m².
    pub gap_area_m2: f64,
    /// Connected gaps (4-neighbour).
    pub gaps: usize,
    /// The largest connected gap, m².
    pub largest_gap_m2: f64,
    /// Outer-beam soundings within the order's TVU, % (both edges, every
    /// metre of survey line); `null` when the plan has no survey line.
    pub tvu_ok_pct: Option<f64>,
    /// Outer-beam soundings checked.
    pub tvu_samples: u64,
    /// The worst outer-beam TVU over the order's limit there (ratio; ≤ 1 is
    /// within).
    pub tvu_worst_ratio: Option<f64>,
    pub tvu_model: TvuModel,
    /// Coverage target met and every outer beam within TVU.
    pub compliant: bool,
}

fn r3(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}

/// Compliance of the legs (as scored into `cov`) with `order`.
pub fn compliance(
    order: Order,
    model: &TvuModel,
    cov: &Coverage,
    legs: &[Leg],
    depth: &DepthModel,
    draft_m: f64,
    tide_m: f64,
) -> Compliance {
    let need = order.passes();
    let g = &cov.grid;
    let valid = cov.stats.valid_cells.max(1);
    let comp = components(g.width, g.height, |i| {
        cov.valid.get(i) && cov.passes.get(i) < need
    });
    let short: u64 = comp.sizes.iter().sum();
    let cell = g.cell_m * g.cell_m;
    let meeting = 100.0 * (valid - short.min(valid)) as f64 / valid as f64;
    let achieved = if need >= 2 {
        100.0 + meeting
    } else {
        cov.stats.coverage_pct
    };
    let target = order.coverage_target_pct();
    let meets_coverage = if need >= 2 {
        achieved >= target - 1e-9
    } else {
        achieved >= target.min(100.0) - 1e-9
    };

    // Outer beams every metre of survey line.
    let caster = EdgeCaster::new(depth, draft_m, tide_m, g.cell_m);
    let (mut ok, mut n, mut worst) = (0u64, 0u64, 0.0f64);
    for leg in legs.iter().filter(|l| l.logging) {
        let pts: Vec<[f64; 2]> = leg
            .points_proj
            .iter()
            .map(|p| depth.to_local(p[0], p[1]))
            .collect();
        for w in pts.windows(2) {
            let d = [w[1][0] - w[0][0], w[1][1] - w[0][1]];
            let len = d[0].hypot(d[1]);
            if len < 1e-6 {
                continue;
            }
            let u = [d[0] / len, d[1] / len];
            let k = len.ceil() as usize;
            for i in 0..k {
                let t = (i as f64 + 0.5) / k as f64;
                let p = [w[0][0] + t * d[0], w[0][1] + t * d[1]];
                for side in [[-u[1], u[0]], [u[1], -u[0]]] {
                    if let Some((h, z)) = caster.edge(p, side, leg.aperture_deg / 2.0) {
                        let seabed = z + draft_m - tide_m;
                        let ratio = model.tvu95_m(z, h) / order.tvu_max_m(seabed);
                        worst = worst.max(ratio);
                        n += 1;
                        ok += (ratio <= 1.0) as u64;
                    }
                }
            }
        }
    }
    let tvu_ok_pct = (n > 0).then(|| r3(100.0 * ok as f64 / n as f64));
    Compliance {
        order,
        coverage_target_pct: target,
        passes_required: need,
        coverage_achieved_pct: r3(achieved),
        cells_meeting_pct: r3(meeting),
        meets_coverage,
        gap_area_m2: r3(short as f64 * cell),
        gaps: comp.sizes.len(),
        largest_gap_m2: r3(comp.sizes.iter().copied().max().unwrap_or(0) as f64 * cell),
        tvu_ok_pct,
        tvu_samples: n,
        tvu_worst_ratio: (n > 0).then(|| r3(worst)),
        tvu_model: *model,
        compliant: meets_coverage && n > 0 && ok == n,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tvu_limits_follow_the_table() {
        // Special order at 40 m: sqrt(0.25² + 0.3²) = 0.3905 m.
        assert!((Order::Special.tvu_max_m(40.0) - 0.3905).abs() < 1e-4);
        assert!((Order::Order2.tvu_max_m(0.0) - 1.0).abs() < 1e-12);
        assert_eq!("1A".parse::<Order>().unwrap(), Order::Order1a);
        assert!("3".parse::<Order>().is_err());
        assert_eq!(Order::Exclusive.passes(), 2);
    }

    #[test]
    fn outer_beams_grow_with_angle_and_depth() {
        let m = TvuModel::default();
        let nadir = m.tvu95_m(20.0, 0.0);
        let outer = m.tvu95_m(20.0, 40.0);
        assert!(outer > nadir);
        assert!(m.tvu95_m(40.0, 0.0) > nadir);
        // 1.96·sqrt(0.05² + 0.04²) at nadir, 20 m.
        assert!((nadir - 1.96 * (0.0025f64 + 0.0016).sqrt()).abs() < 1e-12);
    }
}
