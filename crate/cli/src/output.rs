//! Running the subcommands: read inputs, call the core, write outputs
//! atomically (temporary files in the target folder, renamed at the end).

use crate::args::{DemoArgs, Format, OutputArgs, PlanArgs};
use crate::progress::Reporter;
use crate::Failure;
use std::fs;
use std::path::{Path, PathBuf};
use swathplan_core::error::Input;
use swathplan_core::export::autopilot::{mission, qgc_plan, waypoints_wpl};
use swathplan_core::export::csv::legs_csv;
use swathplan_core::export::geojson::{legs_geojson, polygons_geojson};
use swathplan_core::export::kml::{plan_kml, KmlExtras};
use swathplan_core::export::lnw::legs_lnw;
use swathplan_core::export::shapefile::shapefile_files;
use swathplan_core::export::thin::{thin_for_autopilot, ThinConfig};
use swathplan_core::export::ExportError;
use swathplan_core::pipeline::EvaluateOptions;
use swathplan_core::summary::Summary;
use swathplan_core::{plan, Inputs, PlanOptions, PlanOutput};

pub(crate) fn read_file(path: &Path, what: &str) -> Result<Vec<u8>, Failure> {
    fs::read(path).map_err(|e| {
        Failure::input(format!(
            "{}: cannot read the {what} ({e}); check the path",
            path.display()
        ))
    })
}

/// Maps a core error to a failure naming the file it concerns.
pub(crate) fn core_failure(e: swathplan_core::Error, dem: &Path, roi: Option<&Path>) -> Failure {
    let msg = match e.input() {
        Input::Dem => format!("{}: {e}", dem.display()),
        Input::Roi => match roi {
            Some(r) => format!("{}: {e}", r.display()),
            None => format!("{} (data footprint): {e}", dem.display()),
        },
        _ => e.to_string(),
    };
    if e.is_cancelled() {
        Failure {
            code: 130,
            message: msg,
        }
    } else if e.is_user_error() {
        Failure::input(msg)
    } else {
        Failure::internal(msg)
    }
}

/// Writes all files or none: each goes to a hidden temporary file in `dir`
/// first and is renamed into place only when every write succeeded.
pub fn write_atomic(dir: &Path, files: &[(String, Vec<u8>)]) -> Result<Vec<PathBuf>, Failure> {
    fs::create_dir_all(dir).map_err(|e| {
        Failure::input(format!(
            "{}: cannot create the output folder ({e}); choose a writable --out",
            dir.display()
        ))
    })?;
    let pid = std::process::id();
    let mut temps = Vec::new();
    let cleanup = |temps: &[PathBuf]| {
        for t in temps {
            let _ = fs::remove_file(t);
        }
    };
    for (name, bytes) in files {
        let tmp = dir.join(format!(".{name}.tmp-{pid}"));
        let res = (|| -> std::io::Result<()> {
            use std::io::Write;
            let mut f = fs::File::create(&tmp)?;
            f.write_all(bytes)?;
            f.sync_all()
        })();
        temps.push(tmp);
        if let Err(e) = res {
            cleanup(&temps);
            return Err(Failure::input(format!(
                "{}: cannot write {name} ({e}); choose a writable --out with free space",
                dir.display()
            )));
        }
    }
    let mut done = Vec::new();
    for ((name, _), tmp) in files.iter().zip(&temps) {
        let dst = dir.join(name);
        if let Err(e) = fs::rename(tmp, &dst) {
            cleanup(&temps);
            return Err(Failure::input(format!(
                "{}: cannot move {name} into place ({e})",
                dir.display()
            )));
        }
        done.push(dst);
    }
    Ok(done)
}

