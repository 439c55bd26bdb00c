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
    edge_faces: true,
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

#[cfg(test)]
mod tests {
    use crate::config::sensor::SensorConfig;
    use crate::config::{Banding, PlanConfig, Planner};
    use crate::coverage::{evaluate, CoverageConfig};
    use crate::input::depth::{DepthModel, ValueConvention};
    use crate::input::scene::{scene, SceneKind};
    use crate::planners::plan_area;
    use crate::progress::NoProgress;
    use crate::testutil::model;
    use geo::{Contains, Coord, LineString, MapCoords, MultiPolygon, Point, Polygon};

    /// Share of the points of `area` (a 1 m lattice) within half a swath of
    /// a survey leg of `planner`'s plan over a flat 30 m seabed: on a flat
    /// bottom that is the swath coverage.
    fn swept_share(planner: Planner, area: &MultiPolygon<f64>) -> f64 {
        let d = model(140, 140, 1.0, |_, _| 30.0);
        let cfg = PlanConfig {
            planner,
            banding: Banding::Equal(2),
            // W = 16 m: faces of 22.2 m, so the disc is a few faces wide.
            sensor: SensorConfig {
                beams: 64,
                resolution_m: 0.25,
                ..SensorConfig::default()
            },
            ..PlanConfig::default()
        };
        let plan = plan_area(&d, area, &cfg, &mut NoProgress).unwrap();
        let half = cfg.sensor.footprint_width_m() / 2.0;
        let segs: Vec<[[f64; 2]; 2]> = plan
            .legs
            .iter()
            .filter(|l| l.logging)
            .flat_map(|l| {
                let o = d.origin;
                let pts: Vec<[f64; 2]> = l
                    .points_proj
                    .iter()
                    .map(|p| [p[0] - o[0], p[1] - o[1]])
                    .collect();
                pts.windows(2).map(|w| [w[0], w[1]]).collect::<Vec<_>>()
            })
            .collect();
        let dist = |p: [f64; 2], [a, b]: [[f64; 2]; 2]| {
            let (vx, vy) = (b[0] - a[0], b[1] - a[1]);
            let t = (((p[0] - a[0]) * vx + (p[1] - a[1]) * vy) / (vx * vx + vy * vy).max(1e-12))
                .clamp(0.0, 1.0);
            (p[0] - a[0] - t * vx).hypot(p[1] - a[1] - t * vy)
        };
        let (mut inside, mut swept) = (0usize, 0usize);
        for i in 0..140 {
            for j in 0..140 {
                // Local coordinates: the model's centre is the origin.
                let p = [i as f64 - 69.5, j as f64 - 69.5];
                if area.contains(&Point::new(p[0], p[1])) {
                    inside += 1;
                    swept += usize::from(segs.iter().any(|&s| dist(p, s) <= half));
                }
            }
        }
        swept as f64 / inside as f64
    }

    /// A disc no mesh row lines up with: faces partly inside it are kept
    /// and refined (docs/algorithm.md §3.2), so the strip along its edge is
    /// swept. With faces kept by their centroid alone and the tour left
    /// open (before), 98.2 % of the disc was within half a swath of a pass
    /// (MDNUC and NUC); now all of it.
    #[test]
    fn the_strip_along_the_area_edge_is_swept() {
        let ring: Vec<(f64, f64)> = (0..96)
            .map(|k| {
                let t = k as f64 / 96.0 * std::f64::consts::TAU;
                (58.0 * t.cos(), 58.0 * t.sin())
            })
            .collect();
        let disc = MultiPolygon(vec![Polygon::new(LineString::from(ring), vec![])]);
        for planner in [Planner::Mdnuc, Planner::Nuc] {
            let share = swept_share(planner, &disc);
            assert!(
                share >= 0.995,
                "{}: {:.2} % of the disc swept",
                planner.as_str(),
                share * 100.0
            );
        }
    }

    /// The paper's saddle at its own 80 m scale, 10 cm, 256 beams, four
    /// equal bands, scored by the coverage model, at both headings of the
    /// square's axes (the command, whose ROI goes through WGS 84,
    /// gets 180°; `tests/cli_mdplus.rs` runs it). Before the area's edge
    /// was refined (a strip up to one 36 m face wide had no face) MDNUC
    /// covered 85.0 % (90°) and 83.9 % (180°), NUC 84.9 % and 83.5 %; now
    /// MDNUC 98.7 % and 99.1 %, NUC 98.1 % at both (the paper: 99.34 % and
    /// 98.03 %).
    #[test]
    fn mdnuc_covers_the_saddle_at_its_own_scale() {
        let s = scene(SceneKind::Saddle, 1.0, None).unwrap();
        let d = DepthModel::from_raster(&s.raster, ValueConvention::Elevation).unwrap();
        let o = d.origin;
        let roi = MultiPolygon(vec![s.roi.map_coords(|c| Coord {
            x: c.x - o[0],
            y: c.y - o[1],
        })]);
        let covered = |planner, heading| {
            let cfg = PlanConfig {
                planner,
                banding: Banding::Equal(4),
                sensor: SensorConfig {
                    resolution_m: 0.1,
                    ..SensorConfig::default()
                },
                heading_deg: Some(heading),
                ..PlanConfig::default()
            };
            let plan = plan_area(&d, &roi, &cfg, &mut NoProgress).unwrap();
            let ccfg = CoverageConfig {
                resolution_m: 0.1,
                sounding: false,
                ..CoverageConfig::default()
            };
            evaluate(&d, &roi, &plan.legs, &ccfg, &mut |_| true)
                .unwrap()
                .stats
                .coverage_pct
        };
        for heading in [90.0, 180.0] {
            let (md, nuc) = (
                covered(Planner::Mdnuc, heading),
                covered(Planner::Nuc, heading),
            );
            assert!(
                md >= 98.5,
                "{heading}°: MDNUC covers {md:.2} % of the saddle"
            );
            assert!(
                nuc >= 97.5,
                "{heading}°: NUC covers {nuc:.2} % of the saddle"
            );
        }
    }

    /// The built-in harbour as the demo plans it (MDNUC, 10 cm, bands split
    /// at 15 m): the tour's waypoints at the area's edge are pulled onto
    /// safe water, so the safety repair cuts little. With the waypoints of
    /// the edge faces left where they fall (often past the area's edge),
    /// the repair cut 298 m of track out of this path in 48 places (the
    /// demo: 99 legs); now under 60 m (the demo: 17 m, 13 legs).
    #[test]
    fn the_tour_at_the_area_edge_stays_on_safe_water() {
        let s = scene(SceneKind::Harbour, 1.0, None).unwrap();
        let d = DepthModel::from_raster(&s.raster, ValueConvention::Elevation).unwrap();
        let o = d.origin;
        let roi = MultiPolygon(vec![s.roi.map_coords(|c| Coord {
            x: c.x - o[0],
            y: c.y - o[1],
        })]);
        let cfg = PlanConfig {
            planner: Planner::Mdnuc,
            banding: Banding::Breaks(vec![15.0]),
            sensor: SensorConfig {
                resolution_m: 0.1,
                ..SensorConfig::default()
            },
            ..PlanConfig::default()
        };
        let plan = plan_area(&d, &roi, &cfg, &mut NoProgress).unwrap();
        let r = &plan.repair;
        assert!(
            r.cut_m < 60.0 && r.reroutes <= 10,
            "the repair cut {:.0} m in {} places",
            r.cut_m,
            r.reroutes
        );
    }
}
