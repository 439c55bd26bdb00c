//! The one entry point every adapter (CLI, wasm, QGIS through the CLI)
//! calls: [`plan`] runs the planner on loaded [`Inputs`] and, unless told
//! not to, the coverage evaluation, and returns the plan with its summary.

use crate::config::PlanConfig;
use crate::coverage::{evaluate, BeamMode, Coverage, CoverageConfig};
use crate::error::Error;
use crate::input::gaps::GapRaster;
use crate::load::Inputs;
use crate::planners::{plan_area_with, Plan, PlanError};
use crate::progress::{Progress, Stage, Stopwatch};
use crate::report::s44::{Order, TvuModel};
use crate::report::summary::{CoverageSummary, CrosslineSummary, Summary};
use crate::route::legs::{self, LegConfig};
use crate::route::path::Path;
use crate::route::transit::Router;
use crate::safety::{NoGo, SafeWater};
use web_time::Instant;

/// How the plan is scored on the seabed (docs/algorithm.md §5). Resolution,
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
    /// Settings that cannot be simulated.
    pub fn validate(&self) -> Result<(), crate::config::ConfigError> {
        if !(self.track_error_m.is_finite() && self.track_error_m >= 0.0) {
            return Err(crate::config::ConfigError::TrackError(self.track_error_m));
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
    /// Sortie launch points in WGS 84 (lon, lat); override
    /// `config.launch_local` when given.
    pub launch_lonlat: Vec<[f64; 2]>,
    /// Score the plan (`None` skips the evaluation).
    pub evaluate: Option<EvaluateOptions>,
    /// IHO S-44 order: its coverage target (Exclusive: a second, crossing
    /// set of lines for 200 %) and the compliance report.
    pub order: Option<Order>,
    /// Sensor uncertainty model of the TVU check.
    pub tvu: TvuModel,
    /// Plan only for these gaps (`swathplan infill`; adaptive planner).
    pub gaps: Option<GapRaster>,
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
        sound_speed_ms: cfg.sound_speed_ms,
        track_error_m: e.track_error_m,
        seed: e.seed,
        max_memory_bytes: e.max_memory_bytes,
        sounding: e.sounding,
    }
}

