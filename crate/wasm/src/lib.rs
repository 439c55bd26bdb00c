//! SwathPlan in WebAssembly: a thin wasm-bindgen adapter over
//! `swathplan-core`, for the browser worker (`web/`) and Node.
//!
//! Bytes and text in, plain JS values out; the options object is the CLI's
//! flags in camelCase ([`options::JsOptions`]), and a core error becomes a
//! `JsError` with the core's one-line message (a setting named by its
//! option key, `resolutionM`, where the CLI names its flag). `plan` keeps
//! its result so `exportPlan(format)` can hand out every file `swathplan
//! plan --out` writes, byte for byte (the same core function makes both).

pub mod options;

use js_sys::{Float32Array, Float64Array, Function, Object, Reflect, Uint32Array, Uint8Array};
use options::{JsOptions, Settings};
use std::cell::RefCell;
use swathplan_core::config::{Planner, Setting};
use swathplan_core::export::bundle::{plan_files, sortie_files, Format};
use swathplan_core::pipeline::{coverage_config, score, PlanOutput};
use swathplan_core::progress::Stage;
use swathplan_core::report::summary::Summary;
use swathplan_core::{Inputs, Progress};
use wasm_bindgen::prelude::*;

/// A one-line failure message, thrown as a JS `Error`.
#[derive(Debug)]
pub struct Failure(pub String);

impl From<Failure> for JsError {
    fn from(f: Failure) -> JsError {
        JsError::new(&f.0)
    }
}

impl From<String> for Failure {
    fn from(s: String) -> Failure {
        Failure(s)
    }
}

/// The last planned result, for `exportPlan`.
struct LastPlan {
    inputs: Inputs,
    out: PlanOutput,
    files: Vec<(String, Vec<u8>)>,
}

thread_local! {
    static LAST: RefCell<Option<LastPlan>> = const { RefCell::new(None) };
}

