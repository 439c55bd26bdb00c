//! Every file of a plan at once: what `swathplan plan --out` writes and what
//! the browser offers as downloads, from one function so both are the same
//! bytes. The summary comes back with the autopilot thinning figures filled
//! in (they exist only once the autopilot files are made).

use super::autopilot::{mission, qgc_plan, waypoints_wpl};
use super::csv::legs_csv;
use super::geojson::{legs_geojson, polygons_geojson};
use super::kml::{plan_kml, KmlExtras};
use super::lnw::legs_lnw;
use super::rtz::legs_rtz;
use super::shapefile::shapefile_files;
use super::thin::{thin_for_autopilot, ThinConfig};
use super::ExportError;
use crate::input::crs::Crs;
use crate::load::Inputs;
use crate::pipeline::{EvaluateOptions, PlanOutput};
use crate::progress::{Progress, Stopwatch};
use crate::report::summary::Summary;
use crate::route::legs::Leg;
use thiserror::Error;

/// An export format (`--format` in the CLI, `exportPlan(format)` in wasm).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Format {
    Shp,
    Kml,
    Geojson,
    Lnw,
    Rtz,
    Waypoints,
    Plan,
    Csv,
}

impl Format {
    pub const ALL: [Format; 8] = [
        Format::Shp,
        Format::Kml,
        Format::Geojson,
        Format::Lnw,
        Format::Rtz,
        Format::Waypoints,
        Format::Plan,
        Format::Csv,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Format::Shp => "shp",
            Format::Kml => "kml",
            Format::Geojson => "geojson",
            Format::Lnw => "lnw",
            Format::Rtz => "rtz",
            Format::Waypoints => "waypoints",
            Format::Plan => "plan",
            Format::Csv => "csv",
        }
    }

    /// The file this format is written to (the shapefile's main member).
    pub fn file_name(self) -> &'static str {
        match self {
            Format::Shp => "plan.shp",
            Format::Kml => "plan.kml",
            Format::Geojson => "plan.geojson",
            Format::Lnw => "plan.lnw",
            Format::Rtz => "plan.rtz",
            Format::Waypoints => "plan.waypoints",
            Format::Plan => "plan.plan",
            Format::Csv => "legs.csv",
        }
    }
}

impl std::str::FromStr for Format {
    type Err = String;
    fn from_str(s: &str) -> Result<Format, String> {
        let t = s.trim().to_ascii_lowercase();
        Format::ALL
            .into_iter()
            .find(|f| f.name() == t)
            .ok_or_else(|| {
                let names: Vec<&str> = Format::ALL.iter().map(|f| f.name()).collect();
                format!("unknown format '{s}'; valid formats: {}", names.join(", "))
            })
    }
}

/// Which files to make.
#[derive(Clone, Debug, PartialEq)]
pub struct BundleOptions {
    pub formats: Vec<Format>,
    /// Most mission items (home included) in the autopilot files.
    pub max_waypoints: usize,
}

impl Default for BundleOptions {
    fn default() -> Self {
        BundleOptions {
            formats: Format::ALL.to_vec(),
            max_waypoints: ThinConfig::default().max_waypoints,
        }
    }
}

/// A file that could not be made, named.
#[derive(Debug, Error)]
#[error("exporting {what}: {source}")]
pub struct BundleError {
    pub what: String,
    pub source: ExportError,
}

fn named(what: &str) -> impl Fn(ExportError) -> BundleError + '_ {
    move |source| BundleError {
        what: what.to_string(),
        source,
    }
}

fn json_bytes<T: serde::Serialize>(
    v: &T,
    pretty: bool,
    what: &str,
) -> Result<Vec<u8>, BundleError> {
    let r = if pretty {
        serde_json::to_vec_pretty(v)
    } else {
        serde_json::to_vec(v)
    };
    r.map_err(|e| {
        named(what)(ExportError::Encode {
            format: "json",
            reason: e.to_string(),
        })
    })
}

/// Files of a plan: (file name, bytes), in writing order.
pub type Files = Vec<(String, Vec<u8>)>;

