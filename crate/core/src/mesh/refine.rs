//! Depth-limit-aware face sizes for `mdnuc+`: each region's faces
//! are as small as the swath it can really achieve, with conforming
//! transitions between regions of different face size.
//!
//! **Face size.** MDNUC sizes every face for the footprint `W = N·r`. In
//! shallow water the aperture clamps at `θmax` and the swath is only
//! `2·d·tan(θmax/2)`. Here a region's achievable swath is
//! `S = min(W, 2·d_q·tan(θmax/2))` at a low quantile `d_q` of its face
//! depths (range = depth − draft + tide), its aperture is the one for `d_q`
//! (so `S` is reached down to `d_q`, wider below), and its faces are the
//! base faces bisected `g = ⌈2·log2(W/S)⌉` times: a right-isosceles face
//! bisected through its right angle gives two right-isosceles faces with
//! legs `1/√2` as long, so after `g` bisections the leg is `a/√2^g ≤
//! face_factor·S` (two bisections are the quarter subdivision: the grid at
//! half the side).
//!
//! **Conforming transitions.** Bisection is newest-vertex bisection
//! (Mitchell; Binev–Dahmen–DeVore): a face is split at the midpoint of its
//! hypotenuse, and before that its neighbour across the hypotenuse is split
//! too — first recursively until that neighbour's own hypotenuse is the
//! same edge. The result has no hanging vertex: every interior edge is
//! shared by exactly two faces, so the mesh invariants of docs/algorithm.md §3.2
//! hold, and region tree, gates, face tree and the tour (§3.4–3.6) run on
//! it unchanged — gates are shared edges, every face is visited once and
//! `tour::check` holds. The grid's diagonal split is a compatible initial
//! labelling (the two triangles of a square share their hypotenuse), so the
//! recursion only ever climbs to coarser faces and stops. Closure refines a
//! band a few faces wide on the coarse side of a region boundary (face
//! sizes change by at most one bisection across an edge), which only adds
//! coverage there.
//!
//! Owns: the bisection, the per-region generations and the regions of the
//! refined mesh.

use crate::config::sensor::{swath_width_m, SensorConfig};
use crate::input::depth::DepthModel;
use crate::mesh::regions::{Region, Regions};
use crate::mesh::{Mesh, MeshError, NONE};
use std::collections::HashMap;

/// Most bisections of a base face (leg `a/16`): bounds the mesh size in
/// very shallow water, where a warning says the swath is still too narrow.
pub const MAX_GENERATION: u8 = 8;

/// A mesh refined by newest-vertex bisection.
#[derive(Clone, Debug)]
pub struct Refinement {
    pub mesh: Mesh,
    /// Base face containing each refined face.
    pub base_of: Vec<u32>,
    /// Number of bisections from its base face, per refined face.
    pub generation: Vec<u8>,
}

/// Bisections needed so a face of leg `base_side_m / √2^g` is no more than
/// `face_factor·swath_m`, given the base side `face_factor·W`:
/// `⌈2·log2(W / swath)⌉`, clamped to `0..=MAX_GENERATION`.
pub fn generation_for(footprint_m: f64, swath_m: f64) -> u8 {
    if !(swath_m > 0.0) {
        return MAX_GENERATION;
    }
    let g = (2.0 * (footprint_m / swath_m).log2() - 1e-9).ceil();
    g.clamp(0.0, f64::from(MAX_GENERATION)) as u8
}

/// The depth quantile `q` (0 = shallowest) of the face mean depths of each
/// region, by nearest rank.
pub fn region_depth_quantiles(mesh: &Mesh, regions: &Regions, q: f64) -> Vec<f64> {
    let mut per: Vec<Vec<f64>> = vec![Vec::new(); regions.regions.len()];
    for (f, &r) in regions.face_region.iter().enumerate() {
        per[r as usize].push(mesh.depth_mean_m[f]);
    }
    per.into_iter()
        .map(|mut d| {
            d.sort_by(f64::total_cmp);
            let i = ((d.len().max(1) - 1) as f64 * q.clamp(0.0, 1.0)).round() as usize;
            d.get(i).copied().unwrap_or(f64::NAN)
        })
        .collect()
}

