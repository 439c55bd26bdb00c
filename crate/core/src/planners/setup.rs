//! The setup every planner starts from: validated settings, the line
//! heading, the mesh, the depth regions with their apertures, the parts of
//! the area with their roots, and the router.

use super::{stage, PlanError, PlannerSpec};
use crate::config::sensor::swath_width_m;
use crate::config::{Banding, ConfigError, PlanConfig, TreeKind};
use crate::input::depth::DepthModel;
use crate::input::gaps::GapRaster;
use crate::mesh::refine;
use crate::mesh::regions::{self, RegionConfig, Regions};
use crate::mesh::{main_axis_heading_deg, Mesh, MeshConfig};
use crate::progress::{Progress, Stage};
use crate::route::transit::Router;
use crate::safety::{NoGo, SafeWater};
use geo::{Contains, MultiPolygon};

/// What every planner's path is drawn from.
pub struct Setup<'a> {
    pub depth: &'a DepthModel,
    /// The survey area, local coordinates (holes excluded).
    pub area: &'a MultiPolygon<f64>,
    pub cfg: &'a PlanConfig,
    /// Plan only for these gaps (`swathplan infill`).
    pub gaps: Option<&'a GapRaster>,
    /// The sensor's footprint width (the line spacing), metres.
    pub footprint_m: f64,
    /// Line heading: `--heading`, else the area's main axis; degrees.
    pub heading_deg: f64,
    pub mesh: Mesh,
    /// Depth regions with their apertures (one region banding, and one
    /// aperture from the mean depth, for single-depth planners).
    pub regions: Regions,
    /// Separate water bodies of the mesh.
    pub parts: usize,
    /// One root face per part, nearest-first from the launch point.
    pub roots: Vec<u32>,
    /// Transits and water tests on safe water (depth, no-go areas,
    /// clearance).
    pub router: Router<'a>,
    /// Warnings of the setup (depth-limited faces, clamped apertures).
    pub warnings: Vec<String>,
}

impl<'a> Setup<'a> {
    /// Validates `cfg` and builds the mesh, regions and roots the planner
    /// described by `spec` needs.
    pub fn new(
        depth: &'a DepthModel,
        area: &'a MultiPolygon<f64>,
        cfg: &'a PlanConfig,
        gaps: Option<&'a GapRaster>,
        nogo: &[NoGo],
        spec: &PlannerSpec,
        progress: &mut dyn Progress,
    ) -> Result<Setup<'a>, PlanError> {
        cfg.validate()?;
        if gaps.is_some() && !spec.infill {
            return Err(ConfigError::InfillPlanner(cfg.planner.as_str()).into());
        }
        let mut warnings = Vec::new();
        let heading_deg = cfg
            .heading_deg
            .map(|h| h.rem_euclid(360.0))
            .unwrap_or_else(|| main_axis_heading_deg(area));
        stage(progress, Stage::Mesh, 0.0)?;
        let mesh = build_mesh(depth, area, cfg, spec, heading_deg)?;
        stage(progress, Stage::Regions, 0.0)?;
        let (mesh, regions) = build_regions(depth, area, mesh, cfg, spec, &mut warnings)?;
        let (parts, roots) = roots(&mesh, cfg.start_local, spec.edge_faces);
        Ok(Setup {
            depth,
            area,
            cfg,
            gaps,
            footprint_m: cfg.sensor.footprint_width_m(),
            heading_deg,
            mesh,
            regions,
            parts,
            roots,
            router: Router::on(SafeWater::new(
                depth,
                cfg.min_depth_m,
                cfg.tide_m,
                nogo.to_vec(),
                cfg.clearance_m,
            )),
            warnings,
        })
    }

    /// Where the vessel starts: the launch point, else the first root.
    pub fn start(&self) -> [f64; 2] {
        self.cfg
            .start_local
            .unwrap_or(self.mesh.centroids[self.roots[0] as usize])
    }
}

fn build_mesh(
    depth: &DepthModel,
    area: &MultiPolygon<f64>,
    cfg: &PlanConfig,
    spec: &PlannerSpec,
    heading_deg: f64,
) -> Result<Mesh, PlanError> {
    let mesh = Mesh::build(
        depth,
        area,
        &MeshConfig {
            face_side_m: cfg.face_side_m(),
            heading_deg,
            min_depth_m: cfg.min_depth_m,
            tide_m: cfg.tide_m,
            max_faces: cfg.max_faces,
            keep_partial: spec.edge_faces,
        },
    )?;
    if cfg.check_invariants {
        mesh.sanity_check().map_err(|detail| PlanError::Invariant {
            stage: "mesh",
            detail,
        })?;
    }
    Ok(mesh)
}

