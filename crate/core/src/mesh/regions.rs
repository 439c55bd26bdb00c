//! Regions: depth bands and their edge-connected components
//! (docs/algorithm.md §3.3), with one aperture per region.
//!
//! Owns: banding (explicit breaks, equal bands, quantiles), connected
//! components, merging of tiny regions, region statistics and apertures.

use crate::config::sensor::SensorConfig;
use crate::config::Banding;
use crate::mesh::{Mesh, NONE};
use serde::Serialize;
use thiserror::Error;

#[derive(Clone, Debug, PartialEq)]
pub struct RegionConfig {
    pub banding: Banding,
    /// Regions with fewer faces are merged into the neighbour they share
    /// the most edges with.
    pub min_region_faces: usize,
    pub draft_m: f64,
    pub tide_m: f64,
}

impl RegionConfig {
    /// `banding` with the usual defaults: regions under 3 faces merge, no
    /// draft or tide.
    pub fn new(banding: Banding) -> Self {
        RegionConfig {
            banding,
            min_region_faces: 3,
            draft_m: 0.0,
            tide_m: 0.0,
        }
    }
}

#[derive(Debug, Error, PartialEq)]
pub enum RegionError {
    #[error("depth breaks {0:?} are not strictly increasing; give them shallow to deep, e.g. --depth-breaks 10,20")]
    UnsortedBreaks(Vec<f64>),
    #[error("depth break {break_m} m lies outside the water depths of the area ({min_m:.2}–{max_m:.2} m); pick breaks inside that range")]
    BreakOutsideRange {
        break_m: f64,
        min_m: f64,
        max_m: f64,
    },
    #[error("band count {0} is invalid; use --bands between 1 and 64")]
    BadBandCount(usize),
}

/// One depth region: an edge-connected set of faces in one band.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Region {
    pub id: u32,
    pub band: u32,
    pub faces: usize,
    pub depth_min_m: f64,
    pub depth_mean_m: f64,
    pub depth_max_m: f64,
    pub aperture_deg: f64,
    /// True when the aperture hit its maximum: the real swath over the
    /// region's mean depth is narrower than the footprint width.
    pub clamped: bool,
    /// Flat-bottom swath at the region's mean depth with its aperture.
    pub swath_mean_m: f64,
    /// Flat-bottom swath at the region's shallowest face mean.
    pub swath_shallow_m: f64,
    /// Leg of the region's mesh faces, metres (mdnuc+ refines shallow
    /// regions below the base mesh side).
    pub face_side_m: f64,
}

/// Faces labelled by region.
#[derive(Clone, Debug)]
pub struct Regions {
    pub face_region: Vec<u32>,
    pub regions: Vec<Region>,
    /// Band edges actually used (ascending, outer edges = data range).
    pub band_edges_m: Vec<f64>,
}

impl Regions {
    pub fn aperture_of_face(&self, f: u32) -> f64 {
        self.regions[self.face_region[f as usize] as usize].aperture_deg
    }
}

