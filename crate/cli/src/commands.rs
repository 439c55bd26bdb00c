//! `compare`, `evaluate` and `scene`: the experiment and scoring commands.

use crate::args::{EvaluateArgs, InputArgs, PlanArgs, SceneArg, SceneArgs};
use crate::output::{core_failure, read_file, write_atomic};
use crate::progress::Reporter;
use crate::Failure;
use std::fs;
use swathplan_core::config::Planner;
use swathplan_core::export::picture::plan_png;
use swathplan_core::input::raster::RasterOptions;
use swathplan_core::pipeline::{coverage_config, score};
use swathplan_core::{plan, Inputs, PlanOptions};

/// Reads the raster (with a `.prj` beside it, if any) and the ROI.
pub(crate) fn load_inputs(a: &InputArgs, rep: &mut Reporter) -> Result<Inputs, Failure> {
    if a.band == 0 {
        return Err(Failure::input(
            "--band is 1-based; use --band 1 for the first band",
        ));
    }
    let epsg = match &a.crs {
        Some(c) => Some(
            swathplan_core::input::crs::parse_crs(c)
                .map_err(|e| Failure::input(format!("--crs: {e}")))?,
        ),
        None => None,
    };
    let dem = read_file(&a.dem, "depth raster")?;
    let prj = a.dem.with_extension("prj");
    let prj_text = if prj.exists() {
        fs::read_to_string(&prj).ok()
    } else {
        None
    };
    let roi_text = match &a.roi {
        Some(p) => Some(String::from_utf8(read_file(p, "ROI")?).map_err(|_| {
            Failure::input(format!(
                "{}: the ROI is not UTF-8 text; give GeoJSON or WKT",
                p.display()
            ))
        })?),
        None => None,
    };
    let ropts = RasterOptions {
        epsg,
        prj: prj_text,
        band: a.band,
    };
    let inputs = Inputs::load(&dem, &ropts, a.values.convention(), roi_text.as_deref())
        .map_err(|e| core_failure(e, &a.dem, a.roi.as_deref()))?;
    for n in &inputs.notes {
        rep.note(n);
    }
    Ok(inputs)
}

fn json<T: serde::Serialize>(v: &T) -> Result<String, Failure> {
    serde_json::to_string_pretty(v).map_err(|e| Failure::internal(e.to_string()))
}

pub fn run_compare(a: &PlanArgs) -> Result<(), Failure> {
    let base = a.survey.to_config()?;
    let evaluate = a.eval.to_options()?;
    let tvu = a.survey.tvu()?;
    let mut rep = Reporter::new(a.output.progress, a.output.quiet);
    let inputs = load_inputs(&a.input, &mut rep)?;
    let mut rows = Vec::new();
    let mut files = Vec::new();
    let mut pngs = Vec::new();
    for planner in Planner::ALL {
        rep.note(&format!("planning with {}", planner.as_str()));
        let opts = PlanOptions {
            config: swathplan_core::config::PlanConfig {
                planner,
                ..base.clone()
            },
            start_lonlat: a.survey.start,
            evaluate: evaluate.clone(),
            order: a.survey.order,
            tvu,
            gaps: None,
        };
        let out = plan(&inputs, &opts, &mut rep)
            .map_err(|e| core_failure(e, &a.input.dem, a.input.roi.as_deref()))?;
        if a.output.out.is_some() {
            let png = plan_png(
                &out,
                &inputs,
                a.output.png_width.unwrap_or(1000),
                a.output.png_mesh,
            )
            .map_err(|e| Failure::internal(format!("rendering {}.png: {e}", planner.as_str())))?;
            files.push((format!("{}.png", planner.as_str()), png.clone()));
            pngs.push(png);
        }
        rows.push(out.summary);
    }
    rep.finish();
    let table = swathplan_core::report::summary::compare_table(&rows);
    if let Some(dir) = &a.output.out {
        let side = swathplan_core::render::side_by_side_png(&pngs, 2)
            .map_err(|e| Failure::internal(format!("rendering compare.png: {e}")))?;
        files.push(("compare.png".into(), side));
        files.push(("compare.json".into(), json(&rows)?.into_bytes()));
        files.push(("compare.md".into(), table.clone().into_bytes()));
        write_atomic(dir, &files)?;
        rep.note(&format!("wrote {} files to {}", files.len(), dir.display()));
    }
    if a.output.json {
        println!("{}", json(&rows)?);
    } else {
        print!("{table}");
    }
    Ok(())
}