/// The TypeScript types of the API. Option keys, summary keys and planner
/// names are checked against the Rust types by the tests below.
pub const TS_TYPES: &str = r#"
export type PlannerName = 'bf' | 'mdbf' | 'nuc' | 'mdnuc' | 'mdnuc+' | 'adaptive';
/** The CLI's flags in camelCase; unset ones take the CLI defaults (see `defaults()`). */
export interface SwathPlanOptions {
  band?: number; values?: 'auto' | 'depth' | 'elevation'; crs?: string; prj?: string;
  demName?: string; roiName?: string;
  resolutionM?: number; beams?: number; apertureMinDeg?: number; apertureMaxDeg?: number;
  /** A fixed-angle sonar's one opening angle (0–180°) set on every leg, not with apertureMinDeg/apertureMaxDeg;
   *  in evaluate(), the aperture of features without aperture_deg. */
  apertureDeg?: number;
  draftM?: number; tideM?: number; speedMs?: number;
  /** Sound speed in water, m/s (default 1500): the two-way travel time of the pings. */
  soundSpeedMs?: number;
  /** The sonar's top ping rate, Hz (default 50): survey legs slow to min(speedMs, resolutionM · min(this, c/2R)). */
  pingRateMaxHz?: number;
  planner?: PlannerName; transitSpeedMs?: number; depthBreaks?: number[]; bands?: number; quantileBands?: number;
  faceFactor?: number; headingDeg?: number; start?: [number, number]; minDepthM?: number; maxLegM?: number;
  /** Sail the whole plan in the opposite order (legs renumbered 1..n along it). */
  reverse?: boolean;
  /** Start at survey leg N (1-based) or at the end nearest a corner of the area. */
  firstLine?: number | 'ne' | 'nw' | 'se' | 'sw';
  /** Resume at this leg id of the full plan, from `start` (required): legs keep their ids, the transit there is leg 0. */
  resumeFrom?: number;
  /** The back-and-forth planners visit their lanes in a skip order so every U-turn is at least 2 × turnRadiusM wide. */
  skipLanes?: boolean;
  minRegionFaces?: number; tree?: 'bfs' | 'comb'; aperturePer?: 'region' | 'leg'; minLegM?: number;
  depthQuantile?: number; overlap?: number; turnRadiusM?: number;
  clearanceM?: number; runInM?: number; runOutM?: number; avoid?: (string | { name: string; text: string })[]; avoidBufferM?: number;
  /** Crosslines across the main scheme totalling at least this % of its survey length (0–100; default 0 = none). */
  crosslinesPct?: number;
  /** The most one sortie may last (minutes) and/or sail (km), reserve included; off by default (no split into sorties). */
  enduranceMin?: number; enduranceKm?: number;
  /** Share of the endurance kept back, % (default 20). */
  reservePct?: number;
  /** Vessels sharing the survey (default 1). */
  vessels?: number;
  /** Launch points [lon, lat]: one for every vessel or one per vessel (default: `start`, else the plan's first point). */
  launch?: [number, number][];
  order?: 'exclusive' | 'special' | '1a' | '1b' | '2';
  noEvaluate?: boolean; beamMode?: 'equiangular' | 'equidistant'; trackErrorM?: number; seed?: number;
  maxMemoryMb?: number; noSoundings?: boolean;
  formats?: string[]; maxWaypoints?: number;
  planName?: string;
}
/** Called at each stage step (a name of `capabilities().stages`); returning `false` cancels the run. */
export type ProgressCallback = (stage: string, fraction: number) => boolean | void;
export interface RegionSummary {
  id: number; depth_min_m: number; depth_mean_m: number; depth_max_m: number; aperture_deg: number;
  faces: number; clamped: boolean; swath_mean_m: number; face_side_m: number;
}
export interface ApertureStep { leg_id: number; aperture_deg: number; at_lon: number; at_lat: number }
export interface TvuModel { fixed_m: number; range_fraction: number; angle_deg: number }
export interface Compliance {
  order: string; coverage_target_pct: number; passes_required: number; coverage_achieved_pct: number;
  cells_meeting_pct: number; meets_coverage: boolean; gap_area_m2: number; gaps: number; largest_gap_m2: number;
  tvu_ok_pct: number | null; tvu_samples: number; tvu_worst_ratio: number | null; tvu_model: TvuModel;
  compliant: boolean;
}
/** `summary.json` → `crosslines` (only with crosslinesPct > 0). */
export interface CrosslineSummary {
  requested_pct: number; heading_deg: number; legs: number; length_m: number; main_scheme_m: number; share_pct: number;
  main_lines: number; main_lines_crossed: number; not_crossed: number[]; min_line_m: number;
  depth_min_m: number | null; depth_max_m: number | null;
}
/** One sortie of one vessel (`summary.json` → `sorties.vessels[].sorties[]`; times in s). */
export interface SortieInfo {
  sortie: number; duration_s: number; length_m: number; survey_s: number; transit_s: number;
  legs: number; survey_legs: number; first_leg: number; last_leg: number;
}
/** One vessel's share (`launch` in the projected CRS). */
export interface VesselSummary {
  vessel: number; launch: [number, number]; sorties: SortieInfo[]; survey_s: number; transit_s: number;
  duration_s: number; length_m: number; legs: number; survey_legs: number;
}
/** `summary.json` → `sorties` (only with enduranceMin, enduranceKm or vessels above 1). */
export interface SortieSummary {
  endurance_min: number | null; endurance_km: number | null; reserve_pct: number;
  budget_s: number | null; budget_m: number | null; vessels: VesselSummary[]; sorties: number;
  unsplit_s: number; total_s: number; survey_s: number; transit_s: number; transit_share: number;
  makespan_s: number; balance: number; cut_legs: number;
  /** How the fleet's work is shared (newer cores): one vessel, sectors around a shared launch point, or stretches of the plan's order. */
  parts?: 'one' | 'sectors' | 'plan_order';
}
export interface InfillSummary { gap_area_before_m2: number; combined_coverage_pct: number | null; combined_gap_area_m2: number | null }
export interface SafetySummary {
  samples: number; min_depth_m: number | null; required_depth_m: number; closest_approach_m: number | null;
  clearance_m: number; max_sample_spacing_m: number; runs_cut: number; cut_m: number; reroutes: number; pieces_dropped: number; dropped_m: number;
}
/** The run-ins and run-outs (`runInM`, `runOutM`). */
export interface RunInOutSummary {
  run_in_m: number; run_out_m: number; lines: number; run_ins: number; run_outs: number; shortened: number;
  shortest_m: number | null; pauses: number; unjoined: number;
}
export interface AvoidSummary { name: string; area_m2: number; removed_m2: number }
/** One cell of the adaptive planner's area decomposition (`heading_deg` from grid north). */
export interface CellSummary { id: number; heading_deg: number; area_m2: number; lines: number; at_lon: number; at_lat: number }
/** `summary.json` of the CLI (keys as written there); the coverage keys only when evaluated. */
export interface Summary {
  planner: PlannerName; resolution_m: number; beams: number; footprint_width_m: number; regions: RegionSummary[];
  gates: number; aperture_changes: number; legs: number; survey_legs: number; path_length_m: number;
  path_lower_bound_m: number; path_over_lower_bound: number | null; path_efficiency: number | null;
  survey_length_m: number; survey_time_s: number; plan_ms: number; face_side_m: number; mesh_faces: number;
  heading_deg: number; parts: number; aperture_min_deg: number; aperture_max_deg: number;
  aperture_fixed_deg: number | null; speed_ms: number;
  ping_rate_max_hz: number; sound_speed_ms: number; slowed_survey_legs: number; min_survey_speed_ms: number | null;
  reversed: boolean; first_line: string | null; resumed_from_leg: number | null; skip_lanes: boolean;
  draft_m: number; tide_m: number; min_depth_m: number; epsg: number | null; value_convention: string | null;
  warnings: string[]; aperture_schedule: ApertureStep[]; waypoints: number | null; waypoints_dropped: number | null;
  thinning_tolerance_m: number | null; thinning_swath_exponent: number | null; thinning_coverage_cost_pp: number | null;
  coverage_pct?: number; sounding_coverage_pct?: number; overlap_pct?: number; soundings_per_cell?: number;
  valid_cells?: number; gap_area_m2?: number; evaluate_ms?: number;
  turns: number; compliance: Compliance | null; infill: InfillSummary | null;
  crosslines?: CrosslineSummary;
  sorties?: SortieSummary;
  safety: SafetySummary; run_in_out: RunInOutSummary; avoid: AvoidSummary[]; cells: CellSummary[];
}
/** A GeoJSON FeatureCollection (RFC 7946, WGS 84). */
export interface FeatureCollection<P = Record<string, unknown>> {
  type: 'FeatureCollection'; bbox?: number[];
  features: { type: 'Feature'; geometry: { type: string; coordinates: any }; properties: P }[];
}
/** Properties of a leg of plan.geojson. */
export interface LegProperties {
  leg_id: number; logging: boolean; kind: 'survey' | 'transit' | 'run_in' | 'run_out' | 'crossline'; region: number | null; aperture_deg: number; depth_min_m: number;
  depth_max_m: number; length_m: number; heading_deg: number; speed_ms: number; [key: string]: unknown;
}
export interface CoverageGrid { width: number; height: number; cellM: number; x0: number; y0: number; cells: Uint8Array }
export interface PlanResult {
  summary: Summary;
  /** plan.geojson: the legs. */
  legs: FeatureCollection<LegProperties>;
  roi: FeatureCollection;
  /** 0 outside, 1 gap, 2 one pass, 3 overlap; null with noEvaluate. */
  coverage: CoverageGrid | null;
  regions: { triangles: Float64Array; faceRegion: Uint32Array; gates: Float64Array };
  notes: string[];
}
export interface CompareResult { rows: Summary[]; table: string; notes: string[] }
export interface RasterInfo {
  epsg: number; proj4: string; crsName: string; width: number; height: number;
  x0: number; y0: number; dx: number; dy: number; depth: Float32Array;
  minM: number; maxM: number; notes: string[]; resampledFrom: number | null; footprint: string;
}
export interface SceneResult { tif: Uint8Array; roi: string; depthBreaks: number[]; bands: number | null }
/** What the core offers (`swathplan capabilities --json`, with `keys` for its `flags`). */
export interface Capabilities {
  version: string;
  planners: { name: PlannerName; label: string; description: string }[];
  formats: { name: string; file: string }[];
  orders: string[]; stages: string[];
  settings: { id: string; noun: string }[];
  /** Defaults under the core's setting ids (`resolution_m`), not the option keys. */
  defaults: Record<string, number | string | boolean | string[]>;
  /** The option key of each setting id (`resolution_m` → `resolutionM`). */
  keys: Record<string, string>;
}
"#;