/// Scores legs on the inputs' seabed, with the timing for the summary.
pub fn score(
    inputs: &Inputs,
    legs: &[crate::route::legs::Leg],
    cfg: &CoverageConfig,
    progress: &mut dyn Progress,
) -> Result<(Coverage, CoverageSummary), Error> {
    let t0 = Instant::now();
    let cov = evaluate(&inputs.depth, &inputs.roi_local, legs, cfg, &mut |f| {
        progress.update(Stage::Coverage, f)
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
    if !opts.launch_lonlat.is_empty() {
        cfg.launch_local = opts
            .launch_lonlat
            .iter()
            .map(|&[lon, lat]| inputs.lonlat_to_local(lon, lat))
            .collect::<Result<_, _>>()?;
    }
    cfg.validate_with_start(false).map_err(PlanError::Config)?;
    if cfg.sorties_active() {
        check_launches(inputs, &cfg)?;
    }
    if let Some(s) = cfg
        .line_order_setting()
        .filter(|_| opts.order.is_some_and(|o| o.passes() >= 2))
    {
        return Err(PlanError::Config(crate::config::ConfigError::OrderWithTwoPasses(s)).into());
    }
    let gaps = opts.gaps.as_ref();
    let mut plan = plan_area_with(
        &inputs.depth,
        &inputs.roi_local,
        &cfg,
        gaps,
        &inputs.avoid,
        progress,
    )?;
    let mut watch = Stopwatch::start();
    if opts.order.is_some_and(|o| o.passes() >= 2) {
        // Two independent passes: a second set of lines across the first.
        let cross = PlanConfig {
            heading_deg: Some((plan.heading_deg + 90.0).rem_euclid(360.0)),
            ..cfg.clone()
        };
        let second = plan_area_with(
            &inputs.depth,
            &inputs.roi_local,
            &cross,
            gaps,
            &inputs.avoid,
            progress,
        )?;
        plan = join_passes(plan, second, &inputs.depth, &inputs.avoid)?;
        watch.lap(progress, "second_pass");
    }
    let mut crosslines = None;
    if cfg.crosslines_pct > 0.0 {
        crate::planners::stage(progress, Stage::Legs, 0.0)?;
        let (joined, s) = add_crosslines(plan, inputs)?;
        plan = joined;
        crosslines = Some(s);
        watch.lap(progress, "crosslines");
    }
    let mut sorties = None;
    if cfg.sorties_active() {
        let (split, report) = split_sorties(plan, inputs)?;
        plan = split;
        sorties = Some(report);
        watch.lap(progress, "sorties");
    }
    if let Some(w) = legs::slowed_warning(&plan.legs, &LegConfig::from(&cfg)) {
        plan.warnings.push(w);
    }
    let mut summary = Summary::from_plan(&plan);
    summary.crosslines = crosslines;
    summary.sorties = sorties;
    let ideal = crate::report::ideal::path_lower_bound_m(
        &inputs.depth,
        &inputs.roi_local,
        &cfg.sensor,
        cfg.draft_m,
        cfg.tide_m,
    );
    summary.path_lower_bound_m = (ideal * 1000.0).round() / 1000.0;
    summary.path_over_lower_bound =
        (ideal > 0.0).then(|| (plan.path_length_m / ideal * 1000.0).round() / 1000.0);
    summary.path_efficiency = (ideal > 0.0 && plan.path_length_m > 0.0)
        .then(|| (ideal / plan.path_length_m * 1000.0).round() / 1000.0);
    summary.epsg = Some(inputs.crs.epsg());
    summary.avoid = inputs.avoid_summary.clone();
    summary.value_convention = Some(format!("{:?}", inputs.depth.convention).to_lowercase());
    summary.aperture_schedule = crate::report::summary::aperture_schedule(&plan.legs, &inputs.crs)
        .map_err(|e| Error::Settings(format!("aperture schedule: {e}")))?;
    summary.cells = crate::report::summary::cell_summaries(
        &plan.cells,
        |p| inputs.depth.to_projected(p),
        &inputs.crs,
    )
    .map_err(|e| Error::Settings(format!("cells: {e}")))?;
    watch.lap(progress, "summary");
    let coverage = match &opts.evaluate {
        Some(e) => {
            let (cov, s) = score(inputs, &plan.legs, &coverage_config(&cfg, e), progress)?;
            summary.coverage = Some(s);
            watch.lap(progress, "coverage");
            if let Some(order) = opts.order {
                summary.compliance = Some(crate::report::s44::compliance(
                    order,
                    &opts.tvu,
                    &cov,
                    &plan.legs,
                    &inputs.depth,
                    cfg.draft_m,
                    cfg.tide_m,
                ));
                watch.lap(progress, "compliance");
            }
            Some(cov)
        }
        None => None,
    };
    if let Some(g) = gaps {
        let cell = g.grid.cell_m * g.grid.cell_m;
        let combined = coverage.as_ref().map(|c| combined_gaps(c, g));
        summary.infill = Some(crate::report::summary::InfillSummary {
            gap_area_before_m2: g.gap_cells() as f64 * cell,
            combined_coverage_pct: combined.map(|(pct, _)| (pct * 1000.0).round() / 1000.0),
            combined_gap_area_m2: combined.map(|(_, a)| (a * 1000.0).round() / 1000.0),
        });
    }
    Ok(PlanOutput {
        plan,
        summary,
        coverage,
    })
}

/// Swath coverage of a plan's coverage and an earlier coverage raster
/// together: % of the plan's valid cells swept by either, and the area left.
pub fn combined_gaps(cov: &Coverage, done: &GapRaster) -> (f64, f64) {
    let g = &cov.grid;
    let (mut valid, mut swept) = (0u64, 0u64);
    let mut line = vec![0u16; g.width];
    for row in 0..g.height {
        cov.passes.row(row, &mut line);
        for (col, &p) in line.iter().enumerate() {
            let i = row * g.width + col;
            if !cov.valid.get(i) {
                continue;
            }
            valid += 1;
            if p >= 1 || done.is_gap(g.centre(col, row)) == Some(false) {
                swept += 1;
            }
        }
    }
    let pct = 100.0 * swept as f64 / valid.max(1) as f64;
    (pct, (valid - swept) as f64 * g.cell_m * g.cell_m)
}

/// The first plan followed by the second, joined by a transit routed on
/// the same safe water as the passes (no-go areas, clearance): the legs
/// renumbered, the totals summed and the joined plan checked again.
fn join_passes(
    mut a: Plan,
    b: Plan,
    depth: &crate::input::depth::DepthModel,
    nogo: &[NoGo],
) -> Result<Plan, Error> {
    let cfg = &a.config;
    let water = SafeWater::new(
        depth,
        cfg.min_depth_m,
        cfg.tide_m,
        nogo.to_vec(),
        cfg.clearance_m,
    );
    let router = Router::on(water);
    let to_local = |l: &crate::route::legs::Leg, last: bool| {
        let p = if last {
            l.points_proj.last()
        } else {
            l.points_proj.first()
        };
        p.map(|p| depth.to_local(p[0], p[1]))
    };
    if let (Some(from), Some(to)) = (
        a.legs.last().and_then(|l| to_local(l, true)),
        b.legs.first().and_then(|l| to_local(l, false)),
    ) {
        if router.route(from, to).unsafe_fallback {
            return Err(Error::from(PlanError::NoSafeRoute {
                from: depth.to_projected(from),
                to: depth.to_projected(to),
            }));
        }
        let mut path = Path::default();
        path.runs.push(crate::route::path::Run::not_logging(
            vec![from],
            b.legs[0].aperture_deg,
            crate::route::path::LegKind::Transit,
        ));
        path.transit_to(&router, to, b.legs[0].aperture_deg);
        a.legs.extend(legs::build(
            &path,
            cfg.planner,
            depth,
            &LegConfig::from(cfg),
        ));
        a.warnings.extend(path.warnings);
    }
    a.legs.extend(b.legs);
    for (i, l) in a.legs.iter_mut().enumerate() {
        l.leg_id = i as u32 + 1;
    }
    if a.legs.is_empty() {
        return Err(Error::from(PlanError::Invariant {
            stage: "passes",
            detail: "no legs in either pass".into(),
        }));
    }
    a.aperture_changes = legs::aperture_changes(&a.legs);
    a.path_length_m = a.legs.iter().map(|l| l.length_m).sum();
    a.survey_time_s = a.legs.iter().map(|l| l.duration_s).sum();
    a.plan_ms += b.plan_ms;
    a.parts += b.parts;
    a.repair.runs_cut += b.repair.runs_cut;
    a.repair.cut_m += b.repair.cut_m;
    a.repair.reroutes += b.repair.reroutes;
    a.repair.pieces_dropped += b.repair.pieces_dropped;
    a.repair.dropped_m += b.repair.dropped_m;
    a.safety = legs::check_safety(router.safe_water(), &a.legs).map_err(PlanError::from)?;
    a.warnings.extend(b.warnings);
    a.warnings.push(format!(
        "S-44 Exclusive order: a second set of lines at {:.0}° crosses the first for 200 % coverage",
        b.heading_deg
    ));
    Ok(a)
}

/// The plan's safe water (its no-go areas and clearance).
fn plan_water<'a>(cfg: &PlanConfig, inputs: &'a Inputs) -> SafeWater<'a> {
    SafeWater::new(
        &inputs.depth,
        cfg.min_depth_m,
        cfg.tide_m,
        inputs.avoid.clone(),
        cfg.clearance_m,
    )
}

