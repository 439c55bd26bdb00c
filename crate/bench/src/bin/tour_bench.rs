//! Tour builder benchmark: face tree + tour walk on 10⁴, 10⁵ and 10⁶ faces
//! (flat square areas), reporting time per face so linear growth shows as a
//! flat column. Run: `cargo run --release -p swathplan-bench --bin tour_bench`.

use geo::{polygon, MultiPolygon};
use std::time::Instant;
use swathplan_core::config::sensor::SensorConfig;
use swathplan_core::config::Banding;
use swathplan_core::input::depth::{DepthModel, ValueConvention};
use swathplan_core::input::raster::{GeoTransform, Raster};
use swathplan_core::mesh::regions::{partition, RegionConfig};
use swathplan_core::mesh::{facetree, gates, tour};
use swathplan_core::mesh::{Mesh, MeshConfig};

fn main() {
    println!("| faces | face tree (ms) | tour (ms) | tree+tour ns/face | check (ms) |");
    println!("|---:|---:|---:|---:|---:|");
    let mut first = None;
    for target in [10_000usize, 100_000, 1_000_000] {
        // n×n squares of 1 m, two faces each.
        let n = ((target / 2) as f64).sqrt().round() as usize;
        let raster = Raster {
            width: n + 2,
            height: n + 2,
            transform: GeoTransform {
                x0: 500_000.0,
                y0: 4_600_000.0,
                dx: 1.0,
                dy: 1.0,
            },
            epsg: Some(32631),
            values: vec![10.0; (n + 2) * (n + 2)],
        };
        let depth = DepthModel::from_raster(&raster, ValueConvention::Depth).unwrap();
        let b = depth.bounds();
        let area = MultiPolygon(vec![
            polygon![(x: b[0] + 1.0, y: b[1] + 1.0), (x: b[2] - 1.0, y: b[1] + 1.0), (x: b[2] - 1.0, y: b[3] - 1.0), (x: b[0] + 1.0, y: b[3] - 1.0)],
        ]);
        let cfg = MeshConfig {
            face_side_m: 1.0,
            heading_deg: 90.0,
            min_depth_m: 0.0,
            tide_m: 0.0,
            max_faces: 10_000_000,
            keep_partial: false,
        };
        let mesh = Mesh::build(&depth, &area, &cfg).unwrap();
        let rcfg = RegionConfig::new(Banding::Single);
        let regions = partition(&mesh, &SensorConfig::default(), &rcfg).unwrap();
        let rtree = gates::build(&mesh, &regions, &[0]);
        let mut best = (f64::MAX, f64::MAX);
        let mut last = None;
        for _ in 0..3 {
            let t0 = Instant::now();
            let ft = facetree::build(&mesh, &regions, &rtree, &[0]);
            let t1 = Instant::now();
            let t = tour::build(&mesh, &ft);
            let t2 = Instant::now();
            best.0 = best.0.min((t1 - t0).as_secs_f64());
            best.1 = best.1.min((t2 - t1).as_secs_f64());
            last = Some((ft, t));
        }
        let (ft, t) = last.unwrap();
        let tc = Instant::now();
        tour::check(&mesh, &ft, &t).expect("tour invariants");
        let check_ms = tc.elapsed().as_secs_f64() * 1e3;
        let per_face = (best.0 + best.1) * 1e9 / mesh.len() as f64;
        first.get_or_insert(per_face);
        println!(
            "| {} | {:.1} | {:.1} | {:.0} | {:.0} |",
            mesh.len(),
            best.0 * 1e3,
            best.1 * 1e3,
            per_face,
            check_ms
        );
    }
    println!("\n(ns/face constant across sizes = linear growth; best of 3 runs, one core)");
}
