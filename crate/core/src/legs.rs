//! Legs: the unit of export. A leg is a maximal run of the path with one
//! aperture setting and one logging state.
//!
//! Owns: the `Leg` type and cutting a path into legs with their attributes.

use serde::Serialize;

/// Which planner produced a plan.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Planner {
    /// Multi-depth non-revisiting uniform coverage (the paper's method).
    #[default]
    Mdnuc,
    /// NUC with a single region and the mean-depth aperture.
    Nuc,
    /// Back-and-forth with one aperture from the mean depth.
    Bf,
    /// Back-and-forth inside each depth region with that region's aperture.
    Mdbf,
}

impl Planner {
    pub const ALL: [Planner; 4] = [Planner::Bf, Planner::Mdbf, Planner::Nuc, Planner::Mdnuc];

    pub fn as_str(self) -> &'static str {
        match self {
            Planner::Mdnuc => "mdnuc",
            Planner::Nuc => "nuc",
            Planner::Bf => "bf",
            Planner::Mdbf => "mdbf",
        }
    }
}

impl std::str::FromStr for Planner {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "mdnuc" => Ok(Planner::Mdnuc),
            "nuc" => Ok(Planner::Nuc),
            "bf" | "b&f" => Ok(Planner::Bf),
            "mdbf" | "mdb&f" => Ok(Planner::Mdbf),
            other => Err(format!(
                "unknown planner '{other}'; use one of mdnuc, nuc, bf, mdbf"
            )),
        }
    }
}

/// One leg of a plan. Coordinates are in the plan's projected CRS (metres).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Leg {
    /// 1-based sequence number along the path.
    pub leg_id: u32,
    pub planner: Planner,
    /// Depth region the leg surveys (`None` for transits between regions).
    pub region: Option<u32>,
    /// Sonar opening angle to set at the start of the leg, degrees.
    pub aperture_deg: f64,
    /// Predicted flat-bottom swath width at the leg's mean depth, metres.
    pub swath_m: f64,
    pub depth_min_m: f64,
    pub depth_mean_m: f64,
    pub depth_max_m: f64,
    pub length_m: f64,
    /// Grid azimuth from the leg's start to its end, degrees clockwise from
    /// grid north, in [0, 360).
    pub heading_deg: f64,
    pub speed_ms: f64,
    pub duration_s: f64,
    /// Whether the sonar logs on this leg (survey) or not (transit).
    pub logging: bool,
    /// Vertices in the plan's projected CRS, metres.
    #[serde(skip)]
    pub points_proj: Vec<[f64; 2]>,
}