/// Every launch point on the raster's data and on safe water, before any
/// planning (a bad one is refused naming its number).
fn check_launches(inputs: &Inputs, cfg: &PlanConfig) -> Result<(), Error> {
    let water = plan_water(cfg, inputs);
    for (i, &p) in cfg.launch_local.iter().enumerate() {
        let b = inputs.depth.bounds();
        let outside = !(b[0]..=b[2]).contains(&p[0]) || !(b[1]..=b[3]).contains(&p[1]);
        if outside || !water.water(p) {
            return Err(PlanError::Config(crate::config::ConfigError::Launch {
                index: i + 1,
                outside,
                unreachable: false,
            })
            .into());
        }
    }
    Ok(())
}

/// Sorties and fleets (docs/algorithm.md §3.12, [`crate::route::sorties`]):
/// the plan's legs cut into sorties from the launch points (the given
/// ones, else the launch point `--start`, else the plan's first point),
/// the trips to and from them routed on the plan's safe water; the split
/// plan is checked again and its totals recomputed.
fn split_sorties(
    mut plan: Plan,
    inputs: &Inputs,
) -> Result<(Plan, crate::route::sorties::SortieReport), Error> {
    use crate::route::sorties::{self, SortieConfig, SortieError};
    let cfg = plan.config.clone();
    let depth = &inputs.depth;
    let mut launches = cfg.launch_local.clone();
    if launches.is_empty() {
        let first = cfg.start_local.or_else(|| {
            plan.legs
                .first()
                .and_then(|l| l.points_proj.first())
                .map(|p| depth.to_local(p[0], p[1]))
        });
        launches.extend(first);
    }
    if launches.is_empty() {
        return Err(Error::from(PlanError::Invariant {
            stage: "sorties",
            detail: "no legs to split".into(),
        }));
    }
    let router = Router::on(plan_water(&cfg, inputs));
    let split = sorties::split(
        &plan.legs,
        &SortieConfig::new(&cfg, launches),
        &router,
        depth,
        &LegConfig::from(&cfg),
        cfg.planner,
    )
    .map_err(|e| match e {
        SortieError::Config(c) => Error::from(PlanError::Config(c)),
    })?;
    plan.legs = split.legs;
    plan.warnings.extend(split.warnings);
    plan.aperture_changes = legs::aperture_changes(&plan.legs);
    plan.path_length_m = plan.legs.iter().map(|l| l.length_m).sum();
    plan.survey_time_s = plan.legs.iter().map(|l| l.duration_s).sum();
    plan.safety = legs::check_safety(router.safe_water(), &plan.legs).map_err(PlanError::from)?;
    Ok((plan, split.report))
}

