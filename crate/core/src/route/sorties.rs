//! Sorties and fleets (issue 16; docs/algorithm.md §3.12): a finished plan
//! cut into sorties that each leave a launch point, sail consecutive work
//! and come back within the endurance less its reserve, and shared
//! between vessels in parts of balanced duration.
//!
//! One vessel keeps the plan's leg order (it is already a tour; contiguous
//! stretches of it are compact pieces of the area). The work is cut into *pieces*:
//! the stretches between the plan's transits (a line with its run-in and
//! run-out and the turns that join it to the next without a transit);
//! a piece that does not fit one sortie is cut at its leg boundaries, and a
//! single leg that does not is cut into equal parts (a warning names where).
//! Then, for a fixed order of pieces and one launch point:
//!
//! - a sortie `s..=e` costs the routed transit launch → start of `s`, the
//!   pieces and the plan's own transits between them, and the routed transit
//!   end of `e` → launch (both on the router's safe water);
//! - the split into sorties is an exact dynamic programme over the cut
//!   points: fewest sorties first, then least total time ([`split_chunk`]);
//! - a fleet: the pieces are cut into `N` contiguous parts by a bisection
//!   on the longest vessel time (each part's time from a greedy sortie cut,
//!   which is what the programme refines), vessel `v` taking part `v` and
//!   launch point `v` (or the shared one);
//! - a fleet from one launch point: sectors of bearing around it instead,
//!   when they cost at most [`SECTOR_SLACK`] more makespan, each sailing
//!   its pieces in its own order ([`local_order`]: nearest first, then
//!   Or-opt), cut by a bisection on their time as sailed ([`bisect_parts`]).
//!
//! Owns: [`split`], the per-vessel report ([`SortieReport`]).

use crate::config::{ConfigError, PlanConfig, Planner, Setting};
use crate::input::depth::DepthModel;
use crate::route::legs::{self, Leg, LegConfig, SortieTag};
use crate::route::path::{polyline_length, LegKind, Path, Run};
use crate::route::transit::Router;
use serde::Serialize;

/// What to split by.
#[derive(Clone, Debug, PartialEq)]
pub struct SortieConfig {
    pub endurance_min: Option<f64>,
    pub endurance_km: Option<f64>,
    pub reserve_pct: f64,
    pub vessels: usize,
    /// Local coordinates: one shared by every vessel, or one per vessel.
    pub launches: Vec<[f64; 2]>,
    pub transit_speed_ms: f64,
}

impl SortieConfig {
    /// From the plan's settings and its launch points.
    pub fn new(cfg: &PlanConfig, launches: Vec<[f64; 2]>) -> SortieConfig {
        SortieConfig {
            endurance_min: cfg.endurance_min,
            endurance_km: cfg.endurance_km,
            reserve_pct: cfg.reserve_pct,
            vessels: cfg.vessels.max(1) as usize,
            launches,
            transit_speed_ms: cfg.transit_speed_ms.unwrap_or(cfg.speed_ms),
        }
    }

    fn usable(&self) -> f64 {
        1.0 - self.reserve_pct / 100.0
    }

    /// Seconds a sortie may last (endurance less reserve); infinite without
    /// an endurance.
    pub fn budget_s(&self) -> f64 {
        self.endurance_min
            .map_or(f64::INFINITY, |m| m * 60.0 * self.usable())
    }

    /// Metres a sortie may sail.
    pub fn budget_m(&self) -> f64 {
        self.endurance_km
            .map_or(f64::INFINITY, |k| k * 1000.0 * self.usable())
    }

    fn launch(&self, vessel: usize) -> [f64; 2] {
        self.launches[vessel.min(self.launches.len() - 1)]
    }
}

/// One sortie of one vessel.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SortieInfo {
    pub sortie: u32,
    pub duration_s: f64,
    pub length_m: f64,
    /// Time logging (survey and crossline legs).
    pub survey_s: f64,
    /// Time not logging: transits (to and from the launch point and
    /// between lines), run-ins and run-outs.
    pub transit_s: f64,
    pub legs: usize,
    pub survey_legs: usize,
    pub first_leg: u32,
    pub last_leg: u32,
}

/// One vessel's share.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VesselReport {
    pub vessel: u32,
    /// Launch point, projected CRS.
    pub launch: [f64; 2],
    pub sorties: Vec<SortieInfo>,
    pub survey_s: f64,
    pub transit_s: f64,
    pub duration_s: f64,
    pub length_m: f64,
    pub legs: usize,
    pub survey_legs: usize,
}

/// `summary.json` → `sorties`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SortieReport {
    pub endurance_min: Option<f64>,
    pub endurance_km: Option<f64>,
    pub reserve_pct: f64,
    /// What a sortie may use (endurance less reserve); `null` when unbounded.
    pub budget_s: Option<f64>,
    pub budget_m: Option<f64>,
    pub vessels: Vec<VesselReport>,
    pub sorties: usize,
    /// Time of the unsplit plan (its first to last line, with its joins).
    pub unsplit_s: f64,
    /// Every vessel's time summed.
    pub total_s: f64,
    pub survey_s: f64,
    pub transit_s: f64,
    /// `transit_s / total_s`.
    pub transit_share: f64,
    /// The longest vessel time.
    pub makespan_s: f64,
    /// `makespan_s / (total_s / vessels)`: 1 is a perfect balance.
    pub balance: f64,
    /// Legs cut in the middle because one alone is longer than a sortie.
    pub cut_legs: usize,
    /// How the fleet's work was shared.
    pub parts: FleetParts,
}