/// Every output file of a plan, and the summary as written (with the
/// autopilot thinning figures when those files are written).
fn output_files(
    out: &PlanOutput,
    inputs: &Inputs,
    o: &OutputArgs,
    eval: Option<&EvaluateOptions>,
    rep: &mut Reporter,
) -> Result<(Vec<(String, Vec<u8>)>, Summary), Failure> {
    let formats = o.formats();
    let want = |f: Format| formats.contains(&f);
    let export = |what: &str, e: ExportError| Failure::internal(format!("exporting {what}: {e}"));
    let legs = &out.plan.legs;
    let crs = &inputs.crs;
    let mut summary = out.summary.clone();
    let mut files: Vec<(String, Vec<u8>)> = Vec::new();
    if want(Format::Geojson) {
        let g = legs_geojson(legs, crs)
            .map_err(|e| Failure::internal(format!("exporting plan.geojson: {e}")))?;
        files.push((
            "plan.geojson".into(),
            serde_json::to_vec(&g).map_err(|e| Failure::internal(e.to_string()))?,
        ));
    }
    let roi = polygons_geojson(&inputs.roi_proj, crs)
        .map_err(|e| Failure::internal(format!("exporting roi.geojson: {e}")))?;
    files.push((
        "roi.geojson".into(),
        serde_json::to_vec(&roi).map_err(|e| Failure::internal(e.to_string()))?,
    ));
    if want(Format::Shp) {
        files.extend(shapefile_files(legs, crs, "plan").map_err(|e| export("plan.shp", e))?);
    }
    if want(Format::Kml) {
        let extras = KmlExtras {
            roi_proj: Some(&inputs.roi_proj),
            gates: &out.plan.gates,
            depth: Some(&inputs.depth),
        };
        let name = format!("SwathPlan {} plan", out.summary.planner);
        files.push((
            "plan.kml".into(),
            plan_kml(legs, crs, &extras, &name).map_err(|e| export("plan.kml", e))?,
        ));
    }
    if want(Format::Lnw) {
        files.push((
            "plan.lnw".into(),
            legs_lnw(legs).map_err(|e| export("plan.lnw", e))?,
        ));
    }
    if want(Format::Csv) {
        files.push((
            "legs.csv".into(),
            legs_csv(legs, crs).map_err(|e| export("legs.csv", e))?,
        ));
    }
    if (want(Format::Waypoints) || want(Format::Plan)) && !legs.is_empty() {
        let cfg = ThinConfig {
            max_waypoints: o.max_waypoints as usize,
            ..ThinConfig::default()
        };
        let t = thin_for_autopilot(inputs, out, eval, &cfg, rep)
            .map_err(|e| export("the autopilot mission", e))?;
        if t.waypoints_dropped > 0 {
            rep.note(&format!(
                "autopilot files thinned to {} items (--max-waypoints {}): {} vertices dropped at {:.3} m tolerance{}",
                t.waypoints,
                cfg.max_waypoints,
                t.waypoints_dropped,
                t.tolerance_m,
                t.coverage_cost_pp
                    .map_or(String::new(), |pp| format!(", coverage cost {pp:.3} pp"))
            ));
        }
        for w in &t.warnings {
            rep.note(&format!("warning: {w}"));
        }
        summary.warnings.extend(t.warnings.iter().cloned());
        summary.waypoints = Some(t.waypoints);
        summary.waypoints_dropped = Some(t.waypoints_dropped);
        summary.thinning_tolerance_m = Some(t.tolerance_m);
        summary.thinning_coverage_cost_pp = t.coverage_cost_pp;
        let m = mission(&t.legs, crs).map_err(|e| export("the autopilot mission", e))?;
        if want(Format::Waypoints) {
            files.push(("plan.waypoints".into(), waypoints_wpl(&m)));
        }
        if want(Format::Plan) {
            files.push((
                "plan.plan".into(),
                qgc_plan(&m).map_err(|e| export("plan.plan", e))?,
            ));
        }
    }
    files.push((
        "summary.json".into(),
        serde_json::to_vec_pretty(&summary).map_err(|e| Failure::internal(e.to_string()))?,
    ));
    if let Some(cov) = &out.coverage {
        let tif = swathplan_core::export::coverage_geotiff(cov, &inputs.depth)
            .map_err(|e| Failure::internal(format!("exporting coverage.tif: {e}")))?;
        files.push(("coverage.tif".into(), tif));
    }
    let png = swathplan_core::export::picture::plan_png(
        out,
        inputs,
        o.png_width.unwrap_or(1400),
        o.png_mesh,
    )
    .map_err(|e| Failure::internal(format!("rendering plan.png: {e}")))?;
    files.push(("plan.png".into(), png));
    Ok((files, summary))
}

