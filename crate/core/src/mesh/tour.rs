//! Tour (docs/algorithm.md §3.6): the non-revisiting quad sequence around the
//! face tree.
//!
//! Each face splits into three quads through its centroid and edge
//! midpoints; quad `k` is the corner quad at vertex `k+1`, touching edges
//! `k` and `k+1`, and its waypoint is the mean of its four corners. A face
//! entered across its local edge `s` emits quads `s, s+1, s+2`; a child
//! across edge `c` is visited between quads `c−1` and `c`. The walk is
//! iterative with an explicit stack, O(F) time and memory (the reference
//! splices vectors: O(F²)).
//!
//! Invariants ([`check`]): every quad exactly once; consecutive quads share a
//! side; the last shares a side with the first (a closed loop with one link
//! left out); each tree edge is crossed exactly twice and no other edge.
//!
//! Owns: quad numbering, waypoints and the tour walk.

use crate::mesh::facetree::FaceTree;
use crate::mesh::{Mesh, NONE};

/// Quad id `3·face + k`.
pub type Quad = u32;

/// One closed walk per connected part (in visiting order).
#[derive(Clone, Debug)]
pub struct Tour {
    pub parts: Vec<Vec<Quad>>,
}

/// The entry side of a root face: a boundary edge (no neighbour, or a
/// neighbour that is not a tree child) when it has one, else edge 0.
fn root_side(mesh: &Mesh, tree: &FaceTree, f: u32) -> usize {
    let nb = mesh.neighbours[f as usize];
    (0..3)
        .find(|&k| nb[k] == NONE)
        .or_else(|| (0..3).find(|&k| !tree.is_tree_edge(f, nb[k])))
        .unwrap_or(0)
}

/// Walks the face tree. O(F) time, O(depth) stack.
pub fn build(mesh: &Mesh, tree: &FaceTree) -> Tour {
    struct Frame {
        f: u32,
        s: u8,
        j: u8,
        root: bool,
    }
    let mut parts = Vec::with_capacity(tree.roots.len());
    let mut stack: Vec<Frame> = Vec::new();
    for &root in &tree.roots {
        let mut out = Vec::new();
        stack.push(Frame {
            f: root,
            s: root_side(mesh, tree, root) as u8,
            j: 0,
            root: true,
        });
        while let Some(top) = stack.last_mut() {
            if top.j == 3 {
                stack.pop();
                continue;
            }
            let (f, s) = (top.f, top.s as usize);
            out.push(f * 3 + ((s + top.j as usize) % 3) as u32);
            top.j += 1;
            // After quad s+j−1 comes the child across edge s+j (for the root,
            // after its last quad, the child across its own entry side).
            let e = match top.j {
                1 | 2 => Some((s + top.j as usize) % 3),
                _ if top.root => Some(s),
                _ => None,
            };
            if let Some(e) = e {
                let g = mesh.neighbours[f as usize][e];
                if g != NONE && tree.parent[g as usize] == f {
                    let sg = mesh.edge_towards(g, f).expect("adjacency is symmetric") as u8;
                    stack.push(Frame {
                        f: g,
                        s: sg,
                        j: 0,
                        root: false,
                    });
                }
            }
        }
        parts.push(out);
    }
    Tour { parts }
}