/// How a fleet's work is shared between its vessels.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FleetParts {
    /// One vessel: nothing shared.
    One,
    /// Sectors around the shared launch point: the vessels' areas do not
    /// overlap.
    Sectors,
    /// Contiguous stretches of the plan's order (a launch point per
    /// vessel, or sectors would have cost more than [`SECTOR_SLACK`]).
    PlanOrder,
}

/// How much longer (a fraction of the makespan) sectors may make the
/// fleet's makespan than contiguous stretches of the plan's order before
/// the plan's order is used instead.
pub const SECTOR_SLACK: f64 = 0.05;

/// Each part's time (`starts` as from [`refine_parts`]).
fn part_times(starts: &[usize], len: usize, time: &dyn Fn(usize, usize, usize) -> f64) -> Vec<f64> {
    (0..starts.len())
        .map(|v| time(v, starts[v], starts.get(v + 1).copied().unwrap_or(len)))
        .collect()
}

/// A stretch of consecutive legs sailed without a return in between.
#[derive(Clone, Debug)]
struct Piece {
    legs: Vec<Leg>,
    /// The plan's transit legs from the previous piece to this one (empty
    /// when it continues it, or for the first).
    gap: Vec<Leg>,
    a: [f64; 2],
    b: [f64; 2],
    t: f64,
    m: f64,
    gap_t: f64,
    gap_m: f64,
}

/// A routed transit's time and length (the length an upper bound of the
/// route finally sailed: [`Router::field_length`]).
#[derive(Clone, Copy, Debug)]
struct Trip {
    t: f64,
    m: f64,
}

/// The plan's time and length without legs: ([s], [m]).
fn sums(legs: &[Leg]) -> (f64, f64) {
    legs.iter()
        .fold((0.0, 0.0), |(t, m), l| (t + l.duration_s, m + l.length_m))
}

fn local(depth: &DepthModel, l: &Leg) -> Vec<[f64; 2]> {
    l.points_proj
        .iter()
        .map(|p| depth.to_local(p[0], p[1]))
        .collect()
}

fn piece(depth: &DepthModel, legs: Vec<Leg>, gap: Vec<Leg>) -> Piece {
    let a = local(depth, &legs[0])[0];
    let last = legs.last().expect("a piece has a leg");
    let b = depth.to_local(
        last.points_proj[last.points_proj.len() - 1][0],
        last.points_proj[last.points_proj.len() - 1][1],
    );
    let (t, m) = sums(&legs);
    let (gap_t, gap_m) = sums(&gap);
    Piece {
        legs,
        gap,
        a,
        b,
        t,
        m,
        gap_t,
        gap_m,
    }
}

/// The plan's work between its first and last non-transit leg, cut at its
/// transits: each piece with the transits that lead to it.
fn pieces(depth: &DepthModel, legs: &[Leg]) -> Vec<Piece> {
    let mut out = Vec::new();
    let mut gap: Vec<Leg> = Vec::new();
    let mut cur: Vec<Leg> = Vec::new();
    for l in legs {
        if l.kind == LegKind::Transit {
            if !cur.is_empty() {
                let g = std::mem::take(&mut gap);
                out.push(piece(depth, std::mem::take(&mut cur), g));
            }
            if !out.is_empty() {
                gap.push(l.clone());
            }
        } else {
            cur.push(l.clone());
        }
    }
    if !cur.is_empty() {
        out.push(piece(depth, cur, gap));
    }
    out
}

/// Routes from each launch point, per piece: out to its start, back from
/// its end.
struct Trips {
    out: Vec<Vec<Trip>>,
    back: Vec<Vec<Trip>>,
}

/// Why a plan cannot be split.
#[derive(Debug, PartialEq)]
pub enum SortieError {
    Config(ConfigError),
}

impl From<ConfigError> for SortieError {
    fn from(e: ConfigError) -> Self {
        SortieError::Config(e)
    }
}

/// Context shared by the steps of a split.
struct Ctx<'a> {
    router: &'a Router<'a>,
    depth: &'a DepthModel,
    cfg: &'a SortieConfig,
    legcfg: &'a LegConfig,
    planner: Planner,
    budget_s: f64,
    budget_m: f64,
    /// Routes already made: (launch index, point bits) → trip out.
    cache: std::cell::RefCell<std::collections::HashMap<(usize, [u64; 2]), Trip>>,
    /// Per launch point, its distance field (one Dijkstra each).
    fields: Vec<crate::route::transit::Field>,
    /// Routed joins between pieces (indices into the fitted pieces) that
    /// are not consecutive in the plan.
    joins: std::cell::RefCell<std::collections::HashMap<(usize, usize), Vec<Leg>>>,
}

