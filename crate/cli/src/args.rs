//! Command-line arguments and their conversion into core settings.

use crate::failure::Failure;
use clap::{Args, Parser, Subcommand, ValueEnum};
use std::path::PathBuf;
use swathplan_core::config::sensor::{ApertureSetting, SensorConfig};
use swathplan_core::config::AperturePer;
use swathplan_core::config::Banding;
use swathplan_core::config::PlanConfig;
use swathplan_core::config::Planner;
use swathplan_core::config::TreeKind;
use swathplan_core::config::{ConfigError, FirstLine, Setting};
use swathplan_core::coverage::BeamMode;
use swathplan_core::export::bundle::BundleOptions;
use swathplan_core::input::depth::ValueConvention;
use swathplan_core::input::raster::RasterOptions;
use swathplan_core::pipeline::EvaluateOptions;
use swathplan_core::report::s44::{Order, TvuModel};

#[derive(Parser, Debug)]
#[command(name = "swathplan", version, about = "Depth-aware multibeam survey planner (MDNUC and baselines)", long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Plan a survey over a depth raster and ROI.
    #[command(
        allow_negative_numbers = true,
        after_help = "Example:\n  swathplan plan --dem cove.tif --roi cove.geojson --resolution 0.25 --beams 256 --depth-breaks 15 --out plan/"
    )]
    Plan(PlanArgs),
    /// Plan the built-in example (a synthetic harbour) and write the results.
    #[command(after_help = "Example:\n  swathplan demo --out demo")]
    Demo(DemoArgs),
    /// Run every planner on the same input and compare them.
    #[command(
        allow_negative_numbers = true,
        after_help = "Example:\n  swathplan compare --dem cove.tif --roi cove.geojson --resolution 0.1 --depth-breaks 15 --out cmp/"
    )]
    Compare(PlanArgs),
    /// Score any line plan (GeoJSON) on the seabed: swath and sounding coverage.
    #[command(
        allow_negative_numbers = true,
        after_help = "Example:\n  swathplan evaluate --dem cove.tif --roi cove.geojson --plan lines.geojson --aperture 120 --resolution 0.25 --json"
    )]
    Evaluate(EvaluateArgs),
    /// Plan lines only for the gaps of a coverage raster (a plan's
    /// coverage.tif or a logged one), with the adaptive planner.
    #[command(
        allow_negative_numbers = true,
        after_help = "Example:\n  swathplan infill --dem cove.tif --roi cove.geojson --coverage day1/coverage.tif --resolution 0.25 --out infill/"
    )]
    Infill(InfillArgs),
    /// Write a synthetic test seabed (saddle, shaft, harbour) as a GeoTIFF.
    #[command(
        after_help = "Example:\n  swathplan scene saddle --out saddle.tif --roi-out saddle_roi.geojson"
    )]
    Scene(SceneArgs),
    /// Write HYPACK, autopilot and GIS files from a line plan (e.g. edited in QGIS).
    #[command(
        after_help = "Example:\n  swathplan export --plan lines.geojson --format lnw,waypoints,plan --out nav/"
    )]
    Export(ExportArgs),
    /// What this swathplan offers: planners, formats, progress stages, defaults
    /// (for plugins and scripts: --json).
    #[command(after_help = "Example:\n  swathplan capabilities --json")]
    Capabilities(CapabilitiesArgs),
}

#[derive(Args, Debug)]
pub struct CapabilitiesArgs {
    /// Print them as JSON on stdout (the form the QGIS plugin reads).
    #[arg(long)]
    pub json: bool,
}

#[derive(Copy, Clone, Debug, ValueEnum, PartialEq, Eq)]
pub enum PlannerArg {
    Mdnuc,
    Nuc,
    Bf,
    Mdbf,
    /// MDNUC with depth-limit-aware face sizes.
    #[value(name = "mdnuc+")]
    MdnucPlus,
    /// Swath-edge lines from the predicted seabed swath.
    Adaptive,
}

/// Shape of the face tree (`--tree`).
#[derive(Copy, Clone, Debug, ValueEnum, PartialEq, Eq)]
pub enum TreeArg {
    Bfs,
    Comb,
}

/// Where the aperture is chosen (`--aperture-per`).
#[derive(Copy, Clone, Debug, ValueEnum, PartialEq, Eq)]
pub enum AperturePerArg {
    Region,
    Leg,
}

/// `Display` as clap names the value, so `default_value_t` can take a core
/// default and `--help` shows it as before.
macro_rules! display_as_value {
    ($($t:ty),*) => {$(
        impl std::fmt::Display for $t {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                let v = self.to_possible_value().expect("no skipped values");
                f.write_str(v.get_name())
            }
        }
    )*};
}
display_as_value!(PlannerArg, TreeArg, AperturePerArg, ValuesArg, BeamModeArg);

