//! Settings: every planning option, their defaults and their validation.
//!
//! A leaf: nothing here depends on a pipeline stage. Stages and adapters
//! read the option types from here ([`PlanConfig`], [`Planner`],
//! [`Banding`], [`TreeKind`], [`AperturePer`]); `sensor` holds the sonar
//! physics (footprint, aperture, swath).

pub mod sensor;

use sensor::{ApertureSetting, SensorConfig};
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

/// A corner of the survey area's bounding box (grid north up).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Corner {
    Ne,
    Nw,
    Se,
    Sw,
}

/// Where the survey starts (`first_line`): a survey leg of the plan as it
/// would be without this option (1-based among the logging legs), or the
/// end of the path nearest a corner of the area's bounding box.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FirstLine {
    Leg(u32),
    Corner(Corner),
}

impl std::str::FromStr for FirstLine {
    type Err = String;
    /// `N` (a survey leg, from 1) or `ne`, `nw`, `se`, `sw`.
    fn from_str(s: &str) -> Result<Self, String> {
        let t = s.trim().to_ascii_lowercase();
        Ok(match t.as_str() {
            "ne" => FirstLine::Corner(Corner::Ne),
            "nw" => FirstLine::Corner(Corner::Nw),
            "se" => FirstLine::Corner(Corner::Se),
            "sw" => FirstLine::Corner(Corner::Sw),
            _ => FirstLine::Leg(t.parse::<u32>().map_err(|_| {
                format!("'{s}' is not a survey leg number (1, 2, ...) or a corner (ne, nw, se, sw)")
            })?),
        })
    }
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
    /// The sonar's top ping rate, Hz: survey legs slow below `speed_ms`
    /// where pinging at `min(this, c/2R)` would space pings wider than the
    /// resolution along track.
    pub ping_rate_max_hz: f64,
    /// Sound speed in water, m/s: the two-way travel time of the survey
    /// speed and of the coverage evaluation's pings.
    pub sound_speed_ms: f64,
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
    /// Keep this far from land, nodata, no-go shallows and no-go areas,
    /// metres (0 = only stay on safe water).
    pub clearance_m: f64,
    /// Straight approach on the line's heading before logging starts on
    /// each survey line, metres (0 = none).
    pub run_in_m: f64,
    /// Straight overrun on the line's heading after logging stops, metres.
    pub run_out_m: f64,
    /// Sail the whole plan in the opposite order (`route::order`).
    pub reverse: bool,
    /// Start the survey at this survey leg or corner (`route::order`).
    pub first_line: Option<FirstLine>,
    /// Resume from this leg of the full plan (its `leg_id`), from the
    /// launch point (`start_local`, required).
    pub resume_from: Option<u32>,
    /// Back-and-forth planners: visit lanes in a skip order so that every
    /// U-turn between lanes is at least two turn radii wide.
    pub skip_lanes: bool,
    /// Crosslines (check lines across the main scheme) totalling at least
    /// this % of the main scheme's survey length; 0 = none.
    pub crosslines_pct: f64,
    /// Sorties (`route::sorties`): the longest a vessel sails before it
    /// is back at its launch point, minutes, reserve included.
    pub endurance_min: Option<f64>,
    /// The same as a distance, kilometres (both may be given).
    pub endurance_km: Option<f64>,
    /// Share of the endurance kept back, % (a sortie uses the rest).
    pub reserve_pct: f64,
    /// Vessels the survey is shared between (1 = no fleet split).
    pub vessels: u32,
    /// Launch points in local coordinates: one for every vessel or one per
    /// vessel; empty = the plan's first point.
    #[serde(skip)]
    pub launch_local: Vec<[f64; 2]>,
}

/// Most vessels a fleet split takes.
pub const MAX_VESSELS: i64 = 100;

/// Longest run-in or run-out accepted, metres: longer straight runs are a
/// typing error, not an approach.
pub const MAX_RUN_M: f64 = 1000.0;

/// Default growth of every no-go area (`--avoid-buffer`, `avoidBufferM`),
/// metres: the areas as drawn. Not a [`PlanConfig`] field: the buffer is
/// applied when the areas are read, before planning.
pub const AVOID_BUFFER_M: f64 = 0.0;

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
            ping_rate_max_hz: sensor::PING_RATE_MAX_HZ,
            sound_speed_ms: sensor::SOUND_SPEED_MS,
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
            clearance_m: 0.0,
            run_in_m: 0.0,
            run_out_m: 0.0,
            reverse: false,
            first_line: None,
            resume_from: None,
            skip_lanes: false,
            crosslines_pct: 0.0,
            endurance_min: None,
            endurance_km: None,
            reserve_pct: 20.0,
            vessels: 1,
            launch_local: Vec::new(),
        }
    }
}

