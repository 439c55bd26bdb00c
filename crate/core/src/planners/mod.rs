//! The planning entry point: chains the typed stages
//! `DepthModel → Mesh → Regions → RegionTree+Gates → FaceTree → Tour → Path
//! → Legs` for one planner (ALGORITHM.md §3–§4).
//!
//! Owns: `PlanConfig` (validated settings), `Plan` (the result) and
//! [`plan_area`].

pub mod adaptive;
pub mod bf;

use crate::config::ConfigError;
use crate::config::PlanConfig;
use crate::config::{AperturePer, Banding, Planner, TreeKind};
use crate::input::depth::DepthModel;
use crate::input::gaps::GapRaster;
use crate::mesh::facetree;
use crate::mesh::gates;
use crate::mesh::refine;
use crate::mesh::regions::{self, Region, RegionConfig, RegionError, Regions};
use crate::mesh::tour;
use crate::mesh::{main_axis_heading_deg, Mesh, MeshConfig, MeshError};
use crate::planners::adaptive::AdaptiveConfig;
use crate::progress::{Progress, Stage};
use crate::route::aperture::{self, LegApertureConfig};
use crate::route::legs::{self, Leg, LegConfig};
use crate::route::path::{self, Path};
use crate::route::transit::Router;
use geo::{Contains, MultiPolygon};
use serde::Serialize;
use thiserror::Error;
use web_time::Instant;