impl From<Planner> for PlannerArg {
    fn from(p: Planner) -> PlannerArg {
        match p {
            Planner::Mdnuc => PlannerArg::Mdnuc,
            Planner::Nuc => PlannerArg::Nuc,
            Planner::Bf => PlannerArg::Bf,
            Planner::Mdbf => PlannerArg::Mdbf,
            Planner::MdnucPlus => PlannerArg::MdnucPlus,
            Planner::Adaptive => PlannerArg::Adaptive,
        }
    }
}

impl From<TreeKind> for TreeArg {
    fn from(t: TreeKind) -> TreeArg {
        match t {
            TreeKind::Bfs => TreeArg::Bfs,
            TreeKind::Comb => TreeArg::Comb,
        }
    }
}

impl From<TreeArg> for TreeKind {
    fn from(t: TreeArg) -> TreeKind {
        match t {
            TreeArg::Bfs => TreeKind::Bfs,
            TreeArg::Comb => TreeKind::Comb,
        }
    }
}

impl From<AperturePer> for AperturePerArg {
    fn from(a: AperturePer) -> AperturePerArg {
        match a {
            AperturePer::Region => AperturePerArg::Region,
            AperturePer::Leg => AperturePerArg::Leg,
        }
    }
}

impl From<AperturePerArg> for AperturePer {
    fn from(a: AperturePerArg) -> AperturePer {
        match a {
            AperturePerArg::Region => AperturePer::Region,
            AperturePerArg::Leg => AperturePer::Leg,
        }
    }
}

impl From<ValueConvention> for ValuesArg {
    fn from(v: ValueConvention) -> ValuesArg {
        match v {
            ValueConvention::Auto => ValuesArg::Auto,
            ValueConvention::Depth => ValuesArg::Depth,
            ValueConvention::Elevation => ValuesArg::Elevation,
        }
    }
}

impl From<PlannerArg> for Planner {
    fn from(p: PlannerArg) -> Planner {
        match p {
            PlannerArg::Mdnuc => Planner::Mdnuc,
            PlannerArg::Nuc => Planner::Nuc,
            PlannerArg::Bf => Planner::Bf,
            PlannerArg::Mdbf => Planner::Mdbf,
            PlannerArg::MdnucPlus => Planner::MdnucPlus,
            PlannerArg::Adaptive => Planner::Adaptive,
        }
    }
}

#[derive(Copy, Clone, Debug, ValueEnum, PartialEq, Eq)]
pub enum ValuesArg {
    Auto,
    Depth,
    Elevation,
}

#[derive(Copy, Clone, Debug, ValueEnum, PartialEq, Eq, Default)]
pub enum ProgressArg {
    /// Progress bars on stderr (default on a terminal).
    #[default]
    Bar,
    /// JSON Lines on stderr: {"stage":…,"fraction":…} and {"message":…}.
    Json,
    /// Nothing.
    None,
}

/// The sonar and vessel, shared by `plan`, `compare` and `evaluate`.
#[derive(Args, Debug, Clone)]
pub struct SensorArgs {
    /// Target sounding spacing on the seabed, metres (footprint width = beams × resolution).
    #[arg(long, default_value_t = SensorConfig::default().resolution_m)]
    pub resolution: f64,
    /// Number of beams across the fan.
    #[arg(long, default_value_t = SensorConfig::default().beams)]
    pub beams: u32,
    /// Smallest settable aperture, degrees (the aperture is chosen per depth between the limits).
    #[arg(long, value_name = "DEG", help = limit_help("Smallest", default_limits().0))]
    pub aperture_min: Option<f64>,
    /// Largest settable aperture, degrees.
    #[arg(long, value_name = "DEG", help = limit_help("Largest", default_limits().1))]
    pub aperture_max: Option<f64>,
    /// Transducer draft below the surface, metres.
    #[arg(long, default_value_t = PlanConfig::default().draft_m)]
    pub draft: f64,
    /// Tide above chart datum, metres.
    #[arg(long, default_value_t = PlanConfig::default().tide_m)]
    pub tide: f64,
    /// Survey speed, m/s (survey legs slow below it where the ping rate needs it; see --ping-rate-max).
    #[arg(long, default_value_t = PlanConfig::default().speed_ms)]
    pub speed: f64,
    /// Sound speed in water, m/s: the two-way travel time 2R/c that limits the ping rate
    /// (survey speed and the coverage evaluation's pings).
    #[arg(long, value_name = "M/S", default_value_t = PlanConfig::default().sound_speed_ms)]
    pub sound_speed: f64,
}

