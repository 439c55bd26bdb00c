//! Mask: polygon rasterisation onto a regular north-up grid by scanlines.
//!
//! Owns: [`GridSpec`] (the geometry of an evaluation grid in local metres)
//! and turning polygons into runs of inside cells ("spans"), for the ROI
//! mask and for the swath footprints of the coverage evaluation; and the
//! connected components of a cell mask ([`components`], for gaps).
//!
//! Method: classic scanline fill with an active edge table. Every ring edge
//! (exteriors and holes alike) is crossed with the horizontal line through
//! the cell centres of each row it spans; the sorted crossings, taken in
//! pairs, bound the runs of centres that lie inside under the even-odd rule
//! (so holes are excluded). An edge takes part in a row when exactly one of
//! its end points lies on or below the row's `y` (half-open in `y`), so a
//! vertex lying exactly on a scanline is counted once and horizontal edges
//! never. Cost: O(edges · rows spanned + cells in spans), memory O(edges).

use geo::{LineString, MultiPolygon};
use std::ops::Range;

/// A regular north-up grid in *local* metric coordinates (see
/// [`crate::input::depth::DepthModel::to_local`]).
///
/// Cell `(col, row)` has its centre at `(x0 + col·cell_m, y0 − row·cell_m)`:
/// row 0 is the north row and rows go south.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct GridSpec {
    /// Local x of the centre of column 0, metres.
    pub x0: f64,
    /// Local y of the centre of row 0 (the north row), metres.
    pub y0: f64,
    /// Cell side, metres (positive).
    pub cell_m: f64,
    pub width: usize,
    pub height: usize,
}

impl GridSpec {
    /// Number of cells, `None` when `width · height` overflows `usize`.
    pub fn cells(&self) -> Option<usize> {
        self.width.checked_mul(self.height)
    }

    /// Local x of the centre of column `col`.
    #[inline]
    pub fn col_x(&self, col: usize) -> f64 {
        self.x0 + col as f64 * self.cell_m
    }

    /// Local y of the centre of row `row`.
    #[inline]
    pub fn row_y(&self, row: usize) -> f64 {
        self.y0 - row as f64 * self.cell_m
    }

    /// Local coordinates of the centre of cell `(col, row)`.
    #[inline]
    pub fn centre(&self, col: usize, row: usize) -> [f64; 2] {
        [self.col_x(col), self.row_y(row)]
    }

    /// The cell whose square contains the local point, `None` outside.
    #[inline]
    pub fn cell_of(&self, x: f64, y: f64) -> Option<(usize, usize)> {
        let c = ((x - self.x0) / self.cell_m + 0.5).floor();
        let r = ((self.y0 - y) / self.cell_m + 0.5).floor();
        if c >= 0.0 && r >= 0.0 && c < self.width as f64 && r < self.height as f64 {
            Some((c as usize, r as usize))
        } else {
            None
        }
    }

    /// Columns whose centres lie in `[xl, xr)`, clamped to the grid.
    #[inline]
    fn col_range(&self, xl: f64, xr: f64) -> (usize, usize) {
        let w = self.width as f64;
        let a = ((xl - self.x0) / self.cell_m).ceil().clamp(0.0, w);
        let b = ((xr - self.x0) / self.cell_m).ceil().clamp(0.0, w);
        (a as usize, b as usize)
    }

    /// Rows whose centres may lie in `[ymin, ymax]`, clamped to `rows`
    /// (widened by one each side; callers test the exact predicate).
    #[inline]
    fn row_range(&self, ymin: f64, ymax: f64, rows: &Range<usize>) -> Range<usize> {
        let lo = ((self.y0 - ymax) / self.cell_m).floor() - 1.0;
        let hi = ((self.y0 - ymin) / self.cell_m).floor() + 2.0;
        let lo = lo.clamp(rows.start as f64, rows.end as f64) as usize;
        let hi = hi.clamp(rows.start as f64, rows.end as f64) as usize;
        lo..hi.max(lo)
    }
}