/// Labels each face with its region; `aperture_override` (NUC/B&F) gives
/// every region the mean-depth aperture of the whole mesh instead.
pub fn partition(
    mesh: &Mesh,
    sensor: &SensorConfig,
    cfg: &RegionConfig,
) -> Result<Regions, RegionError> {
    let n = mesh.len();
    let (lo, hi) = mesh
        .depth_mean_m
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &d| (a.min(d), b.max(d)));
    let edges = band_edges(&cfg.banding, &mesh.depth_mean_m, lo, hi)?;
    let band_of = |d: f64| -> u32 {
        // Interior edges only: edges[1..len-1].
        let interior = &edges[1..edges.len() - 1];
        interior.partition_point(|&b| b <= d) as u32
    };
    let band: Vec<u32> = mesh.depth_mean_m.iter().map(|&d| band_of(d)).collect();

    // Connected components within a band.
    let (mut label, count) = mesh.components(|f, g| band[f as usize] == band[g as usize]);
    let count = count as u32;

    merge_small(mesh, &mut label, count as usize, cfg.min_region_faces);

    // Renumber in order of first face so ids are deterministic and dense.
    let mut remap = vec![NONE; count as usize];
    let mut next = 0u32;
    for l in label.iter_mut() {
        if remap[*l as usize] == NONE {
            remap[*l as usize] = next;
            next += 1;
        }
        *l = remap[*l as usize];
    }
    let mut regions: Vec<Region> = (0..next)
        .map(|id| Region {
            id,
            band: 0,
            faces: 0,
            depth_min_m: f64::MAX,
            depth_mean_m: 0.0,
            depth_max_m: f64::MIN,
            aperture_deg: 0.0,
            clamped: false,
            swath_mean_m: 0.0,
            swath_shallow_m: 0.0,
            face_side_m: mesh.face_side_m,
        })
        .collect();
    let mut shallowest = vec![f64::MAX; next as usize];
    for f in 0..n {
        let r = &mut regions[label[f] as usize];
        if r.faces == 0 {
            r.band = band[f];
        }
        r.faces += 1;
        r.depth_mean_m += mesh.depth_mean_m[f];
        r.depth_min_m = r.depth_min_m.min(mesh.depth_min_m[f]);
        r.depth_max_m = r.depth_max_m.max(mesh.depth_max_m[f]);
        shallowest[label[f] as usize] = shallowest[label[f] as usize].min(mesh.depth_mean_m[f]);
    }
    for (r, shallow) in regions.iter_mut().zip(shallowest) {
        r.depth_mean_m /= r.faces as f64;
        let range = r.depth_mean_m - cfg.draft_m + cfg.tide_m;
        let ap = sensor.aperture_for_range(range);
        r.aperture_deg = ap.deg;
        r.clamped = ap.clamped_max;
        r.swath_mean_m = crate::config::sensor::swath_width_m(range, ap.deg);
        r.swath_shallow_m =
            crate::config::sensor::swath_width_m(shallow - cfg.draft_m + cfg.tide_m, ap.deg);
    }
    Ok(Regions {
        face_region: label,
        regions,
        band_edges_m: edges,
    })
}

fn band_edges(
    banding: &Banding,
    depths: &[f64],
    lo: f64,
    hi: f64,
) -> Result<Vec<f64>, RegionError> {
    let mut edges = vec![lo];
    match banding {
        Banding::Single => {}
        Banding::Breaks(b) => {
            if b.windows(2).any(|w| !(w[0] < w[1])) || b.iter().any(|x| !x.is_finite()) {
                return Err(RegionError::UnsortedBreaks(b.clone()));
            }
            for &x in b {
                if x <= lo || x >= hi {
                    return Err(RegionError::BreakOutsideRange {
                        break_m: x,
                        min_m: lo,
                        max_m: hi,
                    });
                }
                edges.push(x);
            }
        }
        Banding::Equal(k) => {
            if *k == 0 || *k > 64 {
                return Err(RegionError::BadBandCount(*k));
            }
            for i in 1..*k {
                edges.push(lo + (hi - lo) * i as f64 / *k as f64);
            }
        }
        Banding::Quantile(k) => {
            if *k == 0 || *k > 64 {
                return Err(RegionError::BadBandCount(*k));
            }
            let mut s = depths.to_vec();
            s.sort_by(f64::total_cmp);
            for i in 1..*k {
                let q = s[(s.len() * i / k).min(s.len() - 1)];
                if q > *edges.last().unwrap() && q < hi {
                    edges.push(q);
                }
            }
        }
    }
    edges.push(hi);
    Ok(edges)
}

