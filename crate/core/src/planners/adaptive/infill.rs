//! The main sweep and the infill sweeps over what it leaves, with the
//! predicted swaths rasterised on the target grid.

use super::order::order_and_join;
use super::sweep::sweep;
use super::{
    AdaptivePlan, CellLayout, CellReport, Ctx, Segment, Swath, Target, INFILL_ROUNDS,
    MIN_INFILL_CELLS, MISSED_PENALTY,
};
use crate::geom::mask::GridSpec;
use crate::route::path::polyline_length;

/// What one cell's sweeps give: the segments, the target cells their
/// predicted swaths cover, and the cost the heading choice minimises.
pub(super) struct CellSweep {
    pub segments: Vec<Segment>,
    pub covered: Vec<bool>,
    /// Survey length plus one turn per segment plus the missed area's
    /// penalty (see [`cell_cost`]).
    pub cost: f64,
}

/// The main sweep of `target` at `heading_deg` and the infill sweeps over
/// what it leaves (first across the main lines, then along them).
pub(super) fn sweep_cell(ctx: &Ctx, target: &Target, heading_deg: f64) -> CellSweep {
    let mut covered = vec![false; target.need.len()];
    let mut segments: Vec<Segment> = Vec::new();
    let mut t = target.clone();
    for round in 0..=INFILL_ROUNDS {
        if round > 0 {
            for (n, c) in t.need.iter_mut().zip(&covered) {
                *n &= !*c;
            }
            t.drop_specks(MIN_INFILL_CELLS);
            if t.count() == 0 {
                break;
            }
        }
        // The first infill sweep runs across the main lines: slivers at the
        // lines' ends (along a boundary or the grid's edge, where no line
        // can run on) lie across them.
        let h = if round == 1 {
            (heading_deg + 90.0) % 360.0
        } else {
            heading_deg
        };
        let (segs, swaths) = sweep(ctx, &t, h, round > 0);
        for s in &swaths {
            rasterise(&target.grid, s, &mut covered);
        }
        segments.extend(segs);
    }
    let missed = target.uncovered(&covered);
    let cost = cell_cost(ctx, &segments, missed, target.grid.cell_m);
    CellSweep {
        segments,
        covered,
        cost,
    }
}

/// The cost of a cell's sweep: the survey length, a half-circle turn of
/// radius `max(turn radius, W/4)` per segment, and for the target left
/// uncovered [`MISSED_PENALTY`] times the shortest line that could sweep
/// it (area / W).
pub(super) fn cell_cost(ctx: &Ctx, segments: &[Segment], missed: u64, cell_m: f64) -> f64 {
    let len: f64 = segments
        .iter()
        .flat_map(|s| &s.chunks)
        .map(|(p, _)| polyline_length(p))
        .sum();
    let turn = std::f64::consts::PI * ctx.cfg.turn_radius_m.max(ctx.w / 4.0);
    len + turn * segments.len() as f64 + MISSED_PENALTY * missed as f64 * cell_m * cell_m / ctx.w
}

/// Predicted coverage of `target` by `covered`, %.
pub(super) fn coverage_pct(target: &Target, covered: &[bool]) -> f64 {
    let total = target.count().max(1);
    let hit = target.count() - target.uncovered(covered);
    100.0 * hit as f64 / total as f64
}

/// The main sweep, the infill sweeps, ordering and joins for one heading
/// over the whole target (no decomposition: `--heading`).
pub(super) fn plan_heading(ctx: &Ctx, target: &Target, heading_deg: f64) -> AdaptivePlan {
    let cs = sweep_cell(ctx, target, heading_deg);
    let lines = cs.segments.iter().filter(|s| !s.infill).count();
    let infill_lines = cs.segments.len() - lines;
    let predicted_coverage_pct = coverage_pct(target, &cs.covered);
    let o = order_and_join(ctx, cs.segments);
    AdaptivePlan {
        path: o.path,
        heading_deg,
        lines,
        infill_lines,
        routed_joins: o.routed,
        unreachable: (o.unreachable, o.unreachable_m),
        predicted_coverage_pct,
        cells: CellLayout {
            cells: vec![CellReport {
                heading_deg,
                area_m2: target.count() as f64 * target.grid.cell_m.powi(2),
                lines,
                label_at: target.label_point().unwrap_or_default(),
            }],
            dividers: Vec::new(),
        },
    }
}

/// Marks the target cells inside the quads between consecutive stations.
pub(super) fn rasterise(grid: &GridSpec, sw: &Swath, covered: &mut [bool]) {
    for w in sw.windows(2) {
        let (a, b, c, d) = (w[0].0, w[0].1, w[1].1, w[1].0);
        fill_triangle(grid, a, b, c, covered);
        fill_triangle(grid, a, c, d, covered);
    }
}

fn fill_triangle(grid: &GridSpec, a: [f64; 2], b: [f64; 2], c: [f64; 2], out: &mut [bool]) {
    let cross = |o: [f64; 2], p: [f64; 2], q: [f64; 2]| {
        (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0])
    };
    let area = cross(a, b, c);
    if area.abs() < 1e-12 {
        return;
    }
    let xs = [a[0], b[0], c[0]];
    let ys = [a[1], b[1], c[1]];
    let (x0, x1) = (
        xs.iter().copied().fold(f64::MAX, f64::min),
        xs.iter().copied().fold(f64::MIN, f64::max),
    );
    let (y0, y1) = (
        ys.iter().copied().fold(f64::MAX, f64::min),
        ys.iter().copied().fold(f64::MIN, f64::max),
    );
    let cm = grid.cell_m;
    let c0 = (((x0 - grid.x0) / cm).floor().max(0.0)) as usize;
    let c1 = (((x1 - grid.x0) / cm).ceil().max(0.0) as usize).min(grid.width.saturating_sub(1));
    let r0 = (((grid.y0 - y1) / cm).floor().max(0.0)) as usize;
    let r1 = (((grid.y0 - y0) / cm).ceil().max(0.0) as usize).min(grid.height.saturating_sub(1));
    for r in r0..=r1 {
        for col in c0..=c1 {
            let p = grid.centre(col, r);
            let (w0, w1, w2) = (cross(b, c, p), cross(c, a, p), cross(a, b, p));
            let inside = if area > 0.0 {
                w0 >= 0.0 && w1 >= 0.0 && w2 >= 0.0
            } else {
                w0 <= 0.0 && w1 <= 0.0 && w2 <= 0.0
            };
            if inside {
                out[r * grid.width + col] = true;
            }
        }
    }
}
