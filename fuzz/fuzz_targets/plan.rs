//! The whole pipeline on small random rasters, ROIs and settings, with the
//! stage invariants checked (`check_invariants`, plus the always-on tour
//! check). Any `Err` is fine; a panic, or an `Ok` plan that breaks an
//! output invariant, is a bug.
#![no_main]
use libfuzzer_sys::fuzz_target;
use swathplan_core::depth::ValueConvention;
use swathplan_core::legs::Planner;
use swathplan_core::pipeline::EvaluateOptions;
use swathplan_core::raster::{GeoTransform, Raster};
use swathplan_core::regions::Banding;
use swathplan_core::{plan, Inputs, NoProgress, PlanOptions};

struct Bytes<'a>(&'a [u8], usize);

impl Bytes<'_> {
    fn next(&mut self) -> u8 {
        let b = self.0.get(self.1).copied().unwrap_or(0);
        self.1 += 1;
        b
    }
}

fuzz_target!(|data: &[u8]| {
    let mut b = Bytes(data, 0);
    let (w, h) = (2 + (b.next() % 30) as usize, 2 + (b.next() % 30) as usize);
    let cell = 0.5 + f64::from(b.next()) / 16.0;
    let values: Vec<f32> = (0..w * h)
        .map(|_| match b.next() {
            255 => f32::NAN,
            254 => 3.0, // land
            v => -(f32::from(v) / 4.0),
        })
        .collect();
    let (x0, y0) = (586_000.0, 4_797_000.0);
    let raster = Raster {
        width: w,
        height: h,
        transform: GeoTransform { x0, y0, dx: cell, dy: cell },
        epsg: Some(25830),
        values,
    };
    // An optional quadrilateral ROI over (or off) the grid.
    let roi = (b.next() & 1 == 1).then(|| {
        let span = (w.max(h) as f64) * cell * 1.5;
        let pts: Vec<String> = (0..4)
            .map(|_| {
                let (u, v) = (f64::from(b.next()) / 255.0, f64::from(b.next()) / 255.0);
                format!("{} {}", x0 - 0.25 * span + u * span, y0 - span + v * span)
            })
            .collect();
        format!("POLYGON(({}, {}, {}, {}, {}))", pts[0], pts[1], pts[2], pts[3], pts[0])
    });
    let Ok(inputs) = Inputs::from_raster(raster, ValueConvention::Auto, roi.as_deref()) else {
        return;
    };
    let mut opts = PlanOptions::default();
    let c = &mut opts.config;
    c.planner = [Planner::Mdnuc, Planner::Nuc, Planner::Bf, Planner::Mdbf][(b.next() % 4) as usize];
    c.sensor.beams = 8 + u32::from(b.next()) * 2;
    c.sensor.resolution_m = 0.02 + f64::from(b.next()) / 400.0;
    c.banding = match b.next() % 3 {
        0 => Banding::Equal(1 + (b.next() % 4) as usize),
        1 => Banding::Quantile(1 + (b.next() % 4) as usize),
        _ => Banding::Breaks(vec![f64::from(b.next()) / 4.0]),
    };
    c.min_depth_m = f64::from(b.next() % 8);
    c.heading_deg = Some(f64::from(b.next()) * 360.0 / 256.0);
    c.max_faces = 20_000;
    c.check_invariants = true;
    opts.evaluate = (b.next() & 1 == 1).then(|| EvaluateOptions {
        sounding: b.next() & 1 == 1,
        max_memory_bytes: Some(64 << 20),
        ..EvaluateOptions::default()
    });
    if let Ok(out) = plan(&inputs, &opts, &mut NoProgress) {
        let legs = &out.plan.legs;
        assert!(!legs.is_empty(), "an Ok plan has legs");
        for l in legs {
            assert!(l.aperture_deg > 0.0 && l.aperture_deg < 180.0, "{}", l.aperture_deg);
            assert!(l.length_m.is_finite() && l.length_m >= 0.0);
        }
        if let Some(cov) = &out.coverage {
            let s = cov.stats;
            assert!((0.0..=100.0).contains(&s.coverage_pct), "{}", s.coverage_pct);
        }
    }
});
