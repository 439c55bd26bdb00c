//! The subcommands, one module each; what several share (reading the
//! inputs, JSON on stdout) lives here. Each module depends on `args`, `io`,
//! `progress` and this one, never on a sibling.

pub mod capabilities;
pub mod compare;
pub mod evaluate;
pub mod export;
pub mod plan;
pub mod scene;

use crate::args::{AvoidArgs, InputArgs};
use crate::failure::Failure;
use crate::io::{core_failure, read_file};
use crate::progress::Reporter;
use std::fs;
use swathplan_core::input::raster::RasterOptions;
use swathplan_core::Inputs;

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

/// [`load_inputs`], then the no-go areas of `--avoid` cut from the ROI.
pub(crate) fn load_plan_inputs(
    a: &InputArgs,
    avoid: &AvoidArgs,
    rep: &mut Reporter,
) -> Result<Inputs, Failure> {
    let t0 = std::time::Instant::now();
    let b = avoid.avoid_buffer;
    if !(avoid.avoid.is_empty() || b.is_finite() && b >= 0.0) {
        return Err(Failure::input(format!(
            "--avoid-buffer {b} is not a finite number of metres ≥ 0; give it in metres, e.g. 10"
        )));
    }
    let mut inputs = load_inputs(a, rep)?;
    for p in &avoid.avoid {
        let name = p.display().to_string();
        let text = String::from_utf8(read_file(p, "avoid file")?).map_err(|_| {
            Failure::input(format!(
                "{name}: the avoid file is not UTF-8 text; give GeoJSON or WKT polygons"
            ))
        })?;
        let notes = inputs.notes.len();
        inputs
            .add_avoid(&text, &name, b)
            .map_err(|e| core_failure(e, &a.dem, a.roi.as_deref()))?;
        for n in &inputs.notes[notes..] {
            rep.note(n);
        }
    }
    swathplan_core::Progress::timing(rep, "load", t0.elapsed().as_secs_f64() * 1e3);
    Ok(inputs)
}

pub(crate) fn json<T: serde::Serialize>(v: &T) -> Result<String, Failure> {
    serde_json::to_string_pretty(v).map_err(|e| Failure::internal(e.to_string()))
}
