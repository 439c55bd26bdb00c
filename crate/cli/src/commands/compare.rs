//! `compare`: every planner on the same input, side by side.

use crate::args::PlanArgs;
use crate::commands::{json, load_plan_inputs};
use crate::failure::Failure;
use crate::io::{core_failure, write_atomic};
use crate::progress::Reporter;
use swathplan_core::config::Planner;
use swathplan_core::export::picture::plan_png;
use swathplan_core::{plan, PlanOptions};

pub fn run_compare(a: &PlanArgs) -> Result<(), Failure> {
    let base = a.survey.to_config()?;
    let evaluate = a.eval.to_options()?;
    let tvu = a.survey.tvu()?;
    let mut rep = Reporter::new(a.output.progress, a.output.quiet);
    let inputs = load_plan_inputs(&a.input, &a.avoid, &mut rep)?;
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
            launch_lonlat: a.survey.launch.clone(),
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
