//! Transit routing: safe connections between survey runs.
//!
//! A straight line when it stays on safe water ([`SafeWater`]: charted,
//! deep enough, outside no-go areas, clear of hazards by the clearance);
//! otherwise A* over the depth grid (8-connected, Euclidean costs, every
//! step checked densely) followed by line-of-sight shortcutting. Transits
//! may leave the ROI — any safe charted water is navigable — but never
//! cross land, nodata, no-go shallows or no-go areas. Used between parts of
//! a split ROI, between MDB&F regions, between B&F lines split by holes,
//! and to repair paths that leave safe water (`route::repair`).
//!
//! Owns: the `Router`.

use crate::input::depth::DepthModel;
use crate::safety::SafeWater;
use std::cmp::Ordering;
use std::collections::BinaryHeap;

pub struct Router<'a> {
    depth: &'a DepthModel,
    water: SafeWater<'a>,
    /// Cells per routing node (grids above ~4 M cells are routed coarser).
    block: usize,
    /// Which node centres are on safe water, computed at the first route
    /// (every A* search needs it; a planner may route thousands of joins).
    node_water: std::sync::OnceLock<Vec<bool>>,
    /// 8-connected components of the water nodes (a superset of what A*
    /// steps connect), so a route between different components fails at
    /// once instead of searching all the water it can reach.
    node_component: std::sync::OnceLock<Vec<u32>>,
}

/// A route and whether it had to fall back to a straight line over land or
/// shallows (no water connection exists).
pub struct Route {
    pub points: Vec<[f64; 2]>,
    pub unsafe_fallback: bool,
}

#[derive(PartialEq)]
struct Node(f64, usize);
impl Eq for Node {}
impl Ord for Node {
    fn cmp(&self, o: &Self) -> Ordering {
        o.0.total_cmp(&self.0).then(o.1.cmp(&self.1))
    }
}
impl PartialOrd for Node {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

impl<'a> Router<'a> {
    /// A router on water at least `min_depth_m` deep after tide, with no
    /// no-go areas and no clearance.
    pub fn new(depth: &'a DepthModel, min_depth_m: f64, tide_m: f64) -> Self {
        Self::on(SafeWater::new(depth, min_depth_m, tide_m, Vec::new(), 0.0))
    }

    /// A router on the given safe water.
    pub fn on(water: SafeWater<'a>) -> Self {
        let depth = water.depth();
        let cells = depth.width * depth.height;
        let block = ((cells as f64 / 4.0e6).sqrt().ceil() as usize).max(1);
        Router {
            depth,
            water,
            block,
            node_water: std::sync::OnceLock::new(),
            node_component: std::sync::OnceLock::new(),
        }
    }

    /// The safe-water model the router keeps to.
    pub fn safe_water(&self) -> &SafeWater<'a> {
        &self.water
    }

    /// Is the local point on safe water?
    #[inline]
    pub fn water(&self, p: [f64; 2]) -> bool {
        self.water.water(p)
    }

    /// Does the straight segment stay on safe water (sampled at half a
    /// cell, no-go areas tested exactly)?
    pub fn clear(&self, a: [f64; 2], b: [f64; 2]) -> bool {
        self.water.clear(a, b)
    }

    pub fn route(&self, a: [f64; 2], b: [f64; 2]) -> Route {
        if self.clear(a, b) {
            return Route {
                points: vec![a, b],
                unsafe_fallback: false,
            };
        }
        match self.astar(a, b) {
            Some(mut pts) => {
                pts.insert(0, a);
                pts.push(b);
                Route {
                    points: self.shortcut(&pts),
                    unsafe_fallback: false,
                }
            }
            // No safe water connects them: the straight line, flagged (the
            // path repair and the safety check turn it into an error).
            None => Route {
                points: vec![a, b],
                unsafe_fallback: true,
            },
        }
    }

    fn node_size(&self) -> (usize, usize) {
        (
            self.depth.width.div_ceil(self.block),
            self.depth.height.div_ceil(self.block),
        )
    }

    fn node_centre(&self, c: usize, r: usize) -> [f64; 2] {
        let b = self.block;
        let cc = (c * b + b / 2).min(self.depth.width - 1);
        let rr = (r * b + b / 2).min(self.depth.height - 1);
        self.depth.cell_centre(cc, rr)
    }

