//! The choice of the first line's direction: the longest boundary edge,
//! the dominant isobath and the ROI's main axis.

use super::{dist, sub, Frame, Target};
use crate::input::depth::DepthModel;
use crate::mesh::main_axis_heading_deg;
use geo::MultiPolygon;
use std::f64::consts::PI;

/// Candidate line directions: the longest boundary edge (swept away from
/// it), the dominant isobath and the main axis (both senses each).
pub(super) fn candidate_headings(
    depth: &DepthModel,
    area: &MultiPolygon<f64>,
    target: &Target,
) -> Vec<f64> {
    let mut out = Vec::new();
    // Longest exterior edge of the largest polygon.
    let mut longest = (0.0, [0.0, 0.0], [0.0, 0.0]);
    for poly in &area.0 {
        for l in poly.exterior().lines() {
            let (a, b) = ([l.start.x, l.start.y], [l.end.x, l.end.y]);
            let len = dist(a, b);
            if len > longest.0 {
                longest = (len, a, b);
            }
        }
    }
    // Centre of the target.
    let (mut cx, mut cy, mut n) = (0.0, 0.0, 0.0);
    let g = &target.grid;
    for (r, c) in target.cells() {
        let p = g.centre(c, r);
        cx += p[0];
        cy += p[1];
        n += 1.0;
    }
    if longest.0 > 0.0 && n > 0.0 {
        let d = sub(longest.2, longest.1);
        let h = d[0].atan2(d[1]).to_degrees().rem_euclid(360.0);
        // Sweep from the edge towards the centre: the centre must lie on
        // the +v side (left of the heading).
        let f = Frame::new(h);
        let mid = [
            (longest.1[0] + longest.2[0]) / 2.0,
            (longest.1[1] + longest.2[1]) / 2.0,
        ];
        let h = if f.uv([cx / n, cy / n])[1] >= f.uv(mid)[1] {
            h
        } else {
            (h + 180.0) % 360.0
        };
        out.push(h);
    }
    if let Some(iso) = dominant_isobath_deg(depth, target) {
        out.push(iso);
        out.push((iso + 180.0) % 360.0);
    }
    let m = main_axis_heading_deg(area);
    out.push(m);
    out.push((m + 180.0) % 360.0);
    distinct(out)
}

/// Direction of the dominant isobath (perpendicular to the dominant depth
/// gradient, from the gradient's structure tensor over the target), when
/// the gradient has a clear direction (coherence ≥ 0.3). The 2×2
/// symmetric eigenproblem has a closed form (orientation
/// `½·atan2(2·Jxy, Jxx − Jyy)`), so no linear-algebra crate is used.
fn dominant_isobath_deg(depth: &DepthModel, target: &Target) -> Option<f64> {
    let g = &target.grid;
    let h = g.cell_m.max(depth.dx);
    let (mut jxx, mut jxy, mut jyy) = (0.0, 0.0, 0.0);
    let step = ((g.width * g.height) as f64 / 250_000.0)
        .sqrt()
        .ceil()
        .max(1.0) as usize;
    for r in (0..g.height).step_by(step) {
        for c in (0..g.width).step_by(step) {
            if !target.need()[r * g.width + c] {
                continue;
            }
            let p = g.centre(c, r);
            let s = |dx: f64, dy: f64| depth.sample(p[0] + dx, p[1] + dy);
            if let (Some(a), Some(b), Some(cc), Some(d)) =
                (s(h, 0.0), s(-h, 0.0), s(0.0, h), s(0.0, -h))
            {
                let (gx, gy) = ((a - b) / (2.0 * h), (cc - d) / (2.0 * h));
                jxx += gx * gx;
                jxy += gx * gy;
                jyy += gy * gy;
            }
        }
    }
    let tr = jxx + jyy;
    if tr <= 1e-12 {
        return None;
    }
    let coherence = ((jxx - jyy).powi(2) + 4.0 * jxy * jxy).sqrt() / tr;
    if coherence < 0.3 {
        return None;
    }
    // Gradient angle (math convention), then the isobath at +90°.
    let phi = 0.5 * (2.0 * jxy).atan2(jxx - jyy);
    let iso = phi + PI / 2.0;
    // Heading from grid north, clockwise.
    Some((iso.cos().atan2(iso.sin())).to_degrees().rem_euclid(360.0))
}

/// Line directions tried for one cell: its dominant isobath and its main
/// axis, each in both senses (the sweep starts on the left or the right
/// boundary), without near-duplicates.
pub(super) fn cell_headings(cell: &super::cells::Cell, target: &Target) -> Vec<f64> {
    let mut out = Vec::new();
    let axis = if target.count() < cell.cells {
        target.axis_deg()
    } else {
        cell.axis_deg
    };
    for h in cell.isobath_deg.into_iter().chain([axis]) {
        out.push(h % 360.0);
        out.push((h + 180.0) % 360.0);
    }
    distinct(out)
}

/// `headings` without those within 2° of an earlier one.
fn distinct(headings: Vec<f64>) -> Vec<f64> {
    let mut uniq: Vec<f64> = Vec::new();
    for h in headings {
        if !uniq.iter().any(|&u| {
            let d = (u - h).rem_euclid(360.0);
            d.min(360.0 - d) < 2.0
        }) {
            uniq.push(h);
        }
    }
    uniq
}
