//! Mesh: uniform right-isosceles triangles over the survey domain
//! (docs/algorithm.md §3.2).
//!
//! A square grid of side `a`, rotated to the survey heading, each square
//! split on its (u, v)-diagonal into two right-isosceles triangles
//! (hypotenuse `a·√2`). A face is kept when its centroid lies inside the ROI
//! on water at least `min_depth_m` deep. Because the mesh is a rotated grid,
//! locating the face under a point is O(1) ([`Mesh::locate`]), which the
//! back-and-forth planners and transit routing use as their domain test.
//!
//! Owns: the `Mesh` type, face adjacency, per-face depth statistics.

pub mod facetree;
pub mod gates;
pub mod refine;
pub mod regions;
pub mod tour;

use crate::input::depth::DepthModel;
use geo::{Contains, MultiPolygon, Point};
use std::collections::HashMap;
use thiserror::Error;

/// Sentinel for "no neighbour" / "no face".
pub const NONE: u32 = u32::MAX;

#[derive(Clone, Debug, PartialEq)]
pub struct MeshConfig {
    /// Square side `a`, metres.
    pub face_side_m: f64,
    /// Direction of the grid's u axis, degrees clockwise from grid north.
    pub heading_deg: f64,
    /// Water shallower than this (after tide) is a no-go hole.
    pub min_depth_m: f64,
    pub tide_m: f64,
    /// Refuse meshes with more faces than this.
    pub max_faces: usize,
    /// Also keep a face whose centroid is outside the ROI (or not on water)
    /// when part of it is: mdnuc+ refines such faces and keeps the refined
    /// faces whose centroids are in (see `refine`).
    pub keep_partial: bool,
}

#[derive(Debug, Error, PartialEq)]
pub enum MeshError {
    #[error(
        "face size {0} m is not a positive number; check --resolution, --beams and --face-factor"
    )]
    BadFaceSize(f64),
    #[error("the survey area holds no mesh face of {face_m:.1} m on water (ROI smaller than one face, outside the raster, or all shallower than --min-depth); use a larger ROI or a finer --resolution")]
    Empty { face_m: f64 },
    #[error("the mesh would have about {faces} faces (more than {max}); use a coarser --resolution, more --beams or a smaller ROI")]
    TooLarge { faces: usize, max: usize },
}

/// Triangle faces over the domain in local coordinates.
///
/// Face `f` has vertices `faces[f] = [v0, v1, v2]` counter-clockwise; its
/// local edge `k` joins `v_k` and `v_(k+1)`; `neighbours[f][k]` is the face
/// across edge `k` or [`NONE`].
#[derive(Clone, Debug)]
pub struct Mesh {
    pub vertices: Vec<[f64; 2]>,
    pub faces: Vec<[u32; 3]>,
    pub neighbours: Vec<[u32; 3]>,
    pub centroids: Vec<[f64; 2]>,
    /// Mean seabed depth over each face (positive down), metres.
    pub depth_mean_m: Vec<f64>,
    pub depth_min_m: Vec<f64>,
    pub depth_max_m: Vec<f64>,
    pub face_side_m: f64,
    pub heading_deg: f64,
    grid: GridFrame,
    /// Face id of each grid triangle slot `(j·nu + i)·2 + t`, or NONE.
    slots: Vec<u32>,
    /// For a refined mesh ([`Mesh::refined`]): the faces inside each base
    /// face, which `slots` then indexes.
    sub: Option<SubFaces>,
}

/// Faces of a refined mesh grouped by the base face they lie in (CSR).
#[derive(Clone, Debug)]
struct SubFaces {
    start: Vec<u32>,
    faces: Vec<u32>,
}

/// The rotated grid: local (x, y) → (u, v) = rotation, then cell indices.
#[derive(Clone, Copy, Debug)]
struct GridFrame {
    cos: f64,
    sin: f64,
    u0: f64,
    v0: f64,
    a: f64,
    nu: usize,
    nv: usize,
}