    fn node_of(&self, p: [f64; 2]) -> Option<(usize, usize)> {
        let (gx, gy) = self.depth.grid_coords(p[0], p[1]);
        let (nw, nh) = self.node_size();
        let c = (gx.round().max(0.0) as usize / self.block).min(nw - 1);
        let r = (gy.round().max(0.0) as usize / self.block).min(nh - 1);
        Some((c, r))
    }

    /// Nodes near `p` (within two nodes) whose centre is safe and reachable
    /// from `p` in a straight safe line, with that distance.
    fn entries(&self, p: [f64; 2]) -> Vec<(usize, f64)> {
        let (nw, nh) = self.node_size();
        let Some((c, r)) = self.node_of(p) else {
            return Vec::new();
        };
        let mut out = Vec::new();
        for nr in r.saturating_sub(2)..(r + 3).min(nh) {
            for nc in c.saturating_sub(2)..(c + 3).min(nw) {
                let q = self.node_centre(nc, nr);
                if self.water(q) && self.clear(p, q) {
                    out.push((nr * nw + nc, (q[0] - p[0]).hypot(q[1] - p[1])));
                }
            }
        }
        out
    }

    /// The water component `p` belongs to (of the routing nodes it can
    /// enter in a straight safe line): points of different components
    /// have no route between them. `None` when `p` reaches no node.
    pub fn component(&self, p: [f64; 2]) -> Option<u32> {
        let (nw, nh) = self.node_size();
        let comp = self.components(nw, nh);
        self.entries(p).first().map(|&(n, _)| comp[n])
    }

    fn components(&self, nw: usize, nh: usize) -> &Vec<u32> {
        let water = self.node_water.get_or_init(|| {
            (0..nw * nh)
                .map(|i| self.water(self.node_centre(i % nw, i / nw)))
                .collect()
        });
        self.node_component
            .get_or_init(|| node_components(water, nw, nh))
    }

    /// One step of the grid search from node `i` (A*'s and the field's
    /// Dijkstra's): every one of the eight neighbours on water that a safe
    /// straight line reaches more cheaply than before gets its new distance
    /// and predecessor, and `push` queues it.
    fn relax(
        &self,
        i: usize,
        water: &[bool],
        g: &mut [f64],
        from: &mut [usize],
        mut push: impl FnMut(usize, f64),
    ) {
        let (nw, nh) = self.node_size();
        let (c, r) = ((i % nw) as i64, (i / nw) as i64);
        let pi = self.node_centre(c as usize, r as usize);
        for (dc, dr) in [
            (-1i64, 0i64),
            (1, 0),
            (0, -1),
            (0, 1),
            (-1, -1),
            (1, -1),
            (-1, 1),
            (1, 1),
        ] {
            let (nc, nr) = (c + dc, r + dr);
            if nc < 0 || nr < 0 || nc >= nw as i64 || nr >= nh as i64 {
                continue;
            }
            let j = nr as usize * nw + nc as usize;
            if !water[j] {
                continue;
            }
            let pj = self.node_centre(nc as usize, nr as usize);
            let ng = g[i] + (pj[0] - pi[0]).hypot(pj[1] - pi[1]);
            if ng < g[j] && self.clear(pi, pj) {
                g[j] = ng;
                from[j] = i;
                push(j, ng);
            }
        }
    }