/// Planner and survey settings shared by `plan` and `compare`.
#[derive(Args, Debug, Clone)]
pub struct SurveyArgs {
    /// Planner: mdnuc (multi-depth NUC), nuc, bf (back-and-forth), mdbf (multi-depth B&F),
    /// mdnuc+ (MDNUC with face sizes for the swath each region really achieves),
    /// adaptive (swath-edge lines from the predicted seabed swath).
    #[arg(long, value_enum, default_value_t = PlanConfig::default().planner.into())]
    pub planner: PlannerArg,
    #[command(flatten)]
    pub sensor: SensorArgs,
    /// Fixed opening angle of a fixed-angle sonar, degrees (0 < DEG < 180): every planner
    /// sets it at every depth, so the swath is 2·d·tan(DEG/2); not with --aperture-min/--aperture-max.
    #[arg(long, value_name = "DEG")]
    pub aperture: Option<f64>,
    /// Transit speed (not logging), m/s; default: the survey speed.
    #[arg(long)]
    pub transit_speed: Option<f64>,
    /// The sonar's top ping rate, Hz. Each survey leg pings at min(HZ, c/2R), R the slant
    /// range to the outer beam at the leg's deepest point, and sails at
    /// min(--speed, --resolution × that rate) so pings stay --resolution apart along track.
    /// Default 50 Hz: shallow-water heads reach 50–60 Hz (Kongsberg EM 2040 50 Hz,
    /// Norbit iWBMS and R2Sonic 2024 60 Hz); set your sonar's figure.
    #[arg(long, value_name = "HZ", default_value_t = PlanConfig::default().ping_rate_max_hz)]
    pub ping_rate_max: f64,
    /// Interior depth breaks in metres, shallow to deep, e.g. 15 or 10,20.
    #[arg(long, value_delimiter = ',', conflicts_with_all = ["bands", "quantile_bands"])]
    pub depth_breaks: Option<Vec<f64>>,
    /// Number of equal-width depth bands (default 2).
    #[arg(long, conflicts_with = "quantile_bands")]
    pub bands: Option<usize>,
    /// Number of depth bands with equal face counts.
    #[arg(long)]
    pub quantile_bands: Option<usize>,
    /// Mesh square side over footprint width (paper's rule: 1.39).
    #[arg(long, default_value_t = PlanConfig::default().face_factor)]
    pub face_factor: f64,
    /// Line / mesh direction in degrees from grid north (default: ROI main axis).
    #[arg(long)]
    pub heading: Option<f64>,
    /// Launch point "lon,lat" (WGS 84): the tour starts and ends nearest to it. With
    /// --reverse or --first-line the plan begins with a transit from it (routed on safe
    /// water); with --resume-from it is where the vessel is now.
    #[arg(long, value_parser = parse_lonlat, allow_hyphen_values = true)]
    pub start: Option<[f64; 2]>,
    /// Sail the whole plan in the opposite order: legs and their points reversed, each
    /// leg's aperture, region and speed kept, legs numbered 1..n along the new order.
    #[arg(long)]
    pub reverse: bool,
    /// Start the survey at survey leg N (1-based among the survey legs of the plan
    /// without this option) or at the end nearest a corner of the area (ne, nw, se, sw):
    /// an open path is sailed from there (rotated, or reversed for a corner), a closed
    /// tour (mdnuc, nuc) rotated to start there.
    #[arg(long, value_name = "N|ne|nw|se|sw", value_parser = parse_first_line)]
    pub first_line: Option<FirstLine>,
    /// Resume after a stop: the legs LEG..n of the full plan (LEG its leg_id in
    /// legs.csv; the same settings, planned as without --start), after a transit routed
    /// on safe water from --start (where the vessel is now; required). The legs keep the
    /// full plan's ids; the transit to LEG is leg 0.
    #[arg(long, value_name = "LEG")]
    pub resume_from: Option<u32>,
    /// bf, mdbf: visit the lanes in a skip order (out along every k-th lane, back through
    /// the skipped ones, k the smallest with k x spacing >= 2 x --turn-radius) so that
    /// every U-turn fits the vessel's turn radius.
    #[arg(long)]
    pub skip_lanes: bool,
    /// Water shallower than this (after tide) is a no-go hole, metres.
    #[arg(long, default_value_t = PlanConfig::default().min_depth_m)]
    pub min_depth: f64,
    /// Distance every sailed point keeps from land, nodata, water shallower
    /// than --min-depth and --avoid areas, metres (position error + half the
    /// vessel's width + a margin).
    #[arg(long, default_value_t = PlanConfig::default().clearance_m)]
    pub clearance: f64,
    /// Straight approach before each survey line, metres, on the line's first
    /// heading and not logging, so the sonar and motion sensor are steady
    /// when logging starts (e.g. 15). Shortened where safe water ends (a warning
    /// says so); 0 = none.
    #[arg(long, value_name = "M", default_value_t = PlanConfig::default().run_in_m)]
    pub run_in: f64,
    /// Straight overrun after each survey line, metres, on its last heading
    /// and not logging (e.g. 10); 0 = none.
    #[arg(long, value_name = "M", default_value_t = PlanConfig::default().run_out_m)]
    pub run_out: f64,
    /// Crosslines: straight check lines across the main scheme (at its
    /// length-weighted heading + 90°), spread evenly over the area and
    /// clipped to safe water, totalling at least PCT % of the main scheme's
    /// survey length, sailed after it (legs of kind crossline); 0 = none.
    /// E.g. 4 or 8 (see docs/algorithm.md §3.11 on specifications).
    #[arg(long, value_name = "PCT", default_value_t = PlanConfig::default().crosslines_pct)]
    pub crosslines: f64,
    /// Sorties: the most a sortie may last, minutes, reserve included (e.g. 90 for
    /// a battery USV). The plan is cut into sorties that each leave the launch point
    /// (--launch), sail whole survey lines and come back, transits routed on safe
    /// water, within the endurance less --reserve: fewest sorties, then least time.
    #[arg(long, value_name = "MIN", allow_hyphen_values = true)]
    pub endurance: Option<f64>,
    /// Sorties by distance: the most a sortie may sail, kilometres, reserve
    /// included (with --endurance both hold).
    #[arg(long, value_name = "KM", allow_hyphen_values = true)]
    pub endurance_km: Option<f64>,
    /// Share of --endurance / --endurance-km kept back, % (0-90).
    #[arg(long, value_name = "PCT", default_value_t = PlanConfig::default().reserve_pct, allow_hyphen_values = true)]
    pub reserve: f64,
    /// Fleet: share the survey between N vessels in contiguous parts of balanced
    /// duration (each then cut into sorties with --endurance).
    #[arg(long, value_name = "N", default_value_t = i64::from(PlanConfig::default().vessels), allow_hyphen_values = true)]
    pub vessels: i64,
    /// Sortie launch point "lon,lat" (WGS 84), on safe water; once for every vessel
    /// or once per vessel (repeat the flag). Default: --start, else the plan's first point.
    #[arg(long, value_parser = parse_lonlat, allow_hyphen_values = true)]
    pub launch: Vec<[f64; 2]>,
    /// Split legs longer than this, metres.
    #[arg(long)]
    pub max_leg: Option<f64>,
    /// Regions with fewer faces are merged into a neighbour.
    #[arg(long, default_value_t = PlanConfig::default().min_region_faces)]
    pub min_region_faces: usize,
    /// Face tree of the NUC planners: bfs (breadth-first) or comb (long rows along the heading).
    #[arg(long, value_enum, default_value_t = PlanConfig::default().tree.into())]
    pub tree: TreeArg,
    /// Aperture per depth region, or per leg from the depth under the leg's swath.
    #[arg(long, value_enum, default_value_t = PlanConfig::default().aperture_per.into())]
    pub aperture_per: AperturePerArg,
    /// With --aperture-per leg: shortest stretch with its own aperture, metres.
    #[arg(long, default_value_t = PlanConfig::default().min_leg_m)]
    pub min_leg_m: f64,
    /// Low depth quantile (0–1) that mdnuc+ sizes faces for, and per-leg apertures use.
    #[arg(long, default_value_t = PlanConfig::default().depth_quantile)]
    pub depth_quantile: f64,
    /// Adaptive planner: overlap of neighbouring predicted swath edges, as a
    /// fraction of the swath (0.1 = 10 %).
    #[arg(long, default_value_t = PlanConfig::default().overlap)]
    pub overlap: f64,
    /// Smallest turning radius of the vessel, metres: the adaptive planner's turns, and
    /// the lane skip order of bf/mdbf with --skip-lanes.
    #[arg(long, default_value_t = PlanConfig::default().turn_radius_m)]
    pub turn_radius: f64,
    /// IHO S-44 order: exclusive (200 %: a second, crossing set of lines),
    /// special, 1a (100 %), 1b, 2 (5 %); the summary reports compliance.
    #[arg(long, value_parser = parse_order)]
    pub order: Option<Order>,
    /// TVU model, fixed part σ₀ (heave, draft, tide), metres (1σ).
    #[arg(long, default_value_t = TvuModel::default().fixed_m)]
    pub tvu_fixed: f64,
    /// TVU model, range part: σ per metre of vertical range (1σ; 0.002 = 0.2 %).
    #[arg(long, default_value_t = TvuModel::default().range_fraction)]
    pub tvu_range: f64,
    /// TVU model, pointing error (roll, beam steering), degrees (1σ).
    #[arg(long, default_value_t = TvuModel::default().angle_deg)]
    pub tvu_angle: f64,
}