impl Ctx<'_> {
    fn fits(&self, t: f64, m: f64) -> bool {
        t <= self.budget_s * (1.0 + 1e-12) && m <= self.budget_m * (1.0 + 1e-12)
    }

    fn unreachable(index: usize) -> SortieError {
        ConfigError::Launch {
            index,
            outside: false,
            unreachable: true,
        }
        .into()
    }

    /// The trip from launch `i` (1-based) to `p`, measured once.
    fn trip(&self, i: usize, p: [f64; 2]) -> Result<Trip, SortieError> {
        let key = (i, [p[0].to_bits(), p[1].to_bits()]);
        if let Some(t) = self.cache.borrow().get(&key) {
            return Ok(*t);
        }
        let m = self
            .router
            .field_length(&self.fields[i - 1], p)
            .ok_or_else(|| Self::unreachable(i))?;
        let t = Trip {
            t: m / self.cfg.transit_speed_ms,
            m,
        };
        self.cache.borrow_mut().insert(key, t);
        Ok(t)
    }

    /// The route from launch `i` (1-based) to `p`, its points.
    fn route(&self, i: usize, p: [f64; 2]) -> Result<Vec<[f64; 2]>, SortieError> {
        self.router
            .field_route(&self.fields[i - 1], p)
            .ok_or_else(|| Self::unreachable(i))
    }

    /// Distinct launch points (1-based index for messages, point).
    fn launches(&self) -> Vec<(usize, [f64; 2])> {
        self.cfg
            .launches
            .iter()
            .enumerate()
            .map(|(i, &p)| (i + 1, p))
            .collect()
    }

    /// Whether `p` fits one sortie from every launch point.
    fn fits_alone(&self, p: &Piece) -> Result<bool, SortieError> {
        for (i, _) in self.launches() {
            let o = self.trip(i, p.a)?;
            let b = self.trip(i, p.b)?;
            if !self.fits(o.t + p.t + b.t, o.m + p.m + b.m) {
                return Ok(false);
            }
        }
        Ok(true)
    }

    /// The endurance error: the longest round trip to a piece end.
    fn too_short(&self, pieces: &[Piece]) -> Result<SortieError, SortieError> {
        let (mut worst_t, mut worst_m) = (0.0f64, 0.0f64);
        // Every leg end of the plan, not only the failing piece's.
        let ends = pieces.iter().flat_map(|p| p.legs.iter()).flat_map(|l| {
            let pts = local(self.depth, l);
            [pts[0], pts[pts.len() - 1]]
        });
        let ends: Vec<[f64; 2]> = ends.collect();
        for (i, _) in self.launches() {
            for &p in &ends {
                let o = self.trip(i, p)?;
                worst_t = worst_t.max(2.0 * o.t);
                worst_m = worst_m.max(2.0 * o.m);
            }
        }
        let u = self.cfg.usable();
        let (setting, value, need) = match self.cfg.endurance_min {
            Some(v) if worst_t > self.budget_s || self.cfg.endurance_km.is_none() => {
                (Setting::Endurance, v, worst_t / 60.0 / u)
            }
            _ => (
                Setting::EnduranceKm,
                self.cfg.endurance_km.unwrap_or(0.0),
                worst_m / 1000.0 / u,
            ),
        };
        Ok(ConfigError::EnduranceTooShort {
            setting,
            value,
            need,
        }
        .into())
    }

    /// A leg cut into `k` equal parts (each rebuilt as legs).
    fn cut_leg(&self, leg: &Leg, k: usize) -> Vec<Vec<Leg>> {
        let pts = local(self.depth, leg);
        let part = polyline_length(&pts) / k as f64;
        legs::split_by_length(&pts, Some(part * (1.0 + 1e-9)))
            .into_iter()
            .map(|points| {
                let run = Run {
                    points,
                    region: leg.region,
                    aperture_deg: leg.aperture_deg,
                    logging: leg.logging,
                    kind: leg.kind,
                };
                let path = Path {
                    runs: vec![run],
                    warnings: Vec::new(),
                };
                let mut v = legs::build(&path, self.planner, self.depth, self.legcfg);
                // The part keeps the whole leg's speed (a run-in's is the
                // line's; build alone would give it the transit speed).
                for l in &mut v {
                    l.speed_ms = leg.speed_ms;
                    l.duration_s = l.length_m / leg.speed_ms;
                }
                v
            })
            .filter(|v| !v.is_empty())
            .collect()
    }

    /// Pieces that fit a sortie each: a piece too long cut at its legs, a
    /// leg too long into equal parts.
    fn fitting(
        &self,
        pieces: Vec<Piece>,
        warnings: &mut Vec<String>,
    ) -> Result<(Vec<Piece>, usize), SortieError> {
        let all = pieces.clone();
        let mut out = Vec::new();
        let mut cut = 0usize;
        for p in pieces {
            if self.fits_alone(&p)? {
                out.push(p);
                continue;
            }
            let mut gap = Some(p.gap.clone());
            for leg in &p.legs {
                let one = piece(
                    self.depth,
                    vec![leg.clone()],
                    gap.take().unwrap_or_default(),
                );
                if self.fits_alone(&one)? {
                    out.push(one);
                    continue;
                }
                let mut done = false;
                for k in 2..=256 {
                    let parts: Vec<Piece> = self
                        .cut_leg(leg, k)
                        .into_iter()
                        .enumerate()
                        .map(|(i, legs)| {
                            piece(
                                self.depth,
                                legs,
                                if i == 0 { one.gap.clone() } else { Vec::new() },
                            )
                        })
                        .collect();
                    let mut all = true;
                    for q in &parts {
                        if !self.fits_alone(q)? {
                            all = false;
                            break;
                        }
                    }
                    if all {
                        let at: Vec<String> = parts[1..]
                            .iter()
                            .map(|q| {
                                let p = self.depth.to_projected(q.a);
                                format!("({:.1}, {:.1})", p[0], p[1])
                            })
                            .collect();
                        warnings.push(format!(
                            "leg {} ({:.0} m) is longer than one sortie: cut into {k} equal parts at {}",
                            leg.leg_id,
                            leg.length_m,
                            at.join(", ")
                        ));
                        cut += 1;
                        out.extend(parts);
                        done = true;
                        break;
                    }
                }
                if !done {
                    return Err(self.too_short(&all)?);
                }
            }
        }
        Ok((out, cut))
    }

    /// The pieces in `order` (indices into `p`, the plan's order). A piece
    /// that no longer follows the one before it in the plan gets a new
    /// join: routed on safe water when `routed`, else the straight line's
    /// length only (for the sector balance, which the routed order then
    /// replaces).
    fn reorder(&self, p: &[Piece], order: &[usize], routed: bool) -> Vec<Piece> {
        let mut out: Vec<Piece> = Vec::with_capacity(order.len());
        for (k, &i) in order.iter().enumerate() {
            let mut q = p[i].clone();
            if k > 0 && order[k - 1] + 1 != i {
                let prev = &p[order[k - 1]];
                if routed {
                    let key = (order[k - 1], i);
                    let cached = self.joins.borrow().get(&key).cloned();
                    q.gap = cached.unwrap_or_else(|| {
                        let ap = prev.legs.last().map_or(0.0, |l| l.aperture_deg);
                        let gap = self.transit(&self.router.route(prev.b, q.a).points, ap);
                        self.joins.borrow_mut().insert(key, gap.clone());
                        gap
                    });
                    (q.gap_t, q.gap_m) = sums(&q.gap);
                } else {
                    q.gap = Vec::new();
                    q.gap_m = (q.a[0] - prev.b[0]).hypot(q.a[1] - prev.b[1]);
                    q.gap_t = q.gap_m / self.cfg.transit_speed_ms;
                }
            }
            out.push(q);
        }
        out
    }

    fn trips(&self, pieces: &[Piece]) -> Result<Trips, SortieError> {
        let mut out = Vec::new();
        let mut back = Vec::new();
        for (i, _) in self.launches() {
            let mut o = Vec::with_capacity(pieces.len());
            let mut b = Vec::with_capacity(pieces.len());
            for p in pieces {
                o.push(self.trip(i, p.a)?);
                b.push(self.trip(i, p.b)?);
            }
            out.push(o);
            back.push(b);
        }
        Ok(Trips { out, back })
    }

    /// Transit legs along a routed trip.
    fn transit(&self, points: &[[f64; 2]], aperture_deg: f64) -> Vec<Leg> {
        let path = Path {
            runs: vec![Run::not_logging(
                points.to_vec(),
                aperture_deg,
                LegKind::Transit,
            )],
            warnings: Vec::new(),
        };
        legs::build(&path, self.planner, self.depth, self.legcfg)
    }
}