/// The files of a plan: the chosen formats plus `roi.geojson`,
/// `summary.json` and (when evaluated) `coverage.tif`; not the picture.
/// Notes (thinning) go to `progress.message`. Natively `coverage.tif` is
/// written on a thread of its own beside the other files (its timing line
/// is its own time, overlapping theirs); in wasm after them.
pub fn plan_files(
    out: &PlanOutput,
    inputs: &Inputs,
    opts: &BundleOptions,
    eval: Option<&EvaluateOptions>,
    progress: &mut dyn Progress,
) -> Result<(Files, Summary), BundleError> {
    let tif = || {
        out.coverage.as_ref().map(|cov| {
            let t0 = web_time::Instant::now();
            let tif = super::coverage_geotiff(cov, &inputs.depth);
            (tif, t0.elapsed())
        })
    };
    let (tif, rest) = beside(tif, || {
        files_but_coverage(out, inputs, opts, eval, &mut *progress)
    });
    let (mut files, summary) = rest?;
    if let Some((tif, took)) = tif {
        let tif = tif.map_err(|e| named("coverage.tif")(ExportError::Raster(e)))?;
        files.push(("coverage.tif".into(), tif));
        progress.timing("coverage_tif", took.as_secs_f64() * 1e3);
    }
    Ok((files, summary))
}

/// Runs `a` and `b` at once natively (`a` on a new thread), one after the
/// other in wasm, which has no threads.
fn beside<A: Send, B>(a: impl FnOnce() -> A + Send, b: impl FnOnce() -> B) -> (A, B) {
    if cfg!(target_arch = "wasm32") {
        let b = b();
        (a(), b)
    } else {
        std::thread::scope(|sc| {
            let h = sc.spawn(a);
            let b = b();
            (h.join().expect("the coverage.tif thread panicked"), b)
        })
    }
}

/// [`plan_files`] but `coverage.tif`.
fn files_but_coverage(
    out: &PlanOutput,
    inputs: &Inputs,
    opts: &BundleOptions,
    eval: Option<&EvaluateOptions>,
    progress: &mut dyn Progress,
) -> Result<(Files, Summary), BundleError> {
    let want = |f: Format| opts.formats.contains(&f);
    let legs = &out.plan.legs;
    let crs = &inputs.crs;
    let mut summary = out.summary.clone();
    let mut files: Vec<(String, Vec<u8>)> = Vec::new();
    let extras = KmlExtras {
        roi_proj: Some(&inputs.roi_proj),
        gates: &out.plan.gates,
        depth: Some(&inputs.depth),
    };
    let name = format!("SwathPlan {} plan", out.summary.planner);
    let mut watch = Stopwatch::start();
    // One format at a time (in leg_files' order), each timed.
    let mut leg = Vec::new();
    for f in [
        Format::Geojson,
        Format::Shp,
        Format::Kml,
        Format::Lnw,
        Format::Rtz,
        Format::Csv,
    ] {
        if want(f) {
            leg.extend(leg_files(legs, crs, &[f], &extras, &name)?);
            watch.lap(progress, f.name());
        }
    }
    // roi.geojson right after plan.geojson, as it always was.
    let at = usize::from(want(Format::Geojson));
    let roi =
        polygons_geojson(&inputs.roi_proj, crs).map_err(|e| named("roi.geojson")(e.into()))?;
    leg.insert(
        at,
        (
            "roi.geojson".into(),
            json_bytes(&roi, false, "roi.geojson")?,
        ),
    );
    watch.lap(progress, "roi");
    files.extend(leg);
    if (want(Format::Waypoints) || want(Format::Plan)) && !legs.is_empty() {
        let what = "the autopilot mission";
        let cfg = ThinConfig {
            max_waypoints: opts.max_waypoints,
            ..ThinConfig::default()
        };
        let t = thin_for_autopilot(inputs, out, eval, &cfg, progress).map_err(named(what))?;
        watch.lap(progress, "thinning");
        if t.waypoints_dropped > 0 {
            progress.message(&format!(
                "autopilot files thinned to {} items (--max-waypoints {}): {} vertices dropped at {:.3} m tolerance{}{}",
                t.waypoints,
                cfg.max_waypoints,
                t.waypoints_dropped,
                t.tolerance_m,
                if t.swath_exponent > 0.0 {
                    format!(
                        " where the swath is widest, × (swath / widest)^{} elsewhere",
                        t.swath_exponent
                    )
                } else {
                    String::new()
                },
                t.coverage_cost_pp
                    .map_or(String::new(), |pp| format!(", coverage cost {pp:.3} pp"))
            ));
        }
        for w in &t.warnings {
            progress.message(&format!("warning: {w}"));
        }
        summary.warnings.extend(t.warnings.iter().cloned());
        summary.waypoints = Some(t.waypoints);
        summary.waypoints_dropped = Some(t.waypoints_dropped);
        summary.thinning_tolerance_m = Some(t.tolerance_m);
        summary.thinning_swath_exponent = Some(t.swath_exponent);
        summary.thinning_coverage_cost_pp = t.coverage_cost_pp;
        files.extend(autopilot_files(&t.legs, crs, &opts.formats)?);
        if summary.sorties.is_some() {
            files.extend(per_sortie(&t.legs, |l| {
                autopilot_files(l, crs, &opts.formats)
            })?);
        }
        watch.lap(progress, "autopilot");
    }
    if let Some(s) = &summary.sorties {
        // Route formats per sortie, and the summary table.
        let formats = sortie_route_formats(&opts.formats);
        files.extend(per_sortie(legs, |l| {
            leg_files(l, crs, &formats, &extras, &name)
        })?);
        files.push(("sorties.csv".into(), sorties_csv(s)));
        watch.lap(progress, "sorties");
    }
    files.push((
        "summary.json".into(),
        json_bytes(&summary, true, "summary.json")?,
    ));
    Ok((files, summary))
}