pub fn run_evaluate(a: &EvaluateArgs) -> Result<(), Failure> {
    let eval = a.eval.to_options()?.unwrap_or_default();
    // Validated before any reading, like `plan`.
    let cfg = swathplan_core::config::PlanConfig {
        sensor: a.sensor.to_sensor(),
        draft_m: a.sensor.draft,
        tide_m: a.sensor.tide,
        speed_ms: a.sensor.speed,
        ..Default::default()
    };
    cfg.validate().map_err(|e| Failure::input(e.to_string()))?;
    let mut rep = Reporter::new(a.output.progress, a.output.quiet);
    let inputs = load_inputs(&a.input, &mut rep)?;
    let text = String::from_utf8(read_file(&a.plan, "line plan")?).map_err(|_| {
        Failure::input(format!(
            "{}: not UTF-8 text; give GeoJSON",
            a.plan.display()
        ))
    })?;
    let legs =
        swathplan_core::route::lines::parse_lines(&text, &inputs.crs, a.aperture, a.sensor.speed)
            .map_err(|e| Failure::input(format!("{}: {e}", a.plan.display())))?;
    let (cov, s) = score(&inputs, &legs, &coverage_config(&cfg, &eval), &mut rep)
        .map_err(|e| core_failure(e, &a.input.dem, a.input.roi.as_deref()))?;
    rep.finish();
    let report = swathplan_core::report::summary::evaluation_report(
        &a.plan.display().to_string(),
        &cfg.sensor,
        &legs,
        &s,
    );
    if let Some(dir) = &a.output.out {
        let tif = swathplan_core::export::coverage_geotiff(&cov, &inputs.depth)
            .map_err(|e| Failure::internal(e.to_string()))?;
        write_atomic(
            dir,
            &[
                ("coverage.tif".into(), tif),
                ("evaluation.json".into(), json(&report)?.into_bytes()),
            ],
        )?;
    }
    if a.output.json {
        println!("{}", json(&report)?);
    } else {
        println!(
            "{}: swath coverage {:.2} %, sounding coverage {:.2} %, overlap {:.2} %, {:.1} soundings/cell, gaps {:.0} m² over {} cells",
            a.plan.display(),
            s.coverage_pct,
            s.sounding_coverage_pct,
            s.overlap_pct,
            s.soundings_per_cell,
            s.gap_area_m2,
            s.valid_cells
        );
    }
    Ok(())
}

pub fn run_scene(a: &SceneArgs) -> Result<(), Failure> {
    use swathplan_core::input::scene::{scene, SceneKind};
    let kind = match a.kind {
        SceneArg::Saddle => SceneKind::Saddle,
        SceneArg::Shaft => SceneKind::Shaft,
        SceneArg::Harbour => SceneKind::Harbour,
    };
    let s = scene(kind, a.scale, a.cell).map_err(|e| Failure::input(e.to_string()))?;
    let tif = swathplan_core::input::raster::write_raster_f32(&s.raster, -9999.0)
        .map_err(|e| Failure::internal(e.to_string()))?;
    let dir = a
        .out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(std::path::Path::new("."));
    let name = a
        .out
        .file_name()
        .ok_or_else(|| Failure::input(format!("{}: --out must name a file", a.out.display())))?
        .to_string_lossy()
        .into_owned();
    let mut files = vec![(name, tif)];
    let mut roi_dir = None;
    if let Some(r) = &a.roi_out {
        let crs =
            swathplan_core::input::crs::Crs::from_epsg(swathplan_core::input::scene::SCENE_EPSG)
                .map_err(|e| Failure::internal(e.to_string()))?;
        let gj = swathplan_core::export::geojson::polygons_geojson(
            &geo::MultiPolygon(vec![s.roi.clone()]),
            &crs,
        )
        .map_err(|e| Failure::internal(e.to_string()))?;
        let rname = r
            .file_name()
            .ok_or_else(|| Failure::input(format!("{}: --roi-out must name a file", r.display())))?
            .to_string_lossy()
            .into_owned();
        let rdir = r
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(std::path::Path::new("."))
            .to_path_buf();
        if rdir == dir {
            files.push((rname, gj.to_string().into_bytes()));
        } else {
            roi_dir = Some((rdir, rname, gj.to_string().into_bytes()));
        }
    }
    write_atomic(dir, &files)?;
    if let Some((d, n, b)) = roi_dir {
        write_atomic(&d, &[(n, b)])?;
    }
    let (lo, hi) = s
        .raster
        .values
        .iter()
        .filter(|v| v.is_finite())
        .fold((f32::MAX, f32::MIN), |(a, b), &v| (a.min(-v), b.max(-v)));
    eprintln!(
        "{}: {} scene, {}×{} cells of {} m in EPSG:{}, depth {:.2}–{:.2} m; suggested bands: {}",
        a.out.display(),
        kind.as_str(),
        s.raster.width,
        s.raster.height,
        s.raster.transform.dx,
        swathplan_core::input::scene::SCENE_EPSG,
        lo,
        hi,
        match s.bands {
            Some(k) => format!("--bands {k}"),
            None => format!(
                "--depth-breaks {}",
                s.depth_breaks_m
                    .iter()
                    .map(|b| b.to_string())
                    .collect::<Vec<_>>()
                    .join(",")
            ),
        }
    );
    Ok(())
}