/// The pieces ordered by the bearing of their centre (the mean of their
/// legs' points) from the launch point, starting after the widest empty
/// arc, so contiguous runs of the order are sectors around the launch
/// point: a fleet's parts that do not overlap, the transits to each inside
/// its own sector.
fn sector_order(depth: &DepthModel, p: &[Piece], launch: [f64; 2]) -> Vec<usize> {
    let bearing = |q: &Piece| {
        let pts = q.legs.iter().flat_map(|l| &l.points_proj);
        let (sx, sy, n) = pts.fold((0.0, 0.0, 0.0), |(x, y, n), pt| {
            (x + pt[0], y + pt[1], n + 1.0)
        });
        let c = depth.to_local(sx / n, sy / n);
        (c[1] - launch[1]).atan2(c[0] - launch[0])
    };
    let mut idx: Vec<(f64, usize)> = p.iter().enumerate().map(|(i, q)| (bearing(q), i)).collect();
    idx.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let n = idx.len();
    let widest = (0..n)
        .max_by(|&i, &j| {
            let gap = |k: usize| {
                let next = idx[(k + 1) % n].0
                    + if k + 1 == n {
                        std::f64::consts::TAU
                    } else {
                        0.0
                    };
                next - idx[k].0
            };
            gap(i).total_cmp(&gap(j))
        })
        .unwrap_or(n - 1);
    (0..n).map(|k| idx[(widest + 1 + k) % n].1).collect()
}

/// Longest chain of pieces an Or-opt move of [`local_order`] relocates.
const OR_CHAIN: usize = 3;
/// Improvement passes of [`local_order`].
const OR_PASSES: usize = 8;
/// How far along the tour (in pieces, either side) an Or-opt move of
/// [`local_order`] looks for a new place for its chain in a sector of more
/// than [`OR_FULL`] pieces; smaller ones search every place. The
/// nearest-neighbour tour keeps neighbours in space close in the tour, so
/// a window finds most good moves while a pass stays linear in the pieces
/// (the full search is quadratic: 5 minutes for the 10^4-leg benchmark,
/// whose sectors are bisected over; 8 s windowed).
const OR_WINDOW: usize = 48;
/// Sectors up to this many pieces get the full Or-opt search.
const OR_FULL: usize = 400;