/// Gives each region of `regions` (on the base `mesh`) the aperture for its
/// depth quantile `d_q` and returns the generation each region needs
/// (rounded up to an even number with `even`: axis-aligned faces, as the
/// comb tree wants); `face_side_m` of each region is set to its refined
/// leg.
pub fn depth_limited_generations(
    mesh: &Mesh,
    regions: &mut Regions,
    sensor: &SensorConfig,
    quantile: f64,
    draft_m: f64,
    tide_m: f64,
    even: bool,
) -> Vec<u8> {
    let w = sensor.footprint_width_m();
    let dq = region_depth_quantiles(mesh, regions, quantile);
    regions
        .regions
        .iter_mut()
        .zip(dq)
        .map(|(r, d)| {
            let range = d - draft_m + tide_m;
            let ap = sensor.aperture_for_range(range);
            r.aperture_deg = ap.deg;
            r.clamped = ap.clamped_max;
            r.swath_mean_m = swath_width_m(r.depth_mean_m - draft_m + tide_m, ap.deg);
            let s = swath_width_m(range, ap.deg).min(w);
            let g = generation_for(w, s);
            let g = if even { g.div_ceil(2) * 2 } else { g }.min(MAX_GENERATION);
            r.face_side_m = mesh.face_side_m / 2f64.sqrt().powi(i32::from(g));
            g
        })
        .collect()
}

/// Refines `base` so every face inside base face `f` has at least
/// `target[f]` bisections, conformingly, then keeps the faces whose
/// centroid passes `keep` (the base mesh's rule: inside the ROI on water).
/// Errors when the refined mesh would exceed `max_faces`.
pub fn refine(
    base: &Mesh,
    depth: &DepthModel,
    target: &[u8],
    max_faces: usize,
    keep: impl Fn([f64; 2]) -> bool,
) -> Result<Refinement, MeshError> {
    refine_where(
        base,
        depth,
        |face| face.generation < target[face.base as usize],
        max_faces,
        keep,
    )
}

/// A face of the refinement in progress, as [`refine_where`]'s rule sees it.
#[derive(Clone, Copy, Debug)]
pub struct Candidate {
    /// The base face it lies in.
    pub base: u32,
    /// Bisections from that base face.
    pub generation: u8,
    /// Its corners, local metres (`[right angle, b, c]`, counter-clockwise).
    pub corners: [[f64; 2]; 3],
}

impl Candidate {
    /// Leg length (the two short sides), metres.
    pub fn leg_m(&self) -> f64 {
        let [a, b, _] = self.corners;
        (b[0] - a[0]).hypot(b[1] - a[1])
    }

    /// The centroid, local metres.
    pub fn centroid(&self) -> [f64; 2] {
        let p = self.corners;
        [
            (p[0][0] + p[1][0] + p[2][0]) / 3.0,
            (p[0][1] + p[1][1] + p[2][1]) / 3.0,
        ]
    }
}

