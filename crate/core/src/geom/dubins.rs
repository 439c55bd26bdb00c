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

/// Length of the shortest CSC word from `(a, da)` to `(b, db)` with radius
/// `r` (the words of [`dubins_csc`], measured in closed form without
/// sampling), `f64::INFINITY` when none exists.
pub fn dubins_csc_length(a: [f64; 2], da: [f64; 2], b: [f64; 2], db: [f64; 2], r: f64) -> f64 {
    let left = |d: [f64; 2]| [-d[1], d[0]];
    let right = |d: [f64; 2]| [d[1], -d[0]];
    let add = |p: [f64; 2], d: [f64; 2], s: f64| [p[0] + d[0] * s, p[1] + d[1] * s];
    let (da, db) = (unit(da), unit(db));
    if r <= 0.0 {
        return (a[0] - b[0]).hypot(a[1] - b[1]);
    }
    // Angle turned on circle `c` from `p` to `q`.
    let turn = |c: [f64; 2], p: [f64; 2], q: [f64; 2], ccw: bool| {
        let a0 = (p[1] - c[1]).atan2(p[0] - c[0]);
        let a1 = (q[1] - c[1]).atan2(q[0] - c[0]);
        let s = if ccw {
            (a1 - a0).rem_euclid(2.0 * PI)
        } else {
            (a0 - a1).rem_euclid(2.0 * PI)
        };
        if s > 2.0 * PI - 1e-9 {
            0.0
        } else {
            s
        }
    };
    let mut best = f64::INFINITY;
    for (l1, l2) in [(true, true), (false, false), (true, false), (false, true)] {
        let c1 = add(a, if l1 { left(da) } else { right(da) }, r);
        let c2 = add(b, if l2 { left(db) } else { right(db) }, r);
        let d = sub(c2, c1);
        let dd = d[0].hypot(d[1]);
        let (s, straight) = if l1 == l2 {
            if dd < 1e-9 {
                continue;
            }
            (unit(d), dd)
        } else if dd < 2.0 * r {
            continue;
        } else {
            let beta = (2.0 * r / dd).asin();
            let th = d[1].atan2(d[0]) + if l1 { beta } else { -beta };
            (
                [th.cos(), th.sin()],
                (dd * dd - 4.0 * r * r).max(0.0).sqrt(),
            )
        };
        let t1 = add(c1, if l1 { right(s) } else { left(s) }, r);
        let t2 = add(c2, if l2 { right(s) } else { left(s) }, r);
        let len = r * (turn(c1, a, t1, l1) + turn(c2, t2, b, l2)) + straight;
        best = best.min(len);
    }
    best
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

    #[test]
    fn the_closed_form_length_matches_the_sampled_words_and_is_reversible() {
        // Pseudo-random poses (a fixed LCG, so the test is repeatable).
        let mut x: u64 = 12345;
        let mut rnd = || {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (x >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..2000 {
            let a = [rnd() * 200.0 - 100.0, rnd() * 200.0 - 100.0];
            let b = [rnd() * 200.0 - 100.0, rnd() * 200.0 - 100.0];
            let (ta, tb) = (rnd() * 2.0 * PI, rnd() * 2.0 * PI);
            let (da, db) = ([ta.cos(), ta.sin()], [tb.cos(), tb.sin()]);
            let r = 5.0 + rnd() * 20.0;
            let sampled = dubins_csc(a, da, b, db, r)
                .iter()
                .map(|w| polyline_length(w))
                .fold(f64::INFINITY, f64::min);
            let exact = dubins_csc_length(a, da, b, db, r);
            // Chords of ≤ 10° arcs are at most 0.13 % shorter than the arcs.
            assert!(
                exact >= sampled - 1e-6 && exact <= sampled * 1.0013 + 1e-6,
                "{exact} vs {sampled}"
            );
            // Sailing a join backwards is a join of the reversed poses.
            let back = dubins_csc_length(b, [-db[0], -db[1]], a, [-da[0], -da[1]], r);
            assert!(
                (back - exact).abs() < 1e-6 * exact.max(1.0),
                "{back} vs {exact}"
            );
        }
    }
}
