//! Settings: every planning option, their defaults and their validation.
//!
//! A leaf: nothing here depends on a pipeline stage. Stages and adapters
//! read the option types from here ([`PlanConfig`], [`Planner`],
//! [`Banding`], [`TreeKind`], [`AperturePer`]); `sensor` holds the sonar
//! physics (footprint, aperture, swath).

pub mod sensor;

use sensor::SensorConfig;
use serde::Serialize;
use thiserror::Error;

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
    /// MDNUC with depth-limit-aware face sizes (`refine`): each region's
    /// faces fit the swath it can really achieve.
    #[serde(rename = "mdnuc+")]
    MdnucPlus,
    /// Swath-edge lines pre-planned on the prior DEM (`adaptive.rs`).
    Adaptive,
}

impl Planner {
    pub const ALL: [Planner; 6] = [
        Planner::Bf,
        Planner::Mdbf,
        Planner::Nuc,
        Planner::Mdnuc,
        Planner::MdnucPlus,
        Planner::Adaptive,
    ];

    /// A short human name, for menus and legends.
    pub fn label(self) -> &'static str {
        match self {
            Planner::Mdnuc => "MDNUC (multi-depth non-revisiting coverage)",
            Planner::Nuc => "NUC (single-depth non-revisiting coverage)",
            Planner::Bf => "Back-and-forth (one aperture)",
            Planner::Mdbf => "Multi-depth back-and-forth",
            Planner::MdnucPlus => "MDNUC+ (depth-limited face sizes)",
            Planner::Adaptive => "Swath-edge lines (adaptive)",
        }
    }

    /// One sentence on what the planner does, for help texts.
    pub fn description(self) -> &'static str {
        match self {
            Planner::Mdnuc => "Depth regions with one aperture each, one continuous non-revisiting path over a triangle mesh that enters each region once through its lowest-slope gate.",
            Planner::Nuc => "One continuous non-revisiting path over the mesh with a single aperture from the mean depth.",
            Planner::Bf => "Parallel lawnmower lines at one spacing with one aperture from the mean depth.",
            Planner::Mdbf => "Parallel lawnmower lines inside each depth region, with that region's aperture.",
            Planner::MdnucPlus => "MDNUC with each region's faces refined to the swath its depth allows, so clamped shallow regions are still covered.",
            Planner::Adaptive => "Survey lines that follow the predicted seabed swath edge of the previous line, with the aperture per stretch, clipped at land and shallows and joined by turns on safe water.",
        }
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Planner::Mdnuc => "mdnuc",
            Planner::Nuc => "nuc",
            Planner::Bf => "bf",
            Planner::Mdbf => "mdbf",
            Planner::MdnucPlus => "mdnuc+",
            Planner::Adaptive => "adaptive",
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
            "mdnuc+" | "mdnucplus" => Ok(Planner::MdnucPlus),
            "adaptive" => Ok(Planner::Adaptive),
            other => Err(format!(
                "unknown planner '{other}'; use one of {}",
                Planner::ALL.map(Planner::as_str).join(", ")
            )),
        }
    }
}

/// How depth is cut into bands.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Banding {
    /// Interior break depths (metres, ascending); the outer bands reach the
    /// shallowest and deepest water (the paper's `3.26–15`, `15–25.96`).
    Breaks(Vec<f64>),
    /// `k` equal-width bands between the shallowest and deepest face.
    Equal(usize),
    /// `k` bands holding equal numbers of faces.
    Quantile(usize),
    /// A single band: NUC and B&F.
    Single,
}

impl Banding {
    /// The banding from the adapters' three mutually exclusive settings
    /// (`--depth-breaks`, `--bands`, `--quantile-bands`, first given wins);
    /// none given: [`PlanConfig`](crate::config::PlanConfig)'s default.
    pub fn choose(
        breaks: Option<Vec<f64>>,
        bands: Option<usize>,
        quantile: Option<usize>,
    ) -> Banding {
        match (breaks, bands, quantile) {
            (Some(b), _, _) => Banding::Breaks(b),
            (None, Some(k), _) => Banding::Equal(k),
            (None, None, Some(k)) => Banding::Quantile(k),
            (None, None, None) => PlanConfig::default().banding,
        }
    }
}