#[derive(Clone, Copy, Debug)]
struct Edge {
    xa: f64,
    ya: f64,
    xb: f64,
    yb: f64,
    rows: (usize, usize),
}

impl Edge {
    /// The x where the edge crosses the horizontal line `y`, when it takes
    /// part in that scanline (half-open rule, see the module header).
    #[inline]
    fn crossing(&self, y: f64) -> Option<f64> {
        ((self.ya <= y) != (self.yb <= y))
            .then(|| self.xa + (y - self.ya) * (self.xb - self.xa) / (self.yb - self.ya))
    }
}

fn push_ring(
    ring: &LineString<f64>,
    grid: &GridSpec,
    all_rows: &Range<usize>,
    out: &mut Vec<Edge>,
) {
    let pts = &ring.0;
    let n = pts.len();
    if n < 2 {
        return;
    }
    // Rings from `Polygon::new` are closed; close an open one all the same.
    let closing = pts[0] != pts[n - 1];
    let m = if closing { n } else { n - 1 };
    for i in 0..m {
        let (a, b) = (pts[i], pts[(i + 1) % n]);
        if !(a.x.is_finite() && a.y.is_finite() && b.x.is_finite() && b.y.is_finite()) || a.y == b.y
        {
            continue;
        }
        let r = grid.row_range(a.y.min(b.y), a.y.max(b.y), all_rows);
        if r.is_empty() {
            continue;
        }
        out.push(Edge {
            xa: a.x,
            ya: a.y,
            xb: b.x,
            yb: b.y,
            rows: (r.start, r.end),
        });
    }
}

/// Calls `f(row, col_start, col_end_excl)` for every maximal run of cells of
/// `grid` whose centres lie inside `area`, row by row from north to south and
/// west to east within a row. Even-odd rule: holes are excluded, and parts
/// of a multipolygon are assumed not to overlap (an overlap would cancel).
/// A centre exactly on the boundary may fall either way; non-finite vertices
/// are ignored.
///
/// ```
/// use geo::{polygon, MultiPolygon};
/// use swathplan_core::geom::mask::{for_each_span, GridSpec};
/// let sq = polygon![(x: 0.0, y: 0.0), (x: 4.0, y: 0.0), (x: 4.0, y: 4.0), (x: 0.0, y: 4.0)];
/// let grid = GridSpec { x0: 0.5, y0: 3.5, cell_m: 1.0, width: 8, height: 8 };
/// let mut cells = 0;
/// for_each_span(&MultiPolygon(vec![sq]), &grid, |_row, a, b| cells += b - a);
/// assert_eq!(cells, 16);
/// ```
pub fn for_each_span(
    area: &MultiPolygon<f64>,
    grid: &GridSpec,
    mut f: impl FnMut(usize, usize, usize),
) {
    if grid.width == 0 || grid.height == 0 || !(grid.cell_m > 0.0) {
        return;
    }
    let all_rows = 0..grid.height;
    let mut edges = Vec::new();
    for poly in &area.0 {
        push_ring(poly.exterior(), grid, &all_rows, &mut edges);
        for hole in poly.interiors() {
            push_ring(hole, grid, &all_rows, &mut edges);
        }
    }
    if edges.is_empty() {
        return;
    }
    edges.sort_unstable_by_key(|e| e.rows.0);
    let last_row = edges.iter().map(|e| e.rows.1).max().unwrap_or(0);
    let mut next = 0;
    let mut active: Vec<Edge> = Vec::new();
    let mut xs: Vec<f64> = Vec::new();
    for row in edges[0].rows.0..last_row {
        while next < edges.len() && edges[next].rows.0 <= row {
            active.push(edges[next]);
            next += 1;
        }
        active.retain(|e| e.rows.1 > row);
        let y = grid.row_y(row);
        xs.clear();
        xs.extend(active.iter().filter_map(|e| e.crossing(y)));
        emit_row(grid, row, &mut xs, &mut f);
    }
}