impl GridFrame {
    /// Unit vector of the u axis in local (x east, y north) coordinates.
    fn new(heading_deg: f64, a: f64, bounds_uv: [f64; 4]) -> Self {
        let h = heading_deg.to_radians();
        // heading is clockwise from north: u axis = (sin h, cos h).
        let (cos, sin) = (h.sin(), h.cos());
        let nu = ((bounds_uv[2] - bounds_uv[0]) / a).ceil().max(1.0) as usize;
        let nv = ((bounds_uv[3] - bounds_uv[1]) / a).ceil().max(1.0) as usize;
        GridFrame {
            cos,
            sin,
            u0: bounds_uv[0],
            v0: bounds_uv[1],
            a,
            nu,
            nv,
        }
    }
    #[inline]
    fn uv_of(&self, p: [f64; 2]) -> [f64; 2] {
        // u along (cos, sin), v along (−sin, cos): a right-handed frame.
        [
            p[0] * self.cos + p[1] * self.sin,
            -p[0] * self.sin + p[1] * self.cos,
        ]
    }
    #[inline]
    fn xy_of(&self, q: [f64; 2]) -> [f64; 2] {
        [
            q[0] * self.cos - q[1] * self.sin,
            q[0] * self.sin + q[1] * self.cos,
        ]
    }
    fn corner(&self, i: usize, j: usize) -> [f64; 2] {
        self.xy_of([self.u0 + i as f64 * self.a, self.v0 + j as f64 * self.a])
    }
}

/// A point in local metres.
type Point2 = [f64; 2];

/// Rotation of the (u, v) frame for a heading; shared with the planners that
/// lay lines along the mesh axis.
pub fn uv_frame(heading_deg: f64) -> (impl Fn(Point2) -> Point2, impl Fn(Point2) -> Point2) {
    let g = GridFrame::new(heading_deg, 1.0, [0.0, 0.0, 1.0, 1.0]);
    (move |p| g.uv_of(p), move |q| g.xy_of(q))
}

/// Heading (degrees clockwise from grid north, in [0, 180)) of the long side
/// of the minimum-area rectangle around the area: the ROI's main axis.
pub fn main_axis_heading_deg(area: &MultiPolygon<f64>) -> f64 {
    use geo::MinimumRotatedRect;
    let Some(rect) = area.minimum_rotated_rect() else {
        return 90.0;
    };
    let c: Vec<_> = rect.exterior().coords().copied().collect();
    if c.len() < 3 {
        return 90.0;
    }
    let e1 = (c[1].x - c[0].x, c[1].y - c[0].y);
    let e2 = (c[2].x - c[1].x, c[2].y - c[1].y);
    let long = if e1.0.hypot(e1.1) >= e2.0.hypot(e2.1) {
        e1
    } else {
        e2
    };
    let h = long.0.atan2(long.1).to_degrees().rem_euclid(180.0);
    // Snap round-off so axis-aligned areas give exactly 0 or 90.
    let snapped = (h * 1e6).round() / 1e6;
    if snapped >= 180.0 {
        0.0
    } else {
        snapped
    }
}