/// Crosslines (docs/algorithm.md §3.11): check lines across the main
/// scheme ([`crate::route::crosslines`]) sailed after its last survey leg,
/// joined by transits routed on the plan's safe water, with per-leg
/// apertures; a transit the main scheme ended with (back to the launch
/// point) comes after them. The joined plan is checked again.
fn add_crosslines(mut plan: Plan, inputs: &Inputs) -> Result<(Plan, CrosslineSummary), Error> {
    use crate::route::crosslines::{self, CrossConfig};
    use crate::route::path::{LegKind, Run};
    let cfg = plan.config.clone();
    let depth = &inputs.depth;
    let water = SafeWater::new(
        depth,
        cfg.min_depth_m,
        cfg.tide_m,
        inputs.avoid.clone(),
        cfg.clearance_m,
    );
    let router = Router::on(water);
    let local = |l: &crate::route::legs::Leg| -> Vec<[f64; 2]> {
        l.points_proj
            .iter()
            .map(|p| depth.to_local(p[0], p[1]))
            .collect()
    };
    let main: Vec<Vec<[f64; 2]>> = plan
        .legs
        .iter()
        .filter(|l| l.kind == LegKind::Survey)
        .map(local)
        .collect();
    let min_piece_m = cfg.sensor.footprint_width_m();
    let set = crosslines::plan(
        router.safe_water(),
        &inputs.roi_local,
        &main,
        &CrossConfig {
            pct: cfg.crosslines_pct,
            min_piece_m,
            max_lines: MAX_CROSSLINES,
        },
    );
    // The main scheme ends with its last line (and that line's run-out).
    let last_log = plan
        .legs
        .iter()
        .rposition(|l| l.logging || l.kind == LegKind::RunOut);
    let tail: Vec<crate::route::legs::Leg> = match last_log {
        Some(i) => plan.legs.split_off(i + 1),
        None => Vec::new(),
    };
    let from = plan.legs.last().map(|l| local(l)[l.points_proj.len() - 1]);
    let back_to = tail.last().map(|l| local(l)[l.points_proj.len() - 1]);
    let mut path = Path::default();
    let mut skipped = 0usize;
    if let Some(from) = from {
        let mut cur = from;
        let chunk = cfg.min_leg_m.max(1.0);
        for piece in set.sailing_order(from) {
            // Reach the piece from either end; a piece no safe route reaches
            // (a pocket) is left out.
            let Some((route, [a, b])) = [piece, [piece[1], piece[0]]]
                .into_iter()
                .map(|p| (router.route(cur, p[0]), p))
                .find(|(r, _)| !r.unsafe_fallback)
            else {
                skipped += 1;
                continue;
            };
            path.runs
                .push(Run::not_logging(route.points, 0.0, LegKind::Transit));
            let len = (b[0] - a[0]).hypot(b[1] - a[1]);
            let k = (len / chunk).ceil().max(1.0) as usize;
            for i in 0..k {
                let p = |j: usize| {
                    let t = j as f64 / k as f64;
                    [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
                };
                let (p0, p1) = (p(i), p(i + 1));
                let mid = [(p0[0] + p1[0]) / 2.0, (p0[1] + p1[1]) / 2.0];
                let region = plan
                    .mesh
                    .locate(mid)
                    .and_then(|f| plan.face_region.get(f as usize).copied());
                path.runs.push(Run {
                    points: vec![p0, p1],
                    region,
                    aperture_deg: cfg.sensor.aperture.limits().1,
                    logging: true,
                    kind: LegKind::Crossline,
                });
            }
            cur = b;
        }
        if let Some(to) = back_to {
            let route = router.route(cur, to);
            path.runs
                .push(Run::not_logging(route.points, 0.0, LegKind::Transit));
        }
    }
    crate::route::aperture::per_leg(
        &mut path,
        depth,
        &cfg.sensor,
        &crate::route::aperture::LegApertureConfig {
            min_leg_m: cfg.min_leg_m,
            quantile: cfg.depth_quantile,
            draft_m: cfg.draft_m,
            tide_m: cfg.tide_m,
        },
    );
    // Crosslines are survey lines too: the same run-ins and run-outs.
    let runs = crate::route::runin::add(
        &mut path,
        &router,
        &crate::route::runin::RunConfig {
            run_in_m: cfg.run_in_m,
            run_out_m: cfg.run_out_m,
        },
    );
    let old = plan.runs.warning();
    plan.warnings.retain(|w| Some(w) != old.as_ref());
    plan.runs.absorb(&runs);
    plan.warnings.extend(plan.runs.warning());
    let added = legs::build(&path, cfg.planner, depth, &LegConfig::from(&cfg));
    if added.iter().any(|l| l.logging) {
        plan.legs.extend(added);
    } else {
        plan.legs.extend(tail);
    }
    for (i, l) in plan.legs.iter_mut().enumerate() {
        l.leg_id = i as u32 + 1;
    }
    plan.aperture_changes = legs::aperture_changes(&plan.legs);
    plan.path_length_m = plan.legs.iter().map(|l| l.length_m).sum();
    plan.survey_time_s = plan.legs.iter().map(|l| l.duration_s).sum();
    plan.safety = legs::check_safety(router.safe_water(), &plan.legs).map_err(PlanError::from)?;
    let summary = crossline_summary(
        &plan,
        inputs,
        cfg.crosslines_pct,
        set.heading_deg,
        min_piece_m,
    );
    if summary.legs == 0 {
        plan.warnings.push(format!(
            "crosslines: no straight line at {:.0}° fits {:.0} m or more of safe water in the area; none planned",
            set.heading_deg, min_piece_m
        ));
    } else {
        plan.warnings.push(format!(
            "crosslines: {} leg(s) at {:.0}°, {:.0} m = {:.2} % of the main scheme ({:.0} m); {} of {} main lines crossed",
            summary.legs,
            summary.heading_deg,
            summary.length_m,
            summary.share_pct,
            summary.main_scheme_m,
            summary.main_lines_crossed,
            summary.main_lines
        ));
        if summary.share_pct < cfg.crosslines_pct {
            plan.warnings.push(format!(
                "crosslines: only {:.2} % of the {} % asked for fit on safe water in the area",
                summary.share_pct, cfg.crosslines_pct
            ));
        }
    }
    if skipped > 0 {
        plan.warnings.push(format!(
            "crosslines: {skipped} piece(s) lie in water no safe route reaches from the rest of the path and were left out"
        ));
    }
    Ok((plan, summary))
}

/// Most crosslines in a plan (even set and lines for missed main lines).
const MAX_CROSSLINES: usize = 500;

/// The crossline figures of a joined plan: lengths, share, and which main
/// survey legs (at least `min_line_m` long) some crossline crosses.
fn crossline_summary(
    plan: &Plan,
    inputs: &Inputs,
    pct: f64,
    heading_deg: f64,
    min_line_m: f64,
) -> CrosslineSummary {
    use crate::route::path::LegKind;
    let depth = &inputs.depth;
    let local = |l: &crate::route::legs::Leg| -> Vec<[f64; 2]> {
        l.points_proj
            .iter()
            .map(|p| depth.to_local(p[0], p[1]))
            .collect()
    };
    let cross: Vec<&crate::route::legs::Leg> = plan
        .legs
        .iter()
        .filter(|l| l.kind == LegKind::Crossline)
        .collect();
    let pieces: Vec<[[f64; 2]; 2]> = cross
        .iter()
        .flat_map(|l| {
            let p = local(l);
            p.windows(2).map(|w| [w[0], w[1]]).collect::<Vec<_>>()
        })
        .collect();
    let main: Vec<&crate::route::legs::Leg> = plan
        .legs
        .iter()
        .filter(|l| l.kind == LegKind::Survey)
        .collect();
    let main_m: f64 = main.iter().map(|l| l.length_m).sum();
    let long: Vec<&&crate::route::legs::Leg> =
        main.iter().filter(|l| l.length_m >= min_line_m).collect();
    let lines: Vec<Vec<[f64; 2]>> = long.iter().map(|l| local(l)).collect();
    let hit = crate::route::crosslines::crossed(&lines, &pieces);
    let length_m: f64 = cross.iter().map(|l| l.length_m).sum();
    let r3 = |v: f64| (v * 1000.0).round() / 1000.0;
    let dmin = cross
        .iter()
        .map(|l| l.depth_min_m)
        .filter(|d| d.is_finite())
        .reduce(f64::min);
    let dmax = cross
        .iter()
        .map(|l| l.depth_max_m)
        .filter(|d| d.is_finite())
        .reduce(f64::max);
    CrosslineSummary {
        requested_pct: pct,
        heading_deg: r3(heading_deg),
        legs: cross.len(),
        length_m: r3(length_m),
        main_scheme_m: r3(main_m),
        share_pct: if main_m > 0.0 {
            r3(100.0 * length_m / main_m)
        } else {
            0.0
        },
        main_lines: long.len(),
        main_lines_crossed: hit.iter().filter(|&&h| h).count(),
        not_crossed: long
            .iter()
            .zip(&hit)
            .filter(|(_, &h)| !h)
            .map(|(l, _)| l.leg_id)
            .collect(),
        min_line_m: r3(min_line_m),
        depth_min_m: dmin.map(r3),
        depth_max_m: dmax.map(r3),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::sensor::{swath_width_m, ApertureSetting, SensorConfig};
    use crate::config::{AperturePer, Planner};
    use crate::input::scene::{scene, SceneKind};
    use crate::progress::NoProgress;
    use crate::route::path::LegKind;
    use geo::MultiPolygon;

    /// The harbour scene's raster and ROI (GeoJSON), with `depth` replacing
    /// every water depth when given (a flat seabed).
    fn harbour(depth: Option<f32>) -> Inputs {
        let mut s = scene(SceneKind::Harbour, 1.0, None).unwrap();
        if let Some(d) = depth {
            for v in s.raster.values.iter_mut().filter(|v| v.is_finite()) {
                *v = -d;
            }
        }
        let crs = crate::input::crs::Crs::from_epsg(s.raster.epsg.unwrap()).unwrap();
        let roi = crate::export::geojson::polygons_geojson(&MultiPolygon(vec![s.roi]), &crs)
            .unwrap()
            .to_string();
        Inputs::from_raster(s.raster, Default::default(), Some(&roi)).unwrap()
    }

    fn fixed(deg: f64) -> PlanConfig {
        let mut c = PlanConfig::default();
        c.sensor.resolution_m = 0.5;
        c.sensor.aperture = ApertureSetting::Fixed { deg };
        c
    }

    /// A fixed-angle head: every planner (and per-leg apertures) sets that
    /// angle on every leg and region, each leg's predicted swath is
    /// `2·d·tan(θ/2)` at its mean depth, and the summary says so.
    #[test]
    fn a_fixed_aperture_is_used_by_every_planner_on_every_leg() {
        let inputs = harbour(None);
        let tan60 = 60f64.to_radians().tan();
        let mut cases: Vec<(Planner, AperturePer)> = Planner::ALL
            .iter()
            .map(|&p| (p, AperturePer::Region))
            .collect();
        cases.push((Planner::Mdnuc, AperturePer::Leg));
        for (planner, per) in cases {
            let mut config = fixed(120.0);
            config.planner = planner;
            config.aperture_per = per;
            let opts = PlanOptions {
                config,
                evaluate: None,
                ..Default::default()
            };
            let out = plan(&inputs, &opts, &mut NoProgress).unwrap();
            let legs = &out.plan.legs;
            assert!(
                legs.iter().any(|l| l.logging),
                "{planner:?}: no survey legs"
            );
            for l in legs {
                assert_eq!(
                    l.aperture_deg, 120.0,
                    "{planner:?} {per:?} leg {}",
                    l.leg_id
                );
                if l.depth_mean_m.is_finite() {
                    let s = 2.0 * l.depth_mean_m * tan60;
                    assert!(
                        (l.swath_m - s).abs() < 1e-9,
                        "{planner:?}: {} vs {s}",
                        l.swath_m
                    );
                }
            }
            for r in &out.plan.regions {
                assert_eq!(r.aperture_deg, 120.0, "{planner:?} region {}", r.id);
            }
            assert_eq!(out.summary.aperture_fixed_deg, Some(120.0));
            assert_eq!(
                (out.summary.aperture_min_deg, out.summary.aperture_max_deg),
                (120.0, 120.0)
            );
            assert_eq!(out.summary.aperture_changes, 0, "{planner:?}");
        }
    }

    /// The coverage simulation paints the fixed angle's swath: on a flat
    /// 40 m seabed each survey leg reaches `40·tan(60°)` = 69.3 m either
    /// side with 120°, where the per-depth aperture for the 32 m half
    /// footprint (128 beams at 0.5 m) reaches 32 m.
    #[test]
    fn coverage_paints_the_fixed_angle_swath() {
        let inputs = harbour(Some(40.0));
        let reach = |aperture: ApertureSetting| {
            let mut config = fixed(120.0);
            config.sensor.beams = 128;
            config.sensor.aperture = aperture;
            config.planner = Planner::Bf;
            let opts = PlanOptions {
                config,
                evaluate: Some(EvaluateOptions {
                    sounding: false,
                    ..Default::default()
                }),
                ..Default::default()
            };
            let out = plan(&inputs, &opts, &mut NoProgress).unwrap();
            let cov = out.coverage.unwrap();
            let legs = &out.plan.legs;
            let survey: Vec<f64> = legs
                .iter()
                .zip(&cov.reach_m)
                .filter(|(l, _)| l.logging && l.length_m > 50.0)
                .map(|(_, &r)| r)
                .collect();
            assert!(!survey.is_empty());
            survey
        };
        let expect = 40.0 * 60f64.to_radians().tan();
        let fixed_reach = reach(ApertureSetting::Fixed { deg: 120.0 });
        for r in &fixed_reach {
            assert!((r - expect).abs() < 0.05 * expect, "reach {r} vs {expect}");
        }
        let range_reach = reach(SensorConfig::default().aperture);
        for r in &range_reach {
            assert!((r - 32.0).abs() < 0.05 * 32.0, "reach {r} vs 32");
        }
        assert!((swath_width_m(40.0, 120.0) - 2.0 * expect).abs() < 1e-9);
    }

    /// A synthetic scene's raster and ROI as loaded inputs.
    fn scene_inputs(kind: SceneKind, scale: f64, cell: f64) -> Inputs {
        let s = scene(kind, scale, Some(cell)).unwrap();
        let crs = crate::input::crs::Crs::from_epsg(s.raster.epsg.unwrap()).unwrap();
        let roi = crate::export::geojson::polygons_geojson(&MultiPolygon(vec![s.roi]), &crs)
            .unwrap()
            .to_string();
        Inputs::from_raster(s.raster, Default::default(), Some(&roi)).unwrap()
    }

    /// The adaptive lines round the shaft (a 5 m plain with a 30 m shaft)
    /// at 10 cm run on unbroken across it. A run's predicted swath once took
    /// its first normal from the line's station before the run, which past
    /// a break in the line lies on another stretch: the swath was turned
    /// along the line, claimed water nobody swept, and the lines planned
    /// next broke into pieces round it (202 legs, 1.75 × the lower bound;
    /// now about 70 and 1.28).
    #[test]
    fn adaptive_lines_round_the_shaft_stay_whole() {
        let inputs = scene_inputs(SceneKind::Shaft, 1.0, 1.0);
        let mut config = PlanConfig {
            planner: Planner::Adaptive,
            ..Default::default()
        };
        config.sensor.resolution_m = 0.1;
        let opts = PlanOptions {
            config,
            evaluate: Some(EvaluateOptions {
                sounding: false,
                ..Default::default()
            }),
            ..Default::default()
        };
        let out = plan(&inputs, &opts, &mut NoProgress).unwrap();
        let ratio = out.summary.path_over_lower_bound.expect("lower bound");
        let cov = out
            .summary
            .coverage
            .as_ref()
            .expect("evaluated")
            .coverage_pct;
        assert!(cov >= 99.5, "coverage {cov:.2} %");
        assert!(
            ratio <= 1.4,
            "path {:.0} m = {ratio:.2} × the lower bound, {} legs",
            out.plan.path_length_m,
            out.plan.legs.len()
        );
    }

    fn crossline_plan(inputs: &Inputs, planner: Planner, pct: f64) -> PlanOutput {
        let mut config = PlanConfig {
            planner,
            crosslines_pct: pct,
            ..Default::default()
        };
        config.sensor.resolution_m = 0.25;
        let opts = PlanOptions {
            config,
            evaluate: Some(EvaluateOptions {
                sounding: false,
                ..Default::default()
            }),
            ..Default::default()
        };
        plan(inputs, &opts, &mut NoProgress).unwrap()
    }

    /// `--crosslines 5` on the saddle (10–60 m, 400 m square): the
    /// crosslines total at least 5 % of the main scheme's survey length,
    /// every main survey leg at least a footprint long is crossed (checked
    /// here by a crossing test of its own), the crossline legs are straight,
    /// logging, after every survey leg, and the whole plan passes the
    /// safety check and is scored with them.
    #[test]
    fn crosslines_reach_the_share_and_cross_every_main_line() {
        let inputs = scene_inputs(SceneKind::Saddle, 5.0, 2.0);
        for planner in [Planner::Adaptive, Planner::Bf, Planner::Mdnuc] {
            let out = crossline_plan(&inputs, planner, 5.0);
            let legs = &out.plan.legs;
            let cs = out.summary.crosslines.as_ref().expect("crossline summary");
            let main_m: f64 = legs
                .iter()
                .filter(|l| l.kind == LegKind::Survey)
                .map(|l| l.length_m)
                .sum();
            let cross: Vec<&crate::route::legs::Leg> = legs
                .iter()
                .filter(|l| l.kind == LegKind::Crossline)
                .collect();
            let cross_m: f64 = cross.iter().map(|l| l.length_m).sum();
            assert!(!cross.is_empty(), "{planner:?}: no crosslines");
            assert!(
                cross_m >= 0.05 * main_m,
                "{planner:?}: {cross_m} m of crosslines for {main_m} m of main scheme"
            );
            assert!((cs.share_pct - 100.0 * cross_m / main_m).abs() < 0.01);
            assert!(cs.share_pct >= 5.0, "{planner:?}: {}", cs.share_pct);
            let last_survey = legs
                .iter()
                .rposition(|l| l.kind == LegKind::Survey)
                .unwrap();
            let first_cross = legs
                .iter()
                .position(|l| l.kind == LegKind::Crossline)
                .unwrap();
            assert!(
                first_cross > last_survey,
                "{planner:?}: crosslines before the main scheme ends"
            );
            // Straight legs; most of the length at the set's heading (the
            // rest: pieces square to main lines the even set missed).
            let mut at_heading = 0.0;
            for l in &cross {
                assert!(l.logging);
                let (a, b) = (l.points_proj[0], l.points_proj[l.points_proj.len() - 1]);
                let straight = ((b[0] - a[0]).hypot(b[1] - a[1]) - l.length_m).abs() < 1e-6;
                assert!(straight, "{planner:?}: leg {} bends", l.leg_id);
                let h = (b[0] - a[0])
                    .atan2(b[1] - a[1])
                    .to_degrees()
                    .rem_euclid(180.0);
                let d = (h - cs.heading_deg).rem_euclid(180.0);
                if d.min(180.0 - d) < 1e-3 {
                    at_heading += l.length_m;
                }
            }
            assert!(
                at_heading >= 0.05 * main_m,
                "{planner:?}: {at_heading} m at the heading"
            );
            // An independent crossing test: every main leg of at least W
            // meets some crossline segment.
            let w = out.plan.config.sensor.footprint_width_m();
            let seg_x = |p: [f64; 2], q: [f64; 2], r: [f64; 2], s: [f64; 2]| {
                let o = |a: [f64; 2], b: [f64; 2], c: [f64; 2]| {
                    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
                };
                o(r, s, p) * o(r, s, q) <= 0.0 && o(p, q, r) * o(p, q, s) <= 0.0
            };
            let mut long = 0;
            for m in legs
                .iter()
                .filter(|l| l.kind == LegKind::Survey && l.length_m >= w)
            {
                long += 1;
                let hit = m.points_proj.windows(2).any(|a| {
                    cross.iter().any(|c| {
                        c.points_proj
                            .windows(2)
                            .any(|b| seg_x(a[0], a[1], b[0], b[1]))
                    })
                });
                assert!(
                    hit,
                    "{planner:?}: main leg {} ({:.0} m) not crossed",
                    m.leg_id, m.length_m
                );
            }
            assert!(long > 0);
            assert_eq!(cs.main_lines, long);
            assert_eq!(cs.main_lines_crossed, long, "{planner:?}");
            assert!(cs.not_crossed.is_empty());
            assert!(out.summary.coverage.is_some());
            assert!(out
                .summary
                .warnings
                .iter()
                .any(|w| w.starts_with("crosslines:")));
        }
    }

    /// Off by default: no crossline legs, no `crosslines` key, and the
    /// same legs as before; on the harbour (land, a rock) the crosslines
    /// stay on safe water (the plan's safety check passes, or `plan` fails)
    /// and reach the share.
    #[test]
    fn crosslines_are_off_by_default_and_stay_on_safe_water() {
        let inputs = harbour(None);
        let off = crossline_plan(&inputs, Planner::Adaptive, 0.0);
        assert!(off.summary.crosslines.is_none());
        assert!(off.plan.legs.iter().all(|l| l.kind != LegKind::Crossline));
        let v = serde_json::to_value(&off.summary).unwrap();
        assert!(v.get("crosslines").is_none());
        let on = crossline_plan(&inputs, Planner::Adaptive, 8.0);
        let cs = on.summary.crosslines.as_ref().unwrap();
        assert!(cs.share_pct >= 8.0, "{}", cs.share_pct);
        let n = off
            .plan
            .legs
            .iter()
            .filter(|l| l.kind == LegKind::Survey)
            .count();
        let survey: Vec<_> = on
            .plan
            .legs
            .iter()
            .filter(|l| l.kind == LegKind::Survey)
            .collect();
        assert_eq!(survey.len(), n, "the main scheme is unchanged");
        assert!(on.plan.path_length_m > off.plan.path_length_m);
        let water = SafeWater::new(&inputs.depth, 0.0, 0.0, Vec::new(), 0.0);
        legs::check_safety(&water, &on.plan.legs).unwrap();
    }

    #[test]
    fn a_crossline_share_outside_0_to_100_is_refused() {
        for v in [-1.0, 100.5, f64::NAN] {
            let c = PlanConfig {
                crosslines_pct: v,
                ..Default::default()
            };
            let e = c.validate().unwrap_err();
            assert_eq!(e.setting(), crate::config::Setting::Crosslines);
            assert!(e.to_string().contains("crosslines_pct"), "{e}");
        }
    }
}