/// A sector's own order of its pieces `idx` (indices into `p`): each
/// sailed the way the plan sails it, nearest start first from the launch
/// point, then Or-opt (move a chain of one to three pieces to where it
/// shortens the path; within [`OR_WINDOW`] places in a large sector) until no move gains.
/// Costs are straight distances from a piece's end to the next one's start
/// (the plan's own transit length where the next piece follows it in the
/// plan), the first from the launch point; the routed joins replace them
/// afterwards ([`Ctx::reorder`]). The plan's order of a sector's pieces
/// jumps to the other sectors' pieces between them, so its joins are long;
/// this is the classic nearest-neighbour + Or-opt heuristic for the
/// asymmetric travelling-salesman path (pieces are not reversed: their
/// run-ins, run-outs and turns are built for the plan's direction). The
/// nearest start is found in an R-tree (`rstar`, the index `geo` uses).
fn local_order(p: &[Piece], idx: &[usize], launch: [f64; 2]) -> Vec<usize> {
    use rstar::primitives::GeomWithData;
    use rstar::RTree;
    let d = |a: [f64; 2], b: [f64; 2]| (b[0] - a[0]).hypot(b[1] - a[1]);
    let join = |i: Option<usize>, j: usize| match i {
        None => d(launch, p[j].a),
        Some(i) if i + 1 == j && !p[j].gap.is_empty() => p[j].gap_m,
        Some(i) => d(p[i].b, p[j].a),
    };
    let mut tree = RTree::bulk_load(idx.iter().map(|&j| GeomWithData::new(p[j].a, j)).collect());
    let mut tour: Vec<usize> = Vec::with_capacity(idx.len());
    while tree.size() > 0 {
        let prev = tour.last().copied();
        let from = prev.map_or(launch, |i| p[i].b);
        // Straight distance is a lower bound of every join, so the search
        // stops once the next start is farther than the best join found.
        let mut best: Option<(f64, GeomWithData<[f64; 2], usize>)> = None;
        for (item, d2) in tree.nearest_neighbor_iter_with_distance_2(from) {
            if best.is_some_and(|(c, _)| d2.sqrt() > c) {
                break;
            }
            let c = join(prev, item.data);
            if best.is_none_or(|(b, it)| c < b || (c == b && item.data < it.data)) {
                best = Some((c, *item));
            }
        }
        let (_, item) = best.expect("a piece left");
        tree.remove(&item);
        tour.push(item.data);
    }
    let n = tour.len();
    let window = if n <= OR_FULL { n } else { OR_WINDOW };
    for _ in 0..OR_PASSES {
        let mut gained = false;
        for len in 1..=OR_CHAIN.min(n.saturating_sub(1)) {
            let mut i = 0;
            while i + len <= n {
                let (first, last) = (tour[i], tour[i + len - 1]);
                let prev = i.checked_sub(1).map(|k| tour[k]);
                let next = tour.get(i + len).copied();
                // What taking the chain out saves (its inner joins stay).
                let out =
                    join(prev, first) + next.map_or(0.0, |q| join(Some(last), q) - join(prev, q));
                // Put it between tour[s - 1] and tour[s]; s in i..=i + len
                // is where it is.
                let lo = i.saturating_sub(window);
                let hi = (i + len + window).min(n);
                let mut moved: Option<(f64, usize)> = None;
                for s in (lo..i).chain(i + len + 1..=hi) {
                    let a = s.checked_sub(1).map(|k| tour[k]);
                    let b = tour.get(s).copied();
                    let add = join(a, first) + b.map_or(0.0, |q| join(Some(last), q) - join(a, q));
                    if add < out - 1e-6 && moved.is_none_or(|(g, _)| add < g) {
                        moved = Some((add, s));
                    }
                }
                match moved {
                    Some((_, s)) if s < i => {
                        tour[s..i + len].rotate_right(len);
                        gained = true;
                    }
                    Some((_, s)) => {
                        tour[i..s].rotate_left(len);
                        gained = true;
                    }
                    None => i += 1,
                }
            }
        }
        if !gained {
            break;
        }
    }
    tour
}

/// The pieces `lo..hi` cut into sorties from launch `li`: fewest sorties,
/// then least total time (exact for this order). Returns the sorties as
/// inclusive index ranges.
fn split_chunk(
    ctx: &Ctx,
    p: &[Piece],
    tr: &Trips,
    li: usize,
    lo: usize,
    hi: usize,
) -> Vec<(usize, usize)> {
    if lo >= hi {
        return Vec::new();
    }
    let n = hi - lo;
    // best[j]: covering lo..lo+j — (sorties, time, previous j).
    let mut best: Vec<(usize, f64, usize)> = vec![(usize::MAX, f64::INFINITY, 0); n + 1];
    best[0] = (0, 0.0, 0);
    for s in 0..n {
        if best[s].0 == usize::MAX {
            continue;
        }
        let (mut t, mut m) = (tr.out[li][lo + s].t, tr.out[li][lo + s].m);
        for e in s..n {
            let q = &p[lo + e];
            if e > s {
                t += q.gap_t;
                m += q.gap_m;
            }
            t += q.t;
            m += q.m;
            if !ctx.fits(t, m) {
                break;
            }
            let (bt, bm) = (tr.back[li][lo + e].t, tr.back[li][lo + e].m);
            if !ctx.fits(t + bt, m + bm) {
                continue;
            }
            let cand = (best[s].0 + 1, best[s].1 + t + bt, s);
            let cur = best[e + 1];
            if cand.0 < cur.0 || (cand.0 == cur.0 && cand.1 < cur.1) {
                best[e + 1] = cand;
            }
        }
    }
    let mut out = Vec::new();
    let mut j = n;
    while j > 0 {
        let s = best[j].2;
        out.push((lo + s, lo + j - 1));
        j = s;
    }
    out.reverse();
    out
}

/// A greedy sortie cut's running state for one vessel.
#[derive(Clone, Copy)]
struct Greedy {
    /// Closed sorties' time.
    closed: f64,
    /// The current sortie from the launch to the end of its last piece.
    t: f64,
    m: f64,
}