/// Refines `base` conformingly, bisecting every face (original or created)
/// for which `split` says so, up to [`MAX_GENERATION`] bisections of a base
/// face, then keeps the faces whose centroid passes `keep`. Errors when the refined mesh would exceed `max_faces`.
pub fn refine_where(
    base: &Mesh,
    depth: &DepthModel,
    split: impl Fn(&Candidate) -> bool,
    max_faces: usize,
    keep: impl Fn([f64; 2]) -> bool,
) -> Result<Refinement, MeshError> {
    let mut b = Bisection::new(base);
    let mut work: Vec<u32> = (0..b.tris.len() as u32).rev().collect();
    let mut out = Vec::new();
    while let Some(t) = work.pop() {
        let tu = t as usize;
        if !b.alive[tu] || b.gen[tu] >= MAX_GENERATION {
            continue;
        }
        let face = Candidate {
            base: b.base[tu],
            generation: b.gen[tu],
            corners: b.tris[tu].map(|i| b.verts[i as usize]),
        };
        if !split(&face) {
            continue;
        }
        b.bisect(t, &mut out);
        if b.live > max_faces {
            return Err(MeshError::TooLarge {
                faces: b.live,
                max: max_faces,
            });
        }
        // Children first, in creation order, so the numbering stays local.
        work.extend(out.drain(..).rev());
    }
    let centroid = |t: [u32; 3]| {
        let p = t.map(|i| b.verts[i as usize]);
        [
            (p[0][0] + p[1][0] + p[2][0]) / 3.0,
            (p[0][1] + p[1][1] + p[2][1]) / 3.0,
        ]
    };
    let keep: Vec<usize> = (0..b.tris.len())
        .filter(|&t| b.alive[t] && keep(centroid(b.tris[t])))
        .collect();
    if keep.is_empty() {
        return Err(MeshError::Empty {
            face_m: base.face_side_m,
        });
    }
    let faces = keep.iter().map(|&t| b.tris[t]).collect();
    let base_of: Vec<u32> = keep.iter().map(|&t| b.base[t]).collect();
    let generation = keep.iter().map(|&t| b.gen[t]).collect();
    let mesh = Mesh::refined(base, depth, b.verts, faces, &base_of);
    Ok(Refinement {
        mesh,
        base_of,
        generation,
    })
}

/// The rule at the survey area's edge for the planners whose faces are not
/// sized by depth (NUC, MDNUC). A face *straddles* the edge when some of
/// its centroid, 16 points spread over it and its corners pushed 5 % out
/// from the centroid pass `inside` and some do not (so the faces with an
/// edge on the area's boundary straddle it, robustly to round-off). A straddling face is bisected
/// while its leg is longer than `edge_leg_m` if its centroid is inside,
/// and longer than `outside_leg_m` if it is not; faces wholly inside or
/// wholly outside are left as they are. After `refine_where` keeps the
/// faces whose centroid is inside, the outermost passes of the tour run on
/// faces of leg ≤ `edge_leg_m` along the edge, and what is dropped at the
/// edge lies under sub-faces of leg ≤ `outside_leg_m`.
pub fn edge_split(
    inside: impl Fn([f64; 2]) -> bool,
    edge_leg_m: f64,
    outside_leg_m: f64,
) -> impl Fn(&Candidate) -> bool {
    move |face| {
        let leg = face.leg_m();
        if leg <= edge_leg_m.min(outside_leg_m) {
            return false;
        }
        let c = face.centroid();
        let centroid_in = inside(c);
        let (mut any_in, mut any_out) = (centroid_in, !centroid_in);
        // Corners pushed out from the centroid by 5 %, so a face with an
        // edge on the area's boundary straddles it whichever side round-off
        // puts the boundary on.
        let pushed = face
            .corners
            .map(|q| [c[0] + (q[0] - c[0]) * 1.05, c[1] + (q[1] - c[1]) * 1.05]);
        for q in pushed
            .into_iter()
            .chain(crate::mesh::sample_points(&face.corners, 4))
        {
            if inside(q) {
                any_in = true;
            } else {
                any_out = true;
            }
            if any_in && any_out {
                break;
            }
        }
        any_in
            && any_out
            && leg
                > if centroid_in {
                    edge_leg_m
                } else {
                    outside_leg_m
                }
    }
}