/// The flag that sets a core setting: what the CLI's messages name.
pub fn flag(s: Setting) -> &'static str {
    match s {
        Setting::Planner => "--planner",
        Setting::Resolution => "--resolution",
        Setting::Beams => "--beams",
        Setting::ApertureMin => "--aperture-min",
        Setting::ApertureMax => "--aperture-max",
        Setting::Aperture => "--aperture",
        Setting::Draft => "--draft",
        Setting::Tide => "--tide",
        Setting::Speed => "--speed",
        Setting::TransitSpeed => "--transit-speed",
        Setting::PingRateMax => "--ping-rate-max",
        Setting::SoundSpeed => "--sound-speed",
        Setting::MinDepth => "--min-depth",
        Setting::FaceFactor => "--face-factor",
        Setting::DepthBreaks => "--depth-breaks",
        Setting::Heading => "--heading",
        Setting::DepthQuantile => "--depth-quantile",
        Setting::MinLeg => "--min-leg-m",
        Setting::Overlap => "--overlap",
        Setting::TurnRadius => "--turn-radius",
        Setting::TrackError => "--track-error-m",
        Setting::TvuFixed => "--tvu-fixed",
        Setting::TvuRange => "--tvu-range",
        Setting::TvuAngle => "--tvu-angle",
        Setting::Clearance => "--clearance",
        Setting::AvoidBuffer => "--avoid-buffer",
        Setting::RunIn => "--run-in",
        Setting::RunOut => "--run-out",
        Setting::Start => "--start",
        Setting::Reverse => "--reverse",
        Setting::FirstLine => "--first-line",
        Setting::ResumeFrom => "--resume-from",
        Setting::SkipLanes => "--skip-lanes",
        Setting::Crosslines => "--crosslines",
        Setting::Endurance => "--endurance",
        Setting::EnduranceKm => "--endurance-km",
        Setting::Reserve => "--reserve",
        Setting::Vessels => "--vessels",
        Setting::Launch => "--launch",
    }
}

