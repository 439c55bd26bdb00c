//! The options object of the JavaScript API: the CLI's flags in camelCase,
//! every one optional. Unset ones take the core defaults, which the CLI's
//! flags use too ([`PlanConfig::default`], [`SensorConfig::default`],
//! [`EvaluateOptions::default`], [`BundleOptions::default`]).

use serde::{Deserialize, Serialize};
use swathplan_core::config::sensor::{ApertureSetting, SensorConfig};
use swathplan_core::config::AperturePer;
use swathplan_core::config::Banding;
use swathplan_core::config::PlanConfig;
use swathplan_core::config::Planner;
use swathplan_core::config::TreeKind;
use swathplan_core::config::{ConfigError, FirstLine, Setting};
use swathplan_core::export::bundle::{BundleOptions, Format};
use swathplan_core::input::depth::ValueConvention;
use swathplan_core::input::raster::RasterOptions;
use swathplan_core::pipeline::{EvaluateOptions, PlanOptions};
use swathplan_core::report::s44::Order;

/// Default `maxMemoryMb` in the browser: a wasm32 page addresses 4 GB at
/// most, and the raster, mesh and exports need room beside the coverage grid.
pub const DEFAULT_MAX_MEMORY_MB: u64 = 2048;

/// `{ planner: 'mdnuc', resolutionM: 0.25, beams: 256, depthBreaks: [15], … }`.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct JsOptions {
    // Inputs (--band, --values, --crs; the .prj beside an ASCII grid).
    pub band: Option<usize>,
    pub values: Option<String>,
    pub crs: Option<String>,
    pub prj: Option<String>,
    /// Names the error messages use for the raster and the ROI (file names).
    pub dem_name: Option<String>,
    pub roi_name: Option<String>,
    // Sensor and vessel.
    pub resolution_m: Option<f64>,
    pub beams: Option<u32>,
    pub aperture_min_deg: Option<f64>,
    pub aperture_max_deg: Option<f64>,
    pub draft_m: Option<f64>,
    pub tide_m: Option<f64>,
    pub speed_ms: Option<f64>,
    /// Sound speed in water, m/s (`--sound-speed`).
    pub sound_speed_ms: Option<f64>,
    // Survey.
    pub planner: Option<String>,
    pub transit_speed_ms: Option<f64>,
    /// The sonar's top ping rate, Hz (`--ping-rate-max`).
    pub ping_rate_max_hz: Option<f64>,
    pub depth_breaks: Option<Vec<f64>>,
    pub bands: Option<usize>,
    pub quantile_bands: Option<usize>,
    pub face_factor: Option<f64>,
    pub heading_deg: Option<f64>,
    /// Launch point `[lon, lat]`, WGS 84.
    pub start: Option<[f64; 2]>,
    pub min_depth_m: Option<f64>,
    pub max_leg_m: Option<f64>,
    pub min_region_faces: Option<usize>,
    pub tree: Option<String>,
    pub aperture_per: Option<String>,
    pub min_leg_m: Option<f64>,
    pub depth_quantile: Option<f64>,
    pub overlap: Option<f64>,
    pub turn_radius_m: Option<f64>,
    pub clearance_m: Option<f64>,
    /// Straight run before / after each survey line, metres (`--run-in`,
    /// `--run-out`).
    pub run_in_m: Option<f64>,
    pub run_out_m: Option<f64>,
    /// Sail the plan in the opposite order (`--reverse`).
    pub reverse: Option<bool>,
    /// Start at survey leg N (a number) or a corner `"ne"`, `"nw"`, `"se"`,
    /// `"sw"` (`--first-line`).
    pub first_line: Option<serde_json::Value>,
    /// Resume from this leg id of the full plan, from `start` (`--resume-from`).
    pub resume_from: Option<u32>,
    /// bf, mdbf: lanes in a skip order so every U-turn fits `turnRadiusM` (`--skip-lanes`).
    pub skip_lanes: Option<bool>,
    /// Crossline length, % of the main scheme (`--crosslines`).
    pub crosslines_pct: Option<f64>,
    /// Sorties: the most a sortie may last, minutes, reserve included
    /// (`--endurance`), and/or kilometres (`--endurance-km`).
    pub endurance_min: Option<f64>,
    pub endurance_km: Option<f64>,
    /// Share of the endurance kept back, % (`--reserve`).
    pub reserve_pct: Option<f64>,
    /// Vessels sharing the survey (`--vessels`).
    pub vessels: Option<i64>,
    /// Launch points `[lon, lat]`: one for every vessel or one per vessel
    /// (`--launch`).
    pub launch: Option<Vec<[f64; 2]>>,
    /// No-go areas: GeoJSON or WKT texts, or `{ name, text }` (`name` for
    /// messages and the summary, like a file name).
    pub avoid: Option<Vec<AvoidText>>,
    pub avoid_buffer_m: Option<f64>,
    pub order: Option<String>,
    // Evaluation.
    pub no_evaluate: Option<bool>,
    pub beam_mode: Option<String>,
    pub track_error_m: Option<f64>,
    pub seed: Option<u64>,
    pub max_memory_mb: Option<u64>,
    pub no_soundings: Option<bool>,
    // Exports.
    pub formats: Option<Vec<String>>,
    pub max_waypoints: Option<usize>,
    /// The one opening angle of a fixed-angle sonar (plan() and compare():
    /// every leg at that angle; not with apertureMinDeg/apertureMaxDeg);
    /// evaluate(): the aperture of features without aperture_deg.
    pub aperture_deg: Option<f64>,
    // evaluate(): name in the report.
    pub plan_name: Option<String>,
}