#[wasm_bindgen(typescript_custom_section)]
const TS_SECTION: &str = TS_TYPES;

#[wasm_bindgen(start)]
pub fn start() {
    console_error_panic_hook::set_once();
}

/// Progress to a JS callback `(stage, fraction) => boolean | undefined`;
/// returning `false` cancels the run. Calls are thinned to every 1 % or a
/// new stage. Notes are collected for the result.
struct JsProgress {
    cb: Option<Function>,
    last: (String, f64),
    notes: Vec<String>,
}

impl JsProgress {
    fn new(cb: Option<Function>) -> Self {
        JsProgress {
            cb,
            last: (String::new(), -1.0),
            notes: Vec::new(),
        }
    }
}

impl Progress for JsProgress {
    fn update(&mut self, stage: Stage, fraction: f64) -> bool {
        let stage = stage.as_str();
        let Some(cb) = &self.cb else { return true };
        if self.last.0 == stage && (fraction - self.last.1).abs() < 0.01 && fraction < 1.0 {
            return true;
        }
        self.last = (stage.to_string(), fraction);
        match cb.call2(
            &JsValue::NULL,
            &JsValue::from_str(stage),
            &JsValue::from_f64(fraction),
        ) {
            Ok(v) => v.as_bool() != Some(false),
            // A throwing callback cancels too.
            Err(_) => false,
        }
    }

    fn message(&mut self, text: &str) {
        self.notes.push(text.to_string());
    }
}

fn settings(options: JsValue) -> Result<Settings, Failure> {
    let o: JsOptions = if options.is_undefined() || options.is_null() {
        JsOptions::default()
    } else {
        non_finite_check(&options)?;
        // Through JSON text: serde-wasm-bindgen reads only the known keys of
        // an object, so a misspelt option would be silently ignored.
        let text: String = js_sys::JSON::stringify(&options)
            .map_err(|_| Failure("options: not a plain object".into()))?
            .into();
        serde_json::from_str(&text).map_err(|e| Failure(format!("options: {e}")))?
    };
    Settings::try_from(o).map_err(|e| Failure(e.to_string()))
}

/// JSON has no NaN or infinity: `JSON.stringify` would turn
/// `{ resolutionM: NaN }` into `null`, i.e. silently into the default.
/// Refuse such numbers by name instead.
fn non_finite_check(options: &JsValue) -> Result<(), Failure> {
    if !options.is_object() {
        return Ok(());
    }
    let non_finite = |v: &JsValue| v.as_f64().filter(|x| !x.is_finite());
    for entry in js_sys::Object::entries(&js_sys::Object::from(options.clone())).iter() {
        let pair = js_sys::Array::from(&entry);
        let (key, value) = (pair.get(0).as_string().unwrap_or_default(), pair.get(1));
        let found = if js_sys::Array::is_array(&value) {
            js_sys::Array::from(&value)
                .iter()
                .find_map(|x| non_finite(&x))
        } else {
            non_finite(&value)
        };
        if let Some(x) = found {
            return Err(Failure(format!(
                "options: {key} holds {x}, not a finite number; give a number such as the CLI's default"
            )));
        }
    }
    Ok(())
}

/// A core error as this API says it: a setting named by its option key,
/// anything else prefixed with the name of the input it concerns.
fn core_failure(e: swathplan_core::Error, s: &Settings, roi: bool) -> Failure {
    match e.config_error() {
        Some(c) => Failure(c.message(&options::option_key)),
        None => Failure(e.located(&s.dem_name, roi.then_some(s.roi_name.as_str()))),
    }
}