    /// A* from `a` to `b` over node centres on safe water, each step a safe
    /// straight line; the centres visited, without `a` and `b`.
    fn astar(&self, a: [f64; 2], b: [f64; 2]) -> Option<Vec<[f64; 2]>> {
        let (nw, nh) = self.node_size();
        let starts = self.entries(a);
        let goals: std::collections::HashMap<usize, f64> = self.entries(b).into_iter().collect();
        if starts.is_empty() || goals.is_empty() {
            return None;
        }
        let comp = self.components(nw, nh);
        let water = self.node_water.get().expect("computed with the components");
        if !starts
            .iter()
            .any(|&(s, _)| goals.keys().any(|&g| comp[s] == comp[g]))
        {
            return None;
        }
        let mut g = vec![f64::INFINITY; nw * nh];
        let mut from = vec![usize::MAX; nw * nh];
        let h = |i: usize| {
            let p = self.node_centre(i % nw, i / nw);
            (p[0] - b[0]).hypot(p[1] - b[1])
        };
        let mut heap = BinaryHeap::new();
        for &(s, d) in &starts {
            g[s] = d;
            heap.push(Node(d + h(s), s));
        }
        // The best complete route so far: (length to b, last node).
        let mut best: Option<(f64, usize)> = None;
        while let Some(Node(f, i)) = heap.pop() {
            if best.is_some_and(|(len, _)| f >= len) {
                break;
            }
            if let Some(&tail) = goals.get(&i) {
                let len = g[i] + tail;
                if best.is_none_or(|(l, _)| len < l) {
                    best = Some((len, i));
                }
            }
            self.relax(i, water, &mut g, &mut from, |j, ng| {
                heap.push(Node(ng + h(j), j))
            });
        }
        let (_, t) = best?;
        let mut out = Vec::new();
        let mut k = t;
        while k != usize::MAX {
            out.push(self.node_centre(k % nw, k / nw));
            k = from[k];
        }
        out.reverse();
        Some(out)
    }

    /// Distances from `a` to every routing node it reaches (one Dijkstra,
    /// the same steps as [`Self::route`]'s A*), for many routes from one
    /// point (the sorties' launch point). `None` when `a` enters no node.
    pub fn field(&self, a: [f64; 2]) -> Option<Field> {
        let (nw, nh) = self.node_size();
        let starts = self.entries(a);
        if starts.is_empty() {
            return None;
        }
        let water = {
            self.components(nw, nh);
            self.node_water.get().expect("computed with the components")
        };
        let mut g = vec![f64::INFINITY; nw * nh];
        let mut from = vec![usize::MAX; nw * nh];
        let mut heap = BinaryHeap::new();
        for &(s, d) in &starts {
            g[s] = d;
            heap.push(Node(d, s));
        }
        while let Some(Node(d, i)) = heap.pop() {
            if d > g[i] {
                continue;
            }
            self.relax(i, water, &mut g, &mut from, |j, ng| heap.push(Node(ng, j)));
        }
        Some(Field { a, g, from })
    }

    /// The length of a safe route from the field's point to `b`: the
    /// straight line when it is clear, else the grid route's length (at
    /// least the shortcut route's, [`Self::field_route`]); `None` when no
    /// safe water connects them.
    pub fn field_length(&self, f: &Field, b: [f64; 2]) -> Option<f64> {
        if self.clear(f.a, b) {
            return Some((b[0] - f.a[0]).hypot(b[1] - f.a[1]));
        }
        self.field_end(f, b).map(|(len, _)| len)
    }

    /// The best entry node of `b` in the field: (route length, node).
    fn field_end(&self, f: &Field, b: [f64; 2]) -> Option<(f64, usize)> {
        self.entries(b)
            .into_iter()
            .filter(|&(n, _)| f.g[n].is_finite())
            .map(|(n, tail)| (f.g[n] + tail, n))
            .min_by(|x, y| x.0.total_cmp(&y.0))
    }

    /// A safe route from the field's point to `b` (shortcut like
    /// [`Self::route`]'s), no longer than [`Self::field_length`]; `None`
    /// when no safe water connects them.
    pub fn field_route(&self, f: &Field, b: [f64; 2]) -> Option<Vec<[f64; 2]>> {
        if self.clear(f.a, b) {
            return Some(vec![f.a, b]);
        }
        let (nw, _) = self.node_size();
        let (_, t) = self.field_end(f, b)?;
        let mut pts = Vec::new();
        let mut k = t;
        while k != usize::MAX {
            pts.push(self.node_centre(k % nw, k / nw));
            k = f.from[k];
        }
        pts.push(f.a);
        pts.reverse();
        pts.push(b);
        Some(self.shortcut(&pts))
    }

    /// Greedy line-of-sight shortcutting of a polyline.
    fn shortcut(&self, pts: &[[f64; 2]]) -> Vec<[f64; 2]> {
        let mut out = vec![pts[0]];
        let mut i = 0;
        while i + 1 < pts.len() {
            let mut j = pts.len() - 1;
            while j > i + 1 && !self.clear(pts[i], pts[j]) {
                j -= 1;
            }
            out.push(pts[j]);
            i = j;
        }
        out
    }
}