#[derive(Debug, Error, PartialEq)]
pub enum PlanError {
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error(transparent)]
    Mesh(#[from] MeshError),
    #[error(transparent)]
    Regions(#[from] RegionError),
    #[error("the {} planner found no survey line in the area (its water is narrower than one line spacing of {spacing_m:.1} m); use a finer --resolution, fewer --beams, a larger ROI or the mdnuc planner", planner.as_str())]
    NoSurveyLine { planner: Planner, spacing_m: f64 },
    #[error("planning was cancelled")]
    Cancelled,
    #[error("internal invariant violated in stage {stage}: {detail} (please report this with the input files)")]
    Invariant { stage: &'static str, detail: String },
}

/// A gate in output form: the edge the path crosses to enter a region.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GateInfo {
    pub from_region: u32,
    pub to_region: u32,
    pub slope: f64,
    /// Edge end points, local coordinates.
    #[serde(skip)]
    pub edge_local: [[f64; 2]; 2],
}

/// The result of planning one area with one planner.
#[derive(Clone, Debug)]
pub struct Plan {
    pub config: PlanConfig,
    pub legs: Vec<Leg>,
    pub regions: Vec<Region>,
    pub gates: Vec<GateInfo>,
    pub mesh: Mesh,
    pub face_region: Vec<u32>,
    pub footprint_width_m: f64,
    pub heading_deg: f64,
    /// Separate water bodies planned as separate tours.
    pub parts: usize,
    pub aperture_changes: usize,
    pub path_length_m: f64,
    pub survey_time_s: f64,
    pub plan_ms: f64,
    pub warnings: Vec<String>,
}

fn stage(progress: &mut dyn Progress, name: Stage, f: f64) -> Result<(), PlanError> {
    if progress.update(name, f) {
        Ok(())
    } else {
        Err(PlanError::Cancelled)
    }
}

fn nearest_face(mesh: &Mesh, p: [f64; 2], mut keep: impl FnMut(usize) -> bool) -> Option<u32> {
    let mut best = (f64::MAX, None);
    for (f, c) in mesh.centroids.iter().enumerate() {
        if keep(f) {
            let d = (c[0] - p[0]).powi(2) + (c[1] - p[1]).powi(2);
            if d < best.0 {
                best = (d, Some(f as u32));
            }
        }
    }
    best.1
}

/// mdnuc+: apertures and face sizes from each region's depth quantile,
/// then the conforming refinement of the mesh (`refine`).
fn depth_limited(
    depth: &DepthModel,
    area: &MultiPolygon<f64>,
    mesh: Mesh,
    mut regions: Regions,
    cfg: &PlanConfig,
    warnings: &mut Vec<String>,
) -> Result<(Mesh, Regions), PlanError> {
    let generations = refine::depth_limited_generations(
        &mesh,
        &mut regions,
        &cfg.sensor,
        cfg.depth_quantile,
        cfg.draft_m,
        cfg.tide_m,
        // A comb's teeth are straight rows on axis-aligned faces, after an
        // even number of bisections (odd ones are turned 45°).
        cfg.tree == TreeKind::Comb,
    );
    let dq = refine::region_depth_quantiles(&mesh, &regions, cfg.depth_quantile);
    for ((r, &g), d) in regions.regions.iter().zip(&generations).zip(dq) {
        let range = d - cfg.draft_m + cfg.tide_m;
        let swath = crate::config::sensor::swath_width_m(range, r.aperture_deg);
        if g == refine::MAX_GENERATION && r.face_side_m > cfg.face_factor * swath {
            warnings.push(format!(
                "region {} (depth {:.1} m at the {:.0}% quantile) has a swath of only {:.2} m: its faces stop at {:.2} m (the finest mdnuc+ makes), so expect gaps there",
                r.id,
                range,
                cfg.depth_quantile * 100.0,
                swath,
                r.face_side_m
            ));
        }
    }
    // Base faces only partly in the survey area (kept by `keep_partial`)
    // are refined two more generations and lose the refined faces outside
    // it, so the mesh follows the ROI edge to half a face.
    let inside = |c: [f64; 2]| {
        matches!(depth.sample(c[0], c[1]), Some(d) if d + cfg.tide_m >= cfg.min_depth_m)
            && area.contains(&geo::Point::new(c[0], c[1]))
    };
    let target: Vec<u8> = (0..mesh.len())
        .map(|f| {
            let g = generations[regions.face_region[f] as usize];
            if inside(mesh.centroids[f]) {
                g
            } else {
                (g + 2).min(refine::MAX_GENERATION)
            }
        })
        .collect();
    let refined = refine::refine(&mesh, depth, &target, cfg.max_faces, inside)?;
    if cfg.check_invariants {
        refined
            .mesh
            .sanity_check()
            .map_err(|detail| PlanError::Invariant {
                stage: "refine",
                detail,
            })?;
    }
    let regions = refine::refined_regions(&regions, &refined);
    Ok((refined.mesh, regions))
}

/// Plans the area `area` (local coordinates; holes excluded) over `depth`.
pub fn plan_area(
    depth: &DepthModel,
    area: &MultiPolygon<f64>,
    cfg: &PlanConfig,
    progress: &mut dyn Progress,
) -> Result<Plan, PlanError> {
    plan_area_gaps(depth, area, cfg, None, progress)
}

/// [`plan_area`], with `gaps`: plan only for the gaps of a coverage raster
/// (`swathplan infill`; adaptive planner only).
pub fn plan_area_gaps(
    depth: &DepthModel,
    area: &MultiPolygon<f64>,
    cfg: &PlanConfig,
    gaps: Option<&GapRaster>,
    progress: &mut dyn Progress,
) -> Result<Plan, PlanError> {
    let t0 = Instant::now();
    cfg.validate()?;
    if gaps.is_some() && cfg.planner != Planner::Adaptive {
        return Err(ConfigError::InfillPlanner(cfg.planner.as_str()).into());
    }
    let mut warnings = Vec::new();
    let w = cfg.sensor.footprint_width_m();
    let heading_deg = cfg
        .heading_deg
        .map(|h| h.rem_euclid(360.0))
        .unwrap_or_else(|| main_axis_heading_deg(area));
    stage(progress, Stage::Mesh, 0.0)?;
    let mesh = Mesh::build(
        depth,
        area,
        &MeshConfig {
            face_side_m: cfg.face_side_m(),
            heading_deg,
            min_depth_m: cfg.min_depth_m,
            tide_m: cfg.tide_m,
            max_faces: cfg.max_faces,
            keep_partial: cfg.planner == Planner::MdnucPlus,
        },
    )?;
    if cfg.check_invariants {
        mesh.sanity_check().map_err(|detail| PlanError::Invariant {
            stage: "mesh",
            detail,
        })?;
    }
    stage(progress, Stage::Regions, 0.0)?;
    let multi_depth = matches!(
        cfg.planner,
        Planner::Mdnuc | Planner::Mdbf | Planner::MdnucPlus
    );
    let banding = if multi_depth {
        cfg.banding.clone()
    } else {
        Banding::Single
    };
    let rcfg = RegionConfig {
        banding,
        min_region_faces: cfg.min_region_faces,
        draft_m: cfg.draft_m,
        tide_m: cfg.tide_m,
    };
    let regions = regions::partition(&mesh, &cfg.sensor, &rcfg)?;
    let (mesh, mut regions) = if cfg.planner == Planner::MdnucPlus {
        depth_limited(depth, area, mesh, regions, cfg, &mut warnings)?
    } else {
        (mesh, regions)
    };
    if !multi_depth {
        // One aperture from the mean depth of the whole area.
        let mean = mesh.depth_mean_m.iter().sum::<f64>() / mesh.len() as f64;
        let range = mean - cfg.draft_m + cfg.tide_m;
        let ap = cfg.sensor.aperture_for_range(range);
        for r in &mut regions.regions {
            r.aperture_deg = ap.deg;
            r.clamped = ap.clamped_max;
            r.swath_mean_m = crate::config::sensor::swath_width_m(
                r.depth_mean_m - cfg.draft_m + cfg.tide_m,
                ap.deg,
            );
        }
    }
    // mdnuc+ sizes the faces of clamped regions for their real swath, and
    // the adaptive planner its lines: a clamped aperture means no gaps there.
    let sized = matches!(cfg.planner, Planner::MdnucPlus | Planner::Adaptive);
    for r in regions.regions.iter().filter(|r| r.clamped && !sized) {
        warnings.push(format!(
            "region {} (mean depth {:.1} m) needs more than the {:.0}° aperture limit: its swath is {:.1} m, narrower than the {:.1} m footprint, so expect gaps there (raise --aperture-max if the sonar allows, or use a finer --resolution)",
            r.id, r.depth_mean_m, cfg.sensor.aperture_max_deg, r.swath_mean_m, w
        ));
    }

    // Parts of the area, visited nearest-first from the launch point.
    let (part_of, nparts) = mesh.components(|_, _| true);
    let mut pos = cfg.start_local.unwrap_or(mesh.centroids[0]);
    let mut part_done = vec![false; nparts];
    let mut roots = Vec::with_capacity(nparts);
    // mdnuc+ roots each part on a face with a boundary edge: an interior
    // root (possible once refinement drops faces at the ROI edge) has all
    // three neighbours as tree children, the tour then ends in the child
    // across its entry side, and if that child is across a gate its region
    // is never left. Every part has boundary faces.
    let boundary_root = cfg.planner == Planner::MdnucPlus;
    for _ in 0..nparts {
        let f = nearest_face(&mesh, pos, |f| {
            !part_done[part_of[f] as usize]
                && (!boundary_root || mesh.neighbours[f].contains(&crate::mesh::NONE))
        })
        .expect("an unvisited part has faces");
        part_done[part_of[f as usize] as usize] = true;
        roots.push(f);
        pos = mesh.centroids[f as usize];
    }
    let router = Router::new(depth, cfg.min_depth_m, cfg.tide_m);
    let root_regions: Vec<u32> = roots
        .iter()
        .map(|&f| regions.face_region[f as usize])
        .collect();

    stage(progress, Stage::Gates, 0.0)?;
    let rtree = gates::build(&mesh, &regions, &root_regions);
    let nuc = matches!(
        cfg.planner,
        Planner::Mdnuc | Planner::Nuc | Planner::MdnucPlus
    );
    let gate_info: Vec<GateInfo> = rtree
        .gates
        .iter()
        .filter(|_| nuc)
        .map(|g| {
            let (a, b) = mesh.edge(g.parent_face, g.parent_edge as usize);
            GateInfo {
                from_region: g.parent_region,
                to_region: g.child_region,
                slope: g.slope,
                edge_local: [a, b],
            }
        })
        .collect();

    let mut heading_deg = heading_deg;
    let mut path = match cfg.planner {
        Planner::Adaptive => {
            stage(progress, Stage::Lines, 0.0)?;
            let acfg = AdaptiveConfig {
                sensor: cfg.sensor.clone(),
                overlap: cfg.overlap,
                turn_radius_m: cfg.turn_radius_m,
                draft_m: cfg.draft_m,
                tide_m: cfg.tide_m,
                min_depth_m: cfg.min_depth_m,
                heading_deg: cfg.heading_deg,
                start_local: cfg.start_local,
            };
            let ap = adaptive::plan(depth, area, &acfg, &router, gaps);
            heading_deg = match ap.heading_deg.rem_euclid(360.0) {
                h if h >= 360.0 - 1e-9 => 0.0,
                h => h,
            };
            let mut p = ap.path;
            if ap.routed_joins > 0 {
                warnings.push(format!(
                    "{} of the joins between adaptive lines had no room for a {:.0} m turn on safe water and follow a routed transit with sharper corners",
                    ap.routed_joins, cfg.turn_radius_m
                ));
            }
            if p.runs.is_empty() {
                warnings.push(
                    "nothing to survey: the target has no cells (no gaps, or no water in the ROI)"
                        .into(),
                );
            }
            for run in p.runs.iter_mut().filter(|r| r.logging) {
                run.region = mesh
                    .locate(run.points[0])
                    .map(|f| regions.face_region[f as usize]);
            }
            p
        }
        Planner::Mdnuc | Planner::Nuc | Planner::MdnucPlus => {
            stage(progress, Stage::Tour, 0.0)?;
            let ftree = facetree::build_kind(cfg.tree, &mesh, &regions, &rtree, &roots);
            let t = tour::build(&mesh, &ftree);
            // Always on (O(F), ~10% of the tour build): a broken tour is an
            // error, never a plan file.
            tour::check(&mesh, &ftree, &t).map_err(|detail| PlanError::Invariant {
                stage: "tour",
                detail,
            })?;
            stage(progress, Stage::Path, 0.0)?;
            let mut p = path::from_tour(&mesh, &regions, &t, &router);
            if cfg.tree == TreeKind::Comb {
                path::straighten(&mut p, &router, |run| {
                    run.region
                        .map_or(0.0, |r| regions.regions[r as usize].face_side_m * 0.1)
                });
            }
            p
        }
        Planner::Bf => {
            stage(progress, Stage::Lanes, 0.0)?;
            let ap = regions.regions[0].aperture_deg;
            let lanes = bf::lanes(&mesh, w, |_, p| router.water(p));
            let mut p = Path::default();
            bf::append_lanes(
                &mut p,
                &router,
                &lanes,
                cfg.start_local.unwrap_or(mesh.centroids[roots[0] as usize]),
                None,
                ap,
            );
            for run in p.runs.iter_mut().filter(|r| r.logging) {
                run.region = mesh
                    .locate(run.points[0])
                    .map(|f| regions.face_region[f as usize]);
            }
            p
        }
        Planner::Mdbf => {
            stage(progress, Stage::Lanes, 0.0)?;
            let per_region: Vec<Vec<bf::Lane>> = (0..regions.regions.len() as u32)
                .map(|r| {
                    bf::lanes(&mesh, w, |f, p| {
                        regions.face_region[f as usize] == r && router.water(p)
                    })
                })
                .collect();
            let mut p = Path::default();
            let mut done = vec![false; per_region.len()];
            let mut pos = cfg.start_local.unwrap_or(mesh.centroids[roots[0] as usize]);
            for _ in 0..per_region.len() {
                let d2 = |q: [f64; 2]| (q[0] - pos[0]).powi(2) + (q[1] - pos[1]).powi(2);
                let next = (0..per_region.len())
                    .filter(|&r| !done[r] && !per_region[r].is_empty())
                    .min_by(|&a, &b| {
                        let da = per_region[a]
                            .iter()
                            .map(|l| d2(l.a).min(d2(l.b)))
                            .fold(f64::MAX, f64::min);
                        let db = per_region[b]
                            .iter()
                            .map(|l| d2(l.a).min(d2(l.b)))
                            .fold(f64::MAX, f64::min);
                        da.total_cmp(&db)
                    });
                let Some(r) = next else { break };
                done[r] = true;
                bf::append_lanes(
                    &mut p,
                    &router,
                    &per_region[r],
                    pos,
                    Some(r as u32),
                    regions.regions[r].aperture_deg,
                );
                pos = *p.runs.last().and_then(|x| x.points.last()).unwrap_or(&pos);
            }
            let skipped = (0..per_region.len())
                .filter(|&r| per_region[r].is_empty())
                .count();
            if skipped > 0 {
                warnings.push(format!("{skipped} region(s) are too small for a back-and-forth line at {w:.1} m spacing and get no survey line"));
            }
            p
        }
    };
    warnings.append(&mut path.warnings);
    if cfg.aperture_per == AperturePer::Leg {
        stage(progress, Stage::Apertures, 0.0)?;
        aperture::per_leg(
            &mut path,
            depth,
            &cfg.sensor,
            &LegApertureConfig {
                min_leg_m: cfg.min_leg_m,
                quantile: cfg.depth_quantile,
                draft_m: cfg.draft_m,
                tide_m: cfg.tide_m,
            },
        );
    }
    stage(progress, Stage::Legs, 0.0)?;
    let lcfg = LegConfig {
        survey_speed_ms: cfg.speed_ms,
        transit_speed_ms: cfg.transit_speed_ms.unwrap_or(cfg.speed_ms),
        draft_m: cfg.draft_m,
        tide_m: cfg.tide_m,
        max_leg_m: cfg.max_leg_m,
    };
    let legs = legs::build(&path, cfg.planner, depth, &lcfg);
    // (Infill over a raster with no gaps has nothing to plan, legitimately.)
    if gaps.is_none() && !legs.iter().any(|l| l.logging) {
        // Found by fuzzing: B&F on a one-face mesh had no lane to run.
        return Err(PlanError::NoSurveyLine {
            planner: cfg.planner,
            spacing_m: w,
        });
    }
    let aperture_changes = legs::aperture_changes(&legs);
    let path_length_m = legs.iter().map(|l| l.length_m).sum();
    let survey_time_s = legs.iter().map(|l| l.duration_s).sum();
    stage(progress, Stage::Legs, 1.0)?;
    Ok(Plan {
        config: cfg.clone(),
        legs,
        regions: regions.regions,
        gates: gate_info,
        face_region: regions.face_region,
        mesh,
        footprint_width_m: w,
        heading_deg,
        parts: nparts,
        aperture_changes,
        path_length_m,
        survey_time_s,
        plan_ms: t0.elapsed().as_secs_f64() * 1e3,
        warnings,
    })
}