fn parse_first_line(s: &str) -> Result<FirstLine, String> {
    s.parse()
}

/// A refused setting as the CLI says it: the core's message naming the flag.
pub fn config_message(e: &ConfigError) -> String {
    let m = e.message(&|s| flag(s).to_string());
    match e {
        ConfigError::Tvu { .. } => m + "; see 'swathplan plan --help' for the uncertainty model",
        _ => m,
    }
}

pub fn config_failure(e: &ConfigError) -> Failure {
    Failure::input(config_message(e))
}

fn parse_order(s: &str) -> Result<Order, String> {
    s.parse()
}

impl SurveyArgs {
    /// The TVU model of `--tvu-*`, validated.
    pub fn tvu(&self) -> Result<TvuModel, Failure> {
        let m = TvuModel {
            fixed_m: self.tvu_fixed,
            range_fraction: self.tvu_range,
            angle_deg: self.tvu_angle,
        };
        m.validate().map_err(|e| config_failure(&e))?;
        Ok(m)
    }
}

fn parse_lonlat(s: &str) -> Result<[f64; 2], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let bad = || format!("'{s}' is not \"lon,lat\" in degrees, e.g. --start 3.2215,42.0467");
    if parts.len() != 2 {
        return Err(bad());
    }
    let lon: f64 = parts[0].parse().map_err(|_| bad())?;
    let lat: f64 = parts[1].parse().map_err(|_| bad())?;
    if !(lon.abs() <= 180.0 && lat.abs() <= 90.0) {
        return Err(bad());
    }
    Ok([lon, lat])
}

#[derive(Copy, Clone, Debug, ValueEnum, PartialEq, Eq)]
pub enum BeamModeArg {
    Equiangular,
    Equidistant,
}

/// How the plan is scored on the seabed.
#[derive(Args, Debug, Clone)]
pub struct EvalArgs {
    /// Skip the coverage simulation.
    #[arg(long)]
    pub no_evaluate: bool,
    /// Beam spacing of the simulated sonar.
    #[arg(long, value_enum, default_value_t = EvaluateOptions::default().beam_mode.into())]
    pub beam_mode: BeamModeArg,
    /// σ of a seeded cross-track tracking error in the simulation, metres.
    #[arg(long, default_value_t = EvaluateOptions::default().track_error_m)]
    pub track_error_m: f64,
    /// Seed of the tracking error.
    #[arg(long, default_value_t = EvaluateOptions::default().seed)]
    pub seed: u64,
    /// Refuse evaluations estimated to need more memory than this, MB
    /// (default: 80% of the memory available when the run starts).
    #[arg(long)]
    pub max_memory: Option<u64>,
    /// Skip the (slower) per-sounding simulation; swath coverage only.
    #[arg(long)]
    pub no_soundings: bool,
}