/// One `avoid` entry: the text alone, or with a name.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(untagged, deny_unknown_fields)]
pub enum AvoidText {
    Text(String),
    Named { name: String, text: String },
}

/// Validated settings for the core, from [`JsOptions`].
#[derive(Clone, Debug)]
pub struct Settings {
    pub raster: RasterOptions,
    pub convention: ValueConvention,
    pub plan: PlanOptions,
    pub bundle: BundleOptions,
    pub dem_name: String,
    pub roi_name: String,
    /// No-go areas: (name, text).
    pub avoid: Vec<(String, String)>,
    pub avoid_buffer_m: f64,
    pub aperture_deg: Option<f64>,
    pub plan_name: String,
}

/// The option key of a core setting: its id in camelCase
/// (`resolution_m` → `resolutionM`).
pub fn option_key(s: Setting) -> String {
    let mut key = String::new();
    let mut upper = false;
    for c in s.id().chars() {
        if c == '_' {
            upper = true;
        } else if upper {
            key.push(c.to_ascii_uppercase());
            upper = false;
        } else {
            key.push(c);
        }
    }
    key
}

/// Options that cannot be used: a core setting out of range (named by its
/// option key), or an option of this API itself (a value not in its list,
/// two exclusive options).
#[derive(Debug, PartialEq)]
pub enum OptionsError {
    Setting(ConfigError),
    Invalid(String),
}

impl std::fmt::Display for OptionsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            OptionsError::Setting(e) => f.write_str(&e.message(&option_key)),
            OptionsError::Invalid(m) => f.write_str(m),
        }
    }
}

impl From<ConfigError> for OptionsError {
    fn from(e: ConfigError) -> Self {
        OptionsError::Setting(e)
    }
}

impl From<String> for OptionsError {
    fn from(m: String) -> Self {
        OptionsError::Invalid(m)
    }
}

impl From<&str> for OptionsError {
    fn from(m: &str) -> Self {
        OptionsError::Invalid(m.to_string())
    }
}

fn both_set(a: bool, b: bool, what: &str) -> Result<(), OptionsError> {
    if a && b {
        return Err(format!("give only one of {what}").into());
    }
    Ok(())
}

impl TryFrom<JsOptions> for Settings {
    type Error = OptionsError;