/// A setting adapters expose, by a stable id: errors carry it so each
/// adapter can name its own flag or field (the CLI `--resolution`, the
/// JavaScript options `resolutionM`, QGIS its parameter).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Setting {
    Planner,
    Resolution,
    Beams,
    ApertureMin,
    ApertureMax,
    /// The one opening angle of a fixed-angle head.
    Aperture,
    Draft,
    Tide,
    Speed,
    TransitSpeed,
    /// The sonar's top ping rate.
    PingRateMax,
    /// Sound speed in water.
    SoundSpeed,
    MinDepth,
    FaceFactor,
    DepthBreaks,
    Heading,
    DepthQuantile,
    MinLeg,
    Overlap,
    TurnRadius,
    TrackError,
    TvuFixed,
    TvuRange,
    TvuAngle,
    Clearance,
    /// Growth of the no-go areas ([`AVOID_BUFFER_M`]).
    AvoidBuffer,
    /// Straight approach before each survey line.
    RunIn,
    /// Straight overrun after each survey line.
    RunOut,
    /// The launch point.
    Start,
    /// The plan sailed in the opposite order.
    Reverse,
    /// The survey leg or corner the survey starts at.
    FirstLine,
    /// The leg of the full plan a resumed plan starts at.
    ResumeFrom,
    /// Lanes of the back-and-forth planners in a skip order.
    SkipLanes,
    /// Crossline length, % of the main scheme.
    Crosslines,
    /// Sortie endurance, minutes.
    Endurance,
    /// Sortie endurance, kilometres.
    EnduranceKm,
    /// Share of the endurance kept back.
    Reserve,
    /// Vessels of a fleet.
    Vessels,
    /// The sorties' launch point(s).
    Launch,
}

impl Setting {
    pub const ALL: [Setting; 39] = [
        Setting::Planner,
        Setting::Resolution,
        Setting::Beams,
        Setting::ApertureMin,
        Setting::ApertureMax,
        Setting::Aperture,
        Setting::Draft,
        Setting::Tide,
        Setting::Speed,
        Setting::TransitSpeed,
        Setting::PingRateMax,
        Setting::SoundSpeed,
        Setting::MinDepth,
        Setting::FaceFactor,
        Setting::DepthBreaks,
        Setting::Heading,
        Setting::DepthQuantile,
        Setting::MinLeg,
        Setting::Overlap,
        Setting::TurnRadius,
        Setting::TrackError,
        Setting::TvuFixed,
        Setting::TvuRange,
        Setting::TvuAngle,
        Setting::Clearance,
        Setting::AvoidBuffer,
        Setting::RunIn,
        Setting::RunOut,
        Setting::Start,
        Setting::Reverse,
        Setting::FirstLine,
        Setting::ResumeFrom,
        Setting::SkipLanes,
        Setting::Crosslines,
        Setting::Endurance,
        Setting::EnduranceKm,
        Setting::Reserve,
        Setting::Vessels,
        Setting::Launch,
    ];

