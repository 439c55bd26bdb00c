//! `plan`, `infill` and `demo`: a plan and every output file of it.

use crate::args::{DemoArgs, InfillArgs, OutputArgs, PlanArgs};
use crate::commands::load_plan_inputs;
use crate::failure::Failure;
use crate::io::{core_failure, read_file, write_atomic};
use crate::progress::Reporter;
use std::path::PathBuf;
use swathplan_core::export::bundle::{plan_files, BundleOptions};
use swathplan_core::export::geojson::polygons_geojson;
use swathplan_core::pipeline::EvaluateOptions;
use swathplan_core::report::summary::Summary;
use swathplan_core::{plan, Inputs, PlanOptions, PlanOutput, Progress};

/// Output files: name and bytes.
type Files = Vec<(String, Vec<u8>)>;

/// Every output file of a plan (the core's bundle plus the picture), and
/// the summary as written (with the autopilot thinning figures).
fn output_files(
    out: &PlanOutput,
    inputs: &Inputs,
    o: &OutputArgs,
    eval: Option<&EvaluateOptions>,
    rep: &mut Reporter,
) -> Result<(Files, Summary), Failure> {
    let opts = BundleOptions {
        formats: o.formats(),
        max_waypoints: o.max_waypoints as usize,
    };
    // The picture is drawn on a thread of its own beside the files (its
    // timing line is its own time, overlapping theirs).
    let (png, bundle) = std::thread::scope(|sc| {
        let png = sc.spawn(|| {
            let t0 = std::time::Instant::now();
            let png = swathplan_core::export::picture::plan_png(
                out,
                inputs,
                o.png_width.unwrap_or(1400),
                o.png_mesh,
            );
            (png, t0.elapsed())
        });
        let bundle = plan_files(out, inputs, &opts, eval, rep);
        (png.join().expect("the plan.png thread panicked"), bundle)
    });
    let (mut files, summary) = bundle.map_err(|e| Failure::internal(e.to_string()))?;
    let (png, took) = png;
    let png = png.map_err(|e| Failure::internal(format!("rendering plan.png: {e}")))?;
    files.push(("plan.png".into(), png));
    rep.timing("plan_png", took.as_secs_f64() * 1e3);
    Ok((files, summary))
}

fn human_summary(s: &Summary) -> String {
    let mut t = format!(
        "{}: {} regions, {} gates, {} aperture changes, {} legs ({} survey), path {:.0} m{}, survey time {:.1} min, footprint W = {:.1} m, plan {:.0} ms\n",
        s.planner,
        s.regions.len(),
        s.gates,
        s.aperture_changes,
        s.legs,
        s.survey_legs,
        s.path_length_m,
        s.path_over_lower_bound
            .map(|r| format!(" ({r:.2}× the lower bound {:.0} m)", s.path_lower_bound_m))
            .unwrap_or_default(),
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
        let t0 = std::time::Instant::now();
        let written = write_atomic(dir, &files)?;
        rep.timing("write", t0.elapsed().as_secs_f64() * 1e3);
        rep.note(&format!(
            "wrote {} files to {}",
            written.len(),
            dir.display()
        ));
    }
    rep.total();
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
    let inputs = load_plan_inputs(&a.input, &a.avoid, &mut rep)?;
    let opts = PlanOptions {
        config,
        start_lonlat: a.survey.start,
        launch_lonlat: a.survey.launch.clone(),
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
pub fn run_infill(a: &InfillArgs) -> Result<(), Failure> {
    use crate::args::PlannerArg;
    let p = &a.plan;
    if !matches!(p.survey.planner, PlannerArg::Mdnuc | PlannerArg::Adaptive) {
        return Err(Failure::input(
            "infill plans with the adaptive planner only; drop --planner or give --planner adaptive",
        ));
    }
    let mut config = p.survey.to_config()?;
    config.planner = swathplan_core::config::Planner::Adaptive;
    let evaluate = p.eval.to_options()?;
    let tvu = p.survey.tvu()?;
    let mut rep = Reporter::new(p.output.progress, p.output.quiet);
    let inputs = load_plan_inputs(&p.input, &p.avoid, &mut rep)?;
    let bytes = read_file(&a.coverage, "coverage raster")?;
    let raster = swathplan_core::input::raster::read_raster(&bytes, &Default::default())
        .map_err(|e| Failure::input(format!("{}: {e}", a.coverage.display())))?;
    let passes = p.survey.order.map_or(1, |o| o.passes());
    let gaps =
        swathplan_core::input::gaps::GapRaster::from_coverage(&raster, &inputs.depth, passes)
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
        launch_lonlat: p.survey.launch.clone(),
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
    use swathplan_core::input::scene::{scene, SceneKind};
    let s = scene(SceneKind::Harbour, 1.0, None).map_err(|e| Failure::internal(e.to_string()))?;
    let mut rep = Reporter::new(a.output.progress, a.output.quiet);
    let crs = swathplan_core::input::crs::Crs::from_epsg(s.raster.epsg.unwrap_or(25830))
        .map_err(|e| Failure::internal(e.to_string()))?;
    let roi_proj = geo::MultiPolygon(vec![s.roi.clone()]);
    let roi_json = polygons_geojson(&roi_proj, &crs)
        .map_err(|e| Failure::internal(e.to_string()))?
        .to_string();
    let tif = swathplan_core::input::raster::write_raster_f32(&s.raster, -9999.0)
        .map_err(|e| Failure::internal(e.to_string()))?;
    let inputs = Inputs::from_raster(s.raster.clone(), Default::default(), Some(&roi_json))
        .map_err(|e| Failure::internal(e.to_string()))?;
    for n in &inputs.notes {
        rep.note(n);
    }
    let config = swathplan_core::config::PlanConfig {
        sensor: swathplan_core::config::sensor::SensorConfig {
            resolution_m: 0.1,
            ..Default::default()
        },
        banding: swathplan_core::config::Banding::Breaks(s.depth_breaks_m.clone()),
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
            launch_lonlat: Vec::new(),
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
        "demo: planned the built-in harbour ({}) with MDNUC at 10 cm, 256 beams, bands split at 15 m; files in {}/ (plan.png, plan.geojson, plan.shp, plan.kml, plan.lnw, plan.rtz, plan.waypoints, plan.plan, legs.csv, summary.json, coverage.tif, harbour_depth.tif, harbour_roi.geojson)",
        "350 × 350 m, 3.26–25.96 m deep",
        dir.display()
    ));
    let o = OutputArgs {
        out: None,
        ..a.output.clone()
    };
    finish(&out, &inputs, &o, Some(&eval), &mut rep)
}