/// The legs of each sortie, in order, with its folder
/// (`vessel1/sortie01`), the sorties by vessel then sortie; legs outside a
/// sortie are left out. A sortie's legs need not be consecutive (a line
/// plan edited elsewhere): each keeps its place among its sortie's.
pub fn by_sortie(legs: &[Leg]) -> Vec<(String, Vec<Leg>)> {
    let mut out: std::collections::BTreeMap<crate::route::legs::SortieTag, Vec<Leg>> =
        Default::default();
    for l in legs {
        if let Some(t) = l.sortie {
            out.entry(t).or_default().push(l.clone());
        }
    }
    out.into_iter()
        .map(|(t, v)| (format!("vessel{}/sortie{:02}", t.vessel, t.sortie), v))
        .collect()
}

/// The formats written again in each sortie's folder: the route files
/// (`plan.lnw`, `plan.rtz`, `legs.csv`) among `formats`; the autopilot
/// missions are added from the thinned legs.
pub fn sortie_route_formats(formats: &[Format]) -> Vec<Format> {
    [Format::Lnw, Format::Rtz, Format::Csv]
        .into_iter()
        .filter(|f| formats.contains(f))
        .collect()
}

/// `files(legs)` for each sortie of `legs` ([`by_sortie`]), named inside
/// the sortie's folder (`vessel1/sortie01/plan.rtz`).
pub fn per_sortie(
    legs: &[Leg],
    mut files: impl FnMut(&[Leg]) -> Result<Files, BundleError>,
) -> Result<Files, BundleError> {
    let mut out = Files::new();
    for (dir, l) in by_sortie(legs) {
        for (n, b) in files(&l)? {
            out.push((format!("{dir}/{n}"), b));
        }
    }
    Ok(out)
}

/// The files of the sorties among a plan's files ([`plan_files`]): every
/// file of a sortie's folder (`vessel1/sortie01/plan.rtz`, …) and
/// `sorties.csv`, in writing order; empty for a plan not split into
/// sorties. The browser zips these as its sorties download, so the folder
/// layout is the one the CLI writes.
pub fn sortie_files(files: &[(String, Vec<u8>)]) -> Files {
    files
        .iter()
        .filter(|(n, _)| n.contains('/') || n == "sorties.csv")
        .cloned()
        .collect()
}

