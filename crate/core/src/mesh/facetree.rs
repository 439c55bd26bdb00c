//! Face tree (docs/algorithm.md §3.5): a spanning tree of the faces over the
//! allowed edges (inside a region, plus the gates), breadth-first from each
//! part's root face.
//!
//! Every gate is a bridge of the allowed-edge graph (the region tree is a
//! tree), so any spanning tree contains all gates and crosses no blocked
//! edge.
//!
//! Owns: the `FaceTree` type.

use crate::config::TreeKind;
use crate::mesh::gates::RegionTree;
use crate::mesh::regions::Regions;
use crate::mesh::{Mesh, NONE};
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

/// A comb-shaped spanning tree (docs/algorithm.md §3.5): a minimum spanning tree
/// (Kruskal) of the allowed edges where crossing a mesh edge that runs
/// across the sweep (at least 45° from the u axis — crossing it moves along
/// u) costs nothing, so every straight row of faces becomes one tooth, and
/// crossing an edge along u (to the next row) costs more the further it is
/// from the low-u end of the mesh, so rows join on a spine at that end.
/// Gates are bridges of the allowed-edge graph, so they are in the tree
/// like in [`build`]; the tree is oriented breadth-first from `roots`.
pub fn build_comb(mesh: &Mesh, regions: &Regions, rtree: &RegionTree, roots: &[u32]) -> FaceTree {
    let n = mesh.len();
    let b = mesh.uv_bounds();
    let span = (b[2] - b[0]).max(1e-9);
    // (spine edge?, position along u, face, neighbour); teeth first.
    let mut edges: Vec<(bool, f64, u32, u32)> = Vec::with_capacity(n * 3 / 2);
    for f in 0..n as u32 {
        for (k, &g) in mesh.neighbours[f as usize].iter().enumerate() {
            if g == NONE || g < f || !rtree.allowed(regions, f, g) {
                continue;
            }
            let (p, q) = mesh.edge(f, k);
            let (p, q) = (mesh.to_uv(p), mesh.to_uv(q));
            let (du, dv) = ((q[0] - p[0]).abs(), (q[1] - p[1]).abs());
            let spine = dv < du * (1.0 - 1e-9);
            let pos = if spine {
                ((p[0] + q[0]) / 2.0 - b[0]) / span
            } else {
                0.0
            };
            edges.push((spine, pos, f, g));
        }
    }
    edges.sort_by(|x, y| {
        x.0.cmp(&y.0)
            .then(x.1.total_cmp(&y.1))
            .then((x.2, x.3).cmp(&(y.2, y.3)))
    });
    // Union-find with path halving; hand-written because the core carries
    // no graph crate and this is its only use.
    let mut up: Vec<u32> = (0..n as u32).collect();
    fn find(up: &mut [u32], mut x: u32) -> u32 {
        while up[x as usize] != x {
            up[x as usize] = up[up[x as usize] as usize];
            x = up[x as usize];
        }
        x
    }
    let mut adj: Vec<Vec<u32>> = vec![Vec::new(); n];
    for &(_, _, f, g) in &edges {
        let (rf, rg) = (find(&mut up, f), find(&mut up, g));
        if rf != rg {
            up[rf as usize] = rg;
            adj[f as usize].push(g);
            adj[g as usize].push(f);
        }
    }
    let mut parent = vec![NONE; n];
    let mut seen = vec![false; n];
    let mut used_roots = Vec::new();
    let mut queue = VecDeque::new();
    for &r in roots {
        if std::mem::replace(&mut seen[r as usize], true) {
            continue;
        }
        used_roots.push(r);
        queue.push_back(r);
        while let Some(f) = queue.pop_front() {
            for &g in &adj[f as usize] {
                if !std::mem::replace(&mut seen[g as usize], true) {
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

/// Builds the face tree of the chosen shape.
pub fn build_kind(
    kind: TreeKind,
    mesh: &Mesh,
    regions: &Regions,
    rtree: &RegionTree,
    roots: &[u32],
) -> FaceTree {
    match kind {
        TreeKind::Bfs => build(mesh, regions, rtree, roots),
        TreeKind::Comb => build_comb(mesh, regions, rtree, roots),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::sensor::SensorConfig;
    use crate::config::Banding;
    use crate::mesh::regions::{partition, RegionConfig};
    use crate::testutil::{cfg, full_area, model};

    fn flat_tree(kind: TreeKind) -> (Mesh, FaceTree) {
        // 100 m × 60 m at 5 m squares: 20 × 12 squares.
        let d = model(100, 60, 1.0, |_, _| 10.0);
        let m = Mesh::build(&d, &full_area(&d), &cfg(5.0, 90.0)).unwrap();
        let r = partition(
            &m,
            &SensorConfig::default(),
            &RegionConfig::new(Banding::Single),
        )
        .unwrap();
        let rt = crate::mesh::gates::build(&m, &r, &[0]);
        let t = build_kind(kind, &m, &r, &rt, &[0]);
        (m, t)
    }

    /// On a 20×12-square rectangle the comb's teeth are the 12 rows (each
    /// row of 40 faces a path of tree edges) and the spine is the 11 edges
    /// joining them in the first column; the tour around it is valid.
    #[test]
    fn comb_on_a_rectangle_is_rows_and_a_spine() {
        let (m, t) = flat_tree(TreeKind::Comb);
        assert_eq!(m.len(), 2 * 20 * 12);
        assert_eq!(t.tree_edges(), m.len() - 1);
        let row = |f: usize| (m.to_uv(m.centroids[f])[1] / 5.0).floor() as i64;
        let col = |f: usize| (m.to_uv(m.centroids[f])[0] / 5.0).floor() as i64;
        let (mut along, mut across) = (0, Vec::new());
        for f in 0..m.len() {
            let p = t.parent[f];
            if p == NONE {
                continue;
            }
            if row(f) == row(p as usize) {
                along += 1;
            } else {
                across.push(col(f).min(col(p as usize)));
            }
        }
        assert_eq!(along, 12 * (40 - 1));
        assert_eq!(across.len(), 11);
        let first = (0..m.len()).map(col).min().unwrap();
        assert!(
            across.iter().all(|&c| c == first),
            "spine not at the low-u end: {across:?}"
        );
        let tour = crate::mesh::tour::build(&m, &t);
        crate::mesh::tour::check(&m, &t, &tour).unwrap();
    }
}