    /// The stable id: the core's field name with its unit (`resolution_m`);
    /// the JavaScript option is its camelCase form.
    pub fn id(self) -> &'static str {
        match self {
            Setting::Planner => "planner",
            Setting::Resolution => "resolution_m",
            Setting::Beams => "beams",
            Setting::ApertureMin => "aperture_min_deg",
            Setting::ApertureMax => "aperture_max_deg",
            Setting::Aperture => "aperture_deg",
            Setting::Draft => "draft_m",
            Setting::Tide => "tide_m",
            Setting::Speed => "speed_ms",
            Setting::TransitSpeed => "transit_speed_ms",
            Setting::PingRateMax => "ping_rate_max_hz",
            Setting::SoundSpeed => "sound_speed_ms",
            Setting::MinDepth => "min_depth_m",
            Setting::FaceFactor => "face_factor",
            Setting::DepthBreaks => "depth_breaks",
            Setting::Heading => "heading_deg",
            Setting::DepthQuantile => "depth_quantile",
            Setting::MinLeg => "min_leg_m",
            Setting::Overlap => "overlap",
            Setting::TurnRadius => "turn_radius_m",
            Setting::TrackError => "track_error_m",
            Setting::TvuFixed => "tvu_fixed_m",
            Setting::TvuRange => "tvu_range_fraction",
            Setting::TvuAngle => "tvu_angle_deg",
            Setting::Clearance => "clearance_m",
            Setting::AvoidBuffer => "avoid_buffer_m",
            Setting::RunIn => "run_in_m",
            Setting::RunOut => "run_out_m",
            Setting::Start => "start",
            Setting::Reverse => "reverse",
            Setting::FirstLine => "first_line",
            Setting::ResumeFrom => "resume_from",
            Setting::SkipLanes => "skip_lanes",
            Setting::Crosslines => "crosslines_pct",
            Setting::Endurance => "endurance_min",
            Setting::EnduranceKm => "endurance_km",
            Setting::Reserve => "reserve_pct",
            Setting::Vessels => "vessels",
            Setting::Launch => "launch",
        }
    }

    /// What the setting is, in words, for messages.
    pub fn noun(self) -> &'static str {
        match self {
            Setting::Planner => "planner",
            Setting::Resolution => "resolution",
            Setting::Beams => "beam count",
            Setting::ApertureMin => "smallest aperture",
            Setting::ApertureMax => "largest aperture",
            Setting::Aperture => "fixed aperture",
            Setting::Draft => "draft",
            Setting::Tide => "tide",
            Setting::Speed => "speed",
            Setting::TransitSpeed => "transit speed",
            Setting::PingRateMax => "maximum ping rate",
            Setting::SoundSpeed => "sound speed",
            Setting::MinDepth => "minimum depth",
            Setting::FaceFactor => "face factor",
            Setting::DepthBreaks => "depth breaks",
            Setting::Heading => "heading",
            Setting::DepthQuantile => "depth quantile",
            Setting::MinLeg => "minimum leg length",
            Setting::Overlap => "overlap",
            Setting::TurnRadius => "turn radius",
            Setting::TrackError => "tracking error",
            Setting::TvuFixed => "TVU fixed part",
            Setting::TvuRange => "TVU range part",
            Setting::TvuAngle => "TVU pointing error",
            Setting::Clearance => "clearance",
            Setting::AvoidBuffer => "no-go area buffer",
            Setting::RunIn => "run-in",
            Setting::RunOut => "run-out",
            Setting::Start => "launch point",
            Setting::Reverse => "reverse order",
            Setting::FirstLine => "first line",
            Setting::ResumeFrom => "resume leg",
            Setting::SkipLanes => "lane skipping",
            Setting::Crosslines => "crossline share",
            Setting::Endurance => "endurance",
            Setting::EnduranceKm => "endurance distance",
            Setting::Reserve => "reserve",
            Setting::Vessels => "vessel count",
            Setting::Launch => "launch point",
        }
    }
}

