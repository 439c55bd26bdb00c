//! Region tree and gates (docs/algorithm.md §3.4).
//!
//! Every mesh edge between two regions is a gate candidate, costed by the
//! slope across it (|depth difference of the two faces| / centroid
//! distance). The **lowest**-slope candidate of each adjacent pair weights a
//! region graph; a minimum spanning tree of it (Prim from the root region of
//! each connected part) keeps exactly one gate per tree edge and blocks every
//! other inter-region edge. Each non-root region is then entered exactly
//! once, from its parent, and the aperture changes `2·(R−1)` times.
//!
//! The public reference keeps the steepest edge and one gate per adjacent
//! pair (so a cycle of regions is entered twice); neither is copied here.
//!
//! Owns: the `RegionTree` (parents, gates) and the allowed-edge predicate.

use crate::mesh::regions::Regions;
use crate::mesh::{Mesh, NONE};
use serde::Serialize;
use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};

/// A gate: the one mesh edge through which a child region is entered.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Gate {
    pub parent_region: u32,
    pub child_region: u32,
    /// Face on the parent side and its local edge index.
    pub parent_face: u32,
    pub parent_edge: u8,
    pub child_face: u32,
    /// Slope across the gate, m/m.
    pub slope: f64,
}

#[derive(Clone, Debug)]
pub struct RegionTree {
    /// Parent region of each region, NONE for roots.
    pub parent: Vec<u32>,
    pub gates: Vec<Gate>,
    /// Root regions, one per connected part of the mesh, in visiting order.
    pub roots: Vec<u32>,
    /// Mesh edges `(face, local edge)` keyed by face pair that are gates.
    gate_pairs: HashMap<u64, ()>,
}

fn pair_key(a: u32, b: u32) -> u64 {
    (u64::from(a.min(b)) << 32) | u64::from(a.max(b))
}

impl RegionTree {
    /// May the path cross the mesh edge between faces `f` and `g`?
    #[inline]
    pub fn allowed(&self, regions: &Regions, f: u32, g: u32) -> bool {
        regions.face_region[f as usize] == regions.face_region[g as usize]
            || self.gate_pairs.contains_key(&pair_key(f, g))
    }

    pub fn gate_count(&self) -> usize {
        self.gates.len()
    }
}