/// The regions of a refined mesh: each face keeps its base face's region
/// record (aperture, band, face size), split into edge-connected pieces
/// where dropping faces outside the ROI cut a region (the region tree needs
/// connected regions); ids are renumbered in order of first face, and face
/// counts and depth statistics are recomputed over the refined faces.
pub fn refined_regions(base: &Regions, r: &Refinement) -> Regions {
    let old: Vec<u32> = r
        .base_of
        .iter()
        .map(|&b| base.face_region[b as usize])
        .collect();
    let (face_region, count) = r.mesh.components(|f, g| old[f as usize] == old[g as usize]);
    let mut regions: Vec<Region> = vec![base.regions[0].clone(); count];
    let mut seen = vec![false; count];
    for (f, &l) in face_region.iter().enumerate() {
        if !std::mem::replace(&mut seen[l as usize], true) {
            regions[l as usize] = Region {
                id: l,
                ..base.regions[old[f] as usize].clone()
            };
        }
    }
    for reg in &mut regions {
        reg.faces = 0;
        reg.depth_mean_m = 0.0;
        reg.depth_min_m = f64::MAX;
        reg.depth_max_m = f64::MIN;
    }
    for (f, &l) in face_region.iter().enumerate() {
        let reg = &mut regions[l as usize];
        reg.faces += 1;
        reg.depth_mean_m += r.mesh.depth_mean_m[f];
        reg.depth_min_m = reg.depth_min_m.min(r.mesh.depth_min_m[f]);
        reg.depth_max_m = reg.depth_max_m.max(r.mesh.depth_max_m[f]);
    }
    for reg in &mut regions {
        reg.depth_mean_m /= reg.faces.max(1) as f64;
    }
    Regions {
        face_region,
        regions,
        band_edges_m: base.band_edges_m.clone(),
    }
}

fn edge_key(a: u32, b: u32) -> u64 {
    (u64::from(a.min(b)) << 32) | u64::from(a.max(b))
}

/// Working state of newest-vertex bisection. Triangles are stored as
/// `[peak, b, c]`, counter-clockwise, with `b–c` the refinement edge (the
/// hypotenuse) and `peak` the right-angle vertex.
struct Bisection {
    verts: Vec<[f64; 2]>,
    tris: Vec<[u32; 3]>,
    gen: Vec<u8>,
    base: Vec<u32>,
    alive: Vec<bool>,
    live: usize,
    /// The (at most two) live triangles on each edge.
    edges: HashMap<u64, [u32; 2]>,
    /// Midpoint vertex of each bisected edge.
    mids: HashMap<u64, u32>,
}

impl Bisection {
    fn new(base: &Mesh) -> Self {
        let mut b = Bisection {
            verts: base.vertices.clone(),
            tris: Vec::with_capacity(base.len()),
            gen: Vec::new(),
            base: Vec::new(),
            alive: Vec::new(),
            live: 0,
            edges: HashMap::with_capacity(base.len() * 2),
            mids: HashMap::new(),
        };
        for (f, v) in base.faces.iter().enumerate() {
            // The hypotenuse is the longest edge; its opposite vertex is the
            // right angle. A cyclic rotation keeps the face counter-clockwise.
            let p = v.map(|i| base.vertices[i as usize]);
            let len2 = |k: usize| {
                let (a, c) = (p[k], p[(k + 1) % 3]);
                (a[0] - c[0]).powi(2) + (a[1] - c[1]).powi(2)
            };
            let k = (0..3).max_by(|&x, &y| len2(x).total_cmp(&len2(y))).unwrap();
            b.push([v[(k + 2) % 3], v[k], v[(k + 1) % 3]], 0, f as u32);
        }
        b
    }

    fn push(&mut self, t: [u32; 3], gen: u8, base: u32) -> u32 {
        let id = self.tris.len() as u32;
        self.tris.push(t);
        self.gen.push(gen);
        self.base.push(base);
        self.alive.push(true);
        self.live += 1;
        for k in 0..3 {
            let e = self
                .edges
                .entry(edge_key(t[k], t[(k + 1) % 3]))
                .or_insert([NONE; 2]);
            let slot = if e[0] == NONE { 0 } else { 1 };
            e[slot] = id;
        }
        id
    }

    fn kill(&mut self, id: u32) {
        let t = self.tris[id as usize];
        self.alive[id as usize] = false;
        self.live -= 1;
        for k in 0..3 {
            let key = edge_key(t[k], t[(k + 1) % 3]);
            if let Some(e) = self.edges.get_mut(&key) {
                for s in e.iter_mut() {
                    if *s == id {
                        *s = NONE;
                    }
                }
                if e[0] == NONE && e[1] == NONE {
                    self.edges.remove(&key);
                }
            }
        }
    }