/// A setting that cannot be planned with. [`ConfigError::setting`] says
/// which; the message ([`ConfigError::message`]) names it the way the
/// adapter asks, `Display` by its [`Setting::id`].
#[derive(Debug, PartialEq)]
pub enum ConfigError {
    Resolution(f64),
    Beams(u32),
    Aperture {
        min: f64,
        max: f64,
    },
    /// The fixed angle of a fixed-angle head.
    FixedAperture(f64),
    /// A fixed angle and aperture limits both given (the limits given, the
    /// other `None`).
    ApertureConflict {
        deg: f64,
        min: Option<f64>,
        max: Option<f64>,
    },
    /// Survey or transit speed.
    Speed {
        setting: Setting,
        value: f64,
    },
    /// The top ping rate (Hz) or the sound speed (m/s).
    Ping {
        setting: Setting,
        value: f64,
    },
    /// Draft, tide or minimum depth.
    NotFinite {
        setting: Setting,
        value: f64,
    },
    FaceFactor(f64),
    Breaks(Vec<f64>),
    Heading(f64),
    DepthQuantile(f64),
    MinLeg(f64),
    Overlap(f64),
    TurnRadius(f64),
    Clearance(f64),
    /// Run-in or run-out length.
    RunLength {
        setting: Setting,
        value: f64,
    },
    /// The crossline share, % of the main scheme.
    Crosslines(f64),
    InfillPlanner(&'static str),
    /// The simulated cross-track error of the evaluation.
    TrackError(f64),
    /// A part of the TVU model.
    Tvu {
        setting: Setting,
        value: f64,
    },
    /// A first line that is not a survey leg of the plan (`survey_legs` of
    /// them; 0 when only its number was checked).
    FirstLine {
        leg: u32,
        survey_legs: usize,
    },
    /// A resume leg that is not a leg of the full plan (`legs` of them; 0
    /// when only its number was checked).
    ResumeFrom {
        leg: u32,
        legs: usize,
    },
    /// Resuming without the vessel's position.
    ResumeNeedsStart,
    /// A line-order setting with the two passes of S-44 Exclusive order.
    OrderWithTwoPasses(Setting),
    /// Endurance in minutes or kilometres not a positive number.
    Endurance {
        setting: Setting,
        value: f64,
    },
    /// Reserve outside 0..=90 %.
    Reserve(f64),
    /// Vessel count outside 1..=[`MAX_VESSELS`].
    Vessels(i64),
    /// Launch points neither one nor one per vessel.
    LaunchCount {
        given: usize,
        vessels: u32,
    },
    /// A launch point (1-based `index`) not on safe water: `outside` the
    /// raster or its data, else on land, shallows, a no-go area or within
    /// the clearance; `unreachable`: on water no survey line is reached from.
    Launch {
        index: usize,
        outside: bool,
        unreachable: bool,
    },
    /// The endurance (`setting`) cannot hold the longest return trip plus
    /// its share of the reserve: `need` (minutes or km) would.
    EnduranceTooShort {
        setting: Setting,
        value: f64,
        need: f64,
    },
    /// Sorties and fleets with a resumed plan (its leg ids are the full
    /// plan's, a split renumbers them).
    SortiesWithResume(Setting),
}

impl std::fmt::Display for ConfigError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message(&|s| s.id().to_string()))
    }
}

impl std::error::Error for ConfigError {}

impl ConfigError {
    /// The setting to change.
    pub fn setting(&self) -> Setting {
        match self {
            ConfigError::Resolution(_) => Setting::Resolution,
            ConfigError::Beams(_) => Setting::Beams,
            ConfigError::Aperture { .. } => Setting::ApertureMin,
            ConfigError::FixedAperture(_) | ConfigError::ApertureConflict { .. } => {
                Setting::Aperture
            }
            ConfigError::Speed { setting, .. }
            | ConfigError::Ping { setting, .. }
            | ConfigError::NotFinite { setting, .. }
            | ConfigError::Tvu { setting, .. }
            | ConfigError::RunLength { setting, .. } => *setting,
            ConfigError::FaceFactor(_) => Setting::FaceFactor,
            ConfigError::Breaks(_) => Setting::DepthBreaks,
            ConfigError::Heading(_) => Setting::Heading,
            ConfigError::DepthQuantile(_) => Setting::DepthQuantile,
            ConfigError::MinLeg(_) => Setting::MinLeg,
            ConfigError::Overlap(_) => Setting::Overlap,
            ConfigError::TurnRadius(_) => Setting::TurnRadius,
            ConfigError::Clearance(_) => Setting::Clearance,
            ConfigError::Crosslines(_) => Setting::Crosslines,
            ConfigError::InfillPlanner(_) => Setting::Planner,
            ConfigError::TrackError(_) => Setting::TrackError,
            ConfigError::FirstLine { .. } => Setting::FirstLine,
            ConfigError::ResumeFrom { .. } | ConfigError::ResumeNeedsStart => Setting::ResumeFrom,
            ConfigError::OrderWithTwoPasses(s) => *s,
            ConfigError::Endurance { setting, .. }
            | ConfigError::EnduranceTooShort { setting, .. } => *setting,
            ConfigError::Reserve(_) => Setting::Reserve,
            ConfigError::Vessels(_) => Setting::Vessels,
            ConfigError::LaunchCount { .. } | ConfigError::Launch { .. } => Setting::Launch,
            ConfigError::SortiesWithResume(s) => *s,
        }
    }