fn human_summary(s: &Summary) -> String {
    let mut t = format!(
        "{}: {} regions, {} gates, {} aperture changes, {} legs ({} survey), path {:.0} m, survey time {:.1} min, footprint W = {:.1} m, plan {:.0} ms\n",
        s.planner,
        s.regions.len(),
        s.gates,
        s.aperture_changes,
        s.legs,
        s.survey_legs,
        s.path_length_m,
        s.survey_time_s / 60.0,
        s.footprint_width_m,
        s.plan_ms
    );
    for r in &s.regions {
        t +=
            &format!(
            "  region {:>2}: depth {:6.2}–{:6.2} m (mean {:6.2}), aperture {:6.2}°{}, {} faces\n",
            r.id,
            r.depth_min_m,
            r.depth_max_m,
            r.depth_mean_m,
            r.aperture_deg,
            if r.clamped { " (clamped: swath < W)" } else { "" },
            r.faces
        );
    }
    t
}

fn finish(
    out: &PlanOutput,
    inputs: &Inputs,
    o: &OutputArgs,
    eval: Option<&EvaluateOptions>,
    rep: &mut Reporter,
) -> Result<(), Failure> {
    for w in &out.summary.warnings {
        rep.note(&format!("warning: {w}"));
    }
    let mut summary = out.summary.clone();
    if let Some(dir) = &o.out {
        let (files, s) = output_files(out, inputs, o, eval, rep)?;
        summary = s;
        let written = write_atomic(dir, &files)?;
        rep.note(&format!(
            "wrote {} files to {}",
            written.len(),
            dir.display()
        ));
    }
    rep.finish();
    if let Some(c) = &out.summary.coverage {
        rep.note(&format!(
            "coverage: swath {:.2} %, soundings {:.2} %, overlap {:.2} %, {:.1} soundings/cell, gaps {:.0} m² ({} cells at {} m, {:.0} ms)",
            c.coverage_pct, c.sounding_coverage_pct, c.overlap_pct, c.soundings_per_cell, c.gap_area_m2, c.valid_cells, out.summary.resolution_m, c.evaluate_ms
        ));
    }
    if o.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&summary).map_err(|e| Failure::internal(e.to_string()))?
        );
    } else if !o.quiet {
        print!("{}", human_summary(&summary));
    }
    Ok(())
}

pub fn run_plan(a: &PlanArgs) -> Result<(), Failure> {
    let config = a.survey.to_config()?;
    let evaluate = a.eval.to_options()?;
    let mut rep = Reporter::new(a.output.progress, a.output.quiet);
    let inputs = crate::commands::load_inputs(&a.input, &mut rep)?;
    let opts = PlanOptions {
        config,
        start_lonlat: a.survey.start,
        evaluate,
        order: a.survey.order,
        tvu: a.survey.tvu()?,
        gaps: None,
    };
    let out = plan(&inputs, &opts, &mut rep)
        .map_err(|e| core_failure(e, &a.input.dem, a.input.roi.as_deref()))?;
    finish(&out, &inputs, &a.output, opts.evaluate.as_ref(), &mut rep)
}