impl From<BeamMode> for BeamModeArg {
    fn from(m: BeamMode) -> BeamModeArg {
        match m {
            BeamMode::Equiangular => BeamModeArg::Equiangular,
            BeamMode::Equidistant => BeamModeArg::Equidistant,
        }
    }
}

impl EvalArgs {
    pub fn to_options(&self) -> Result<Option<EvaluateOptions>, Failure> {
        if self.no_evaluate {
            return Ok(None);
        }
        let opts = EvaluateOptions {
            beam_mode: match self.beam_mode {
                BeamModeArg::Equiangular => BeamMode::Equiangular,
                BeamModeArg::Equidistant => BeamMode::Equidistant,
            },
            track_error_m: self.track_error_m,
            seed: self.seed,
            max_memory_bytes: self
                .max_memory
                .map(|mb| mb.saturating_mul(1 << 20))
                .or_else(default_memory_limit),
            sounding: !self.no_soundings,
        };
        opts.validate().map_err(|e| config_failure(&e))?;
        Ok(Some(opts))
    }
}

/// 80% of the memory the kernel says is available now (`MemAvailable` in
/// `/proc/meminfo`), so a too-large evaluation is refused with its estimate
/// instead of being killed. `None` where that file does not exist. Read by
/// hand: one line of one file does not warrant a system-information crate.
pub fn default_memory_limit() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let kb: u64 = text
        .lines()
        .find_map(|l| l.strip_prefix("MemAvailable:"))?
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()?;
    Some(kb * 1024 / 10 * 8)
}

/// Where outputs go and how the run talks.
#[derive(Args, Debug, Clone)]
pub struct OutputArgs {
    /// Output folder (created if missing).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// No progress or notes on stderr.
    #[arg(long, short)]
    pub quiet: bool,
    /// Progress style on stderr.
    #[arg(long, value_enum, default_value = "bar")]
    pub progress: ProgressArg,
    /// Width of the PNG pictures, pixels (default 1400; 1000 per panel for compare).
    #[arg(long)]
    pub png_width: Option<u32>,
    /// Draw the mesh faces in the pictures.
    #[arg(long)]
    pub png_mesh: bool,
    /// Export formats to write, comma-separated: shp, kml, geojson, lnw,
    /// rtz, waypoints, plan, csv (default: all). summary.json, roi.geojson and
    /// coverage.tif are always written.
    #[arg(long, value_delimiter = ',', value_parser = parse_format)]
    pub format: Option<Vec<Format>>,
    /// Most mission items (home included) in the autopilot files; longer
    /// paths are thinned (Douglas–Peucker) to fit.
    #[arg(long, default_value_t = BundleOptions::default().max_waypoints as u64, value_parser = clap::value_parser!(u64).range(3..))]
    pub max_waypoints: u64,
}

pub use swathplan_core::export::bundle::Format;

fn parse_format(s: &str) -> Result<Format, String> {
    s.parse()
}

impl OutputArgs {
    /// The formats to write (all by default).
    pub fn formats(&self) -> Vec<Format> {
        self.format.clone().unwrap_or_else(|| Format::ALL.to_vec())
    }
}

/// Inputs and settings of `plan`, and of `compare` (all four planners).
#[derive(Args, Debug)]
pub struct PlanArgs {
    #[command(flatten)]
    pub input: InputArgs,
    #[command(flatten)]
    pub avoid: AvoidArgs,
    #[command(flatten)]
    pub survey: SurveyArgs,
    #[command(flatten)]
    pub eval: EvalArgs,
    #[command(flatten)]
    pub output: OutputArgs,
}

/// `infill`: the plan arguments plus the coverage raster whose gaps to fill.
#[derive(Args, Debug)]
pub struct InfillArgs {
    /// Coverage raster: passes per cell, 0 = gap, nodata outside (the
    /// coverage.tif of `plan`, or a logged survey's in the same form).
    #[arg(long)]
    pub coverage: PathBuf,
    #[command(flatten)]
    pub plan: PlanArgs,
}

#[derive(Args, Debug)]
pub struct DemoArgs {
    #[command(flatten)]
    pub output: OutputArgs,
}

impl ValuesArg {
    pub fn convention(self) -> ValueConvention {
        match self {
            ValuesArg::Auto => ValueConvention::Auto,
            ValuesArg::Depth => ValueConvention::Depth,
            ValuesArg::Elevation => ValueConvention::Elevation,
        }
    }
}