impl Mesh {
    pub fn build(
        depth: &DepthModel,
        area: &MultiPolygon<f64>,
        cfg: &MeshConfig,
    ) -> Result<Mesh, MeshError> {
        let a = cfg.face_side_m;
        if !(a.is_finite() && a > 0.0) {
            return Err(MeshError::BadFaceSize(a));
        }
        let probe = GridFrame::new(cfg.heading_deg, a, [0.0; 4]);
        let (mut umin, mut vmin, mut umax, mut vmax) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for poly in area {
            for c in poly.exterior().coords() {
                let q = probe.uv_of([c.x, c.y]);
                umin = umin.min(q[0]);
                umax = umax.max(q[0]);
                vmin = vmin.min(q[1]);
                vmax = vmax.max(q[1]);
            }
        }
        if umin > umax {
            return Err(MeshError::Empty { face_m: a });
        }
        let estimate = ((umax - umin) / a + 1.0) * ((vmax - vmin) / a + 1.0) * 2.0;
        if estimate > cfg.max_faces as f64 * 4.0 {
            return Err(MeshError::TooLarge {
                faces: estimate as usize,
                max: cfg.max_faces,
            });
        }
        let g = GridFrame::new(cfg.heading_deg, a, [umin, vmin, umax, vmax]);
        let (nu, nv) = (g.nu, g.nv);
        let mut slots = vec![NONE; nu * nv * 2];
        let mut vert_id = vec![NONE; (nu + 1) * (nv + 1)];
        let mut mesh = Mesh {
            vertices: Vec::new(),
            faces: Vec::new(),
            neighbours: Vec::new(),
            centroids: Vec::new(),
            depth_mean_m: Vec::new(),
            depth_min_m: Vec::new(),
            depth_max_m: Vec::new(),
            face_side_m: a,
            heading_deg: cfg.heading_deg,
            grid: g,
            slots: Vec::new(),
            sub: None,
        };
        // Sub-sampling for the face mean: about one sample per raster cell,
        // between 2 and 8 subdivisions per edge.
        let cell = depth.dx.min(depth.dy);
        let n = ((a / cell).ceil() as usize).clamp(2, 8);
        for j in 0..nv {
            for i in 0..nu {
                // t = 0: (i,j) (i+1,j) (i+1,j+1); t = 1: (i,j) (i+1,j+1) (i,j+1).
                for t in 0..2 {
                    let corners = if t == 0 {
                        [(i, j), (i + 1, j), (i + 1, j + 1)]
                    } else {
                        [(i, j), (i + 1, j + 1), (i, j + 1)]
                    };
                    let p: [[f64; 2]; 3] = corners.map(|(ci, cj)| g.corner(ci, cj));
                    let c = [
                        (p[0][0] + p[1][0] + p[2][0]) / 3.0,
                        (p[0][1] + p[1][1] + p[2][1]) / 3.0,
                    ];
                    let wet = |q: [f64; 2]| {
                        matches!(depth.sample(q[0], q[1]), Some(d) if d + cfg.tide_m >= cfg.min_depth_m)
                            && area.contains(&Point::new(q[0], q[1]))
                    };
                    let (dc, mean, lo, hi) = if wet(c) {
                        let dc = depth.sample(c[0], c[1]).expect("wet centroid has a depth");
                        let (mean, lo, hi) = face_depth_stats(depth, &p, n).unwrap_or((dc, dc, dc));
                        (dc, mean, lo, hi)
                    } else if cfg.keep_partial
                        && (p.iter().any(|&q| wet(q)) || sample_points(&p, n.min(4)).any(wet))
                    {
                        match face_depth_stats(depth, &p, n) {
                            Some((mean, lo, hi)) => (mean, mean, lo, hi),
                            None => continue,
                        }
                    } else {
                        continue;
                    };
                    let ids = corners.map(|(ci, cj)| {
                        let k = cj * (nu + 1) + ci;
                        if vert_id[k] == NONE {
                            vert_id[k] = mesh.vertices.len() as u32;
                            mesh.vertices.push(g.corner(ci, cj));
                        }
                        vert_id[k]
                    });
                    slots[(j * nu + i) * 2 + t] = mesh.faces.len() as u32;
                    mesh.faces.push(ids);
                    mesh.centroids.push(c);
                    mesh.depth_mean_m.push(mean);
                    mesh.depth_min_m.push(lo.min(dc));
                    mesh.depth_max_m.push(hi.max(dc));
                    if mesh.faces.len() > cfg.max_faces {
                        return Err(MeshError::TooLarge {
                            faces: estimate as usize,
                            max: cfg.max_faces,
                        });
                    }
                }
            }
        }
        if mesh.faces.is_empty() {
            return Err(MeshError::Empty { face_m: a });
        }
        mesh.slots = slots;
        mesh.neighbours = adjacency(&mesh.faces);
        Ok(mesh)
    }

    pub fn len(&self) -> usize {
        self.faces.len()
    }

    pub fn is_empty(&self) -> bool {
        self.faces.is_empty()
    }