fn load(dem: &[u8], roi: Option<&str>, s: &Settings) -> Result<Inputs, Failure> {
    Inputs::load(dem, &s.raster, s.convention, roi).map_err(|e| core_failure(e, s, roi.is_some()))
}

/// [`load`], then the no-go areas of `avoid` cut from the ROI (`plan`,
/// `compare`).
fn load_planning(dem: &[u8], roi: Option<&str>, s: &Settings) -> Result<Inputs, Failure> {
    let mut inputs = load(dem, roi, s)?;
    for (name, text) in &s.avoid {
        inputs
            .add_avoid(text, name, s.avoid_buffer_m)
            .map_err(|e| core_failure(e, s, roi.is_some()))?;
    }
    Ok(inputs)
}

fn run_plan(
    inputs: &Inputs,
    opts: &swathplan_core::PlanOptions,
    s: &Settings,
    roi: bool,
    p: &mut JsProgress,
) -> Result<PlanOutput, Failure> {
    swathplan_core::plan(inputs, opts, p).map_err(|e| core_failure(e, s, roi))
}

fn set(obj: &Object, key: &str, v: impl Into<JsValue>) -> Result<(), Failure> {
    Reflect::set(obj, &JsValue::from_str(key), &v.into())
        .map(|_| ())
        .map_err(|_| Failure(format!("internal: cannot set {key}")))
}

/// Serialises through JSON so the JS value has exactly the keys and values
/// of the CLI's JSON files (a non-finite number is `null` there, as in the
/// file). serde-wasm-bindgen's direct conversion measured slower on
/// typical results (×1.2–2.2, under Node) and faster only on
/// multi-megabyte leg sets (×0.6), so JSON text stays.
fn json_value<T: serde::Serialize>(v: &T) -> Result<JsValue, Failure> {
    let text = serde_json::to_string(v).map_err(|e| Failure(e.to_string()))?;
    js_sys::JSON::parse(&text).map_err(|_| Failure("internal: JSON.parse failed".into()))
}

fn strings(v: &[String]) -> js_sys::Array {
    v.iter().map(|s| JsValue::from_str(s)).collect()
}

/// The core's capabilities (planners with labels and descriptions, export
/// formats, S-44 orders, progress stages, defaults under the core's setting
/// ids) plus `keys`: the option key of each setting id. The same value
/// `swathplan capabilities --json` prints, with `keys` for its `flags`.
#[wasm_bindgen(unchecked_return_type = "Capabilities")]
pub fn capabilities() -> Result<JsValue, JsError> {
    #[derive(serde::Serialize)]
    struct WithKeys {
        #[serde(flatten)]
        core: swathplan_core::capabilities::Capabilities,
        keys: std::collections::BTreeMap<&'static str, String>,
    }
    let c = WithKeys {
        core: swathplan_core::capabilities::capabilities(),
        keys: Setting::ALL
            .iter()
            .map(|&s| (s.id(), options::option_key(s)))
            .collect(),
    };
    Ok(json_value(&c)?)
}

/// The planners, in the order `swathplan compare` runs them.
#[wasm_bindgen]
pub fn planners() -> Vec<String> {
    swathplan_core::capabilities::capabilities()
        .planners
        .iter()
        .map(|p| p.name.to_string())
        .collect()
}

/// The export formats of `exportPlan` (the CLI's `--format` names), plus
/// `summary`, `roi`, `coverage` (GeoTIFF) and `png`.
#[wasm_bindgen]
pub fn formats() -> Vec<String> {
    swathplan_core::capabilities::capabilities()
        .formats
        .iter()
        .map(|f| f.name.to_string())
        .chain(["summary", "roi", "coverage", "png"].map(String::from))
        .collect()
}

/// The options object with every default filled in (what the CLI uses when
/// a flag is not given).
#[wasm_bindgen(unchecked_return_type = "SwathPlanOptions")]
pub fn defaults() -> Result<JsValue, JsError> {
    Ok(json_value(&options::defaults())?)
}

/// The proj4 definition of an EPSG code (from the bundled EPSG table).
#[wasm_bindgen(js_name = proj4Def)]
pub fn proj4_def(epsg: u32) -> Result<String, JsError> {
    let crs =
        swathplan_core::input::crs::Crs::from_epsg(epsg).map_err(|e| Failure(e.to_string()))?;
    Ok(crs.proj4().to_string())
}

/// Reads a raster for display: `{ epsg, proj4, crsName, width, height,
/// x0, y0 (top-left corner), dx, dy, depth: Float32Array (positive down,
/// NaN = no data, row 0 north), minM, maxM, notes, resampledFrom,
/// footprint (GeoJSON, WGS 84) }`. Geographic rasters come back resampled
/// into UTM, as they are planned.
#[wasm_bindgen(js_name = loadRaster, unchecked_return_type = "RasterInfo")]
pub fn load_raster(
    dem: &[u8],
    #[wasm_bindgen(unchecked_optional_param_type = "SwathPlanOptions")] options: JsValue,
) -> Result<JsValue, JsError> {
    let s = settings(options)?;
    let inputs = load(dem, None, &s)?;
    let d = &inputs.depth;
    let o = Object::new();
    set(&o, "epsg", inputs.crs.epsg())?;
    set(&o, "proj4", inputs.crs.proj4())?;
    set(&o, "crsName", inputs.crs.name())?;
    set(&o, "width", d.width as u32)?;
    set(&o, "height", d.height as u32)?;
    set(&o, "dx", d.dx)?;
    set(&o, "dy", d.dy)?;
    let b = d.bounds();
    set(&o, "x0", b[0] + d.origin[0])?;
    set(&o, "y0", b[3] + d.origin[1])?;
    set(&o, "depth", Float32Array::from(&d.depth[..]))?;
    set(&o, "minM", d.stats.min_m)?;
    set(&o, "maxM", d.stats.max_m)?;
    set(&o, "notes", strings(&inputs.notes))?;
    set(
        &o,
        "resampledFrom",
        inputs.resampled_from.map_or(JsValue::NULL, JsValue::from),
    )?;
    let fp = swathplan_core::export::geojson::polygons_geojson(&inputs.roi_proj, &inputs.crs)
        .map_err(|e| Failure(e.to_string()))?;
    set(&o, "footprint", fp.to_string())?;
    Ok(o.into())
}