/// `sorties.csv`: one row per sortie (vessel, sortie, legs, survey legs,
/// duration, survey and transit time, length, first and last leg id), then
/// one row per vessel (`sortie` = `all`) and the fleet (`vessel` = `all`,
/// every vessel's time summed; the makespan is in `summary.json`).
pub fn sorties_csv(s: &crate::route::sorties::SortieReport) -> Vec<u8> {
    let mut t = String::from(
        "vessel,sortie,legs,survey_legs,duration_s,survey_s,transit_s,length_m,first_leg,last_leg\n",
    );
    let f1 = |x: f64| super::fixed(x, 1);
    for v in &s.vessels {
        for q in &v.sorties {
            t += &format!(
                "{},{},{},{},{},{},{},{},{},{}\n",
                v.vessel,
                q.sortie,
                q.legs,
                q.survey_legs,
                f1(q.duration_s),
                f1(q.survey_s),
                f1(q.transit_s),
                f1(q.length_m),
                q.first_leg,
                q.last_leg
            );
        }
        t += &format!(
            "{},all,{},{},{},{},{},{},,\n",
            v.vessel,
            v.legs,
            v.survey_legs,
            f1(v.duration_s),
            f1(v.survey_s),
            f1(v.transit_s),
            f1(v.length_m)
        );
    }
    let legs: usize = s.vessels.iter().map(|v| v.legs).sum();
    let survey_legs: usize = s.vessels.iter().map(|v| v.survey_legs).sum();
    let length: f64 = s.vessels.iter().map(|v| v.length_m).sum();
    t += &format!(
        "all,all,{legs},{survey_legs},{},{},{},{},,\n",
        f1(s.total_s),
        f1(s.survey_s),
        f1(s.transit_s),
        f1(length)
    );
    t.into_bytes()
}

/// The files of the chosen formats that need only the legs: GeoJSON,
/// shapefile, KML, HYPACK LNW, the RTZ route and legs.csv (for `plan` and
/// for exporting a line plan read back).
pub fn leg_files(
    legs: &[Leg],
    crs: &Crs,
    formats: &[Format],
    extras: &KmlExtras,
    kml_name: &str,
) -> Result<Vec<(String, Vec<u8>)>, BundleError> {
    let want = |f: Format| formats.contains(&f);
    let mut files: Vec<(String, Vec<u8>)> = Vec::new();
    if want(Format::Geojson) {
        let g = legs_geojson(legs, crs).map_err(|e| named("plan.geojson")(e.into()))?;
        files.push((
            "plan.geojson".into(),
            json_bytes(&g, false, "plan.geojson")?,
        ));
    }
    if want(Format::Shp) {
        files.extend(shapefile_files(legs, crs, "plan").map_err(named("plan.shp"))?);
    }
    if want(Format::Kml) {
        files.push((
            "plan.kml".into(),
            plan_kml(legs, crs, extras, kml_name).map_err(named("plan.kml"))?,
        ));
    }
    if want(Format::Lnw) {
        files.push((
            "plan.lnw".into(),
            legs_lnw(legs).map_err(named("plan.lnw"))?,
        ));
    }
    if want(Format::Rtz) {
        // The route is named after its file, as IEC 61174 asks. A plan
        // without a drawable leg has no route (as it has no mission).
        match legs_rtz(legs, crs, "plan") {
            Ok(b) => files.push(("plan.rtz".into(), b)),
            Err(ExportError::Empty(_)) => {}
            Err(e) => return Err(named("plan.rtz")(e)),
        }
    }
    if want(Format::Csv) {
        files.push((
            "legs.csv".into(),
            legs_csv(legs, crs).map_err(named("legs.csv"))?,
        ));
    }
    Ok(files)
}

/// The autopilot files of the chosen formats (ArduPilot waypoints, QGC
/// `.plan`) from already thinned legs.
pub fn autopilot_files(
    legs: &[Leg],
    crs: &Crs,
    formats: &[Format],
) -> Result<Vec<(String, Vec<u8>)>, BundleError> {
    let mut files = Vec::new();
    if !(formats.contains(&Format::Waypoints) || formats.contains(&Format::Plan)) {
        return Ok(files);
    }
    let m = mission(legs, crs).map_err(named("the autopilot mission"))?;
    if formats.contains(&Format::Waypoints) {
        files.push(("plan.waypoints".into(), waypoints_wpl(&m)));
    }
    if formats.contains(&Format::Plan) {
        files.push((
            "plan.plan".into(),
            qgc_plan(&m).map_err(named("plan.plan"))?,
        ));
    }
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_parse_by_name_and_list_the_valid_ones() {
        for f in Format::ALL {
            assert_eq!(f.name().parse::<Format>(), Ok(f));
        }
        assert_eq!(" KML ".parse::<Format>(), Ok(Format::Kml));
        let e = "gpx".parse::<Format>().unwrap_err();
        assert!(
            e.contains("unknown format 'gpx'") && e.contains("shp, kml"),
            "{e}"
        );
    }
}
