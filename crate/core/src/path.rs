//! Path (ALGORITHM.md §3.7): the vessel track as a sequence of runs, each
//! with one region, aperture and logging state, in local coordinates.
//!
//! For the NUC planners the path follows the tour's quad waypoints and is
//! cut where it crosses a gate (at the midpoint of the link, which lies on
//! the gate edge); separate parts of the area are joined by routed transits.
//! The back-and-forth planners build their `Path` in `bf.rs`.
//!
//! Owns: `Run`, `Path`, and turning a tour into a path.

use crate::mesh::Mesh;
use crate::regions::Regions;
use crate::tour::{waypoint, Tour};
use crate::transit::Router;

/// A stretch of track with one setting.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    /// Local coordinates, metres.
    pub points: Vec<[f64; 2]>,
    pub region: Option<u32>,
    pub aperture_deg: f64,
    pub logging: bool,
}

#[derive(Clone, Debug, Default)]
pub struct Path {
    pub runs: Vec<Run>,
    pub warnings: Vec<String>,
}

impl Path {
    pub fn length_m(&self) -> f64 {
        self.runs.iter().map(|r| polyline_length(&r.points)).sum()
    }

    /// Appends a transit from the current end to `to` (no-op when already
    /// there), with the aperture of what follows.
    pub fn transit_to(&mut self, router: &Router, to: [f64; 2], aperture_deg: f64) {
        let Some(from) = self.runs.last().and_then(|r| r.points.last().copied()) else {
            return;
        };
        if (from[0] - to[0]).hypot(from[1] - to[1]) < 1e-6 {
            return;
        }
        let route = router.route(from, to);
        if route.unsafe_fallback {
            self.warnings.push(format!(
                "no navigable water connects ({:.0}, {:.0}) to ({:.0}, {:.0}) (local m); the transit between them is a straight line over land or shallows — check it before sailing",
                from[0], from[1], to[0], to[1]
            ));
        }
        self.runs.push(Run {
            points: route.points,
            region: None,
            aperture_deg,
            logging: false,
        });
    }
}

pub fn polyline_length(p: &[[f64; 2]]) -> f64 {
    p.windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum()
}

/// Path along the tour waypoints, split at region changes.
pub fn from_tour(mesh: &Mesh, regions: &Regions, tour: &Tour, router: &Router) -> Path {
    let mut path = Path::default();
    for part in &tour.parts {
        let region_of = |q: u32| regions.face_region[(q / 3) as usize];
        let first = waypoint(mesh, part[0]);
        let r0 = region_of(part[0]);
        path.transit_to(router, first, regions.regions[r0 as usize].aperture_deg);
        let mut run = Run {
            points: vec![first],
            region: Some(r0),
            aperture_deg: regions.regions[r0 as usize].aperture_deg,
            logging: true,
        };
        for w in part.windows(2) {
            let (ra, rb) = (region_of(w[0]), region_of(w[1]));
            let pb = waypoint(mesh, w[1]);
            if ra != rb {
                let pa = *run.points.last().expect("run is never empty");
                let mid = [(pa[0] + pb[0]) / 2.0, (pa[1] + pb[1]) / 2.0];
                run.points.push(mid);
                let next = Run {
                    points: vec![mid],
                    region: Some(rb),
                    aperture_deg: regions.regions[rb as usize].aperture_deg,
                    logging: true,
                };
                path.runs.push(std::mem::replace(&mut run, next));
            }
            run.points.push(pb);
        }
        path.runs.push(run);
    }
    path
}
