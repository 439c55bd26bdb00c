//! The one entry point every adapter (CLI, wasm, QGIS through the CLI)
//! calls: [`plan`] runs the planner on loaded [`Inputs`] and, unless told
//! not to, the coverage evaluation, and returns the plan with its summary.

use crate::coverage::{evaluate, BeamMode, Coverage, CoverageConfig};
use crate::error::Error;
use crate::inputs::Inputs;
use crate::plan::{plan_area, Plan, PlanConfig};
use crate::progress::Progress;
use crate::summary::{CoverageSummary, Summary};
use web_time::Instant;

/// How the plan is scored on the seabed (ALGORITHM.md §5). Resolution,
/// beams, draft and tide come from the plan's settings.
#[derive(Clone, Debug, PartialEq)]
pub struct EvaluateOptions {
    pub beam_mode: BeamMode,
    /// σ of a seeded cross-track tracking error, metres (0 = none).
    pub track_error_m: f64,
    pub seed: u64,
    pub max_memory_bytes: Option<u64>,
    /// Also simulate individual soundings.
    pub sounding: bool,
}

impl Default for EvaluateOptions {
    fn default() -> Self {
        EvaluateOptions {
            beam_mode: BeamMode::Equiangular,
            track_error_m: 0.0,
            seed: 1,
            max_memory_bytes: None,
            sounding: true,
        }
    }
}

impl EvaluateOptions {
    /// Settings that cannot be simulated (one line, naming the CLI flag).
    pub fn validate(&self) -> Result<(), String> {
        if !(self.track_error_m.is_finite() && self.track_error_m >= 0.0) {
            return Err(format!(
                "--track-error-m {} must be a finite number of metres ≥ 0",
                self.track_error_m
            ));
        }
        Ok(())
    }
}

/// What to plan: the planner settings plus adapter-level conveniences.
#[derive(Clone, Debug, Default)]
pub struct PlanOptions {
    pub config: PlanConfig,
    /// Launch point in WGS 84 (lon, lat); overrides `config.start_local`.
    pub start_lonlat: Option<[f64; 2]>,
    /// Score the plan (`None` skips the evaluation).
    pub evaluate: Option<EvaluateOptions>,
}

#[derive(Clone, Debug)]
pub struct PlanOutput {
    pub plan: Plan,
    pub summary: Summary,
    pub coverage: Option<Coverage>,
}

/// The coverage settings matching a plan's sensor and survey settings.
pub fn coverage_config(cfg: &PlanConfig, e: &EvaluateOptions) -> CoverageConfig {
    CoverageConfig {
        resolution_m: cfg.sensor.resolution_m,
        beams: cfg.sensor.beams as usize,
        beam_mode: e.beam_mode,
        draft_m: cfg.draft_m,
        tide_m: cfg.tide_m,
        track_error_m: e.track_error_m,
        seed: e.seed,
        max_memory_bytes: e.max_memory_bytes,
        sounding: e.sounding,
        ..CoverageConfig::default()
    }
}

/// Scores legs on the inputs' seabed, with the timing for the summary.
pub fn score(
    inputs: &Inputs,
    legs: &[crate::legs::Leg],
    cfg: &CoverageConfig,
    progress: &mut dyn Progress,
) -> Result<(Coverage, CoverageSummary), Error> {
    let t0 = Instant::now();
    let cov = evaluate(&inputs.depth, &inputs.roi_local, legs, cfg, &mut |f| {
        progress.update("coverage", f)
    })?;
    let s = CoverageSummary::new(&cov.stats, t0.elapsed().as_secs_f64() * 1e3);
    Ok((cov, s))
}

/// Plans the loaded inputs.
pub fn plan(
    inputs: &Inputs,
    opts: &PlanOptions,
    progress: &mut dyn Progress,
) -> Result<PlanOutput, Error> {
    let mut cfg = opts.config.clone();
    if let Some([lon, lat]) = opts.start_lonlat {
        cfg.start_local = Some(inputs.lonlat_to_local(lon, lat)?);
    }
    let plan = plan_area(&inputs.depth, &inputs.roi_local, &cfg, progress)?;
    let mut summary = Summary::from_plan(&plan);
    summary.epsg = Some(inputs.crs.epsg());
    summary.value_convention = Some(format!("{:?}", inputs.depth.convention).to_lowercase());
    summary.aperture_schedule = crate::summary::aperture_schedule(&plan.legs, &inputs.crs)
        .map_err(|e| Error::Settings(format!("aperture schedule: {e}")))?;
    let coverage = match &opts.evaluate {
        Some(e) => {
            let (cov, s) = score(inputs, &plan.legs, &coverage_config(&cfg, e), progress)?;
            summary.coverage = Some(s);
            Some(cov)
        }
        None => None,
    };
    Ok(PlanOutput {
        plan,
        summary,
        coverage,
    })
}