    /// The live triangle other than `t` on the edge `a–b`, or NONE.
    fn across(&self, t: u32, a: u32, b: u32) -> u32 {
        self.edges
            .get(&edge_key(a, b))
            .and_then(|e| e.iter().copied().find(|&s| s != NONE && s != t))
            .unwrap_or(NONE)
    }

    /// Splits `t` at the midpoint of its refinement edge (no closure).
    fn split(&mut self, t: u32, out: &mut Vec<u32>) {
        let [a, b, c] = self.tris[t as usize];
        let key = edge_key(b, c);
        let m = match self.mids.get(&key) {
            Some(&m) => m,
            None => {
                let (pb, pc) = (self.verts[b as usize], self.verts[c as usize]);
                let m = self.verts.len() as u32;
                self.verts
                    .push([(pb[0] + pc[0]) / 2.0, (pb[1] + pc[1]) / 2.0]);
                self.mids.insert(key, m);
                m
            }
        };
        let (g, base) = (self.gen[t as usize] + 1, self.base[t as usize]);
        self.kill(t);
        out.push(self.push([m, a, b], g, base));
        out.push(self.push([m, c, a], g, base));
    }

    /// Bisects `t` and whatever closure needs to keep the mesh conforming;
    /// every triangle created is appended to `out`.
    fn bisect(&mut self, t: u32, out: &mut Vec<u32>) {
        let [_, b, c] = self.tris[t as usize];
        loop {
            let n = self.across(t, b, c);
            if n == NONE {
                break;
            }
            let [_, nb, nc] = self.tris[n as usize];
            if edge_key(nb, nc) == edge_key(b, c) {
                self.split(n, out);
                break;
            }
            // The neighbour is coarser: refine it until its child on this
            // edge has the edge as its hypotenuse.
            self.bisect(n, out);
        }
        self.split(t, out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::MeshConfig;
    use crate::testutil::{cfg, full_area, model};

    fn flat(n: usize, a: f64) -> (DepthModel, Mesh) {
        let d = model(n, n, 1.0, |_, _| 10.0);
        let m = Mesh::build(&d, &full_area(&d), &cfg(a, 90.0)).unwrap();
        (d, m)
    }

    #[test]
    fn generations_follow_the_swath() {
        assert_eq!(generation_for(64.0, 64.0), 0);
        assert_eq!(generation_for(64.0, 70.0), 0);
        // √2 narrower: one bisection; half: two (the half-side grid).
        assert_eq!(generation_for(64.0, 64.0 / 2f64.sqrt()), 1);
        assert_eq!(generation_for(64.0, 32.0), 2);
        assert_eq!(generation_for(64.0, 31.0), 3);
        assert_eq!(generation_for(64.0, 0.0), MAX_GENERATION);
        assert_eq!(generation_for(64.0, 1e-6), MAX_GENERATION);
    }

    #[test]
    fn two_bisections_are_the_half_side_grid() {
        let (d, m) = flat(40, 10.0);
        let r = refine(&m, &d, &vec![2; m.len()], usize::MAX, |_| true).unwrap();
        assert_eq!(r.mesh.len(), 4 * m.len());
        r.mesh.sanity_check().unwrap();
        let (_, fine) = flat(40, 5.0);
        assert_eq!(fine.len(), r.mesh.len());
        // Same interior edge count as the half-side grid.
        let count = |x: &Mesh| {
            x.neighbours
                .iter()
                .flatten()
                .filter(|&&g| g != NONE)
                .count()
        };
        assert_eq!(count(&r.mesh), count(&fine));
        for f in 0..r.mesh.len() {
            assert!(r.generation[f] == 2);
            assert_eq!(r.mesh.locate(r.mesh.centroids[f]), Some(f as u32));
        }
    }

    /// One coarse half and one fine half: no hanging vertex (every vertex
    /// on an edge is one of its ends), all faces right-isosceles, and the
    /// refined area equals the base area.
    #[test]
    fn transitions_are_conforming() {
        let (d, m) = flat(80, 10.0);
        let target: Vec<u8> = m
            .centroids
            .iter()
            .map(|c| if c[0] > 0.0 { 4 } else { 0 })
            .collect();
        let r = refine(&m, &d, &target, usize::MAX, |_| true).unwrap();
        let mm = &r.mesh;
        mm.sanity_check().unwrap();
        let area = |x: &Mesh| -> f64 {
            x.faces
                .iter()
                .map(|v| {
                    let p = v.map(|i| x.vertices[i as usize]);
                    ((p[1][0] - p[0][0]) * (p[2][1] - p[0][1])
                        - (p[2][0] - p[0][0]) * (p[1][1] - p[0][1]))
                        / 2.0
                })
                .sum()
        };
        assert!((area(mm) - area(&m)).abs() < 1e-6);
        // Hanging vertices: a vertex strictly inside some face edge.
        let used: std::collections::HashSet<u32> = mm.faces.iter().flatten().copied().collect();
        for (f, v) in mm.faces.iter().enumerate() {
            let p = v.map(|i| mm.vertices[i as usize]);
            let l = |i: usize, j: usize| (p[i][0] - p[j][0]).hypot(p[i][1] - p[j][1]);
            let (s0, s1, s2) = (l(0, 1), l(0, 2), l(1, 2));
            // [peak, b, c]: legs peak–b and peak–c, hypotenuse b–c.
            assert!((s0 - s1).abs() < 1e-9 && (s2 - s0 * 2f64.sqrt()).abs() < 1e-9);
            for k in 0..3 {
                let (a, b) = (p[k], p[(k + 1) % 3]);
                for &w in &used {
                    let q = mm.vertices[w as usize];
                    if v.contains(&w) {
                        continue;
                    }
                    let cross = (b[0] - a[0]) * (q[1] - a[1]) - (b[1] - a[1]) * (q[0] - a[0]);
                    let dot = (q[0] - a[0]) * (b[0] - a[0]) + (q[1] - a[1]) * (b[1] - a[1]);
                    let len2 = (b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2);
                    assert!(
                        !(cross.abs() < 1e-9 && dot > 1e-9 && dot < len2 - 1e-9),
                        "face {f} edge {k} has a hanging vertex"
                    );
                }
            }
        }
        // The fine side reached its generation; the coarse side is only
        // refined in a band along the boundary.
        for (f, c) in mm.centroids.iter().enumerate() {
            if c[0] > 2.0 {
                assert!(r.generation[f] >= 4);
            }
            if c[0] < -30.0 {
                assert_eq!(
                    r.generation[f], 0,
                    "coarse face far from the boundary refined"
                );
            }
            assert_eq!(mm.locate(*c), Some(f as u32));
        }
    }

    /// Faces outside a disc are dropped after refinement; a region cut in
    /// two by that becomes two regions with the same aperture.
    #[test]
    fn dropped_faces_split_regions_into_connected_pieces() {
        let (d, m) = flat(80, 10.0);
        let target = vec![2; m.len()];
        // Keep two separate bands of the square: |y| > 20.
        let r = refine(&m, &d, &target, usize::MAX, |c| c[1].abs() > 20.0).unwrap();
        assert!(r.mesh.centroids.iter().all(|c| c[1].abs() > 20.0));
        r.mesh.sanity_check().unwrap();
        let mut base = crate::mesh::regions::partition(
            &m,
            &SensorConfig::default(),
            &crate::mesh::regions::RegionConfig::new(crate::config::Banding::Single),
        )
        .unwrap();
        base.regions[0].aperture_deg = 77.0;
        let regs = refined_regions(&base, &r);
        assert_eq!(regs.regions.len(), 2);
        assert!(regs.regions.iter().all(|x| x.aperture_deg == 77.0));
        assert_eq!(
            regs.regions.iter().map(|x| x.faces).sum::<usize>(),
            r.mesh.len()
        );
        assert_eq!(regs.regions[1].id, 1);
    }

    /// The edge rule on a disc: faces straddling its edge end with legs of
    /// at most `edge` (centroid inside) or `outside` (centroid outside),
    /// the mesh stays conforming, only faces with their centroid inside are
    /// kept, interior faces stay whole, and the kept faces cover more of
    /// the disc than the base faces kept by their centroid.
    #[test]
    fn edge_split_refines_only_the_faces_on_the_edge() {
        let (d, m0) = flat(120, 10.0);
        // Local coordinates: the model's centre is the origin.
        let c0 = [0.0, 0.0];
        let disc = move |p: [f64; 2]| (p[0] - c0[0]).hypot(p[1] - c0[1]) < 47.0;
        let m = Mesh::build(
            &d,
            &full_area(&d),
            &MeshConfig {
                keep_partial: true,
                ..cfg(10.0, 90.0)
            },
        )
        .unwrap();
        assert_eq!(m.len(), m0.len());
        let (edge, outside) = (7.2, 3.6);
        let r = refine_where(&m, &d, edge_split(disc, edge, outside), usize::MAX, disc).unwrap();
        let mm = &r.mesh;
        mm.sanity_check().unwrap();
        let leg = |f: usize| {
            let p = mm.faces[f].map(|i| mm.vertices[i as usize]);
            let l = |i: usize, j: usize| (p[i][0] - p[j][0]).hypot(p[i][1] - p[j][1]);
            l(0, 1).min(l(1, 2)).min(l(2, 0))
        };
        let radius = |p: [f64; 2]| (p[0] - c0[0]).hypot(p[1] - c0[1]);
        for f in 0..mm.len() {
            assert!(disc(mm.centroids[f]));
            let corners = mm.faces[f].map(|i| mm.vertices[i as usize]);
            if !corners.iter().all(|&q| disc(q)) {
                assert!(
                    leg(f) <= edge + 1e-9,
                    "face {f} on the edge is {} m",
                    leg(f)
                );
            }
            // Faces more than three base legs inside the edge stay whole.
            if corners.iter().all(|&q| radius(q) < 47.0 - 30.0) {
                assert_eq!(r.generation[f], 0, "interior face {f} refined");
            }
        }
        // Share of the disc (a 1 m lattice) under the kept faces.
        let under = |mesh: &Mesh, faces: &[usize]| {
            let tris: Vec<[[f64; 2]; 3]> = faces
                .iter()
                .map(|&f| mesh.faces[f].map(|i| mesh.vertices[i as usize]))
                .collect();
            let cross = |a: [f64; 2], b: [f64; 2], p: [f64; 2]| {
                (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0])
            };
            let (mut n, mut hit) = (0, 0);
            for i in 0..120 {
                for j in 0..120 {
                    let p = [i as f64 - 59.5, j as f64 - 59.5];
                    if disc(p) {
                        n += 1;
                        hit += usize::from(tris.iter().any(|t| {
                            cross(t[0], t[1], p) >= 0.0
                                && cross(t[1], t[2], p) >= 0.0
                                && cross(t[2], t[0], p) >= 0.0
                        }));
                    }
                }
            }
            hit as f64 / n as f64
        };
        let all: Vec<usize> = (0..mm.len()).collect();
        let base: Vec<usize> = (0..m0.len()).filter(|&f| disc(m0.centroids[f])).collect();
        let (refined, by_centroid) = (under(mm, &all), under(&m0, &base));
        // 98.5 % and 95.7 %.
        assert!(refined > 0.98, "{refined}");
        assert!(by_centroid < refined - 0.02, "{by_centroid} vs {refined}");
        assert!(r.generation.iter().any(|&g| g >= 3));
    }

    #[test]
    fn refinement_respects_the_face_limit() {
        let (d, m) = flat(40, 10.0);
        assert!(matches!(
            refine(&m, &d, &vec![6; m.len()], m.len() * 4, |_| true),
            Err(MeshError::TooLarge { .. })
        ));
    }
}