impl Greedy {
    fn start(tr: &Trips, li: usize, p: &[Piece], i: usize, closed: f64) -> Greedy {
        Greedy {
            closed,
            t: tr.out[li][i].t + p[i].t,
            m: tr.out[li][i].m + p[i].m,
        }
    }

    /// With piece `i` (the next) added.
    fn add(self, ctx: &Ctx, tr: &Trips, li: usize, p: &[Piece], i: usize) -> Greedy {
        let (t, m) = (self.t + p[i].gap_t + p[i].t, self.m + p[i].gap_m + p[i].m);
        let (bt, bm) = (tr.back[li][i].t, tr.back[li][i].m);
        if ctx.fits(t + bt, m + bm) {
            Greedy { t, m, ..self }
        } else {
            let closed = self.closed + self.t + tr.back[li][i - 1].t;
            Greedy::start(tr, li, p, i, closed)
        }
    }

    /// The vessel's time with the current sortie closed after piece `i`.
    fn time(&self, tr: &Trips, li: usize, i: usize) -> f64 {
        self.closed + self.t + tr.back[li][i].t
    }
}

/// Contiguous parts for the vessels (start index of each) such that every
/// vessel's greedy time is at most `cap`, or `None`.
fn parts_within(ctx: &Ctx, p: &[Piece], tr: &Trips, cap: f64) -> Option<Vec<usize>> {
    let li = |v: usize| v.min(tr.out.len() - 1);
    let mut starts = vec![0usize];
    let mut g = Greedy::start(tr, li(0), p, 0, 0.0);
    if g.time(tr, li(0), 0) > cap {
        return None;
    }
    for i in 1..p.len() {
        let v = starts.len() - 1;
        let next = g.add(ctx, tr, li(v), p, i);
        if next.time(tr, li(v), i) <= cap {
            g = next;
            continue;
        }
        if starts.len() == ctx.cfg.vessels {
            return None;
        }
        starts.push(i);
        g = Greedy::start(tr, li(v + 1), p, i, 0.0);
        if g.time(tr, li(v + 1), i) > cap {
            return None;
        }
    }
    Some(starts)
}

/// Balanced contiguous parts: bisection on the longest vessel time.
fn balanced_parts(ctx: &Ctx, p: &[Piece], tr: &Trips) -> Vec<usize> {
    if ctx.cfg.vessels <= 1 || p.len() <= 1 {
        return vec![0];
    }
    let mut g = Greedy::start(tr, 0, p, 0, 0.0);
    for i in 1..p.len() {
        g = g.add(ctx, tr, 0, p, i);
    }
    let hi = g.time(tr, 0, p.len() - 1);
    // One launch for all: one vessel's whole time is feasible; with a
    // launch per vessel, grow until it is.
    least_cap(hi, |cap| parts_within(ctx, p, tr, cap))
}

/// The parts for the least cap on the longest vessel time that `within`
/// accepts (to 0.1 %), by bisection: from `hi`, doubled until it fits;
/// one part when none does.
fn least_cap(mut hi: f64, within: impl Fn(f64) -> Option<Vec<usize>>) -> Vec<usize> {
    let mut best = within(hi);
    while best.is_none() && hi.is_finite() {
        hi *= 2.0;
        best = within(hi);
    }
    let mut lo = 0.0;
    for _ in 0..60 {
        if hi - lo < 1e-3 * hi.max(1.0) {
            break;
        }
        let mid = 0.5 * (lo + hi);
        match within(mid) {
            Some(s) => {
                hi = mid;
                best = Some(s);
            }
            None => lo = mid,
        }
    }
    best.unwrap_or_else(|| vec![0])
}

/// Contiguous parts of an order of `len` items for `n` vessels with the
/// least longest time, by bisection on that time: for a cap, each vessel
/// in turn takes the longest run that fits it (found by bisection, so
/// `time(v, lo, hi)` is taken as growing with `hi`); `whole` = one
/// vessel's time for everything, a cap that always fits. Each part has at
/// least one item: fewer than `n` parts when `len < n`.
fn bisect_parts(
    len: usize,
    n: usize,
    whole: f64,
    time: &dyn Fn(usize, usize, usize) -> f64,
) -> Vec<usize> {
    let within = |cap: f64| -> Option<Vec<usize>> {
        let mut starts = vec![0];
        let mut lo = 0;
        while starts.len() < n && lo + 1 < len {
            let v = starts.len() - 1;
            // Leave at least one item to each vessel after this one.
            let max_hi = len.saturating_sub(n - 1 - v).clamp(lo + 1, len - 1);
            if time(v, lo, lo + 1) > cap {
                return None;
            }
            let (mut ok, mut bad) = (lo + 1, max_hi + 1);
            while bad - ok > 1 {
                let mid = (ok + bad) / 2;
                if time(v, lo, mid) <= cap {
                    ok = mid;
                } else {
                    bad = mid;
                }
            }
            lo = ok;
            starts.push(lo);
        }
        (time(starts.len() - 1, lo, len) <= cap).then_some(starts)
    };
    if n <= 1 || len <= 1 {
        return vec![0];
    }
    least_cap(whole, within)
}

/// Time of the sortie `s..=e` from launch `li`.
fn sortie_time(p: &[Piece], tr: &Trips, li: usize, s: usize, e: usize) -> f64 {
    let inner: f64 = (s..=e)
        .map(|i| p[i].t + if i > s { p[i].gap_t } else { 0.0 })
        .sum();
    tr.out[li][s].t + inner + tr.back[li][e].t
}