    fn try_from(o: JsOptions) -> Result<Settings, OptionsError> {
        if o.band == Some(0) {
            return Err("band is 1-based; use band 1 for the first band".into());
        }
        let epsg = match &o.crs {
            Some(c) => {
                Some(swathplan_core::input::crs::parse_crs(c).map_err(|e| format!("crs: {e}"))?)
            }
            None => None,
        };
        let convention = match o.values.as_deref().unwrap_or("auto") {
            "auto" => ValueConvention::Auto,
            "depth" => ValueConvention::Depth,
            "elevation" => ValueConvention::Elevation,
            v => return Err(format!("values '{v}' is not one of auto, depth, elevation").into()),
        };
        let d = PlanConfig::default();
        let ds = SensorConfig::default();
        let planner: Planner = match &o.planner {
            Some(p) => p.parse()?,
            None => d.planner,
        };
        both_set(
            o.depth_breaks.is_some(),
            o.bands.is_some() || o.quantile_bands.is_some(),
            "depthBreaks, bands and quantileBands",
        )?;
        both_set(
            o.bands.is_some(),
            o.quantile_bands.is_some(),
            "bands and quantileBands",
        )?;
        let config = PlanConfig {
            planner,
            sensor: SensorConfig {
                beams: o.beams.unwrap_or(ds.beams),
                resolution_m: o.resolution_m.unwrap_or(ds.resolution_m),
                aperture: ApertureSetting::choose(
                    o.aperture_deg,
                    o.aperture_min_deg,
                    o.aperture_max_deg,
                )?,
            },
            banding: Banding::choose(o.depth_breaks, o.bands, o.quantile_bands),
            draft_m: o.draft_m.unwrap_or(d.draft_m),
            tide_m: o.tide_m.unwrap_or(d.tide_m),
            speed_ms: o.speed_ms.unwrap_or(d.speed_ms),
            transit_speed_ms: o.transit_speed_ms,
            ping_rate_max_hz: o.ping_rate_max_hz.unwrap_or(d.ping_rate_max_hz),
            sound_speed_ms: o.sound_speed_ms.unwrap_or(d.sound_speed_ms),
            min_depth_m: o.min_depth_m.unwrap_or(d.min_depth_m),
            heading_deg: o.heading_deg,
            face_factor: o.face_factor.unwrap_or(d.face_factor),
            min_region_faces: o.min_region_faces.unwrap_or(d.min_region_faces),
            max_leg_m: o.max_leg_m,
            tree: match o.tree.as_deref() {
                None => d.tree,
                Some("bfs") => TreeKind::Bfs,
                Some("comb") => TreeKind::Comb,
                Some(t) => return Err(format!("tree '{t}' is not one of bfs, comb").into()),
            },
            aperture_per: match o.aperture_per.as_deref() {
                None => d.aperture_per,
                Some("region") => AperturePer::Region,
                Some("leg") => AperturePer::Leg,
                Some(a) => {
                    return Err(format!("aperturePer '{a}' is not one of region, leg").into())
                }
            },
            min_leg_m: o.min_leg_m.unwrap_or(d.min_leg_m),
            depth_quantile: o.depth_quantile.unwrap_or(d.depth_quantile),
            overlap: o.overlap.unwrap_or(d.overlap),
            turn_radius_m: o.turn_radius_m.unwrap_or(d.turn_radius_m),
            clearance_m: o.clearance_m.unwrap_or(d.clearance_m),
            run_in_m: o.run_in_m.unwrap_or(d.run_in_m),
            run_out_m: o.run_out_m.unwrap_or(d.run_out_m),
            reverse: o.reverse.unwrap_or(d.reverse),
            first_line: match &o.first_line {
                None | Some(serde_json::Value::Null) => None,
                Some(serde_json::Value::Number(n)) => Some(
                    n.to_string()
                        .parse::<FirstLine>()
                        .map_err(|e| format!("firstLine: {e}"))?,
                ),
                Some(serde_json::Value::String(t)) => {
                    Some(t.parse::<FirstLine>().map_err(|e| format!("firstLine: {e}"))?)
                }
                Some(v) => {
                    return Err(format!(
                        "firstLine {v} is not a survey leg number (1, 2, ...) or a corner (\"ne\", \"nw\", \"se\", \"sw\")"
                    )
                    .into())
                }
            },
            resume_from: o.resume_from,
            skip_lanes: o.skip_lanes.unwrap_or(d.skip_lanes),
            crosslines_pct: o.crosslines_pct.unwrap_or(d.crosslines_pct),
            endurance_min: o.endurance_min,
            endurance_km: o.endurance_km,
            reserve_pct: o.reserve_pct.unwrap_or(d.reserve_pct),
            vessels: match o.vessels {
                None => d.vessels,
                Some(v) => u32::try_from(v)
                    .ok()
                    .filter(|&n| n >= 1 && i64::from(n) <= swathplan_core::config::MAX_VESSELS)
                    .ok_or(ConfigError::Vessels(v))?,
            },
            launch_local: vec![[0.0; 2]; o.launch.as_ref().map_or(0, Vec::len)],
            ..d
        };
        let avoid_buffer_m = o
            .avoid_buffer_m
            .unwrap_or(swathplan_core::config::AVOID_BUFFER_M);
        if !(avoid_buffer_m.is_finite() && avoid_buffer_m >= 0.0) {
            return Err(format!(
                "avoidBufferM {avoid_buffer_m} is not a finite number of metres ≥ 0; give it in metres, e.g. 10"
            )
            .into());
        }
        let avoid: Vec<(String, String)> = o
            .avoid
            .unwrap_or_default()
            .into_iter()
            .enumerate()
            .map(|(i, a)| match a {
                AvoidText::Text(t) => (format!("avoid area {}", i + 1), t),
                AvoidText::Named { name, text } => (name, text),
            })
            .collect();
        let order: Option<Order> = o.order.as_deref().map(str::parse).transpose()?;
        config.validate_with_start(o.start.is_some())?;
        if let Some([lon, lat]) = o.start {
            if !(lon.abs() <= 180.0 && lat.abs() <= 90.0) {
                return Err(format!(
                    "start [{lon}, {lat}] is not [lon, lat] in degrees, e.g. [3.2215, 42.0467]"
                )
                .into());
            }
        }
        let de = EvaluateOptions::default();
        let evaluate = EvaluateOptions {
            beam_mode: match o.beam_mode.as_deref() {
                None => de.beam_mode,
                Some("equiangular") => swathplan_core::coverage::BeamMode::Equiangular,
                Some("equidistant") => swathplan_core::coverage::BeamMode::Equidistant,
                Some(m) => {
                    return Err(
                        format!("beamMode '{m}' is not one of equiangular, equidistant").into(),
                    )
                }
            },
            track_error_m: o.track_error_m.unwrap_or(de.track_error_m),
            seed: o.seed.unwrap_or(de.seed),
            // A wasm32 page can address 4 GB at most; the default leaves
            // room for the raster, mesh and exports beside the coverage grid,
            // so a too-large evaluation is refused with its estimate instead
            // of the tab running out of memory.
            max_memory_bytes: Some(
                o.max_memory_mb
                    .unwrap_or(DEFAULT_MAX_MEMORY_MB)
                    .saturating_mul(1 << 20),
            ),
            sounding: !o.no_soundings.unwrap_or(false),
        };
        evaluate.validate()?;
        let db = BundleOptions::default();
        let formats = match o.formats {
            Some(f) => f
                .iter()
                .map(|s| s.parse::<Format>())
                .collect::<Result<Vec<_>, _>>()?,
            None => db.formats,
        };
        let max_waypoints = o.max_waypoints.unwrap_or(db.max_waypoints);
        if max_waypoints < 3 {
            return Err(format!(
                "maxWaypoints {max_waypoints} is too small; the autopilot files need at least 3 items"
            )
            .into());
        }
        Ok(Settings {
            raster: RasterOptions {
                epsg,
                prj: o.prj,
                band: o.band.unwrap_or(1),
            },
            convention,
            plan: PlanOptions {
                config,
                start_lonlat: o.start,
                launch_lonlat: o.launch.clone().unwrap_or_default(),
                evaluate: (!o.no_evaluate.unwrap_or(false)).then_some(evaluate),
                order,
                ..PlanOptions::default()
            },
            bundle: BundleOptions {
                formats,
                max_waypoints,
            },
            dem_name: o.dem_name.unwrap_or_else(|| "depth raster".into()),
            roi_name: o.roi_name.unwrap_or_else(|| "ROI".into()),
            avoid,
            avoid_buffer_m,
            aperture_deg: o.aperture_deg,
            plan_name: o.plan_name.unwrap_or_else(|| "plan".into()),
        })
    }
}