    /// The face containing local point `p`, if it is part of the mesh.
    pub fn locate(&self, p: [f64; 2]) -> Option<u32> {
        let g = &self.grid;
        let q = g.uv_of(p);
        let fu = (q[0] - g.u0) / g.a;
        let fv = (q[1] - g.v0) / g.a;
        if !(fu >= 0.0 && fv >= 0.0 && fu < g.nu as f64 && fv < g.nv as f64) {
            return None;
        }
        let (i, j) = (fu as usize, fv as usize);
        // Below the diagonal (v-frac < u-frac) is triangle 0.
        let t = usize::from(fv - j as f64 > fu - i as f64);
        let f = self.slots[(j * g.nu + i) * 2 + t];
        if f == NONE {
            return None;
        }
        let Some(sub) = &self.sub else {
            return Some(f);
        };
        // The sub-face whose barycentric coordinates are least negative: the
        // one containing `p`, also when round-off puts it on an edge.
        let inside = |c: u32| {
            let v = self.faces[c as usize].map(|k| self.vertices[k as usize]);
            let cross = |a: [f64; 2], b: [f64; 2]| {
                (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
            };
            cross(v[0], v[1])
                .min(cross(v[1], v[2]))
                .min(cross(v[2], v[0]))
        };
        sub.faces[sub.start[f as usize] as usize..sub.start[f as usize + 1] as usize]
            .iter()
            .copied()
            .max_by(|&a, &b| inside(a).total_cmp(&inside(b)))
    }

    /// A mesh of `faces` (counter-clockwise, over `vertices`) that subdivide
    /// the faces of `base`: `base_of[f]` is the base face containing face
    /// `f`. Depth statistics are sampled like [`Mesh::build`]'s; a face with
    /// no valid sample keeps its base face's. `locate` still works in O(1)
    /// per base face plus the sub-faces of that face.
    pub fn refined(
        base: &Mesh,
        depth: &DepthModel,
        vertices: Vec<[f64; 2]>,
        faces: Vec<[u32; 3]>,
        base_of: &[u32],
    ) -> Mesh {
        let cell = depth.dx.min(depth.dy);
        let mut start = vec![0u32; base.len() + 1];
        for &b in base_of {
            start[b as usize + 1] += 1;
        }
        for i in 0..base.len() {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut grouped = vec![0u32; faces.len()];
        let (mut centroids, mut dmean, mut dmin, mut dmax) = (
            Vec::with_capacity(faces.len()),
            Vec::with_capacity(faces.len()),
            Vec::with_capacity(faces.len()),
            Vec::with_capacity(faces.len()),
        );
        for (f, (v, &b)) in faces.iter().zip(base_of).enumerate() {
            grouped[fill[b as usize] as usize] = f as u32;
            fill[b as usize] += 1;
            let p = v.map(|k| vertices[k as usize]);
            centroids.push([
                (p[0][0] + p[1][0] + p[2][0]) / 3.0,
                (p[0][1] + p[1][1] + p[2][1]) / 3.0,
            ]);
            let side = (p[1][0] - p[0][0]).hypot(p[1][1] - p[0][1]);
            let n = ((side / cell).ceil() as usize).clamp(2, 8);
            let b = b as usize;
            let (m, lo, hi) = face_depth_stats(depth, &p, n).unwrap_or((
                base.depth_mean_m[b],
                base.depth_min_m[b],
                base.depth_max_m[b],
            ));
            dmean.push(m);
            dmin.push(lo);
            dmax.push(hi);
        }
        Mesh {
            neighbours: adjacency(&faces),
            vertices,
            faces,
            centroids,
            depth_mean_m: dmean,
            depth_min_m: dmin,
            depth_max_m: dmax,
            face_side_m: base.face_side_m,
            heading_deg: base.heading_deg,
            grid: base.grid,
            slots: base.slots.clone(),
            sub: Some(SubFaces {
                start,
                faces: grouped,
            }),
        }
    }

    /// Area of each face, m² (all `a²/2` on an unrefined mesh).
    pub fn face_areas_m2(&self) -> Vec<f64> {
        self.faces
            .iter()
            .map(|v| {
                let p = v.map(|i| self.vertices[i as usize]);
                ((p[1][0] - p[0][0]) * (p[2][1] - p[0][1])
                    - (p[2][0] - p[0][0]) * (p[1][1] - p[0][1]))
                    .abs()
                    / 2.0
            })
            .collect()
    }

    /// Local point → mesh (u along the heading, v to its left) coordinates.
    pub fn to_uv(&self, p: [f64; 2]) -> [f64; 2] {
        self.grid.uv_of(p)
    }

    /// Mesh (u, v) → local coordinates.
    pub fn to_xy(&self, q: [f64; 2]) -> [f64; 2] {
        self.grid.xy_of(q)
    }

    /// Bounds of the grid in (u, v): [umin, vmin, umax, vmax].
    pub fn uv_bounds(&self) -> [f64; 4] {
        let g = &self.grid;
        [
            g.u0,
            g.v0,
            g.u0 + g.nu as f64 * g.a,
            g.v0 + g.nv as f64 * g.a,
        ]
    }

    /// Local coordinates of the two ends of face `f`'s edge `k`.
    pub fn edge(&self, f: u32, k: usize) -> ([f64; 2], [f64; 2]) {
        let v = self.faces[f as usize];
        (
            self.vertices[v[k] as usize],
            self.vertices[v[(k + 1) % 3] as usize],
        )
    }

    /// Local edge index of `f` that borders `g`.
    pub fn edge_towards(&self, f: u32, g: u32) -> Option<usize> {
        self.neighbours[f as usize].iter().position(|&n| n == g)
    }

    /// Edge-connected components of the faces, joining neighbours `f`, `g`
    /// only where `joined(f, g)` holds: a label per face and the count.
    /// Iterative flood fill, O(F).
    pub fn components(&self, joined: impl Fn(u32, u32) -> bool) -> (Vec<u32>, usize) {
        let mut label = vec![NONE; self.len()];
        let mut count = 0u32;
        let mut stack = Vec::new();
        for s in 0..self.len() {
            if label[s] != NONE {
                continue;
            }
            label[s] = count;
            stack.push(s as u32);
            while let Some(f) = stack.pop() {
                for &g in &self.neighbours[f as usize] {
                    if g != NONE && label[g as usize] == NONE && joined(f, g) {
                        label[g as usize] = count;
                        stack.push(g);
                    }
                }
            }
            count += 1;
        }
        (label, count as usize)
    }

    /// Invariants: counter-clockwise faces, symmetric adjacency, shared edges
    /// really shared. Used by tests and debug builds.
    pub fn sanity_check(&self) -> Result<(), String> {
        for (f, n) in self.neighbours.iter().enumerate() {
            let v = self.faces[f];
            let p = v.map(|i| self.vertices[i as usize]);
            let area2 = (p[1][0] - p[0][0]) * (p[2][1] - p[0][1])
                - (p[2][0] - p[0][0]) * (p[1][1] - p[0][1]);
            if area2 <= 0.0 {
                return Err(format!("face {f} is not counter-clockwise"));
            }
            for k in 0..3 {
                if n[k] == NONE {
                    continue;
                }
                let g = n[k];
                let Some(kg) = self.edge_towards(g, f as u32) else {
                    return Err(format!("adjacency {f}->{g} not symmetric"));
                };
                let w = self.faces[g as usize];
                if (v[k], v[(k + 1) % 3]) != (w[(kg + 1) % 3], w[kg]) {
                    return Err(format!(
                        "faces {f} and {g} do not share edge {k} in opposite orientation"
                    ));
                }
            }
        }
        Ok(())
    }
}

/// Mean, min and max of the depth sampled at `n`² points spread evenly over
/// the triangle `p` (sub-triangle centroids); `None` when no sample is on
/// valid depth.
pub(crate) fn face_depth_stats(
    depth: &DepthModel,
    p: &[[f64; 2]; 3],
    n: usize,
) -> Option<(f64, f64, f64)> {
    let (mut sum, mut cnt, mut lo, mut hi) = (0.0, 0usize, f64::MAX, f64::MIN);
    for q in sample_points(p, n) {
        if let Some(d) = depth.sample(q[0], q[1]) {
            sum += d;
            cnt += 1;
            lo = lo.min(d);
            hi = hi.max(d);
        }
    }
    (cnt > 0).then(|| (sum / cnt as f64, lo, hi))
}

/// The centroids of the `n`² sub-triangles of triangle `p` (each edge cut
/// into `n`).
pub(crate) fn sample_points(p: &[[f64; 2]; 3], n: usize) -> impl Iterator<Item = [f64; 2]> + '_ {
    (0..n).flat_map(move |si| {
        (0..n - si).flat_map(move |sj| {
            (0..2).filter_map(move |up| {
                if up == 1 && si + sj + 1 >= n {
                    return None;
                }
                let off = if up == 0 { 1.0 / 3.0 } else { 2.0 / 3.0 };
                let (bu, bv) = ((si as f64 + off) / n as f64, (sj as f64 + off) / n as f64);
                Some([
                    p[0][0] + bu * (p[1][0] - p[0][0]) + bv * (p[2][0] - p[0][0]),
                    p[0][1] + bu * (p[1][1] - p[0][1]) + bv * (p[2][1] - p[0][1]),
                ])
            })
        })
    })
}

/// Face adjacency from shared vertex pairs. Edge keys are u64 so meshes with
/// more than 2^16 vertices do not overflow (the reference code's `u + V·v`
/// in i32 breaks past ~46k vertices).
pub fn adjacency(faces: &[[u32; 3]]) -> Vec<[u32; 3]> {
    let mut first: HashMap<u64, (u32, u8)> = HashMap::with_capacity(faces.len() * 2);
    let mut nb = vec![[NONE; 3]; faces.len()];
    for (f, v) in faces.iter().enumerate() {
        for k in 0..3 {
            let (a, b) = (v[k], v[(k + 1) % 3]);
            let key = (u64::from(a.min(b)) << 32) | u64::from(a.max(b));
            match first.remove(&key) {
                Some((g, kg)) => {
                    nb[f][k] = g;
                    nb[g as usize][kg as usize] = f as u32;
                }
                None => {
                    first.insert(key, (f as u32, k as u8));
                }
            }
        }
    }
    nb
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::{cfg, full_area, model};
    use geo::{polygon, MultiPolygon};

    #[test]
    fn flat_square_mesh_is_regular() {
        let d = model(100, 100, 1.0, |_, _| 10.0);
        let m = Mesh::build(&d, &full_area(&d), &cfg(10.0, 90.0)).unwrap();
        assert_eq!(m.len(), 200);
        m.sanity_check().unwrap();
        let interior = m
            .neighbours
            .iter()
            .flatten()
            .filter(|&&n| n != NONE)
            .count();
        // 10×10 squares: 100 diagonals + 2·90 grid edges, each counted twice.
        assert_eq!(interior, 2 * (100 + 180));
        for f in 0..m.len() as u32 {
            assert_eq!(m.locate(m.centroids[f as usize]), Some(f));
        }
        assert!(m.depth_mean_m.iter().all(|&x| (x - 10.0).abs() < 1e-9));
    }

    #[test]
    fn rotated_mesh_is_consistent() {
        let d = model(120, 80, 1.0, |x, y| (5.0 + 0.1 * x + 0.05 * y) as f32);
        let m = Mesh::build(&d, &full_area(&d), &cfg(7.0, 33.0)).unwrap();
        m.sanity_check().unwrap();
        for f in 0..m.len() as u32 {
            assert_eq!(m.locate(m.centroids[f as usize]), Some(f));
        }
    }

    #[test]
    fn main_axis_of_a_rotated_rectangle() {
        let a = MultiPolygon(vec![
            polygon![(x: 0.0, y: 0.0), (x: 100.0, y: 0.0), (x: 100.0, y: 20.0), (x: 0.0, y: 20.0)],
        ]);
        assert!((main_axis_heading_deg(&a) - 90.0).abs() < 1e-6);
        let b = MultiPolygon(vec![
            polygon![(x: 0.0, y: 0.0), (x: 20.0, y: 0.0), (x: 20.0, y: 100.0), (x: 0.0, y: 100.0)],
        ]);
        let h = main_axis_heading_deg(&b);
        assert!(h.abs() < 1e-6 || (h - 180.0).abs() < 1e-6, "{h}");
    }

    #[test]
    fn shallow_water_becomes_a_hole() {
        let d = model(100, 100, 1.0, |x, _| if x < 50.0 { 2.0 } else { 10.0 });
        let c = MeshConfig {
            min_depth_m: 3.0,
            ..cfg(10.0, 90.0)
        };
        let m = Mesh::build(&d, &full_area(&d), &c).unwrap();
        assert!(m.centroids.iter().all(|c| c[0] >= 0.0));
        assert_eq!(m.len(), 100);
    }

    #[test]
    fn tiny_roi_is_an_error() {
        let d = model(100, 100, 1.0, |_, _| 10.0);
        let tiny = MultiPolygon(vec![
            polygon![(x: 1.0, y: 1.0), (x: 1.5, y: 1.0), (x: 1.5, y: 1.5)],
        ]);
        assert!(matches!(
            Mesh::build(&d, &tiny, &cfg(10.0, 90.0)),
            Err(MeshError::Empty { .. })
        ));
    }
}
