//! `export`: the navigation and GIS files of a line plan made or edited
//! elsewhere (the QGIS plugin's "Export survey lines"), and the leg and
//! autopilot file writers it shares with `plan`.

use crate::args::{ExportArgs, Format, InputArgs, ValuesArg};
use crate::commands::load_inputs;
use crate::failure::Failure;
use crate::io::{read_file, write_atomic};
use crate::progress::Reporter;
use swathplan_core::export::autopilot::mission_len;
use swathplan_core::export::bundle::{
    autopilot_files, by_sortie, leg_files, per_sortie, sortie_route_formats, BundleError,
};
use swathplan_core::export::kml::KmlExtras;
use swathplan_core::export::thin::{fit_mission, Water};
use swathplan_core::input::crs::{parse_crs, utm_epsg_for, Crs};
use swathplan_core::route::legs::Leg;
use swathplan_core::route::lines::parse_lines;

pub fn run_export(a: &ExportArgs) -> Result<(), Failure> {
    if let Some(ap) = a.aperture {
        if !(ap > 0.0 && ap < 180.0) {
            return Err(Failure::input(format!(
                "--aperture {ap} must lie in (0, 180) degrees"
            )));
        }
    }
    if !(a.speed.is_finite() && a.speed > 0.0) {
        return Err(Failure::input(format!(
            "--speed {} must be a positive number of m/s",
            a.speed
        )));
    }
    let mut rep = Reporter::new(a.progress, a.quiet);
    let given_crs = match &a.crs {
        Some(c) => {
            let code = parse_crs(c).map_err(|e| Failure::input(format!("--crs: {e}")))?;
            Some(Crs::from_epsg(code).map_err(|e| Failure::input(format!("--crs: {e}")))?)
        }
        None => None,
    };
    let inputs = match &a.dem {
        Some(dem) => Some(load_inputs(
            &InputArgs {
                dem: dem.clone(),
                roi: None,
                band: 1,
                values: ValuesArg::Auto,
                crs: None,
            },
            &mut rep,
        )?),
        None => None,
    };
    let text = String::from_utf8(read_file(&a.plan, "line plan")?).map_err(|_| {
        Failure::input(format!(
            "{}: not UTF-8 text; give GeoJSON",
            a.plan.display()
        ))
    })?;
    let lines_failure = |e| Failure::input(format!("{}: {e}", a.plan.display()));
    // clap refuses --crs with --dem: the thinning's water check works in the raster's CRS.
    let crs = match (given_crs, &inputs) {
        (_, Some(i)) => i.crs.clone(),
        (Some(c), None) => c,
        (None, None) => {
            let wgs =
                parse_lines(&text, &Crs::wgs84(), a.aperture, a.speed).map_err(lines_failure)?;
            let p = wgs[0].points_proj[0];
            Crs::from_epsg(utm_epsg_for(p[0], p[1]))
                .map_err(|e| Failure::internal(e.to_string()))?
        }
    };
    if crs.is_geographic() {
        return Err(Failure::input(format!(
            "--crs EPSG:{} is geographic; HYPACK and the shapefile need a projected CRS in metres, e.g. a UTM zone",
            crs.epsg()
        )));
    }
    let legs = parse_lines(&text, &crs, a.aperture, a.speed).map_err(lines_failure)?;
    let formats = a.format.clone().unwrap_or_else(|| Format::ALL.to_vec());
    let extras = KmlExtras {
        roi_proj: None,
        gates: &[],
        depth: inputs.as_ref().map(|i| &i.depth),
    };
    let bundle_failure = |e: BundleError| Failure::internal(e.to_string());
    let mut files =
        leg_files(&legs, &crs, &formats, &extras, "SwathPlan line plan").map_err(bundle_failure)?;
    let sorties = by_sortie(&legs).len();
    let water = inputs.as_ref().map(|i| Water::new(&i.depth, 0.0, 0.0));
    let (tolerance_m, thinned, warning) =
        fit_mission(&legs, a.max_waypoints as usize, water.as_ref());
    if let Some(w) = warning {
        rep.note(&format!("warning: {w}"));
    }
    if let Some(w) = &water {
        w.check(&thinned)
            .map_err(|e| Failure::internal(e.to_string()))?;
    }
    files.extend(autopilot_files(&thinned, &crs, &formats).map_err(bundle_failure)?);
    // A split plan (lines with vessel and sortie): each sortie's folder,
    // as `plan` writes it.
    let route = sortie_route_formats(&formats);
    let name = "SwathPlan line plan";
    files.extend(
        per_sortie(&legs, |l| leg_files(l, &crs, &route, &extras, name)).map_err(bundle_failure)?,
    );
    files.extend(
        per_sortie(&thinned, |l| autopilot_files(l, &crs, &formats)).map_err(bundle_failure)?,
    );
    let written = write_atomic(&a.out, &files)?;
    let vertices = |l: &[Leg]| -> usize { l.iter().map(|x| x.points_proj.len()).sum() };
    let report = serde_json::json!({
        "plan": a.plan.display().to_string(),
        "epsg": crs.epsg(),
        "legs": legs.len(),
        "path_length_m": legs.iter().map(|l| l.length_m).sum::<f64>(),
        "files": files.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>(),
        "waypoints": mission_len(&thinned),
        "waypoints_dropped": vertices(&legs) - vertices(&thinned),
        "thinning_tolerance_m": (tolerance_m * 1000.0).round() / 1000.0,
        "sorties": sorties,
    });
    let in_sorties = match sorties {
        0 => String::new(),
        1 => " in 1 sortie".into(),
        n => format!(" in {n} sorties"),
    };
    rep.note(&format!(
        "wrote {} files to {} ({} legs{in_sorties}, EPSG:{})",
        written.len(),
        a.out.display(),
        legs.len(),
        crs.epsg()
    ));
    rep.finish();
    if a.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).map_err(|e| Failure::internal(e.to_string()))?
        );
    }
    Ok(())
}