/// The core's default aperture limits, for the help of `--aperture-min/--aperture-max`.
fn default_limits() -> (f64, f64) {
    SensorConfig::default().aperture.limits()
}

fn limit_help(which: &str, default: f64) -> String {
    format!("{which} settable aperture, degrees; the aperture is chosen per depth between the limits (not with --aperture) [default: {default}]")
}

impl SensorArgs {
    /// The sonar, with `fixed` the opening angle of a fixed-angle head
    /// (`--aperture` of `plan`), which excludes `--aperture-min/--aperture-max`.
    pub fn to_sensor(&self, fixed: Option<f64>) -> Result<SensorConfig, Failure> {
        Ok(SensorConfig {
            beams: self.beams,
            resolution_m: self.resolution,
            aperture: ApertureSetting::choose(fixed, self.aperture_min, self.aperture_max)
                .map_err(|e| config_failure(&e))?,
        })
    }
}

impl SurveyArgs {
    /// Validated core settings.
    pub fn to_config(&self) -> Result<PlanConfig, Failure> {
        let banding = Banding::choose(self.depth_breaks.clone(), self.bands, self.quantile_bands);
        let vessels = u32::try_from(self.vessels)
            .ok()
            .filter(|&v| v >= 1 && i64::from(v) <= swathplan_core::config::MAX_VESSELS)
            .ok_or_else(|| config_failure(&ConfigError::Vessels(self.vessels)))?;
        let cfg = PlanConfig {
            planner: self.planner.into(),
            sensor: self.sensor.to_sensor(self.aperture)?,
            banding,
            draft_m: self.sensor.draft,
            tide_m: self.sensor.tide,
            speed_ms: self.sensor.speed,
            transit_speed_ms: self.transit_speed,
            ping_rate_max_hz: self.ping_rate_max,
            sound_speed_ms: self.sensor.sound_speed,
            min_depth_m: self.min_depth,
            heading_deg: self.heading,
            face_factor: self.face_factor,
            min_region_faces: self.min_region_faces,
            start_local: None,
            max_leg_m: self.max_leg,
            tree: self.tree.into(),
            aperture_per: self.aperture_per.into(),
            min_leg_m: self.min_leg_m,
            depth_quantile: self.depth_quantile,
            overlap: self.overlap,
            turn_radius_m: self.turn_radius,
            clearance_m: self.clearance,
            run_in_m: self.run_in,
            run_out_m: self.run_out,
            reverse: self.reverse,
            first_line: self.first_line,
            resume_from: self.resume_from,
            skip_lanes: self.skip_lanes,
            crosslines_pct: self.crosslines,
            endurance_min: self.endurance,
            endurance_km: self.endurance_km,
            reserve_pct: self.reserve,
            vessels,
            // Converted from lon/lat with the inputs (PlanOptions::launch_lonlat);
            // here only their number is checked.
            launch_local: vec![[0.0; 2]; self.launch.len()],
            ..PlanConfig::default()
        };
        cfg.validate_with_start(self.start.is_some())
            .map_err(|e| config_failure(&e))?;
        Ok(cfg)
    }
}

/// The depth raster and ROI, shared by `plan`, `compare` and `evaluate`.
#[derive(Args, Debug, Clone)]
pub struct InputArgs {
    /// Depth raster: GeoTIFF or ESRI ASCII grid (.asc with .prj, or --crs).
    #[arg(long)]
    pub dem: PathBuf,
    /// Region of interest: GeoJSON (WGS 84 or with a crs member) or WKT; default: the data footprint.
    #[arg(long)]
    pub roi: Option<PathBuf>,
    /// Raster band (1-based).
    #[arg(long, default_value_t = RasterOptions::default().band)]
    pub band: usize,
    /// Raster values: auto-detected, depth (positive down) or elevation (positive up).
    #[arg(long, value_enum, default_value_t = ValueConvention::default().into())]
    pub values: ValuesArg,
    /// CRS of the raster when it has none (ASCII grids), e.g. EPSG:32631.
    #[arg(long)]
    pub crs: Option<String>,
}

/// No-go areas, shared by `plan`, `compare` and `infill`.
#[derive(Args, Debug, Clone)]
pub struct AvoidArgs {
    /// No-go areas the vessel stays out of (cables, moorings, restricted
    /// zones): GeoJSON or WKT polygons like the ROI; repeat for several files.
    #[arg(long, value_name = "FILE")]
    pub avoid: Vec<PathBuf>,
    /// Grows every --avoid area by this many metres.
    #[arg(long, default_value_t = swathplan_core::config::AVOID_BUFFER_M, value_name = "M")]
    pub avoid_buffer: f64,
}