/// The defaults the UI shows, in the options' own names and units: the
/// core's [`capabilities`](swathplan_core::capabilities::capabilities)
/// defaults under their option keys.
pub fn defaults() -> JsOptions {
    let d = swathplan_core::capabilities::capabilities().defaults;
    JsOptions {
        band: Some(d.band),
        values: Some(name(&d.values)),
        resolution_m: Some(d.resolution_m),
        beams: Some(d.beams),
        aperture_min_deg: Some(d.aperture_min_deg),
        aperture_max_deg: Some(d.aperture_max_deg),
        // A range by default: no fixed angle (`apertureDeg`), which
        // excludes the limits.
        draft_m: Some(d.draft_m),
        tide_m: Some(d.tide_m),
        speed_ms: Some(d.speed_ms),
        sound_speed_ms: Some(d.sound_speed_ms),
        ping_rate_max_hz: Some(d.ping_rate_max_hz),
        planner: Some(d.planner.into()),
        bands: Some(d.bands),
        face_factor: Some(d.face_factor),
        min_depth_m: Some(d.min_depth_m),
        min_region_faces: Some(d.min_region_faces),
        tree: Some(name(&d.tree)),
        aperture_per: Some(name(&d.aperture_per)),
        min_leg_m: Some(d.min_leg_m),
        depth_quantile: Some(d.depth_quantile),
        overlap: Some(d.overlap),
        turn_radius_m: Some(d.turn_radius_m),
        clearance_m: Some(d.clearance_m),
        run_in_m: Some(d.run_in_m),
        run_out_m: Some(d.run_out_m),
        reverse: Some(d.reverse),
        skip_lanes: Some(d.skip_lanes),
        crosslines_pct: Some(d.crosslines_pct),
        reserve_pct: Some(d.reserve_pct),
        vessels: Some(i64::from(d.vessels)),
        avoid_buffer_m: Some(d.avoid_buffer_m),
        no_evaluate: Some(false),
        beam_mode: Some(name(&d.beam_mode)),
        track_error_m: Some(d.track_error_m),
        seed: Some(d.seed),
        max_memory_mb: Some(DEFAULT_MAX_MEMORY_MB),
        no_soundings: Some(!d.sounding),
        formats: Some(d.formats.iter().map(|f| f.to_string()).collect()),
        max_waypoints: Some(d.max_waypoints),
        ..JsOptions::default()
    }
}

