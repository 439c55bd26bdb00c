//! Ordering the survey segments and joining them by Dubins turns on safe
//! water (or routed transits).

use super::{dist, Ctx, Segment};
use crate::geom::dubins::dubins_csc;
use crate::route::path::{polyline_length, Path, Run};
use std::f64::consts::PI;

/// Greedy nearest-end order from the launch point, joined by Dubins turns
/// on safe water (or routed transits). Returns the path and the number of
/// routed joins.
pub(super) fn order_and_join(ctx: &Ctx, mut segs: Vec<Segment>) -> (Path, usize) {
    let mut path = Path::default();
    let mut routed = 0;
    if segs.is_empty() {
        return (path, 0);
    }
    let mut pos = ctx.cfg.start_local.unwrap_or(segs[0].first());
    let mut first = true;
    let mut done = vec![false; segs.len()];
    let r = ctx.cfg.turn_radius_m;
    let mut dir: Option<[f64; 2]> = None;
    for _ in 0..segs.len() {
        // The nearest few ends, then the cheapest turn onto them.
        let mut near: Vec<(f64, usize, bool)> = Vec::new();
        for (i, s) in segs.iter().enumerate() {
            if done[i] {
                continue;
            }
            for (flip, end) in [(false, s.first()), (true, s.last())] {
                near.push((dist(pos, end), i, flip));
            }
        }
        near.sort_by(|a, b| a.0.total_cmp(&b.0));
        near.truncate(6);
        let cost = |&(d, i, flip): &(f64, usize, bool)| -> f64 {
            let Some(da) = dir else { return d };
            let s = &segs[i];
            let (start, d0) = if flip {
                (s.last(), {
                    let e = s.dirs().1;
                    [-e[0], -e[1]]
                })
            } else {
                (s.first(), s.dirs().0)
            };
            dubins_csc(pos, da, start, d0, r)
                .iter()
                .map(|p| polyline_length(p))
                .fold(f64::MAX, f64::min)
                .min(d + PI * r * 2.0)
        };
        let (_, i, flip) = near
            .iter()
            .map(|c| (cost(c), c.1, c.2))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .expect("an unvisited segment");
        done[i] = true;
        if flip {
            segs[i] = segs[i].reversed();
        }
        let s = &segs[i];
        if !first {
            let prev_dir = dir.unwrap_or([1.0, 0.0]);
            let (d0, _) = s.dirs();
            match dubins_on_water(ctx, pos, prev_dir, s.first(), d0) {
                Some(points) => path.runs.push(Run {
                    points,
                    region: None,
                    aperture_deg: s.chunks[0].1,
                    logging: false,
                }),
                None => {
                    routed += 1;
                    path.transit_to(ctx.router, s.first(), s.chunks[0].1);
                }
            }
        }
        first = false;
        for (pts, ap) in &s.chunks {
            path.runs.push(Run {
                points: pts.clone(),
                region: None,
                aperture_deg: *ap,
                logging: true,
            });
        }
        pos = s.last();
        dir = Some(s.dirs().1);
    }
    (path, routed)
}

/// The shortest Dubins CSC path from `(a, da)` to `(b, db)` whose samples
/// all lie on navigable water.
fn dubins_on_water(
    ctx: &Ctx,
    a: [f64; 2],
    da: [f64; 2],
    b: [f64; 2],
    db: [f64; 2],
) -> Option<Vec<[f64; 2]>> {
    let r = ctx.cfg.turn_radius_m;
    let mut cands = dubins_csc(a, da, b, db, r);
    cands.sort_by(|x, y| polyline_length(x).total_cmp(&polyline_length(y)));
    cands
        .into_iter()
        .find(|p| p.windows(2).all(|w| ctx.router.clear(w[0], w[1])))
}