/// Shape of the face tree the tour walks around.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum TreeKind {
    /// Breadth-first from the root face (the reference).
    #[default]
    Bfs,
    /// A comb: long teeth along the mesh's u axis (the sweep direction),
    /// joined by a spine across it at the low-u end where the shape allows.
    Comb,
}

/// Where the aperture is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum AperturePer {
    /// One aperture per depth region (the paper's MDNUC).
    #[default]
    Region,
    /// Per leg, from the depth under the leg's swath.
    Leg,
}

/// Every planning setting, validated by [`PlanConfig::validate`] before any
/// work starts.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlanConfig {
    pub planner: Planner,
    pub sensor: SensorConfig,
    /// Depth bands for the multi-depth planners (NUC and B&F use one band).
    pub banding: Banding,
    /// Transducer depth below the surface, metres.
    pub draft_m: f64,
    /// Tide above chart datum, metres (adds to the water depth).
    pub tide_m: f64,
    pub speed_ms: f64,
    /// Speed on non-logging transits (default: the survey speed).
    pub transit_speed_ms: Option<f64>,
    /// Water shallower than this (after tide) is a no-go hole, metres.
    pub min_depth_m: f64,
    /// Direction of the mesh and of B&F lines, degrees from grid north;
    /// default: the ROI's main axis.
    pub heading_deg: Option<f64>,
    /// Mesh square side over footprint width, `a / W`. The paper's rule
    /// (`W` just over half the hypotenuse) is 1.39.
    pub face_factor: f64,
    /// Regions with fewer faces merge into a neighbour.
    pub min_region_faces: usize,
    /// Launch point in local coordinates: the tour starts and ends at the
    /// face nearest to it.
    #[serde(skip)]
    pub start_local: Option<[f64; 2]>,
    /// Split legs longer than this (metres).
    pub max_leg_m: Option<f64>,
    /// Refuse meshes larger than this many faces.
    pub max_faces: usize,
    /// Check the costlier stage invariants (mesh; on in debug builds). The
    /// tour check runs always.
    pub check_invariants: bool,
    /// Shape of the face tree of the NUC planners.
    pub tree: TreeKind,
    /// One aperture per depth region, or per leg from the depth under it.
    pub aperture_per: AperturePer,
    /// With `aperture_per: Leg`, the shortest stretch with its own
    /// aperture, metres.
    pub min_leg_m: f64,
    /// Low depth quantile (0–1) for mdnuc+ face sizes and apertures and for
    /// per-leg apertures.
    pub depth_quantile: f64,
    /// Adaptive planner: overlap of neighbouring predicted swath edges, as a
    /// fraction of the swath (0.10 = 10 %).
    pub overlap: f64,
    /// Adaptive planner: smallest turning radius of the vessel, metres.
    pub turn_radius_m: f64,
}

impl Default for PlanConfig {
    fn default() -> Self {
        PlanConfig {
            planner: Planner::Mdnuc,
            sensor: SensorConfig::default(),
            banding: Banding::Equal(2),
            draft_m: 0.0,
            tide_m: 0.0,
            speed_ms: 2.0,
            transit_speed_ms: None,
            min_depth_m: 0.0,
            heading_deg: None,
            face_factor: 1.39,
            min_region_faces: 3,
            start_local: None,
            max_leg_m: None,
            max_faces: 5_000_000,
            check_invariants: cfg!(debug_assertions),
            tree: TreeKind::Bfs,
            aperture_per: AperturePer::Region,
            min_leg_m: 20.0,
            depth_quantile: 0.1,
            overlap: 0.10,
            turn_radius_m: 10.0,
        }
    }
}