#[derive(Args, Debug)]
pub struct EvaluateArgs {
    #[command(flatten)]
    pub input: InputArgs,
    /// Line plan to score: GeoJSON LineStrings with aperture_deg per feature (e.g. a plan.geojson).
    #[arg(long)]
    pub plan: PathBuf,
    /// Aperture for features without an aperture_deg property, degrees.
    #[arg(long)]
    pub aperture: Option<f64>,
    /// Sonar and vessel (--speed applies to features without a speed_ms property).
    #[command(flatten)]
    pub sensor: SensorArgs,
    #[command(flatten)]
    pub eval: EvalArgs,
    #[command(flatten)]
    pub output: OutputArgs,
}

#[derive(Copy, Clone, Debug, ValueEnum, PartialEq, Eq)]
pub enum SceneArg {
    Saddle,
    Shaft,
    Harbour,
}

#[derive(Args, Debug)]
pub struct SceneArgs {
    /// Which synthetic seabed (docs/algorithm.md §6).
    #[arg(value_enum)]
    pub kind: SceneArg,
    /// Multiplies the horizontal size (depths stay the same).
    #[arg(long, default_value_t = 1.0)]
    pub scale: f64,
    /// Cell size, metres (default per scene).
    #[arg(long)]
    pub cell: Option<f64>,
    /// Output GeoTIFF (elevation, EPSG:25830).
    #[arg(long)]
    pub out: PathBuf,
    /// Also write the scene's survey area as GeoJSON (WGS 84).
    #[arg(long)]
    pub roi_out: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct ExportArgs {
    /// Line plan: GeoJSON LineStrings with aperture_deg (and speed_ms, logging) per feature, e.g. a plan.geojson.
    #[arg(long)]
    pub plan: PathBuf,
    /// Output folder (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Formats to write, comma-separated: shp, kml, geojson, lnw, rtz, waypoints, plan, csv (default: all).
    #[arg(long, value_delimiter = ',', value_parser = parse_format)]
    pub format: Option<Vec<Format>>,
    /// Aperture for features without an aperture_deg property, degrees.
    #[arg(long)]
    pub aperture: Option<f64>,
    /// Speed for features without a speed_ms property, m/s.
    #[arg(long, default_value_t = PlanConfig::default().speed_ms)]
    pub speed: f64,
    /// Projected CRS of the HYPACK and shapefile output, e.g. EPSG:25830
    /// (default: the --dem's CRS, else the UTM zone of the plan's first point).
    #[arg(long, conflicts_with = "dem")]
    pub crs: Option<String>,
    /// Depth raster: thinned autopilot segments then stay on water.
    #[arg(long)]
    pub dem: Option<PathBuf>,
    /// Most mission items (home included) in the autopilot files.
    #[arg(long, default_value_t = BundleOptions::default().max_waypoints as u64, value_parser = clap::value_parser!(u64).range(3..))]
    pub max_waypoints: u64,
    /// Print what was written as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// No notes on stderr.
    #[arg(long, short)]
    pub quiet: bool,
    /// Progress style on stderr.
    #[arg(long, value_enum, default_value = "bar")]
    pub progress: ProgressArg,
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    /// The clap value enums offer exactly the core's values.
    #[test]
    fn value_enums_match_the_core() {
        let names = |v: &[clap::builder::PossibleValue]| -> Vec<String> {
            let mut n: Vec<String> = v.iter().map(|p| p.get_name().to_string()).collect();
            n.sort();
            n
        };
        let pv = |v: &[PlannerArg]| {
            v.iter()
                .filter_map(|x| x.to_possible_value())
                .collect::<Vec<_>>()
        };
        let mut core: Vec<String> = Planner::ALL
            .iter()
            .map(|p| p.as_str().to_string())
            .collect();
        core.sort();
        assert_eq!(names(&pv(PlannerArg::value_variants())), core);
        for p in PlannerArg::value_variants() {
            assert_eq!(Planner::from(*p).as_str(), p.to_string());
            assert_eq!(PlannerArg::from(Planner::from(*p)), *p);
        }
    }

    /// Every flag a message names is one `plan` takes.
    #[test]
    fn every_setting_names_a_flag_of_plan() {
        let cmd = Cli::command();
        let plan = cmd.find_subcommand("plan").unwrap();
        let longs: Vec<&str> = plan.get_arguments().filter_map(|a| a.get_long()).collect();
        for s in Setting::ALL {
            let f = flag(s).trim_start_matches("--");
            assert!(longs.contains(&f), "{s:?}: --{f} is not a flag of plan");
        }
    }
}
