//! The tour-based planners (docs/algorithm.md §3): NUC (one aperture from
//! the mean depth), MDNUC (depth regions with one aperture each) and MDNUC+
//! (MDNUC on faces refined to each region's depth-limited swath). The
//! region tree and its gates order the regions; a face tree inside them
//! gives one non-revisiting tour, the tour the path.
//!
//! Owns: the gates in output form and the tour-to-path step.

use super::{stage, GateInfo, PlanError, Planned, PlannerSpec, Setup};
use crate::config::TreeKind;
use crate::mesh::{facetree, gates, tour};
use crate::progress::{Progress, Stage};
use crate::route::path::{from_tour, straighten};

pub const NUC: PlannerSpec = PlannerSpec {
    path,
    multi_depth: false,
    depth_limited: false,
    sizes_for_clamp: false,
    infill: false,
};

pub const MDNUC: PlannerSpec = PlannerSpec {
    multi_depth: true,
    ..NUC
};

pub const MDNUC_PLUS: PlannerSpec = PlannerSpec {
    multi_depth: true,
    depth_limited: true,
    sizes_for_clamp: true,
    ..NUC
};

/// Gates, face tree, tour (checked) and the path along it; on a comb tree
/// the passes are straightened.
fn path(s: &Setup, progress: &mut dyn Progress) -> Result<Planned, PlanError> {
    let (mesh, regions) = (&s.mesh, &s.regions);
    stage(progress, Stage::Gates, 0.0)?;
    let root_regions: Vec<u32> = s
        .roots
        .iter()
        .map(|&f| regions.face_region[f as usize])
        .collect();
    let rtree = gates::build(mesh, regions, &root_regions);
    let gates = rtree
        .gates
        .iter()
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
    stage(progress, Stage::Tour, 0.0)?;
    let ftree = facetree::build_kind(s.cfg.tree, mesh, regions, &rtree, &s.roots);
    let t = tour::build(mesh, &ftree);
    // Always on (O(F), ~10% of the tour build): a broken tour is an error,
    // never a plan file.
    tour::check(mesh, &ftree, &t).map_err(|detail| PlanError::Invariant {
        stage: "tour",
        detail,
    })?;
    stage(progress, Stage::Path, 0.0)?;
    let mut p = from_tour(mesh, regions, &t, &s.router);
    if s.cfg.tree == TreeKind::Comb {
        straighten(&mut p, &s.router, |run| {
            run.region
                .map_or(0.0, |r| regions.regions[r as usize].face_side_m * 0.1)
        });
    }
    Ok(Planned {
        gates,
        ..Planned::new(s, p)
    })
}