#[derive(PartialEq)]
struct Cand {
    slope: f64,
    key: u64,
    from: u32,
    to: u32,
    ff: u32,
    fe: u8,
    tf: u32,
}
impl Eq for Cand {}
impl Ord for Cand {
    fn cmp(&self, o: &Self) -> Ordering {
        // Min-heap on (slope, edge key) for determinism.
        o.slope.total_cmp(&self.slope).then(o.key.cmp(&self.key))
    }
}
impl PartialOrd for Cand {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// Builds the region tree. `root_regions` are tried in order as the roots of
/// their connected parts; parts without a listed root get their lowest
/// region id as root.
pub fn build(mesh: &Mesh, regions: &Regions, root_regions: &[u32]) -> RegionTree {
    let nr = regions.regions.len();
    // Best (lowest slope) gate candidate for every adjacent region pair.
    let mut best: HashMap<u64, Cand> = HashMap::new();
    for f in 0..mesh.len() as u32 {
        for k in 0..3 {
            let g = mesh.neighbours[f as usize][k];
            if g == NONE || g < f {
                continue;
            }
            let (rf, rg) = (
                regions.face_region[f as usize],
                regions.face_region[g as usize],
            );
            if rf == rg {
                continue;
            }
            let (cf, cg) = (mesh.centroids[f as usize], mesh.centroids[g as usize]);
            let dist = (cf[0] - cg[0]).hypot(cf[1] - cg[1]).max(1e-9);
            let slope =
                (mesh.depth_mean_m[f as usize] - mesh.depth_mean_m[g as usize]).abs() / dist;
            let c = Cand {
                slope,
                key: pair_key(f, g),
                from: rf,
                to: rg,
                ff: f,
                fe: k as u8,
                tf: g,
            };
            let pk = pair_key(rf, rg);
            match best.get(&pk) {
                Some(b) if (b.slope, b.key) <= (c.slope, c.key) => {}
                _ => {
                    best.insert(pk, c);
                }
            }
        }
    }
    let mut adj: Vec<Vec<u64>> = vec![Vec::new(); nr];
    let mut pairs: Vec<u64> = best.keys().copied().collect();
    pairs.sort_unstable();
    for pk in pairs {
        let c = &best[&pk];
        adj[c.from as usize].push(pk);
        adj[c.to as usize].push(pk);
    }

    let mut parent = vec![NONE; nr];
    let mut done = vec![false; nr];
    let mut gates = Vec::new();
    let mut gate_pairs = HashMap::new();
    let mut roots = Vec::new();
    let order: Vec<u32> = root_regions.iter().copied().chain(0..nr as u32).collect();
    for root in order {
        if done[root as usize] {
            continue;
        }
        roots.push(root);
        done[root as usize] = true;
        let mut heap = BinaryHeap::new();
        let push_from = |r: u32, heap: &mut BinaryHeap<Cand>, done: &[bool]| {
            for pk in &adj[r as usize] {
                let c = &best[pk];
                // Orient the candidate from r outward.
                let (to, ff, fe, tf) = if c.from == r {
                    (c.to, c.ff, c.fe, c.tf)
                } else {
                    let fe = mesh.edge_towards(c.tf, c.ff).unwrap_or(0) as u8;
                    (c.from, c.tf, fe, c.ff)
                };
                if !done[to as usize] {
                    heap.push(Cand {
                        slope: c.slope,
                        key: c.key,
                        from: r,
                        to,
                        ff,
                        fe,
                        tf,
                    });
                }
            }
        };
        push_from(root, &mut heap, &done);
        while let Some(c) = heap.pop() {
            if done[c.to as usize] {
                continue;
            }
            done[c.to as usize] = true;
            parent[c.to as usize] = c.from;
            gate_pairs.insert(pair_key(c.ff, c.tf), ());
            gates.push(Gate {
                parent_region: c.from,
                child_region: c.to,
                parent_face: c.ff,
                parent_edge: c.fe,
                child_face: c.tf,
                slope: c.slope,
            });
            push_from(c.to, &mut heap, &done);
        }
    }
    RegionTree {
        parent,
        gates,
        roots,
        gate_pairs,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::sensor::SensorConfig;
    use crate::config::Banding;
    use crate::mesh::regions::{partition, RegionConfig};
    use crate::testutil::{cfg, full_area, model};

    #[test]
    fn ring_of_regions_gets_a_tree_not_a_cycle() {
        // Four quadrants alternating shallow/deep: regions form a 4-cycle.
        let d = model(100, 100, 1.0, |x, y| {
            if (x < 50.0) ^ (y < 50.0) {
                5.0
            } else {
                20.0
            }
        });
        let m = Mesh::build(&d, &full_area(&d), &cfg(10.0, 90.0)).unwrap();
        let rc = RegionConfig::new(Banding::Breaks(vec![10.0]));
        let r = partition(&m, &SensorConfig::default(), &rc).unwrap();
        assert_eq!(r.regions.len(), 4);
        let t = build(&m, &r, &[0]);
        assert_eq!(t.gates.len(), 3);
        assert_eq!(t.roots, vec![0]);
        assert_eq!(t.parent.iter().filter(|&&p| p == NONE).count(), 1);
        for g in &t.gates {
            assert_eq!(r.face_region[g.parent_face as usize], g.parent_region);
            assert_eq!(r.face_region[g.child_face as usize], g.child_region);
            assert_eq!(
                m.neighbours[g.parent_face as usize][g.parent_edge as usize],
                g.child_face
            );
        }
    }

    #[test]
    fn gate_is_the_lowest_slope_edge() {
        // A ramp whose step between bands is gentle at y≈0 and steep at the top.
        let d = model(100, 100, 1.0, |x, y| {
            if x < 50.0 {
                5.0
            } else {
                5.0 + 10.0 + (y as f32) * 0.5
            }
        });
        let m = Mesh::build(&d, &full_area(&d), &cfg(10.0, 90.0)).unwrap();
        let rc = RegionConfig::new(Banding::Breaks(vec![10.0]));
        let r = partition(&m, &SensorConfig::default(), &rc).unwrap();
        let t = build(&m, &r, &[0]);
        assert_eq!(t.gates.len(), 1);
        let g = t.gates[0];
        assert!(
            m.centroids[g.parent_face as usize][1] < d.bounds()[1] + 15.0,
            "gate should sit where the step is lowest"
        );
    }
}