/// Merges regions smaller than `min_faces` into the neighbour region they
/// share the most mesh edges with (ties: the lower label). Isolated small
/// regions (no neighbour at all) stay: they are separate water bodies.
fn merge_small(mesh: &Mesh, label: &mut [u32], count: usize, min_faces: usize) {
    if min_faces <= 1 {
        return;
    }
    loop {
        let mut size = vec![0usize; count];
        for &l in label.iter() {
            size[l as usize] += 1;
        }
        // Smallest first, so slivers join their big neighbour rather than
        // each other.
        let mut small: Vec<u32> = (0..count as u32)
            .filter(|&l| size[l as usize] > 0 && size[l as usize] < min_faces)
            .collect();
        small.sort_by_key(|&l| (size[l as usize], l));
        let mut changed = false;
        let mut faces_of: Vec<Vec<u32>> = vec![Vec::new(); count];
        for (f, &l) in label.iter().enumerate() {
            if size[l as usize] < min_faces {
                faces_of[l as usize].push(f as u32);
            }
        }
        for l in small {
            let mut shared: Vec<(u32, usize)> = Vec::new();
            for &f in &faces_of[l as usize] {
                if label[f as usize] != l {
                    continue;
                }
                for &g in &mesh.neighbours[f as usize] {
                    if g == NONE {
                        continue;
                    }
                    let m = label[g as usize];
                    if m == l {
                        continue;
                    }
                    match shared.iter_mut().find(|(x, _)| *x == m) {
                        Some(e) => e.1 += 1,
                        None => shared.push((m, 1)),
                    }
                }
            }
            if let Some(&(target, _)) = shared
                .iter()
                .max_by(|a, b| a.1.cmp(&b.1).then(b.0.cmp(&a.0)))
            {
                for &f in &faces_of[l as usize] {
                    if label[f as usize] == l {
                        label[f as usize] = target;
                    }
                }
                changed = true;
                break; // sizes changed: recount
            }
        }
        if !changed {
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::{cfg, full_area, model};

    fn rc(banding: Banding) -> RegionConfig {
        RegionConfig::new(banding)
    }

    #[test]
    fn two_bands_on_a_step() {
        let d = model(100, 100, 1.0, |x, _| if x < 50.0 { 5.0 } else { 20.0 });
        let m = Mesh::build(&d, &full_area(&d), &cfg(10.0, 90.0)).unwrap();
        let r = partition(
            &m,
            &SensorConfig::default(),
            &rc(Banding::Breaks(vec![10.0])),
        )
        .unwrap();
        assert_eq!(r.regions.len(), 2);
        let shallow = r.regions.iter().find(|x| x.depth_mean_m < 10.0).unwrap();
        let deep = r.regions.iter().find(|x| x.depth_mean_m > 10.0).unwrap();
        assert!(shallow.aperture_deg > deep.aperture_deg);
        assert_eq!(shallow.faces + deep.faces, m.len());
    }

    #[test]
    fn breaks_are_validated() {
        let d = model(50, 50, 1.0, |x, _| 5.0 + x as f32 / 5.0);
        let m = Mesh::build(&d, &full_area(&d), &cfg(5.0, 90.0)).unwrap();
        let s = SensorConfig::default();
        assert!(matches!(
            partition(&m, &s, &rc(Banding::Breaks(vec![12.0, 8.0]))),
            Err(RegionError::UnsortedBreaks(_))
        ));
        assert!(matches!(
            partition(&m, &s, &rc(Banding::Breaks(vec![100.0]))),
            Err(RegionError::BreakOutsideRange { .. })
        ));
        assert!(matches!(
            partition(&m, &s, &rc(Banding::Equal(0))),
            Err(RegionError::BadBandCount(0))
        ));
        let eq = partition(&m, &s, &rc(Banding::Equal(4))).unwrap();
        assert_eq!(eq.regions.len(), 4);
        let q = partition(&m, &s, &rc(Banding::Quantile(2))).unwrap();
        assert_eq!(q.regions.len(), 2);
    }

    #[test]
    fn tiny_regions_merge_into_their_neighbour() {
        // A single deep cell spike inside a shallow plain.
        let d = model(100, 100, 1.0, |x, y| {
            if (x - 55.0).abs() < 3.0 && (y - 55.0).abs() < 3.0 {
                30.0
            } else {
                5.0
            }
        });
        let m = Mesh::build(&d, &full_area(&d), &cfg(10.0, 90.0)).unwrap();
        let r = partition(
            &m,
            &SensorConfig::default(),
            &rc(Banding::Breaks(vec![10.0])),
        )
        .unwrap();
        assert_eq!(r.regions.len(), 1, "{:?}", r.regions);
        let keep = partition(
            &m,
            &SensorConfig::default(),
            &RegionConfig {
                min_region_faces: 1,
                ..rc(Banding::Breaks(vec![10.0]))
            },
        )
        .unwrap();
        assert!(keep.regions.len() > 1);
    }
}