/// A vessel's time for the pieces `lo..hi` cut into sorties
/// ([`split_chunk`]).
fn chunk_time(ctx: &Ctx, p: &[Piece], tr: &Trips, li: usize, lo: usize, hi: usize) -> f64 {
    split_chunk(ctx, p, tr, li, lo, hi)
        .into_iter()
        .map(|(s, e)| sortie_time(p, tr, li, s, e))
        .sum()
}

/// The bisection's parts improved on the final sortie split: the longest
/// vessel gives a piece at either end to its neighbour while that lowers
/// the makespan. `time(v, lo, hi)` is vessel `v`'s time for the items
/// `lo..hi` of the order the parts cut.
fn refine_parts(
    len: usize,
    mut starts: Vec<usize>,
    time: &dyn Fn(usize, usize, usize) -> f64,
) -> Vec<usize> {
    let n = starts.len();
    if n <= 1 {
        return starts;
    }
    let bounds = |st: &[usize], v: usize| (st[v], st.get(v + 1).copied().unwrap_or(len));
    let memo = std::cell::RefCell::new(std::collections::HashMap::new());
    let times = |st: &[usize]| -> Vec<f64> {
        (0..n)
            .map(|v| {
                let (lo, hi) = bounds(st, v);
                *memo
                    .borrow_mut()
                    .entry((v, lo, hi))
                    .or_insert_with(|| time(v, lo, hi))
            })
            .collect()
    };
    let max = |t: &[f64]| t.iter().copied().fold(0.0, f64::max);
    let mut t = times(&starts);
    for _ in 0..200 {
        let worst = (0..n).max_by(|&a, &b| t[a].total_cmp(&t[b])).unwrap_or(0);
        let (lo, hi) = bounds(&starts, worst);
        let mut tried = Vec::new();
        // Its first piece to the vessel before, its last to the one after.
        if worst > 0 && hi - lo > 1 {
            let mut st = starts.clone();
            st[worst] += 1;
            tried.push(st);
        }
        if worst + 1 < n && hi - lo > 1 {
            let mut st = starts.clone();
            st[worst + 1] -= 1;
            tried.push(st);
        }
        let best = tried
            .into_iter()
            .map(|st| {
                let tt = times(&st);
                (st, tt)
            })
            .min_by(|a, b| max(&a.1).total_cmp(&max(&b.1)));
        match best {
            Some((st, tt)) if max(&tt) < max(&t) - 1e-9 => {
                starts = st;
                t = tt;
            }
            _ => break,
        }
    }
    starts
}

/// The split plan: legs tagged with vessel and sortie, numbered 1..n (by
/// vessel, then sortie), and the report; warnings for cut legs.
pub struct Split {
    pub legs: Vec<Leg>,
    pub report: SortieReport,
    pub warnings: Vec<String>,
}