/// A setting that cannot be planned with.
#[derive(Debug, Error, PartialEq)]
pub enum ConfigError {
    #[error("resolution {0} m is not a positive number; set --resolution to the target sounding spacing, e.g. 0.25")]
    Resolution(f64),
    #[error(
        "beam count {0} is out of range; set --beams between 1 and 10000 (typical: 256 or 512)"
    )]
    Beams(u32),
    #[error("aperture limits {min}°..{max}° are invalid; need 0 < --aperture-min < --aperture-max < 180")]
    Aperture { min: f64, max: f64 },
    #[error("speed {0} m/s is not a positive number; set --speed, e.g. 2")]
    Speed(f64),
    #[error("{name} {value} is not a finite number of metres")]
    NotFinite { name: &'static str, value: f64 },
    #[error("face factor {0} is not a positive number; --face-factor is the mesh square side over the footprint width (paper: 1.39)")]
    FaceFactor(f64),
    #[error("depth breaks {0:?} are not strictly increasing finite depths; give them shallow to deep, e.g. --depth-breaks 10,20")]
    Breaks(Vec<f64>),
    #[error("heading {0}° is not a finite number; give --heading in degrees from grid north")]
    Heading(f64),
    #[error("depth quantile {0} is not between 0 and 1; --depth-quantile is the share of a region's (or leg's) seabed shallower than the depth the swath is sized for, e.g. 0.1")]
    DepthQuantile(f64),
    #[error("minimum leg length {0} m is not a finite number ≥ 0; set --min-leg-m, e.g. 20")]
    MinLeg(f64),
    #[error("overlap {0} is out of range; give --overlap as a fraction from 0 to 0.9, e.g. 0.1 for 10 %")]
    Overlap(f64),
    #[error("turn radius {0} m is not a finite number ≥ 0; give --turn-radius in metres, e.g. 10")]
    TurnRadius(f64),
    #[error("planning only the gaps of a coverage raster needs --planner adaptive (got {0})")]
    InfillPlanner(&'static str),
}

impl PlanConfig {
    pub fn validate(&self) -> Result<(), ConfigError> {
        let s = &self.sensor;
        if !(s.resolution_m.is_finite() && s.resolution_m > 0.0) {
            return Err(ConfigError::Resolution(s.resolution_m));
        }
        if s.beams == 0 || s.beams > 10_000 {
            return Err(ConfigError::Beams(s.beams));
        }
        if !(s.aperture_min_deg > 0.0
            && s.aperture_min_deg < s.aperture_max_deg
            && s.aperture_max_deg < 180.0)
        {
            return Err(ConfigError::Aperture {
                min: s.aperture_min_deg,
                max: s.aperture_max_deg,
            });
        }
        for (v, ok) in [
            (self.speed_ms, true),
            (self.transit_speed_ms.unwrap_or(1.0), true),
        ] {
            if ok && !(v.is_finite() && v > 0.0) {
                return Err(ConfigError::Speed(v));
            }
        }
        for (name, value) in [
            ("draft (--draft)", self.draft_m),
            ("tide (--tide)", self.tide_m),
            ("minimum depth (--min-depth)", self.min_depth_m),
        ] {
            if !value.is_finite() {
                return Err(ConfigError::NotFinite { name, value });
            }
        }
        if !(self.face_factor.is_finite() && self.face_factor > 0.0) {
            return Err(ConfigError::FaceFactor(self.face_factor));
        }
        if let Banding::Breaks(b) = &self.banding {
            if b.windows(2).any(|w| !(w[0] < w[1])) || b.iter().any(|x| !x.is_finite()) {
                return Err(ConfigError::Breaks(b.clone()));
            }
        }
        if let Some(h) = self.heading_deg.filter(|h| !h.is_finite()) {
            return Err(ConfigError::Heading(h));
        }
        if !(0.0..=1.0).contains(&self.depth_quantile) {
            return Err(ConfigError::DepthQuantile(self.depth_quantile));
        }
        if !(self.min_leg_m.is_finite() && self.min_leg_m >= 0.0) {
            return Err(ConfigError::MinLeg(self.min_leg_m));
        }
        if !(self.overlap >= 0.0 && self.overlap <= 0.9) {
            return Err(ConfigError::Overlap(self.overlap));
        }
        if !(self.turn_radius_m.is_finite() && self.turn_radius_m >= 0.0) {
            return Err(ConfigError::TurnRadius(self.turn_radius_m));
        }
        Ok(())
    }

    pub fn face_side_m(&self) -> f64 {
        self.face_factor * self.sensor.footprint_width_m()
    }
}
