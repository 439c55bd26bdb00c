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
    let mut covered = vec![false; target.need().len()];
    let mut segments: Vec<Segment> = Vec::new();
    let mut t = target.clone();
    for round in 0..=INFILL_ROUNDS {
        if round > 0 {
            t.remove(&covered);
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

/// Marks the target cells inside the quads between consecutive stations,
/// each quad `lo_i, hi_i, hi_{i+1}, lo_{i+1}` filled even-odd as the
/// coverage evaluator fills a footprint between two fans: where the fans
/// cross (the line turns under a wide swath) that is the two lobes the fan
/// sweeps, not the triangles across the crossing, which no beam reaches.
pub(super) fn rasterise(grid: &GridSpec, sw: &Swath, covered: &mut [bool]) {
    for w in sw.windows(2) {
        fill_quad(grid, [w[0].0, w[0].1, w[1].1, w[1].0], covered);
    }
}

/// Even-odd fill of the quad `q` at the cell centres: the parity of the
/// fan triangles `q0 q1 q2` and `q0 q2 q3` (each triangle's side on the
/// shared diagonal counted by one of the two only, so a convex quad's
/// diagonal is not left out).
fn fill_quad(grid: &GridSpec, q: [[f64; 2]; 4], out: &mut [bool]) {
    let cross = |o: [f64; 2], p: [f64; 2], r: [f64; 2]| {
        (p[0] - o[0]) * (r[1] - o[1]) - (p[1] - o[1]) * (r[0] - o[0])
    };
    let [a, b, c, d] = q;
    // Inside triangle (p0, p1, p2) of signed area `area`; the edge p2 → p0
    // (the diagonal) inclusive or not.
    let inside = |p0: [f64; 2], p1: [f64; 2], p2: [f64; 2], area: f64, diag: bool, p: [f64; 2]| {
        if area.abs() < 1e-12 {
            return false;
        }
        let s = area.signum();
        let (w0, w1, w2) = (
            s * cross(p1, p2, p),
            s * cross(p2, p0, p),
            s * cross(p0, p1, p),
        );
        w0 >= 0.0 && w2 >= 0.0 && if diag { w1 >= 0.0 } else { w1 > 0.0 }
    };
    let (t1, t2) = (cross(a, b, c), cross(a, c, d));
    if t1.abs() < 1e-12 && t2.abs() < 1e-12 {
        return;
    }
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for p in q {
        x0 = x0.min(p[0]);
        x1 = x1.max(p[0]);
        y0 = y0.min(p[1]);
        y1 = y1.max(p[1]);
    }
    let cm = grid.cell_m;
    let c0 = (((x0 - grid.x0) / cm).floor().max(0.0)) as usize;
    let c1 = (((x1 - grid.x0) / cm).ceil().max(0.0) as usize).min(grid.width.saturating_sub(1));
    let r0 = (((grid.y0 - y1) / cm).floor().max(0.0)) as usize;
    let r1 = (((grid.y0 - y0) / cm).ceil().max(0.0) as usize).min(grid.height.saturating_sub(1));
    for r in r0..=r1 {
        for col in c0..=c1 {
            let p = grid.centre(col, r);
            // The diagonal is edge p2 → p0 of both: c → a of a b c (left
            // out), a → c of c d a (kept).
            let in1 = inside(a, b, c, t1, false, p);
            let in2 = inside(c, d, a, t2, true, p);
            if in1 != in2 {
                out[r * grid.width + col] = true;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> GridSpec {
        GridSpec {
            x0: 0.5,
            y0: 99.5,
            cell_m: 1.0,
            width: 100,
            height: 100,
        }
    }

    fn marked(q: [[f64; 2]; 4]) -> Vec<bool> {
        let g = grid();
        let mut out = vec![false; g.width * g.height];
        fill_quad(&g, q, &mut out);
        out
    }

    fn at(out: &[bool], p: [f64; 2]) -> bool {
        let g = grid();
        let (c, r) = (p[0].floor() as usize, (100.0 - p[1]).floor() as usize);
        out[r * g.width + c]
    }

    /// A square quad marks every cell centre in it, the ones on its
    /// diagonal (shared by the two triangles) included.
    #[test]
    fn a_convex_quad_is_filled_whole() {
        let out = marked([[10.0, 10.0], [10.0, 30.0], [30.0, 30.0], [30.0, 10.0]]);
        assert_eq!(out.iter().filter(|&&m| m).count(), 400);
        for k in 10..30 {
            let p = [k as f64 + 0.5, k as f64 + 0.5];
            assert!(at(&out, p), "diagonal cell at {p:?}");
        }
    }

    /// A fan of 2 × 40 m turning by 20° about its nadir: the quad between
    /// the two fans crosses itself, and what it covers is the two lobes
    /// the fan sweeps (547 m²), not the triangle across the crossing.
    #[test]
    fn a_folded_quad_covers_the_lobes_the_fan_sweeps() {
        let (o, r, t) = ([50.0, 50.0], 40.0, 20f64.to_radians());
        let lo0 = [o[0], o[1] - r];
        let hi0 = [o[0], o[1] + r];
        let hi1 = [o[0] + r * t.sin(), o[1] + r * t.cos()];
        let lo1 = [o[0] - r * t.sin(), o[1] - r * t.cos()];
        let out = marked([lo0, hi0, hi1, lo1]);
        assert!(at(&out, [55.0, 80.0]), "upper lobe");
        assert!(at(&out, [45.0, 20.0]), "lower lobe");
        assert!(!at(&out, [52.0, 40.0]), "across the crossing: no beam");
        let n = out.iter().filter(|&&m| m).count() as f64;
        let lobes = r * r * t.sin();
        assert!(
            (n - lobes).abs() < 0.05 * lobes,
            "{n} cells, lobes {lobes:.0} m²"
        );
    }
}