#[inline]
fn emit_row(grid: &GridSpec, row: usize, xs: &mut [f64], f: &mut impl FnMut(usize, usize, usize)) {
    if xs.len() < 2 {
        return;
    }
    if xs.len() == 2 {
        if xs[0] > xs[1] {
            xs.swap(0, 1);
        }
    } else {
        xs.sort_unstable_by(f64::total_cmp);
    }
    for pair in xs.chunks_exact(2) {
        let (a, b) = grid.col_range(pair[0], pair[1]);
        if a < b {
            f(row, a, b);
        }
    }
}

/// Spans of one small polygon (a ring of `pts`, implicitly closed), limited
/// to `rows`. Even-odd, so a self-intersecting (folded) quad gives its two
/// lobes. Used for swath footprints, where building a `MultiPolygon` per
/// quad would cost more than the fill itself.
#[inline]
pub(crate) fn for_each_span_ring(
    pts: &[[f64; 2]],
    grid: &GridSpec,
    rows: Range<usize>,
    mut f: impl FnMut(usize, usize, usize),
) {
    let n = pts.len();
    let (mut ymin, mut ymax) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in pts {
        ymin = ymin.min(p[1]);
        ymax = ymax.max(p[1]);
    }
    if !(ymin.is_finite() && ymax.is_finite()) {
        return;
    }
    // At most one crossing per edge; swath rings have at most 16.
    let mut small = [0.0f64; 32];
    let mut large = Vec::new();
    let xs: &mut [f64] = if n <= small.len() {
        &mut small[..n]
    } else {
        large.resize(n, 0.0);
        &mut large
    };
    for row in grid.row_range(ymin, ymax, &rows) {
        let y = grid.row_y(row);
        let mut k = 0;
        for i in 0..n {
            let (a, b) = (pts[i], pts[(i + 1) % n]);
            if (a[1] <= y) != (b[1] <= y) {
                xs[k] = a[0] + (y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
                k += 1;
            }
        }
        // Insertion sort: at most n crossings.
        for i in 1..k {
            let mut j = i;
            while j > 0 && xs[j - 1] > xs[j] {
                xs.swap(j - 1, j);
                j -= 1;
            }
        }
        for pair in xs[..k].chunks_exact(2) {
            let (a, b) = grid.col_range(pair[0], pair[1]);
            if a < b {
                f(row, a, b);
            }
        }
    }
}

/// Crossings per row kept by [`for_each_span_ring_by_edge`] before it
/// falls back to [`for_each_span_ring`].
const BY_EDGE_CROSSINGS: usize = 4;

/// Scratch rows of [`for_each_span_ring_by_edge`], reused between calls.
#[derive(Default)]
pub(crate) struct RowCrossings {
    xs: Vec<[f64; BY_EDGE_CROSSINGS]>,
    n: Vec<u8>,
}

/// [`for_each_span_ring`] edge by edge: each edge that is not horizontal
/// visits only the rows it spans, and the crossings are collected per row.
/// Much less work per row for tall, thin rings with many short edges
/// (swath strips across east–west lines). A ring with more than four
/// crossings on a row (a folded strip) is filled by
/// [`for_each_span_ring`]. The crossings are computed as there and come in
/// the same order, so the spans are exactly the same.
pub(crate) fn for_each_span_ring_by_edge(
    pts: &[[f64; 2]],
    grid: &GridSpec,
    rows: Range<usize>,
    scratch: &mut RowCrossings,
    mut f: impl FnMut(usize, usize, usize),
) {
    let (mut ymin, mut ymax) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in pts {
        ymin = ymin.min(p[1]);
        ymax = ymax.max(p[1]);
    }
    if !(ymin.is_finite() && ymax.is_finite()) {
        return;
    }
    let span = grid.row_range(ymin, ymax, &rows);
    if span.is_empty() {
        return;
    }
    let RowCrossings { xs, n } = scratch;
    n.clear();
    n.resize(span.len(), 0);
    if xs.len() < span.len() {
        xs.resize(span.len(), [0.0; BY_EDGE_CROSSINGS]);
    }
    let n_pts = pts.len();
    for i in 0..n_pts {
        let (a, b) = (pts[i], pts[(i + 1) % n_pts]);
        if a[1] == b[1] {
            continue;
        }
        for row in grid.row_range(a[1].min(b[1]), a[1].max(b[1]), &span) {
            let y = grid.row_y(row);
            if (a[1] <= y) != (b[1] <= y) {
                let j = row - span.start;
                let c = n[j] as usize;
                if c == BY_EDGE_CROSSINGS {
                    return for_each_span_ring(pts, grid, rows, f);
                }
                xs[j][c] = a[0] + (y - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
                n[j] += 1;
            }
        }
    }
    for (j, &c) in n.iter().enumerate() {
        let xs = &mut xs[j][..c as usize];
        for i in 1..xs.len() {
            let mut j = i;
            while j > 0 && xs[j - 1] > xs[j] {
                xs.swap(j - 1, j);
                j -= 1;
            }
        }
        for pair in xs.chunks_exact(2) {
            let (a, b) = grid.col_range(pair[0], pair[1]);
            if a < b {
                f(span.start + j, a, b);
            }
        }
    }
}

/// Connected components (4-neighbour) of the cells of a `width × height`
/// row-major grid for which `is_set(index)` holds, found by union–find over
/// row runs, so memory grows with the number of runs, not of cells (a
/// 0.1 m coverage grid has tens of millions of cells).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Components {
    /// Runs `(row, first col, end col, component)`, row by row.
    pub runs: Vec<(usize, usize, usize, u32)>,
    /// Cells per component.
    pub sizes: Vec<u64>,
}

pub fn components(width: usize, height: usize, is_set: impl Fn(usize) -> bool) -> Components {
    fn find(parent: &mut [u32], mut x: u32) -> u32 {
        while parent[x as usize] != x {
            let p = parent[parent[x as usize] as usize];
            parent[x as usize] = p;
            x = p;
        }
        x
    }
    let mut runs: Vec<(usize, usize, usize, u32)> = Vec::new();
    let mut parent: Vec<u32> = Vec::new();
    let mut prev = 0..0; // runs of the previous row
    for row in 0..height {
        let start = runs.len();
        let base = row * width;
        let mut c = 0;
        while c < width {
            if !is_set(base + c) {
                c += 1;
                continue;
            }
            let a = c;
            while c < width && is_set(base + c) {
                c += 1;
            }
            let id = parent.len() as u32;
            parent.push(id);
            runs.push((row, a, c, id));
        }
        // Union with the overlapping runs of the row above (two pointers).
        let (mut i, mut j) = (prev.start, start);
        while i < prev.end && j < runs.len() {
            let (_, a0, b0, l0) = runs[i];
            let (_, a1, b1, l1) = runs[j];
            if a0 < b1 && a1 < b0 {
                let (r0, r1) = (find(&mut parent, l0), find(&mut parent, l1));
                if r0 != r1 {
                    parent[r0.max(r1) as usize] = r0.min(r1);
                }
            }
            if b0 <= b1 {
                i += 1;
            } else {
                j += 1;
            }
        }
        prev = start..runs.len();
    }
    // Relabel roots densely and count cells.
    let mut dense = vec![u32::MAX; parent.len()];
    let mut sizes = Vec::new();
    for run in runs.iter_mut() {
        let r = find(&mut parent, run.3) as usize;
        if dense[r] == u32::MAX {
            dense[r] = sizes.len() as u32;
            sizes.push(0);
        }
        run.3 = dense[r];
        sizes[dense[r] as usize] += (run.2 - run.1) as u64;
    }
    Components { runs, sizes }
}

#[cfg(test)]
mod tests {
    use super::*;
    use geo::{Contains, Coord, Point, Polygon};

    struct SplitMix64(u64);
    impl SplitMix64 {
        fn next_f64(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    /// A star-shaped simple ring around `c` with radii in `[rmin, rmax]`.
    fn star(rng: &mut SplitMix64, c: [f64; 2], rmin: f64, rmax: f64, n: usize) -> LineString<f64> {
        // Jittered even angles: gaps stay below 2·TAU/n, so a ring with
        // n >= 8 keeps its edges farther than rmin·cos(TAU/n) from `c`.
        let angles: Vec<f64> = (0..n)
            .map(|i| (i as f64 + rng.next_f64()) * std::f64::consts::TAU / n as f64)
            .collect();
        let pts: Vec<Coord<f64>> = angles
            .iter()
            .map(|&a| {
                let r = rmin + (rmax - rmin) * rng.next_f64();
                Coord {
                    x: c[0] + r * a.cos(),
                    y: c[1] + r * a.sin(),
                }
            })
            .collect();
        LineString(pts)
    }

    fn spans_to_mask(area: &MultiPolygon<f64>, grid: &GridSpec) -> Vec<bool> {
        let mut m = vec![false; grid.width * grid.height];
        let mut last = (0usize, 0usize);
        for_each_span(area, grid, |row, a, b| {
            assert!(a < b && b <= grid.width && row < grid.height);
            // Rows north to south, spans west to east and disjoint.
            assert!((row, a) >= last, "spans out of order");
            last = (row, b);
            for c in a..b {
                m[row * grid.width + c] = true;
            }
        });
        m
    }

    #[test]
    fn matches_point_in_polygon_on_random_polygons_with_holes() {
        let mut rng = SplitMix64(0x5EED);
        for case in 0..40 {
            let mut polys = Vec::new();
            for k in 0..3 {
                // Disjoint parts (70 m apart, radius <= 28 m); holes (<= 8 m)
                // stay inside the exterior (>= 12·cos(45°) = 8.5 m).
                let c = [
                    k as f64 * 70.0 + 10.0 * rng.next_f64(),
                    20.0 * rng.next_f64(),
                ];
                let ext = star(&mut rng, c, 12.0, 28.0, 8 + case % 20);
                let holes = if k != 1 {
                    vec![star(&mut rng, c, 2.0, 8.0, 3 + case % 7)]
                } else {
                    vec![]
                };
                polys.push(Polygon::new(ext, holes));
            }
            let area = MultiPolygon(polys);
            let cell = 0.37 + rng.next_f64();
            let grid = GridSpec {
                x0: -35.0 + rng.next_f64(),
                y0: 50.0 + rng.next_f64(),
                cell_m: cell,
                width: (240.0 / cell) as usize,
                height: (90.0 / cell) as usize,
            };
            let m = spans_to_mask(&area, &grid);
            let mut inside = 0;
            for row in 0..grid.height {
                for col in 0..grid.width {
                    let [x, y] = grid.centre(col, row);
                    let want = area.contains(&Point::new(x, y));
                    inside += want as usize;
                    assert_eq!(
                        m[row * grid.width + col],
                        want,
                        "case {case} cell ({col}, {row}) at ({x}, {y})"
                    );
                }
            }
            assert!(inside > 100, "case {case}: degenerate test polygon");
        }
    }

    #[test]
    fn axis_aligned_square_with_hole_on_cell_edges() {
        let ext = LineString::from(vec![(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0)]);
        let hole = LineString::from(vec![(2.0, 2.0), (2.0, 5.0), (6.0, 5.0), (6.0, 2.0)]);
        let area = MultiPolygon(vec![Polygon::new(ext, vec![hole])]);
        let grid = GridSpec {
            x0: -4.5,
            y0: 14.5,
            cell_m: 1.0,
            width: 20,
            height: 20,
        };
        let n: usize = spans_to_mask(&area, &grid).iter().filter(|&&b| b).count();
        assert_eq!(n, 100 - 12);
    }

    #[test]
    fn polygon_outside_or_degenerate_grid_gives_nothing() {
        let ext = LineString::from(vec![(0.0, 0.0), (1.0, 0.0), (1.0, 1.0)]);
        let area = MultiPolygon(vec![Polygon::new(ext, vec![])]);
        let far = GridSpec {
            x0: 100.0,
            y0: 100.0,
            cell_m: 1.0,
            width: 5,
            height: 5,
        };
        assert!(spans_to_mask(&area, &far).iter().all(|&b| !b));
        let empty = GridSpec {
            x0: 0.0,
            y0: 0.0,
            cell_m: 1.0,
            width: 0,
            height: 3,
        };
        for_each_span(&area, &empty, |_, _, _| panic!("no cells"));
        let bad = GridSpec {
            cell_m: f64::NAN,
            ..far
        };
        for_each_span(&area, &bad, |_, _, _| panic!("no cells"));
    }

    #[test]
    fn ring_spans_match_multipolygon_spans() {
        let mut rng = SplitMix64(7);
        for _ in 0..200 {
            let q: [[f64; 2]; 4] =
                std::array::from_fn(|_| [rng.next_f64() * 20.0, rng.next_f64() * 20.0]);
            let ls = LineString::from(q.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>());
            let area = MultiPolygon(vec![Polygon::new(ls, vec![])]);
            let grid = GridSpec {
                x0: 0.13,
                y0: 19.91,
                cell_m: 0.5,
                width: 40,
                height: 40,
            };
            let (mut a, mut b) = (Vec::new(), Vec::new());
            for_each_span(&area, &grid, |r, s, e| a.push((r, s, e)));
            for_each_span_ring(&q, &grid, 0..grid.height, |r, s, e| b.push((r, s, e)));
            assert_eq!(a, b);
        }
    }

    #[test]
    fn spans_by_edge_match_the_ring_spans() {
        // Random quads and strips (folded ones included), some padded by
        // repeating the last point, tall and wide.
        let grid = GridSpec {
            x0: 0.125,
            y0: 99.875,
            cell_m: 0.25,
            width: 400,
            height: 400,
        };
        let mut rng = SplitMix64(11);
        let mut scratch = RowCrossings::default();
        let mut folded = 0;
        for n in 0..3000 {
            let mut ring = [[0.0f64; 2]; 16];
            let (cx, cy) = (100.0 * rng.next_f64(), 100.0 * rng.next_f64());
            let (sx, sy) = if n % 2 == 0 { (2.0, 60.0) } else { (60.0, 2.0) };
            let real = 4 + n % 13;
            for (k, p) in ring.iter_mut().enumerate().take(real) {
                *p = [
                    cx + sx * (rng.next_f64() - 0.5),
                    cy + sy * (rng.next_f64() - 0.5) + 0.5 * k as f64,
                ];
            }
            for k in real..16 {
                ring[k] = ring[real - 1];
            }
            let mut a = Vec::new();
            for_each_span_ring(&ring, &grid, 0..grid.height, |r, c0, c1| {
                a.push((r, c0, c1))
            });
            let mut b = Vec::new();
            for_each_span_ring_by_edge(&ring, &grid, 0..grid.height, &mut scratch, |r, c0, c1| {
                b.push((r, c0, c1))
            });
            a.sort_unstable();
            b.sort_unstable();
            folded += usize::from(a.windows(2).any(|w| w[0].0 == w[1].0));
            assert_eq!(a, b, "ring {n}: {ring:?}");
        }
        assert!(folded > 100, "{folded} rings with two spans on a row");
    }
}