/// `infill`: the adaptive planner over the gaps of a coverage raster.
pub fn run_infill(a: &crate::args::InfillArgs) -> Result<(), Failure> {
    use crate::args::PlannerArg;
    let p = &a.plan;
    if !matches!(p.survey.planner, PlannerArg::Mdnuc | PlannerArg::Adaptive) {
        return Err(Failure::input(
            "infill plans with the adaptive planner only; drop --planner or give --planner adaptive",
        ));
    }
    let mut config = p.survey.to_config()?;
    config.planner = swathplan_core::legs::Planner::Adaptive;
    let evaluate = p.eval.to_options()?;
    let tvu = p.survey.tvu()?;
    let mut rep = Reporter::new(p.output.progress, p.output.quiet);
    let inputs = crate::commands::load_inputs(&p.input, &mut rep)?;
    let bytes = read_file(&a.coverage, "coverage raster")?;
    let raster = swathplan_core::raster::read_raster(&bytes, &Default::default())
        .map_err(|e| Failure::input(format!("{}: {e}", a.coverage.display())))?;
    let passes = p.survey.order.map_or(1, |o| o.passes());
    let gaps = swathplan_core::adaptive::GapRaster::from_coverage(&raster, &inputs.depth, passes)
        .map_err(|e| Failure::input(format!("{}: {e}", a.coverage.display())))?;
    rep.note(&format!(
        "{}: {} of {} cells are gaps ({:.0} m²)",
        a.coverage.display(),
        gaps.gap_cells(),
        gaps.valid_cells,
        gaps.gap_cells() as f64 * gaps.grid.cell_m * gaps.grid.cell_m
    ));
    let opts = PlanOptions {
        config,
        start_lonlat: p.survey.start,
        evaluate,
        order: p.survey.order,
        tvu,
        gaps: Some(gaps),
    };
    let out = plan(&inputs, &opts, &mut rep)
        .map_err(|e| core_failure(e, &p.input.dem, p.input.roi.as_deref()))?;
    if out.plan.legs.is_empty() {
        return Err(Failure::input(format!(
            "{}: the coverage raster has no gaps inside the ROI; nothing to infill",
            a.coverage.display()
        )));
    }
    finish(&out, &inputs, &p.output, opts.evaluate.as_ref(), &mut rep)
}

pub fn run_demo(a: &DemoArgs) -> Result<(), Failure> {
    use swathplan_core::scene::{scene, SceneKind};
    let s = scene(SceneKind::Harbour, 1.0, None).map_err(|e| Failure::internal(e.to_string()))?;
    let mut rep = Reporter::new(a.output.progress, a.output.quiet);
    let crs = swathplan_core::crs::Crs::from_epsg(s.raster.epsg.unwrap_or(25830))
        .map_err(|e| Failure::internal(e.to_string()))?;
    let roi_proj = geo::MultiPolygon(vec![s.roi.clone()]);
    let roi_json = polygons_geojson(&roi_proj, &crs)
        .map_err(|e| Failure::internal(e.to_string()))?
        .to_string();
    let tif = swathplan_core::raster::write_raster_f32(&s.raster, -9999.0)
        .map_err(|e| Failure::internal(e.to_string()))?;
    let inputs = Inputs::from_raster(s.raster.clone(), Default::default(), Some(&roi_json))
        .map_err(|e| Failure::internal(e.to_string()))?;
    for n in &inputs.notes {
        rep.note(n);
    }
    let config = swathplan_core::plan::PlanConfig {
        sensor: swathplan_core::sensor::SensorConfig {
            resolution_m: 0.1,
            ..Default::default()
        },
        banding: swathplan_core::regions::Banding::Breaks(s.depth_breaks_m.clone()),
        ..Default::default()
    };
    config
        .validate()
        .map_err(|e| Failure::internal(e.to_string()))?;
    let eval = EvaluateOptions::default();
    let out = plan(
        &inputs,
        &PlanOptions {
            config,
            start_lonlat: None,
            evaluate: Some(eval.clone()),
            ..Default::default()
        },
        &mut rep,
    )
    .map_err(|e| Failure::internal(e.to_string()))?;
    let dir = a
        .output
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("demo"));
    let (mut files, _) = output_files(&out, &inputs, &a.output, Some(&eval), &mut rep)?;
    files.push(("harbour_depth.tif".into(), tif));
    files.push(("harbour_roi.geojson".into(), roi_json.into_bytes()));
    write_atomic(&dir, &files)?;
    rep.note(&format!(
        "demo: planned the built-in harbour ({}) with MDNUC at 10 cm, 256 beams, bands split at 15 m; files in {}/ (plan.png, plan.geojson, plan.shp, plan.kml, plan.lnw, plan.waypoints, plan.plan, legs.csv, summary.json, coverage.tif, harbour_depth.tif, harbour_roi.geojson)",
        "350 × 350 m, 3.26–25.96 m deep",
        dir.display()
    ));
    let o = OutputArgs {
        out: None,
        ..a.output.clone()
    };
    finish(&out, &inputs, &o, Some(&eval), &mut rep)
}