/// Coverage for display, at most 2048 cells a side: `cells` is 0 outside
/// the ROI or on land, 1 gap, 2 one pass, 3 overlap; a block shows a gap if
/// any of its cells is one, so small gaps stay visible.
fn coverage_display(
    inputs: &Inputs,
    cov: &swathplan_core::coverage::Coverage,
) -> Result<Object, Failure> {
    let g = &cov.grid;
    let k = g.width.max(g.height).div_ceil(2048).max(1);
    let (w, h) = (g.width.div_ceil(k), g.height.div_ceil(k));
    let mut cells = vec![0u8; w * h];
    let mut line = vec![0u16; g.width];
    for r in 0..g.height {
        cov.passes.row(r, &mut line);
        for c in 0..g.width {
            let i = r * g.width + c;
            if !cov.valid.get(i) {
                continue;
            }
            let v = match line[c] {
                0 => 1u8,
                1 => 2,
                _ => 3,
            };
            let cell = &mut cells[(r / k) * w + c / k];
            *cell = match (*cell, v) {
                (1, _) | (_, 1) => 1,
                (a, b) => a.max(b),
            };
        }
    }
    let o = Object::new();
    let origin = inputs.depth.origin;
    set(&o, "width", w as u32)?;
    set(&o, "height", h as u32)?;
    set(&o, "cellM", g.cell_m * k as f64)?;
    set(&o, "x0", g.x0 - g.cell_m / 2.0 + origin[0])?;
    set(&o, "y0", g.y0 + g.cell_m / 2.0 + origin[1])?;
    set(&o, "cells", Uint8Array::from(&cells[..]))?;
    Ok(o)
}

/// Regions (mesh triangles by region) and gates, projected coordinates.
fn regions_display(inputs: &Inputs, out: &PlanOutput) -> Result<Object, Failure> {
    let m = &out.plan.mesh;
    let o = inputs.depth.origin;
    let mut tri = Vec::with_capacity(m.faces.len() * 6);
    for f in &m.faces {
        for &v in f {
            let p = m.vertices[v as usize];
            tri.extend([p[0] + o[0], p[1] + o[1]]);
        }
    }
    let mut gates = Vec::with_capacity(out.plan.gates.len() * 4);
    for g in &out.plan.gates {
        for p in g.edge_local {
            gates.extend([p[0] + o[0], p[1] + o[1]]);
        }
    }
    let r = Object::new();
    set(&r, "triangles", Float64Array::from(&tri[..]))?;
    set(
        &r,
        "faceRegion",
        Uint32Array::from(&out.plan.face_region[..]),
    )?;
    set(&r, "gates", Float64Array::from(&gates[..]))?;
    Ok(r)
}

/// Plans: `{ summary, legs, coverage, regions, roi, notes }` where
/// `summary` has the keys and values of the CLI's `summary.json`, `legs`
/// is the FeatureCollection of `plan.geojson` and `coverage` the grid for
/// display (`null` with `noEvaluate`). The result stays for `exportPlan`.
#[wasm_bindgen(unchecked_return_type = "PlanResult")]
pub fn plan(
    dem: &[u8],
    roi: Option<String>,
    #[wasm_bindgen(unchecked_optional_param_type = "SwathPlanOptions")] options: JsValue,
    #[wasm_bindgen(unchecked_optional_param_type = "ProgressCallback")] progress: Option<Function>,
) -> Result<JsValue, JsError> {
    let s = settings(options)?;
    let inputs = load_planning(dem, roi.as_deref(), &s)?;
    let mut p = JsProgress::new(progress);
    p.notes.extend(inputs.notes.iter().cloned());
    let out = run_plan(&inputs, &s.plan, &s, roi.is_some(), &mut p)?;
    p.notes
        .extend(out.summary.warnings.iter().map(|w| format!("warning: {w}")));
    let (files, summary) = plan_files(&out, &inputs, &s.bundle, s.plan.evaluate.as_ref(), &mut p)
        .map_err(|e| Failure(e.to_string()))?;
    let legs = swathplan_core::export::geojson::legs_geojson(&out.plan.legs, &inputs.crs)
        .map_err(|e| Failure(format!("exporting plan.geojson: {e}")))?;
    let roi_gj = swathplan_core::export::geojson::polygons_geojson(&inputs.roi_proj, &inputs.crs)
        .map_err(|e| Failure(format!("exporting roi.geojson: {e}")))?;
    let o = Object::new();
    set(&o, "summary", json_value(&summary)?)?;
    set(&o, "legs", json_value(&legs)?)?;
    set(&o, "roi", json_value(&roi_gj)?)?;
    set(
        &o,
        "coverage",
        match &out.coverage {
            Some(c) => coverage_display(&inputs, c)?.into(),
            None => JsValue::NULL,
        },
    )?;
    set(&o, "regions", regions_display(&inputs, &out)?)?;
    set(&o, "notes", strings(&p.notes))?;
    LAST.with(|l| *l.borrow_mut() = Some(LastPlan { inputs, out, files }));
    Ok(o.into())
}

