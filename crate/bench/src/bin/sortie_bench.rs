//! Sortie split benchmark (issue 16): a synthetic plan of about 10^4 legs
//! (5 000 survey lines of 150 m in 20 columns of 250, joined by 4 999
//! transits) on a 4 km square 20 m deep at 4 m cells, with an island
//! west of the lines that the trips from a launch point on the west edge
//! go round; split with `--endurance 180` (20 % reserve; the far corner is a 70 min round trip) for 1 and 3
//! vessels.
//!
//! `cargo run --release -p swathplan-bench --bin sortie_bench`
//!
//! Prints the wall time of each split (one run; the routes are most of
//! it), the sorties and the makespan. Single-threaded.

use std::time::Instant;
use swathplan_core::config::{PlanConfig, Planner};
use swathplan_core::input::depth::{DepthModel, ValueConvention};
use swathplan_core::input::raster::{GeoTransform, Raster};
use swathplan_core::route::legs::{self, LegConfig};
use swathplan_core::route::path::{LegKind, Path, Run};
use swathplan_core::route::sorties::{split, SortieConfig};
use swathplan_core::route::transit::Router;
use swathplan_core::safety::SafeWater;

const N: usize = 1000;
const CELL: f64 = 4.0;

fn model() -> DepthModel {
    let mut values = Vec::with_capacity(N * N);
    for r in 0..N {
        for c in 0..N {
            // Row 0 is north; the island: x 200-400 m, y 1000-3000 m.
            let (x, y) = (c as f64 * CELL, (N - 1 - r) as f64 * CELL);
            let island = (200.0..400.0).contains(&x) && (1000.0..3000.0).contains(&y);
            values.push(if island { f32::NAN } else { 20.0 });
        }
    }
    let raster = Raster {
        width: N,
        height: N,
        transform: GeoTransform {
            x0: 500_000.0,
            y0: 4_600_000.0 + N as f64 * CELL,
            dx: CELL,
            dy: CELL,
        },
        epsg: Some(32631),
        values,
    };
    DepthModel::from_raster(&raster, ValueConvention::Depth).expect("synthetic depth")
}

fn main() {
    let d = model();
    let sw = d.cell_centre(0, N - 1);
    let at = |e: f64, n: f64| [sw[0] + e, sw[1] + n];
    let mut path = Path::default();
    for col in 0..20 {
        let x0 = 600.0 + col as f64 * 170.0;
        for k in 0..250 {
            let row = if col % 2 == 0 { k } else { 249 - k };
            let y = 20.0 + row as f64 * 15.9;
            let (a, b) = if k % 2 == 0 {
                (at(x0, y), at(x0 + 150.0, y))
            } else {
                (at(x0 + 150.0, y), at(x0, y))
            };
            if let Some(p) = path.runs.last().and_then(|r| r.points.last().copied()) {
                path.runs
                    .push(Run::not_logging(vec![p, a], 120.0, LegKind::Transit));
            }
            path.runs.push(Run {
                points: vec![a, b],
                region: Some(0),
                aperture_deg: 120.0,
                logging: true,
                kind: LegKind::Survey,
            });
        }
    }
    let legcfg = LegConfig::from(&PlanConfig::default());
    let plan = legs::build(&path, Planner::Bf, &d, &legcfg);
    println!(
        "plan: {} legs ({} survey), {:.1} h",
        plan.len(),
        plan.iter().filter(|l| l.logging).count(),
        plan.iter().map(|l| l.duration_s).sum::<f64>() / 3600.0
    );
    for vessels in [1, 3] {
        let router = Router::on(SafeWater::new(&d, 0.0, 0.0, Vec::new(), 0.0));
        let cfg = SortieConfig {
            endurance_min: Some(180.0),
            endurance_km: None,
            reserve_pct: 20.0,
            vessels,
            launches: vec![at(20.0, 2000.0)],
            transit_speed_ms: 2.0,
        };
        let t0 = Instant::now();
        let s = split(&plan, &cfg, &router, &d, &legcfg, Planner::Bf).expect("split");
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        println!(
            "vessels {vessels}: split {ms:.0} ms; {} sorties, {} legs, makespan {:.1} h, balance {:.3}, transit share {:.3}",
            s.report.sorties,
            s.legs.len(),
            s.report.makespan_s / 3600.0,
            s.report.balance,
            s.report.transit_share
        );
    }
}