/// The serde name of a unit-variant option enum (`"bfs"`, `"equiangular"`).
fn name<T: Serialize>(v: &T) -> String {
    match serde_json::to_value(v) {
        Ok(serde_json::Value::String(s)) => s,
        other => unreachable!("not a unit variant: {other:?}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unset_options_take_the_core_defaults() {
        let s = Settings::try_from(JsOptions::default()).unwrap();
        let d = PlanConfig::default();
        assert_eq!(s.plan.config, d);
        // The one browser-specific default: the memory limit of wasm32.
        let e = EvaluateOptions {
            max_memory_bytes: Some(DEFAULT_MAX_MEMORY_MB << 20),
            ..EvaluateOptions::default()
        };
        assert_eq!(s.plan.evaluate, Some(e));
        assert_eq!(s.bundle, BundleOptions::default());
        // The defaults object converts to the same settings.
        let s2 = Settings::try_from(defaults()).unwrap();
        assert_eq!(s2.plan.config, d);
        assert_eq!(s2.plan.evaluate, s.plan.evaluate);
    }

    #[test]
    fn options_map_onto_the_core_settings() {
        let o: JsOptions = serde_json::from_str(
            r#"{"planner":"bf","resolutionM":0.1,"beams":512,"apertureMaxDeg":140,"depthBreaks":[10,20],"start":[-1.93,43.35],"noSoundings":true,"formats":["kml","shp"]}"#,
        )
        .unwrap();
        let s = Settings::try_from(o).unwrap();
        let c = &s.plan.config;
        assert_eq!(c.planner, Planner::Bf);
        assert_eq!(c.sensor.resolution_m, 0.1);
        assert_eq!(c.sensor.beams, 512);
        assert_eq!(c.sensor.aperture.limits(), (10.0, 140.0));
        assert_eq!(c.banding, Banding::Breaks(vec![10.0, 20.0]));
        assert_eq!(s.plan.start_lonlat, Some([-1.93, 43.35]));
        assert!(!s.plan.evaluate.unwrap().sounding);
        assert_eq!(s.bundle.formats, vec![Format::Kml, Format::Shp]);
    }

    #[test]
    fn bad_options_give_one_line_messages_naming_the_option() {
        let bad = |json: &str| {
            let o: JsOptions = serde_json::from_str(json).unwrap();
            Settings::try_from(o).unwrap_err().to_string()
        };
        // The core's message, naming the option key instead of a flag.
        assert_eq!(
            bad(r#"{"resolutionM":-1}"#),
            "resolution -1 m is not a positive number; set resolutionM to the target sounding spacing, e.g. 0.25"
        );
        assert!(bad(r#"{"planner":"zigzag"}"#).contains("unknown planner 'zigzag'"));
        assert!(bad(r#"{"formats":["gpx"]}"#).contains("valid formats: shp"));
        assert!(bad(r#"{"trackErrorM":-2}"#).contains("trackErrorM -2"));
        assert!(bad(r#"{"bands":2,"depthBreaks":[15]}"#).contains("only one of"));
        assert!(serde_json::from_str::<JsOptions>(r#"{"resolution":0.1}"#)
            .unwrap_err()
            .to_string()
            .contains("unknown field `resolution`"));
    }

    /// `apertureDeg` is a fixed-angle head for plan(); with the limits, or
    /// out of (0, 180), one line naming the option keys.
    #[test]
    fn aperture_deg_fixes_the_angle_and_excludes_the_limits() {
        let o: JsOptions = serde_json::from_str(r#"{"apertureDeg":120}"#).unwrap();
        let s = Settings::try_from(o).unwrap();
        assert_eq!(
            s.plan.config.sensor.aperture,
            ApertureSetting::Fixed { deg: 120.0 }
        );
        assert_eq!(s.aperture_deg, Some(120.0));
        let bad = |json: &str| {
            let o: JsOptions = serde_json::from_str(json).unwrap();
            Settings::try_from(o).unwrap_err().to_string()
        };
        let e = bad(r#"{"apertureDeg":120,"apertureMaxDeg":140}"#);
        assert!(
            e.starts_with("apertureDeg 120 (a fixed-angle sonar) cannot be combined with apertureMaxDeg 140; give apertureDeg alone"),
            "{e}"
        );
        assert!(!e.contains('\n') && !e.contains("--"), "{e}");
        for v in ["0", "180", "-3"] {
            let e = bad(&format!(r#"{{"apertureDeg":{v}}}"#));
            assert!(e.contains("give apertureDeg as an opening angle"), "{e}");
        }
    }

    #[test]
    fn avoid_takes_texts_or_named_texts() {
        let o: JsOptions = serde_json::from_str(
            r#"{"avoid":["POLYGON((0 0,1 0,1 1,0 0))",{"name":"cable.geojson","text":"{}"}],"avoidBufferM":5,"clearanceM":3}"#,
        )
        .unwrap();
        let s = Settings::try_from(o).unwrap();
        assert_eq!(s.avoid[0].0, "avoid area 1");
        assert_eq!(s.avoid[1], ("cable.geojson".into(), "{}".into()));
        assert_eq!(s.avoid_buffer_m, 5.0);
        assert_eq!(s.plan.config.clearance_m, 3.0);
        let bad = |json: &str| {
            let o: JsOptions = serde_json::from_str(json).unwrap();
            Settings::try_from(o).unwrap_err().to_string()
        };
        assert!(bad(r#"{"avoidBufferM":-1}"#).contains("avoidBufferM -1"));
        assert!(bad(r#"{"clearanceM":-1}"#).contains("clearanceM"));
    }

    /// Every setting a message can name (all but the TVU model, which the
    /// JavaScript API does not take) is an option key.
    #[test]
    fn every_setting_names_an_option() {
        let keys = serde_json::to_value(JsOptions::default()).unwrap();
        for s in Setting::ALL {
            if matches!(s, Setting::TvuFixed | Setting::TvuRange | Setting::TvuAngle) {
                continue;
            }
            assert!(
                keys.get(option_key(s)).is_some(),
                "{s:?}: no option {}",
                option_key(s)
            );
        }
    }
}