/// One file of the last `plan`: a `formats()` name; `shp` is a zip of the
/// shapefile set (`plan.shp .shx .dbf .prj .cpg`), `sorties` (a plan split
/// into sorties: `enduranceMin`, `enduranceKm`, `vessels`) a zip of every
/// sortie's folder (`vessel1/sortie01/plan.rtz`, …) and `sorties.csv`; the
/// other formats, and every member of the zips, are the very bytes
/// `swathplan plan --out` writes for the same inputs.
#[wasm_bindgen(js_name = exportPlan)]
pub fn export_plan(format: &str) -> Result<Vec<u8>, JsError> {
    LAST.with(|l| {
        let l = l.borrow();
        let Some(last) = l.as_ref() else {
            return Err(Failure("no plan yet; run plan() before exportPlan()".into()).into());
        };
        let file = |name: &str| -> Result<Vec<u8>, JsError> {
            last.files
                .iter()
                .find(|(n, _)| n == name)
                .map(|(_, b)| b.clone())
                .ok_or_else(|| {
                    Failure(format!(
                        "{name} was not made (not in the plan's formats, or the plan has no legs or no evaluation)"
                    ))
                    .into()
                })
        };
        match format {
            "summary" => file("summary.json"),
            "roi" => file("roi.geojson"),
            "coverage" => file("coverage.tif"),
            "png" => Ok(swathplan_core::export::picture::plan_png(&last.out, &last.inputs, 1400, false)
                .map_err(|e| Failure(format!("rendering plan.png: {e}")))?),
            "shp" => {
                let members: Vec<(String, Vec<u8>)> = last
                    .files
                    .iter()
                    .filter(|(n, _)| {
                        [".shp", ".shx", ".dbf", ".prj", ".cpg"]
                            .iter()
                            .any(|e| n == &format!("plan{e}"))
                    })
                    .cloned()
                    .collect();
                if members.is_empty() {
                    return file("plan.shp");
                }
                Ok(swathplan_core::export::zip::zip(&members)
                    .map_err(|e| Failure(format!("exporting plan.zip: {e}")))?)
            }
            "sorties" => {
                let members = sortie_files(&last.files);
                if members.is_empty() {
                    return Err(Failure(
                        "sorties.zip was not made: the plan is not split into sorties; set enduranceMin, enduranceKm or vessels above 1 and plan again".into(),
                    )
                    .into());
                }
                Ok(swathplan_core::export::zip::zip(&members)
                    .map_err(|e| Failure(format!("exporting sorties.zip: {e}")))?)
            }
            f => {
                let f: Format = f.parse::<Format>().map_err(|e| {
                    Failure(format!("{e}, summary, roi, coverage, png, sorties"))
                })?;
                file(f.file_name())
            }
        }
    })
}

/// All planners on the same inputs: `{ rows: [summary…], table }`, the rows
/// and Markdown table of `swathplan compare --json` / `swathplan compare`.
#[wasm_bindgen(unchecked_return_type = "CompareResult")]
pub fn compare(
    dem: &[u8],
    roi: Option<String>,
    #[wasm_bindgen(unchecked_optional_param_type = "SwathPlanOptions")] options: JsValue,
    #[wasm_bindgen(unchecked_optional_param_type = "ProgressCallback")] progress: Option<Function>,
) -> Result<JsValue, JsError> {
    let s = settings(options)?;
    let inputs = load_planning(dem, roi.as_deref(), &s)?;
    let mut p = JsProgress::new(progress);
    let mut rows: Vec<Summary> = Vec::new();
    for planner in Planner::ALL {
        p.message(&format!("planning with {}", planner.as_str()));
        let mut opts = s.plan.clone();
        opts.config.planner = planner;
        rows.push(run_plan(&inputs, &opts, &s, roi.is_some(), &mut p)?.summary);
    }
    let o = Object::new();
    set(&o, "rows", json_value(&rows)?)?;
    set(
        &o,
        "table",
        swathplan_core::report::summary::compare_table(&rows),
    )?;
    set(&o, "notes", strings(&p.notes))?;
    Ok(o.into())
}

/// Scores a line plan (GeoJSON LineStrings, `aperture_deg` per feature or
/// the `apertureDeg` option): the report of `swathplan evaluate --json`.
#[wasm_bindgen]
pub fn evaluate(
    dem: &[u8],
    roi: Option<String>,
    lines_geojson: &str,
    #[wasm_bindgen(unchecked_optional_param_type = "SwathPlanOptions")] options: JsValue,
    #[wasm_bindgen(unchecked_optional_param_type = "ProgressCallback")] progress: Option<Function>,
) -> Result<JsValue, JsError> {
    let s = settings(options)?;
    let inputs = load(dem, roi.as_deref(), &s)?;
    let cfg = &s.plan.config;
    let legs = swathplan_core::route::lines::parse_lines(
        lines_geojson,
        &inputs.crs,
        s.aperture_deg,
        cfg.speed_ms,
    )
    .map_err(|e| Failure(format!("{}: {e}", s.plan_name)))?;
    let mut p = JsProgress::new(progress);
    let eval = s.plan.evaluate.clone().unwrap_or_default();
    let (_, cs) = score(&inputs, &legs, &coverage_config(cfg, &eval), &mut p)
        .map_err(|e| core_failure(e, &s, roi.is_some()))?;
    let report =
        swathplan_core::report::summary::evaluation_report(&s.plan_name, &cfg.sensor, &legs, &cs);
    Ok(json_value(&report)?)
}