    /// The one-line message, with each setting called what `name` says
    /// (an adapter's flag, option key or parameter).
    pub fn message(&self, name: &dyn Fn(Setting) -> String) -> String {
        use Setting as S;
        match self {
            ConfigError::Resolution(v) => format!(
                "resolution {v} m is not a positive number; set {} to the target sounding spacing, e.g. 0.25",
                name(S::Resolution)
            ),
            ConfigError::Beams(v) => format!(
                "beam count {v} is out of range; set {} between 1 and 10000 (typical: 256 or 512)",
                name(S::Beams)
            ),
            ConfigError::Aperture { min, max } => {
                let m = format!(
                    "aperture limits {min}°..{max}° are invalid; need 0 < {} < {} < 180",
                    name(S::ApertureMin),
                    name(S::ApertureMax)
                );
                if min == max {
                    format!(
                        "{m}; for a sonar with one opening angle give {} {min}",
                        name(S::Aperture)
                    )
                } else {
                    m
                }
            }
            ConfigError::FixedAperture(v) => format!(
                "fixed aperture {v}° is invalid; give {} as an opening angle between 0 and 180 degrees (exclusive), e.g. 120",
                name(S::Aperture)
            ),
            ConfigError::ApertureConflict { deg, min, max } => {
                let given: Vec<String> = [(S::ApertureMin, min), (S::ApertureMax, max)]
                    .into_iter()
                    .filter_map(|(s, v)| v.map(|v| format!("{} {v}", name(s))))
                    .collect();
                format!(
                    "{} {deg} (a fixed-angle sonar) cannot be combined with {}; give {} alone for a sonar with one opening angle, or {} and {} for one that opens between two angles",
                    name(S::Aperture),
                    given.join(" and "),
                    name(S::Aperture),
                    name(S::ApertureMin),
                    name(S::ApertureMax)
                )
            }
            ConfigError::Speed { setting, value } => format!(
                "speed {value} m/s is not a positive number; set {}, e.g. 2",
                name(*setting)
            ),
            ConfigError::Ping { setting, value } => {
                let (unit, e) = if *setting == S::SoundSpeed {
                    ("m/s", "1500 (sea water 1450-1550)")
                } else {
                    ("Hz", "50")
                };
                format!(
                    "{} {value} {unit} is not a positive number; set {}, e.g. {e}",
                    setting.noun(),
                    name(*setting)
                )
            }
            ConfigError::NotFinite { setting, value } => format!(
                "{} ({}) {value} is not a finite number of metres",
                setting.noun(),
                name(*setting)
            ),
            ConfigError::FaceFactor(v) => format!(
                "face factor {v} is not a positive number; {} is the mesh square side over the footprint width (paper: 1.39)",
                name(S::FaceFactor)
            ),
            ConfigError::Breaks(b) => format!(
                "depth breaks {b:?} are not strictly increasing finite depths; give them shallow to deep, e.g. {} 10,20",
                name(S::DepthBreaks)
            ),
            ConfigError::Heading(v) => format!(
                "heading {v}° is not a finite number; give {} in degrees from grid north",
                name(S::Heading)
            ),
            ConfigError::DepthQuantile(v) => format!(
                "depth quantile {v} is not between 0 and 1; {} is the share of a region's (or leg's) seabed shallower than the depth the swath is sized for, e.g. 0.1",
                name(S::DepthQuantile)
            ),
            ConfigError::MinLeg(v) => format!(
                "minimum leg length {v} m is not a finite number ≥ 0; set {}, e.g. 20",
                name(S::MinLeg)
            ),
            ConfigError::Overlap(v) => format!(
                "overlap {v} is out of range; give {} as a fraction from 0 to 0.9, e.g. 0.1 for 10 %",
                name(S::Overlap)
            ),
            ConfigError::TurnRadius(v) => format!(
                "turn radius {v} m is not a finite number ≥ 0; give {} in metres, e.g. 10",
                name(S::TurnRadius)
            ),
            ConfigError::Clearance(v) => format!(
                "clearance {v} m is not a finite number ≥ 0; give {} in metres, e.g. 5",
                name(S::Clearance)
            ),
            ConfigError::RunLength { setting, value } => format!(
                "{} {value} m is not a length from 0 to {MAX_RUN_M} m; give {} in metres of straight track on the line's heading, e.g. {}",
                setting.noun(),
                name(*setting),
                if *setting == S::RunIn { 15 } else { 10 }
            ),
            ConfigError::Crosslines(v) => format!(
                "crossline share {v} % is not between 0 and 100; give {} as a % of the main scheme's survey length, e.g. 5 (0 = no crosslines)",
                name(S::Crosslines)
            ),
            ConfigError::InfillPlanner(p) => format!(
                "planning only the gaps of a coverage raster needs {} adaptive (got {p})",
                name(S::Planner)
            ),
            ConfigError::TrackError(v) => format!(
                "{} {v} must be a finite number of metres ≥ 0",
                name(S::TrackError)
            ),
            ConfigError::Tvu { setting, value } => format!(
                "{} {value} is not a finite number ≥ 0",
                name(*setting)
            ),
            ConfigError::FirstLine { leg, survey_legs } => {
                if *survey_legs == 0 {
                    format!(
                        "first line {leg} is not a survey leg; give {} as a survey leg number from 1 (the survey legs counted along the plan) or a corner: ne, nw, se, sw",
                        name(S::FirstLine)
                    )
                } else {
                    format!(
                        "first line {leg} is past the plan's last survey leg; it has {survey_legs}, so give {} from 1 to {survey_legs} or a corner: ne, nw, se, sw",
                        name(S::FirstLine)
                    )
                }
            }
            ConfigError::ResumeFrom { leg, legs } => {
                if *legs == 0 {
                    format!(
                        "resume leg {leg} is not a leg id; give {} as the leg id (from 1) of the full plan's legs.csv to resume at",
                        name(S::ResumeFrom)
                    )
                } else {
                    format!(
                        "resume leg {leg} is past the full plan's last leg; it has {legs} legs, so give {} from 1 to {legs} (the leg_id of legs.csv)",
                        name(S::ResumeFrom)
                    )
                }
            }
            ConfigError::ResumeNeedsStart => format!(
                "{} needs the vessel's position to resume from: give {} too (where the vessel is now)",
                name(S::ResumeFrom),
                name(S::Start)
            ),
            ConfigError::OrderWithTwoPasses(s) => format!(
                "{} cannot be combined with the two crossing passes of S-44 Exclusive order; plan the two passes separately",
                name(*s)
            ),
            ConfigError::Endurance { setting, value } => {
                let (unit, e) = if *setting == S::EnduranceKm {
                    ("km", "8")
                } else {
                    ("min", "90")
                };
                format!(
                    "{} {value} {unit} is not a positive number; give {} as the most a sortie may last, reserve included, e.g. {e}",
                    setting.noun(),
                    name(*setting)
                )
            }
            ConfigError::Reserve(v) => format!(
                "reserve {v} % is not from 0 to 90; give {} as the % of the endurance kept back, e.g. 20",
                name(S::Reserve)
            ),
            ConfigError::Vessels(v) => format!(
                "vessel count {v} is not from 1 to {MAX_VESSELS}; give {} as the number of vessels sharing the survey, e.g. 3",
                name(S::Vessels)
            ),
            ConfigError::LaunchCount { given, vessels } => format!(
                "{given} launch points for {vessels} vessel{}; give {} once (every vessel launches there) or once per vessel ({vessels} times)",
                if *vessels == 1 { "" } else { "s" },
                name(S::Launch)
            ),
            ConfigError::Launch {
                index,
                outside,
                unreachable,
            } => {
                let why = if *outside {
                    "is outside the raster"
                } else if *unreachable {
                    "is on water that no survey line can be reached from"
                } else {
                    "is on land or a cell without data, on water shallower than the minimum depth, inside a no-go area or within the clearance"
                };
                format!(
                    "launch point {index} {why}; give {} as lon,lat on open water connected to the survey area",
                    name(S::Launch)
                )
            }
            ConfigError::EnduranceTooShort {
                setting,
                value,
                need,
            } => {
                let unit = if *setting == S::EnduranceKm { "km" } else { "min" };
                format!(
                    "{} {value} {unit} is too short: the longest return trip from the launch point needs {need:.1} {unit} with the reserve, before any survey; give {} well above it, e.g. {}, or a launch point nearer the area",
                    setting.noun(),
                    name(*setting),
                    (need * 1.25).ceil()
                )
            }
            ConfigError::SortiesWithResume(s) => format!(
                "{} cannot be combined with {} (a resumed plan keeps the full plan's leg ids); split the full plan into sorties instead",
                name(*s),
                name(S::ResumeFrom)
            ),
        }
    }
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
        match s.aperture {
            ApertureSetting::Range { min_deg, max_deg } => {
                if !(min_deg > 0.0 && min_deg < max_deg && max_deg < 180.0) {
                    return Err(ConfigError::Aperture {
                        min: min_deg,
                        max: max_deg,
                    });
                }
            }
            ApertureSetting::Fixed { deg } => {
                if !(deg > 0.0 && deg < 180.0) {
                    return Err(ConfigError::FixedAperture(deg));
                }
            }
        }
        for (setting, value) in [
            (Setting::Speed, self.speed_ms),
            (Setting::TransitSpeed, self.transit_speed_ms.unwrap_or(1.0)),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ConfigError::Speed { setting, value });
            }
        }
        for (setting, value) in [
            (Setting::PingRateMax, self.ping_rate_max_hz),
            (Setting::SoundSpeed, self.sound_speed_ms),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(ConfigError::Ping { setting, value });
            }
        }
        for (setting, value) in [
            (Setting::Draft, self.draft_m),
            (Setting::Tide, self.tide_m),
            (Setting::MinDepth, self.min_depth_m),
        ] {
            if !value.is_finite() {
                return Err(ConfigError::NotFinite { setting, value });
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
        if !(self.clearance_m.is_finite() && self.clearance_m >= 0.0) {
            return Err(ConfigError::Clearance(self.clearance_m));
        }
        for (setting, value) in [
            (Setting::RunIn, self.run_in_m),
            (Setting::RunOut, self.run_out_m),
        ] {
            if !(0.0..=MAX_RUN_M).contains(&value) {
                return Err(ConfigError::RunLength { setting, value });
            }
        }
        if let Some(FirstLine::Leg(0)) = self.first_line {
            return Err(ConfigError::FirstLine {
                leg: 0,
                survey_legs: 0,
            });
        }
        if self.resume_from == Some(0) {
            return Err(ConfigError::ResumeFrom { leg: 0, legs: 0 });
        }
        if !(0.0..=100.0).contains(&self.crosslines_pct) {
            return Err(ConfigError::Crosslines(self.crosslines_pct));
        }
        for (setting, v) in [
            (Setting::Endurance, self.endurance_min),
            (Setting::EnduranceKm, self.endurance_km),
        ] {
            if let Some(value) = v.filter(|v| !(v.is_finite() && *v > 0.0)) {
                return Err(ConfigError::Endurance { setting, value });
            }
        }
        if !(0.0..=90.0).contains(&self.reserve_pct) {
            return Err(ConfigError::Reserve(self.reserve_pct));
        }
        if self.vessels == 0 || i64::from(self.vessels) > MAX_VESSELS {
            return Err(ConfigError::Vessels(i64::from(self.vessels)));
        }
        let n = self.launch_local.len();
        if n > 1 && n != self.vessels as usize {
            return Err(ConfigError::LaunchCount {
                given: n,
                vessels: self.vessels,
            });
        }
        if let Some(s) = self.sortie_setting().filter(|_| self.resume_from.is_some()) {
            return Err(ConfigError::SortiesWithResume(s));
        }
        Ok(())
    }

    /// [`Self::validate`], and the settings that need the launch point
    /// (`has_start`: given to the adapter, or `start_local`).
    pub fn validate_with_start(&self, has_start: bool) -> Result<(), ConfigError> {
        self.validate()?;
        if self.resume_from.is_some() && !has_start && self.start_local.is_none() {
            return Err(ConfigError::ResumeNeedsStart);
        }
        Ok(())
    }

    /// Whether the plan is split into sorties or between vessels.
    pub fn sorties_active(&self) -> bool {
        self.sortie_setting().is_some()
    }

    /// The first sortie or fleet setting in use (`route::sorties`), if any.
    pub fn sortie_setting(&self) -> Option<Setting> {
        if self.endurance_min.is_some() {
            Some(Setting::Endurance)
        } else if self.endurance_km.is_some() {
            Some(Setting::EnduranceKm)
        } else if self.vessels > 1 {
            Some(Setting::Vessels)
        } else {
            None
        }
    }

    /// The first line-order setting in use (`route::order`), if any.
    pub fn line_order_setting(&self) -> Option<Setting> {
        if self.reverse {
            Some(Setting::Reverse)
        } else if self.first_line.is_some() {
            Some(Setting::FirstLine)
        } else if self.resume_from.is_some() {
            Some(Setting::ResumeFrom)
        } else {
            None
        }
    }

    pub fn face_side_m(&self) -> f64 {
        self.face_factor * self.sensor.footprint_width_m()
    }
}