/// The depth regions: partitioned by the planner's banding, then (mdnuc+)
/// the depth-limited refinement, or (single-depth planners) one aperture
/// from the mean depth; warnings for clamped regions the planner does not
/// size for.
fn build_regions(
    depth: &DepthModel,
    area: &MultiPolygon<f64>,
    mesh: Mesh,
    cfg: &PlanConfig,
    spec: &PlannerSpec,
    warnings: &mut Vec<String>,
) -> Result<(Mesh, Regions), PlanError> {
    let banding = if spec.multi_depth {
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
    let (mesh, mut regions) = if spec.depth_limited {
        depth_limited(depth, area, mesh, regions, cfg, warnings)?
    } else if spec.edge_faces {
        edge_refined(depth, area, mesh, regions, cfg)?
    } else {
        (mesh, regions)
    };
    if !spec.multi_depth {
        // One aperture from the mean depth of the whole area (weighted by
        // face area: refined edge faces are smaller).
        let areas = mesh.face_areas_m2();
        let mean = mesh
            .depth_mean_m
            .iter()
            .zip(&areas)
            .map(|(d, a)| d * a)
            .sum::<f64>()
            / areas.iter().sum::<f64>();
        let range = mean - cfg.draft_m + cfg.tide_m;
        let ap = cfg.sensor.aperture_for_range(range);
        for r in &mut regions.regions {
            r.aperture_deg = ap.deg;
            r.clamped = ap.clamped_max;
            r.swath_mean_m = swath_width_m(r.depth_mean_m - cfg.draft_m + cfg.tide_m, ap.deg);
        }
    }
    // A clamped aperture means gaps, unless the planner sizes its faces
    // (mdnuc+) or lines (adaptive) for the real swath.
    let w = cfg.sensor.footprint_width_m();
    for r in regions
        .regions
        .iter()
        .filter(|r| r.clamped && !spec.sizes_for_clamp)
    {
        warnings.push(match cfg.sensor.aperture.fixed_deg() {
            Some(deg) => format!(
                "region {} (mean depth {:.1} m) needs more than the sonar's fixed {deg:.0}° aperture: its swath is {:.1} m, narrower than the {:.1} m footprint, so expect gaps there (plan with mdnuc+ or adaptive, which size for the real swath, or use a finer --resolution)",
                r.id, r.depth_mean_m, r.swath_mean_m, w
            ),
            None => format!(
                "region {} (mean depth {:.1} m) needs more than the {:.0}° aperture limit: its swath is {:.1} m, narrower than the {:.1} m footprint, so expect gaps there (raise --aperture-max if the sonar allows, or use a finer --resolution)",
                r.id, r.depth_mean_m, cfg.sensor.aperture.limits().1, r.swath_mean_m, w
            ),
        });
    }
    Ok((mesh, regions))
}

/// The parts of the mesh and one root face each, visited nearest-first
/// from the launch point (else the first face).
///
/// With `boundary_root` (the planners that refine the area's edge) each part is rooted on a face with a
/// boundary edge: an interior root (possible once refinement drops faces
/// at the ROI edge) has all three neighbours as tree children, the tour
/// then ends in the child across its entry side, and if that child is
/// across a gate its region is never left. Every part has boundary faces.
fn roots(mesh: &Mesh, start: Option<[f64; 2]>, boundary_root: bool) -> (usize, Vec<u32>) {
    let (part_of, nparts) = mesh.components(|_, _| true);
    let mut pos = start.unwrap_or(mesh.centroids[0]);
    let mut part_done = vec![false; nparts];
    let mut roots = Vec::with_capacity(nparts);
    for _ in 0..nparts {
        let f = nearest_face(mesh, pos, |f| {
            !part_done[part_of[f] as usize]
                && (!boundary_root || mesh.neighbours[f].contains(&crate::mesh::NONE))
        })
        .expect("an unvisited part has faces");
        part_done[part_of[f as usize] as usize] = true;
        roots.push(f);
        pos = mesh.centroids[f as usize];
    }
    (nparts, roots)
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

/// NUC and MDNUC at the area's edge (docs/algorithm.md §3.2): faces
/// straddling it are bisected down to a leg of `EDGE_LEG_OVER_W·W` (one
/// bisection of the paper's `1.39·W` faces) ...
const EDGE_LEG_OVER_W: f64 = 1.0;
/// ... and those whose centroid is outside it down to `OUTSIDE_LEG_OVER_W·W`
/// (three bisections).
const OUTSIDE_LEG_OVER_W: f64 = 0.5;

/// NUC and MDNUC: the base faces at the survey area's edge, including
/// those only partly in it (kept by `keep_partial`), are bisected by
/// `refine::edge_split`, and the refined faces whose centroid is inside
/// are kept, so the tour reaches the edge. Interior faces keep the paper's
/// size; closure refines a band next to the edge.
fn edge_refined(
    depth: &DepthModel,
    area: &MultiPolygon<f64>,
    mesh: Mesh,
    regions: Regions,
    cfg: &PlanConfig,
) -> Result<(Mesh, Regions), PlanError> {
    let inside = |c: [f64; 2]| {
        matches!(depth.sample(c[0], c[1]), Some(d) if d + cfg.tide_m >= cfg.min_depth_m)
            && area.contains(&geo::Point::new(c[0], c[1]))
    };
    let w = cfg.sensor.footprint_width_m();
    let split = refine::edge_split(inside, EDGE_LEG_OVER_W * w, OUTSIDE_LEG_OVER_W * w);
    let refined = refine::refine_where(&mesh, depth, split, cfg.max_faces, inside)?;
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
        let swath = swath_width_m(range, r.aperture_deg);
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