/// A synthetic seabed (`saddle`, `shaft`, `harbour`): `{ tif: Uint8Array,
/// roi (GeoJSON, WGS 84), depthBreaks, bands }`, the files of
/// `swathplan scene KIND --out … --roi-out …`.
#[wasm_bindgen(unchecked_return_type = "SceneResult")]
pub fn scene(kind: &str, scale: Option<f64>, cell_m: Option<f64>) -> Result<JsValue, JsError> {
    use swathplan_core::input::scene::{scene, SceneKind, SCENE_EPSG};
    let k: SceneKind = kind
        .parse()
        .map_err(|e: swathplan_core::input::scene::SceneError| Failure(e.to_string()))?;
    let sc = scene(k, scale.unwrap_or(1.0), cell_m).map_err(|e| Failure(e.to_string()))?;
    let tif = swathplan_core::input::raster::write_raster_f32(&sc.raster, -9999.0)
        .map_err(|e| Failure(e.to_string()))?;
    let crs = swathplan_core::input::crs::Crs::from_epsg(SCENE_EPSG)
        .map_err(|e| Failure(e.to_string()))?;
    let roi = swathplan_core::export::geojson::polygons_geojson(
        &geo::MultiPolygon(vec![sc.roi.clone()]),
        &crs,
    )
    .map_err(|e| Failure(e.to_string()))?;
    let o = Object::new();
    set(&o, "tif", Uint8Array::from(&tif[..]))?;
    set(&o, "roi", roi.to_string())?;
    set(&o, "depthBreaks", json_value(&sc.depth_breaks_m)?)?;
    set(
        &o,
        "bands",
        sc.bands.map_or(JsValue::NULL, |b| JsValue::from(b as u32)),
    )?;
    Ok(o.into())
}

#[cfg(test)]
mod tests {
    use super::TS_TYPES;
    use std::collections::BTreeSet;

    /// The keys of `export interface NAME { … }` (top level only), with
    /// whether each is optional.
    fn ts_keys(name: &str) -> Vec<(String, bool)> {
        let start = TS_TYPES
            .find(&format!("export interface {name} {{"))
            .unwrap_or_else(|| panic!("no interface {name}"));
        let body = &TS_TYPES[start..];
        let body = &body[body.find('{').unwrap() + 1..];
        let (mut depth, mut keys, mut word) = (0i32, Vec::new(), String::new());
        let mut chars = body.chars().peekable();
        while let Some(c) = chars.next() {
            match c {
                '{' | '(' | '[' | '<' => depth += 1,
                '}' | ')' | ']' | '>' if depth == 0 => break,
                '}' | ')' | ']' | '>' => depth -= 1,
                _ => {}
            }
            if depth == 0 && (c.is_alphanumeric() || c == '_') {
                word.push(c);
                continue;
            }
            if depth == 0 && !word.is_empty() {
                let optional = c == '?';
                if c == ':' || (optional && chars.peek() == Some(&':')) {
                    keys.push((word.clone(), optional));
                }
            }
            word.clear();
        }
        keys
    }

    fn object_keys(v: &serde_json::Value) -> BTreeSet<String> {
        v.as_object().unwrap().keys().cloned().collect()
    }

    /// The keys of a value of TS interface `name`: every key it has is in
    /// the interface, and every required key of the interface is in it.
    fn check_keys(name: &str, v: &serde_json::Value) {
        let ts = ts_keys(name);
        let all: BTreeSet<String> = ts.iter().map(|k| k.0.clone()).collect();
        let required: BTreeSet<String> = ts.iter().filter(|k| !k.1).map(|k| k.0.clone()).collect();
        let rust = object_keys(v);
        assert!(
            rust.is_subset(&all),
            "{name}: {:?} not in TS",
            rust.difference(&all).collect::<Vec<_>>()
        );
        assert!(
            required.is_subset(&rust),
            "{name}: {:?} not in Rust",
            required.difference(&rust).collect::<Vec<_>>()
        );
    }

    /// The half-size harbour scene, its ROI as GeoJSON text, loaded.
    fn harbour(scale: f64) -> (swathplan_core::Inputs, String) {
        use swathplan_core::input::scene::{scene, SceneKind};
        let s = scene(SceneKind::Harbour, scale, None).unwrap();
        let crs = swathplan_core::input::crs::Crs::from_epsg(s.raster.epsg.unwrap()).unwrap();
        let roi = swathplan_core::export::geojson::polygons_geojson(
            &geo::MultiPolygon(vec![s.roi.clone()]),
            &crs,
        )
        .unwrap()
        .to_string();
        let inputs =
            swathplan_core::Inputs::from_raster(s.raster, Default::default(), Some(&roi)).unwrap();
        (inputs, roi)
    }