/// Splits a plan's legs into sorties and between vessels
/// (docs/algorithm.md §3.12). The transits to and from the launch points
/// are routed on `router`'s safe water; the caller checks the result with
/// [`legs::check_safety`].
pub fn split(
    plan_legs: &[Leg],
    cfg: &SortieConfig,
    router: &Router,
    depth: &DepthModel,
    legcfg: &LegConfig,
    planner: Planner,
) -> Result<Split, SortieError> {
    let mut fields = Vec::new();
    for (i, &l) in cfg.launches.iter().enumerate() {
        fields.push(router.field(l).ok_or_else(|| Ctx::unreachable(i + 1))?);
    }
    let ctx = Ctx {
        fields,
        router,
        depth,
        cfg,
        legcfg,
        planner,
        budget_s: cfg.budget_s(),
        budget_m: cfg.budget_m(),
        cache: Default::default(),
        joins: Default::default(),
    };
    let mut warnings = Vec::new();
    let raw = pieces(depth, plan_legs);
    let unsplit_s = raw
        .iter()
        .enumerate()
        .map(|(i, p)| p.t + if i > 0 { p.gap_t } else { 0.0 })
        .sum::<f64>();
    let (p, cut_legs) = ctx.fitting(raw, &mut warnings)?;
    let shared = cfg.launches.windows(2).all(|w| w[0] == w[1]);
    let makespan = |times: Vec<f64>| times.into_iter().fold(0.0, f64::max);
    // The plan's order cut into contiguous parts.
    let tr = ctx.trips(&p)?;
    let li = |v: usize| v.min(tr.out.len().saturating_sub(1));
    let contiguous = |v: usize, lo: usize, hi: usize| chunk_time(&ctx, &p, &tr, li(v), lo, hi);
    let starts = if p.is_empty() {
        Vec::new()
    } else {
        refine_parts(p.len(), balanced_parts(&ctx, &p, &tr), &contiguous)
    };
    let tour_makespan = makespan(part_times(&starts, p.len(), &contiguous));
    let mut sectors = None;
    if cfg.vessels > 1 && shared && p.len() > 1 {
        // A fleet from one launch point: each vessel a sector around it
        // (contiguous bearings, balanced time), its pieces in the plan's
        // order, joined by routed transits where the plan's are not theirs.
        let launch = cfg.launch(0);
        let order = sector_order(depth, &p, launch);
        let own = |lo: usize, hi: usize| local_order(&p, &order[lo..hi], launch);
        // The sectors' times as sailed (their own order, routed joins)
        // decide the boundaries.
        let memo = std::cell::RefCell::new(std::collections::HashMap::new());
        let sailed = |_v: usize, lo: usize, hi: usize| {
            if let Some(&t) = memo.borrow().get(&(lo, hi)) {
                return t;
            }
            let q = ctx.reorder(&p, &own(lo, hi), true);
            let t = match ctx.trips(&q) {
                Ok(tr) => chunk_time(&ctx, &q, &tr, 0, 0, q.len()),
                Err(_) => f64::INFINITY,
            };
            memo.borrow_mut().insert((lo, hi), t);
            t
        };
        let whole = sailed(0, 0, order.len());
        let first = bisect_parts(order.len(), cfg.vessels, whole, &sailed);
        let sst = refine_parts(order.len(), first, &sailed);
        let sector_makespan = makespan(part_times(&sst, order.len(), &sailed));
        // Sectors keep the vessels apart; they are taken unless they cost
        // more than SECTOR_SLACK of the makespan of the plan's order.
        if sector_makespan <= (1.0 + SECTOR_SLACK) * tour_makespan {
            let mut all = Vec::with_capacity(order.len());
            for (v, &lo) in sst.iter().enumerate() {
                all.extend(own(lo, sst.get(v + 1).copied().unwrap_or(order.len())));
            }
            sectors = Some((all, sst));
        }
    }
    let parts = match (&sectors, cfg.vessels > 1) {
        (Some(_), _) => FleetParts::Sectors,
        (None, true) => FleetParts::PlanOrder,
        (None, false) => FleetParts::One,
    };
    let (p, tr, starts) = match sectors {
        Some((all, sst)) => {
            let q = ctx.reorder(&p, &all, true);
            let qtr = ctx.trips(&q)?;
            (q, qtr, sst)
        }
        None => (p, tr, starts),
    };
    let mut legs_out: Vec<Leg> = Vec::new();
    let mut vessels = Vec::new();
    for v in 0..cfg.vessels {
        let li = v.min(tr.out.len().saturating_sub(1));
        let (lo, hi) = match starts.get(v) {
            Some(&lo) => (lo, starts.get(v + 1).copied().unwrap_or(p.len())),
            None => (p.len(), p.len()),
        };
        let ranges = split_chunk(&ctx, &p, &tr, li, lo, hi);
        let mut sorties = Vec::new();
        for (k, &(s, e)) in ranges.iter().enumerate() {
            let tag = SortieTag {
                vessel: v as u32 + 1,
                sortie: k as u32 + 1,
            };
            let mut sl: Vec<Leg> = Vec::new();
            sl.extend(ctx.transit(&ctx.route(li + 1, p[s].a)?, p[s].legs[0].aperture_deg));
            for (i, q) in p.iter().enumerate().take(e + 1).skip(s) {
                if i > s {
                    sl.extend(q.gap.iter().cloned());
                }
                sl.extend(q.legs.iter().cloned());
            }
            let ap = p[e].legs.last().map_or(0.0, |l| l.aperture_deg);
            let mut back = ctx.route(li + 1, p[e].b)?;
            back.reverse();
            sl.extend(ctx.transit(&back, ap));
            let first = legs_out.len() as u32 + 1;
            for l in &mut sl {
                l.sortie = Some(tag);
            }
            let (t, m) = sums(&sl);
            let survey_s: f64 = sl.iter().filter(|l| l.logging).map(|l| l.duration_s).sum();
            sorties.push(SortieInfo {
                sortie: tag.sortie,
                duration_s: t,
                length_m: m,
                survey_s,
                transit_s: t - survey_s,
                legs: sl.len(),
                survey_legs: sl.iter().filter(|l| l.logging).count(),
                first_leg: first,
                last_leg: first + sl.len() as u32 - 1,
            });
            legs_out.extend(sl);
        }
        let sum = |f: fn(&SortieInfo) -> f64| sorties.iter().map(f).sum::<f64>();
        vessels.push(VesselReport {
            vessel: v as u32 + 1,
            launch: depth.to_projected(cfg.launch(v)),
            survey_s: sum(|s| s.survey_s),
            transit_s: sum(|s| s.transit_s),
            duration_s: sum(|s| s.duration_s),
            length_m: sum(|s| s.length_m),
            legs: sorties.iter().map(|s| s.legs).sum(),
            survey_legs: sorties.iter().map(|s| s.survey_legs).sum(),
            sorties,
        });
    }
    for (i, l) in legs_out.iter_mut().enumerate() {
        l.leg_id = i as u32 + 1;
    }
    let total_s: f64 = vessels.iter().map(|v| v.duration_s).sum();
    let survey_s: f64 = vessels.iter().map(|v| v.survey_s).sum();
    let makespan_s = vessels.iter().map(|v| v.duration_s).fold(0.0, f64::max);
    let per = total_s / cfg.vessels as f64;
    let report = SortieReport {
        endurance_min: cfg.endurance_min,
        endurance_km: cfg.endurance_km,
        reserve_pct: cfg.reserve_pct,
        budget_s: cfg.budget_s().is_finite().then(|| cfg.budget_s()),
        budget_m: cfg.budget_m().is_finite().then(|| cfg.budget_m()),
        sorties: vessels.iter().map(|v| v.sorties.len()).sum(),
        unsplit_s,
        total_s,
        survey_s,
        transit_s: total_s - survey_s,
        transit_share: if total_s > 0.0 {
            (total_s - survey_s) / total_s
        } else {
            0.0
        },
        makespan_s,
        balance: if per > 0.0 { makespan_s / per } else { 1.0 },
        cut_legs,
        parts,
        vessels,
    };
    Ok(Split {
        legs: legs_out,
        report,
        warnings,
    })
}

#[cfg(test)]
mod tests;