/// Shortest distances from one point over the routing nodes
/// ([`Router::field`]).
pub struct Field {
    a: [f64; 2],
    g: Vec<f64>,
    from: Vec<usize>,
}

/// Labels of the 8-connected components of the `true` nodes of a
/// `nw × nh` grid (`u32::MAX` for the others).
fn node_components(water: &[bool], nw: usize, nh: usize) -> Vec<u32> {
    let mut label = vec![u32::MAX; nw * nh];
    let mut next = 0u32;
    let mut stack = Vec::new();
    for s in 0..nw * nh {
        if !water[s] || label[s] != u32::MAX {
            continue;
        }
        label[s] = next;
        stack.push(s);
        while let Some(i) = stack.pop() {
            let (c, r) = ((i % nw) as i64, (i / nw) as i64);
            for dr in -1i64..=1 {
                for dc in -1i64..=1 {
                    let (nc, nr) = (c + dc, r + dr);
                    if nc < 0 || nr < 0 || nc >= nw as i64 || nr >= nh as i64 {
                        continue;
                    }
                    let j = nr as usize * nw + nc as usize;
                    if water[j] && label[j] == u32::MAX {
                        label[j] = next;
                        stack.push(j);
                    }
                }
            }
        }
        next += 1;
    }
    label
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::model;

    #[test]
    fn routes_around_an_island() {
        // Island (NaN) in the middle of a 100 m square.
        let d = model(100, 100, 1.0, |x, y| {
            if (x - 50.0).abs() < 15.0 && (y - 50.0).abs() < 15.0 {
                f32::NAN
            } else {
                10.0
            }
        });
        let r = Router::new(&d, 0.0, 0.0);
        let b = d.bounds();
        let (a, z) = ([b[0] + 10.0, b[1] + 50.0], [b[0] + 90.0, b[1] + 50.0]);
        assert!(!r.clear(a, z));
        let route = r.route(a, z);
        assert!(!route.unsafe_fallback);
        assert!(route.points.len() > 2);
        for w in route.points.windows(2) {
            assert!(r.clear(w[0], w[1]), "leg {w:?} crosses the island");
        }
    }

    #[test]
    fn a_field_routes_like_the_router() {
        let d = model(100, 100, 1.0, |x, y| {
            if (x - 50.0).abs() < 15.0 && (y - 50.0).abs() < 15.0 {
                f32::NAN
            } else {
                10.0
            }
        });
        let r = Router::new(&d, 0.0, 0.0);
        let b = d.bounds();
        let a = [b[0] + 10.0, b[1] + 50.0];
        let f = r.field(a).unwrap();
        for z in [
            [b[0] + 90.0, b[1] + 50.0],
            [b[0] + 50.0, b[1] + 90.0],
            [b[0] + 20.0, b[1] + 52.0],
        ] {
            let pts = r.field_route(&f, z).unwrap();
            assert_eq!((pts[0], *pts.last().unwrap()), (a, z));
            for w in pts.windows(2) {
                assert!(r.clear(w[0], w[1]), "leg {w:?} crosses the island");
            }
            let len = crate::route::path::polyline_length(&pts);
            let bound = r.field_length(&f, z).unwrap();
            assert!(len <= bound + 1e-9, "{len} > {bound}");
            // Within a few cells of the router's own route.
            let own = crate::route::path::polyline_length(&r.route(a, z).points);
            assert!((len - own).abs() < 3.0, "{len} vs {own}");
        }
        // The island's inside is reached from nowhere.
        assert!(r.field_length(&f, [b[0] + 50.0, b[1] + 50.0]).is_none());
    }

    #[test]
    fn no_water_connection_is_flagged() {
        let d = model(100, 100, 1.0, |x, _| {
            if (x - 50.0).abs() < 5.0 {
                f32::NAN
            } else {
                10.0
            }
        });
        let r = Router::new(&d, 0.0, 0.0);
        let b = d.bounds();
        let route = r.route([b[0] + 10.0, b[1] + 50.0], [b[0] + 90.0, b[1] + 50.0]);
        assert!(route.unsafe_fallback);
    }
}