    /// A plan split into sorties (options as the page sends them): the
    /// summary's `sorties` block matches its TS types, and the files the
    /// sorties zip takes are every sortie folder's route files and
    /// sorties.csv, the sorties the summary counts, nothing else.
    #[test]
    fn a_split_plan_has_typed_sorties_and_their_files() {
        let (inputs, _) = harbour(0.4);
        let o: crate::options::JsOptions = serde_json::from_str(
            r#"{"resolutionM":0.5,"enduranceMin":15,"vessels":2,"noSoundings":true}"#,
        )
        .unwrap();
        let s = crate::options::Settings::try_from(o).unwrap();
        let out = swathplan_core::plan(&inputs, &s.plan, &mut swathplan_core::NoProgress).unwrap();
        let (files, summary) = swathplan_core::export::bundle::plan_files(
            &out,
            &inputs,
            &s.bundle,
            s.plan.evaluate.as_ref(),
            &mut swathplan_core::NoProgress,
        )
        .unwrap();
        let v = serde_json::to_value(&summary).unwrap();
        check_keys("Summary", &v);
        let sv = &v["sorties"];
        check_keys("SortieSummary", sv);
        check_keys("VesselSummary", &sv["vessels"][0]);
        check_keys("SortieInfo", &sv["vessels"][0]["sorties"][0]);
        assert_eq!(sv["vessels"].as_array().unwrap().len(), 2);
        let members = swathplan_core::export::bundle::sortie_files(&files);
        let names: BTreeSet<&str> = members.iter().map(|(n, _)| n.as_str()).collect();
        let mut want = BTreeSet::from(["sorties.csv".to_string()]);
        for vessel in sv["vessels"].as_array().unwrap() {
            for q in vessel["sorties"].as_array().unwrap() {
                let n = |v: &serde_json::Value| v.as_u64().unwrap();
                let dir = format!(
                    "vessel{}/sortie{:02}",
                    n(&vessel["vessel"]),
                    n(&q["sortie"])
                );
                for f in [
                    "plan.lnw",
                    "plan.rtz",
                    "legs.csv",
                    "plan.waypoints",
                    "plan.plan",
                ] {
                    want.insert(format!("{dir}/{f}"));
                }
            }
        }
        let want: BTreeSet<&str> = want.iter().map(String::as_str).collect();
        assert_eq!(names, want);
        assert_eq!(
            sv["sorties"].as_u64().unwrap() as usize * 5 + 1,
            members.len()
        );
        // Each member is the plan file of that name, byte for byte.
        for (n, b) in &members {
            assert!(files.iter().any(|(m, c)| m == n && c == b), "{n}");
        }
        // An unsplit plan has none.
        let o: crate::options::JsOptions =
            serde_json::from_str(r#"{"resolutionM":0.5,"noEvaluate":true}"#).unwrap();
        let s = crate::options::Settings::try_from(o).unwrap();
        let out = swathplan_core::plan(&inputs, &s.plan, &mut swathplan_core::NoProgress).unwrap();
        let (files, _) = swathplan_core::export::bundle::plan_files(
            &out,
            &inputs,
            &s.bundle,
            None,
            &mut swathplan_core::NoProgress,
        )
        .unwrap();
        assert!(swathplan_core::export::bundle::sortie_files(&files).is_empty());
    }

    #[test]
    fn the_options_type_has_every_option_key() {
        let rust =
            object_keys(&serde_json::to_value(crate::options::JsOptions::default()).unwrap());
        let ts: BTreeSet<String> = ts_keys("SwathPlanOptions")
            .into_iter()
            .map(|k| k.0)
            .collect();
        assert_eq!(ts, rust, "SwathPlanOptions in TS_TYPES against JsOptions");
    }

    #[test]
    fn the_planner_type_names_every_planner() {
        let line = TS_TYPES
            .lines()
            .find(|l| l.contains("type PlannerName"))
            .unwrap();
        let names: Vec<&str> = line.split('\'').skip(1).step_by(2).collect();
        let core: Vec<&str> = swathplan_core::config::Planner::ALL
            .iter()
            .map(|p| p.as_str())
            .collect();
        assert_eq!(names, core);
    }

    /// Every key a summary (with coverage, an S-44 order and a region) has
    /// is in the TS types, and every required TS key is in the summary.
    #[test]
    fn the_summary_types_match_a_real_summary() {
        let (inputs, _) = harbour(0.4);
        let mut opts = swathplan_core::PlanOptions {
            evaluate: Some(swathplan_core::pipeline::EvaluateOptions {
                sounding: false,
                ..Default::default()
            }),
            order: Some(swathplan_core::report::s44::Order::Order1a),
            ..Default::default()
        };
        opts.config.sensor.resolution_m = 0.5;
        let out = swathplan_core::plan(&inputs, &opts, &mut swathplan_core::NoProgress).unwrap();
        let v = serde_json::to_value(&out.summary).unwrap();
        let check = check_keys;
        check("Summary", &v);
        check("RegionSummary", &v["regions"][0]);
        check("ApertureStep", &v["aperture_schedule"][0]);
        check("Compliance", &v["compliance"]);
        check("TvuModel", &v["compliance"]["tvu_model"]);
        let legs =
            swathplan_core::export::geojson::legs_geojson(&out.plan.legs, &inputs.crs).unwrap();
        let props = serde_json::to_value(&legs).unwrap()["features"][0]["properties"].clone();
        let rust = object_keys(&props);
        for (k, _) in ts_keys("LegProperties") {
            assert!(
                rust.contains(&k),
                "LegProperties.{k} not in plan.geojson: {rust:?}"
            );
        }
        let caps = serde_json::to_value(swathplan_core::capabilities::capabilities()).unwrap();
        let mut rust = object_keys(&caps);
        rust.insert("keys".into());
        let ts: BTreeSet<String> = ts_keys("Capabilities").into_iter().map(|k| k.0).collect();
        assert_eq!(ts, rust, "Capabilities");
    }
}
