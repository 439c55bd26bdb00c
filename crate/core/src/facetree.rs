//! Face tree (ALGORITHM.md §3.5): a spanning tree of the faces over the
//! allowed edges (inside a region, plus the gates), breadth-first from each
//! part's root face.
//!
//! Every gate is a bridge of the allowed-edge graph (the region tree is a
//! tree), so any spanning tree contains all gates and crosses no blocked
//! edge.
//!
//! Owns: the `FaceTree` type.

use crate::gates::RegionTree;
use crate::mesh::{Mesh, NONE};
use crate::regions::Regions;
use std::collections::VecDeque;

#[derive(Clone, Debug)]
pub struct FaceTree {
    /// Parent face of each face, NONE for roots.
    pub parent: Vec<u32>,
    /// Root faces, one per connected part, in visiting order.
    pub roots: Vec<u32>,
}

impl FaceTree {
    /// Is the edge between `f` and `g` a tree edge?
    #[inline]
    pub fn is_tree_edge(&self, f: u32, g: u32) -> bool {
        self.parent[g as usize] == f || self.parent[f as usize] == g
    }

    pub fn tree_edges(&self) -> usize {
        self.parent.iter().filter(|&&p| p != NONE).count()
    }
}

/// Breadth-first spanning trees from each root in `roots` (faces already
/// reached from an earlier root are skipped; unreachable faces are left out
/// and reported by `FaceTree::parent` staying NONE with no root — callers
/// pass one root per connected part).
pub fn build(mesh: &Mesh, regions: &Regions, rtree: &RegionTree, roots: &[u32]) -> FaceTree {
    let n = mesh.len();
    let mut parent = vec![NONE; n];
    let mut seen = vec![false; n];
    let mut used_roots = Vec::new();
    let mut queue = VecDeque::new();
    for &r in roots {
        if seen[r as usize] {
            continue;
        }
        seen[r as usize] = true;
        used_roots.push(r);
        queue.push_back(r);
        while let Some(f) = queue.pop_front() {
            for &g in &mesh.neighbours[f as usize] {
                if g != NONE && !seen[g as usize] && rtree.allowed(regions, f, g) {
                    seen[g as usize] = true;
                    parent[g as usize] = f;
                    queue.push_back(g);
                }
            }
        }
    }
    FaceTree {
        parent,
        roots: used_roots,
    }
}