/// The four corners of quad `q` in local coordinates:
/// vertex `k+1`, midpoint of edge `k+1`, centroid, midpoint of edge `k`.
pub fn quad_corners(mesh: &Mesh, q: Quad) -> [[f64; 2]; 4] {
    let (f, k) = ((q / 3) as usize, (q % 3) as usize);
    let v = mesh.faces[f].map(|i| mesh.vertices[i as usize]);
    let mid = |a: [f64; 2], b: [f64; 2]| [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
    [
        v[(k + 1) % 3],
        mid(v[(k + 1) % 3], v[(k + 2) % 3]),
        mesh.centroids[f],
        mid(v[k], v[(k + 1) % 3]),
    ]
}

/// Waypoint of a quad: the mean of its four corners.
pub fn waypoint(mesh: &Mesh, q: Quad) -> [f64; 2] {
    let c = quad_corners(mesh, q);
    [
        (c[0][0] + c[1][0] + c[2][0] + c[3][0]) / 4.0,
        (c[0][1] + c[1][1] + c[2][1] + c[3][1]) / 4.0,
    ]
}

/// Symbolic corners (vertex / edge-midpoint / centroid ids) for exact
/// adjacency tests.
fn symbolic_corners(mesh: &Mesh, q: Quad) -> [u64; 4] {
    let (f, k) = ((q / 3) as usize, (q % 3) as usize);
    let v = mesh.faces[f];
    let edge = |a: u32, b: u32| (1u64 << 62) | (u64::from(a.min(b)) << 31) | u64::from(a.max(b));
    [
        u64::from(v[(k + 1) % 3]),
        edge(v[(k + 1) % 3], v[(k + 2) % 3]),
        (2u64 << 62) | f as u64,
        edge(v[k], v[(k + 1) % 3]),
    ]
}

fn adjacent(mesh: &Mesh, a: Quad, b: Quad) -> bool {
    let (ca, cb) = (symbolic_corners(mesh, a), symbolic_corners(mesh, b));
    ca.iter().filter(|x| cb.contains(x)).count() == 2
}

/// Checks the tour invariants; `Err` names the first violation: every quad
/// visited exactly once, consecutive quads adjacent, and the tour crossing
/// every face-tree edge exactly twice and no other face edge. O(F) with
/// flat arrays (crossings are counted on the child face of each tree edge),
/// cheap enough to run on every plan, release builds included.
pub fn check(mesh: &Mesh, tree: &FaceTree, tour: &Tour) -> Result<(), String> {
    let n = mesh.len();
    let mut seen = vec![false; n * 3];
    // Crossings of the tree edge (parent[f], f), stored at the child f.
    let mut crossings = vec![0u8; n];
    for part in &tour.parts {
        for (i, &q) in part.iter().enumerate() {
            if q as usize >= n * 3 || std::mem::replace(&mut seen[q as usize], true) {
                return Err(format!("quad {q} visited twice or out of range"));
            }
            let next = part[(i + 1) % part.len()];
            if part.len() > 1 && !adjacent(mesh, q, next) {
                return Err(format!(
                    "quads {q} and {next} (positions {i}, {}) are not adjacent",
                    (i + 1) % part.len()
                ));
            }
            let (f, g) = (q / 3, next / 3);
            if part.len() > 1 && f != g {
                let child = if tree.parent[g as usize] == f {
                    g
                } else if tree.parent[f as usize] == g {
                    f
                } else {
                    return Err(format!(
                        "tour crosses non-tree edge between faces {f} and {g}"
                    ));
                };
                let c = &mut crossings[child as usize];
                *c = c.saturating_add(1);
            }
        }
    }
    if let Some(q) = seen.iter().position(|&s| !s) {
        return Err(format!("quad {q} never visited"));
    }
    // Counted on the closed loop: the closing link (last → first) is left
    // out of the path; it stays inside the root face when the root has a
    // boundary side, else it crosses back from the last child.
    for (f, (&p, &c)) in tree.parent.iter().zip(&crossings).enumerate() {
        let expected = if p == NONE { 0 } else { 2 };
        if c != expected {
            return Err(format!(
                "tree edge ({p}, {f}) crossed {c} times, expected {expected}"
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::sensor::SensorConfig;
    use crate::config::Banding;
    use crate::mesh::gates;
    use crate::mesh::regions::{partition, RegionConfig};
    use crate::testutil::{cfg, full_area, model};

    #[test]
    fn tour_on_a_flat_square_satisfies_invariants() {
        let d = model(60, 40, 1.0, |_, _| 10.0);
        let m = Mesh::build(&d, &full_area(&d), &cfg(5.0, 90.0)).unwrap();
        let rc = RegionConfig::new(Banding::Single);
        let r = partition(&m, &SensorConfig::default(), &rc).unwrap();
        let rt = gates::build(&m, &r, &[0]);
        let ft = crate::mesh::facetree::build(&m, &r, &rt, &[0]);
        let t = build(&m, &ft);
        assert_eq!(t.parts.len(), 1);
        assert_eq!(t.parts[0].len(), m.len() * 3);
        check(&m, &ft, &t).unwrap();
    }

    #[test]
    fn root_with_three_children_closes_the_loop() {
        let d = model(60, 60, 1.0, |_, _| 10.0);
        let m = Mesh::build(&d, &full_area(&d), &cfg(5.0, 90.0)).unwrap();
        let rc = RegionConfig::new(Banding::Single);
        let r = partition(&m, &SensorConfig::default(), &rc).unwrap();
        let rt = gates::build(&m, &r, &[0]);
        // An interior face has three neighbours: all become its children.
        let root = (0..m.len() as u32)
            .find(|&f| m.neighbours[f as usize].iter().all(|&g| g != NONE))
            .unwrap();
        let ft = crate::mesh::facetree::build(&m, &r, &rt, &[root]);
        let t = build(&m, &ft);
        check(&m, &ft, &t).unwrap();
    }

    #[test]
    fn check_rejects_broken_tours() {
        let d = model(40, 30, 1.0, |_, _| 10.0);
        let m = Mesh::build(&d, &full_area(&d), &cfg(5.0, 90.0)).unwrap();
        let rc = RegionConfig::new(Banding::Single);
        let r = partition(&m, &SensorConfig::default(), &rc).unwrap();
        let rt = gates::build(&m, &r, &[0]);
        let ft = crate::mesh::facetree::build(&m, &r, &rt, &[0]);
        let good = build(&m, &ft);
        check(&m, &ft, &good).unwrap();

        let mut dup = good.clone();
        // The first quad again at the end: the closing link stays adjacent.
        let q = dup.parts[0][0];
        dup.parts[0].push(q);
        assert!(check(&m, &ft, &dup).unwrap_err().contains("twice"));

        let mut short = good.clone();
        short.parts[0].pop();
        let e = check(&m, &ft, &short).unwrap_err();
        assert!(e.contains("never visited") || e.contains("adjacent"), "{e}");

        let mut swapped = good.clone();
        swapped.parts[0].swap(3, 40);
        assert!(check(&m, &ft, &swapped).unwrap_err().contains("adjacent"));

        // A tree that disagrees with the tour: cut one tree edge.
        let mut cut = ft.clone();
        let child = cut.parent.iter().position(|&p| p != NONE).unwrap();
        cut.parent[child] = NONE;
        assert!(check(&m, &cut, &good).is_err());
    }
}
