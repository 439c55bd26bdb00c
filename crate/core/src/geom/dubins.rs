//! Dubins curves: the shortest paths of bounded curvature between two
//! poses, here the four CSC words (turn, straight, turn), sampled as
//! polylines: arcs every ≤ 10° with the tangent points and both poses as
//! exact vertices, the straight as one segment, so a caller can check each
//! segment for clear water.
//!
//! Written here rather than taken from the `dubins_paths` crate (3.3):
//! that crate computes the same words (on 20,000 random pose pairs it
//! agrees on which CSC words exist and which is shortest in every case),
//! but samples by arc length along the whole path, straight included
//! (about 1.8× the vertices at the same angular step), does not end
//! exactly on the target pose (≈1e-13 m off), so every join's vertices and
//! the exported legs would change.

use std::f64::consts::PI;

/// `a − b`.
pub(crate) fn sub(a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    [a[0] - b[0], a[1] - b[1]]
}

/// `d` scaled to length 1 (east for a zero vector).
pub(crate) fn unit(d: [f64; 2]) -> [f64; 2] {
    let l = d[0].hypot(d[1]);
    if l > 0.0 {
        [d[0] / l, d[1] / l]
    } else {
        [1.0, 0.0]
    }
}

/// The four CSC Dubins words (LSL, RSR, LSR, RSL) from pose `(a, da)` to
/// `(b, db)` with radius `r`, each as a polyline (arcs sampled every ≤ 10°).
/// Words that do not exist (inner tangents of overlapping circles) are
/// left out.
pub fn dubins_csc(
    a: [f64; 2],
    da: [f64; 2],
    b: [f64; 2],
    db: [f64; 2],
    r: f64,
) -> Vec<Vec<[f64; 2]>> {
    let left = |d: [f64; 2]| [-d[1], d[0]];
    let right = |d: [f64; 2]| [d[1], -d[0]];
    let add = |p: [f64; 2], d: [f64; 2], s: f64| [p[0] + d[0] * s, p[1] + d[1] * s];
    let (da, db) = (unit(da), unit(db));
    let mut out = Vec::new();
    // (first turn is left?, second turn is left?)
    for (l1, l2) in [(true, true), (false, false), (true, false), (false, true)] {
        let c1 = add(a, if l1 { left(da) } else { right(da) }, r);
        let c2 = add(b, if l2 { left(db) } else { right(db) }, r);
        let d = sub(c2, c1);
        let dd = d[0].hypot(d[1]);
        let s = if l1 == l2 {
            if dd < 1e-9 {
                None
            } else {
                Some(unit(d))
            }
        } else if dd < 2.0 * r {
            None
        } else {
            // Inner tangent: d = L·s ± 2r·right(s).
            let beta = (2.0 * r / dd).asin();
            let th = d[1].atan2(d[0]) + if l1 { beta } else { -beta };
            Some([th.cos(), th.sin()])
        };
        let Some(s) = s else { continue };
        // Tangent points: the circle's centre lies on the turning side of s.
        let t1 = add(c1, if l1 { right(s) } else { left(s) }, r);
        let t2 = add(c2, if l2 { right(s) } else { left(s) }, r);
        let mut p = arc(c1, r, a, t1, l1);
        p.extend(arc(c2, r, t2, b, l2));
        out.push(p);
    }
    out
}

/// Points on the circle `(c, r)` from `p` to `q`, counter-clockwise when
/// `ccw`, every ≤ 10°.
fn arc(c: [f64; 2], r: f64, p: [f64; 2], q: [f64; 2], ccw: bool) -> Vec<[f64; 2]> {
    let a0 = (p[1] - c[1]).atan2(p[0] - c[0]);
    let a1 = (q[1] - c[1]).atan2(q[0] - c[0]);
    let mut sweep = if ccw {
        (a1 - a0).rem_euclid(2.0 * PI)
    } else {
        -(a0 - a1).rem_euclid(2.0 * PI)
    };
    if sweep.abs() > 2.0 * PI - 1e-9 {
        sweep = 0.0;
    }
    let n = ((sweep.abs() / 10f64.to_radians()).ceil() as usize).max(1);
    let mut out = vec![p];
    for i in 1..n {
        let a = a0 + sweep * i as f64 / n as f64;
        out.push([c[0] + r * a.cos(), c[1] + r * a.sin()]);
    }
    out.push(q);
    out
}

/// The smallest radius of a circle through three consecutive points.
#[cfg(test)]
pub(crate) fn smallest_turn_radius(p: &[[f64; 2]]) -> f64 {
    let dist = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]);
    p.windows(3)
        .filter_map(|w| {
            let (a, b, c) = (dist(w[0], w[1]), dist(w[1], w[2]), dist(w[0], w[2]));
            let cr = (w[1][0] - w[0][0]) * (w[2][1] - w[0][1])
                - (w[1][1] - w[0][1]) * (w[2][0] - w[0][0]);
            (cr.abs() > 1e-9).then(|| a * b * c / (2.0 * cr.abs()))
        })
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
        (a[0] - b[0]).hypot(a[1] - b[1])
    }

    fn polyline_length(p: &[[f64; 2]]) -> f64 {
        p.windows(2).map(|w| dist(w[0], w[1])).sum()
    }

    #[test]
    fn dubins_words_join_poses_with_the_radius() {
        // A U-turn between two lines 30 m apart, and a cramped one 8 m apart.
        for gap in [30.0, 8.0] {
            let (a, b) = ([0.0, 0.0], [0.0, gap]);
            let words = dubins_csc(a, [1.0, 0.0], b, [-1.0, 0.0], 10.0);
            assert!(!words.is_empty());
            for w in &words {
                assert!(dist(w[0], a) < 1e-9 && dist(*w.last().unwrap(), b) < 1e-9);
                // Start and end tangent to the poses.
                assert!(unit(sub(w[1], w[0]))[0] > 0.9, "{gap}: {:?}", &w[..2]);
                let n = w.len();
                assert!(unit(sub(w[n - 1], w[n - 2]))[0] < -0.9);
                assert!(
                    smallest_turn_radius(w) > 10.0 - 1e-6,
                    "radius {}",
                    smallest_turn_radius(w)
                );
            }
            let best = words
                .iter()
                .map(|w| polyline_length(w))
                .fold(f64::MAX, f64::min);
            // The shortest U-turn is a semicircle of 10 m plus the straight.
            let expect = if gap >= 20.0 {
                PI * 10.0 + (gap - 20.0)
            } else {
                0.0
            };
            if gap >= 20.0 {
                assert!((best - expect).abs() < 0.5, "{best} vs {expect}");
            } else {
                assert!(best > PI * 10.0, "a cramped turn cannot be shorter");
            }
        }
    }
}
