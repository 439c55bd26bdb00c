//! The coverage grid over the ROI: the per-cell bitset and the valid cells.

use super::{try_vec, CoverageError, Stage};
use crate::geom::mask::{for_each_span, GridSpec};
use crate::input::depth::DepthModel;
use crate::seabed::Seabed;
use geo::{BoundingRect, MultiPolygon};
use std::sync::atomic::{AtomicU64, Ordering};

/// A fixed-length set of bits (one per grid cell), 64 to a word.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Bitset {
    words: Vec<u64>,
    len: usize,
}

impl Bitset {
    pub(super) fn try_new(len: usize) -> Result<Self, CoverageError> {
        let n = len.div_ceil(64);
        Ok(Bitset {
            words: try_vec(n, 0u64)?,
            len,
        })
    }

    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Bit `i`; false past the end.
    #[inline]
    pub fn get(&self, i: usize) -> bool {
        i < self.len && (self.words[i >> 6] >> (i & 63)) & 1 == 1
    }

    /// Sets bits `a..b`, a word at a time.
    pub(super) fn set_range(&mut self, a: usize, b: usize) {
        if a >= b {
            return;
        }
        let (wa, wb) = (a >> 6, (b - 1) >> 6);
        let lo = u64::MAX << (a & 63);
        let hi = u64::MAX >> (63 - ((b - 1) & 63));
        if wa == wb {
            self.words[wa] |= lo & hi;
        } else {
            self.words[wa] |= lo;
            for w in &mut self.words[wa + 1..wb] {
                *w = u64::MAX;
            }
            self.words[wb] |= hi;
        }
    }

    /// The 8 bits from bit `i`, bit `i` lowest; bits past the end read 0.
    #[inline]
    pub(super) fn byte_at(&self, i: usize) -> u8 {
        let (w, o) = (i >> 6, i & 63);
        let lo = self.words.get(w).map_or(0, |x| x >> o);
        let hi = if o > 56 {
            self.words.get(w + 1).map_or(0, |x| x << (64 - o))
        } else {
            0
        };
        (lo | hi) as u8
    }

    /// Sets the bits of `b` in the 8 bits from bit `i`; the set bits must
    /// lie within the length.
    #[inline]
    pub(super) fn or_byte_at(&mut self, i: usize, b: u8) {
        let (w, o) = (i >> 6, i & 63);
        self.words[w] |= (b as u64) << o;
        if o > 56 {
            let hi = (b as u64) >> (64 - o);
            if hi != 0 {
                self.words[w + 1] |= hi;
            }
        }
    }

    /// Set bits among `a..b` (within the length), a word at a time; with
    /// `and`, bits set in both.
    pub(super) fn count_range(&self, a: usize, b: usize, and: Option<&Bitset>) -> u64 {
        if a >= b {
            return 0;
        }
        let (wa, wb) = (a >> 6, (b - 1) >> 6);
        let lo = u64::MAX << (a & 63);
        let hi = u64::MAX >> (63 - ((b - 1) & 63));
        let word = |w: usize| self.words[w] & and.map_or(u64::MAX, |o| o.words[w]);
        if wa == wb {
            return (word(wa) & lo & hi).count_ones() as u64;
        }
        let inner: u64 = (wa + 1..wb).map(|w| word(w).count_ones() as u64).sum();
        (word(wa) & lo).count_ones() as u64 + inner + (word(wb) & hi).count_ones() as u64
    }

    pub fn count_ones(&self) -> u64 {
        self.words.iter().map(|w| w.count_ones() as u64).sum()
    }

    /// The words, bit `i` at `words[i / 64] >> (i % 64)`.
    pub fn words(&self) -> &[u64] {
        &self.words
    }
}

/// `n` zeroed words the threads of one stage may set bits in.
pub(super) fn atomic_words(n: usize) -> Result<Vec<AtomicU64>, CoverageError> {
    let mut words = Vec::new();
    words
        .try_reserve_exact(n)
        .map_err(|_| CoverageError::OutOfMemory {
            estimate_bytes: 8 * n as u64,
        })?;
    words.extend((0..n).map(|_| AtomicU64::new(0)));
    Ok(words)
}

/// A bitset the threads of one stage set together: bits are only ever
/// set, so the order of the sets does not matter and the result is the one
/// thread's.
pub(super) struct AtomicBits {
    words: Vec<AtomicU64>,
    len: usize,
}

impl AtomicBits {
    pub(super) fn try_new(len: usize) -> Result<Self, CoverageError> {
        Ok(AtomicBits {
            words: atomic_words(len.div_ceil(64))?,
            len,
        })
    }

    /// Sets bits `a..b`, a word at a time.
    pub(super) fn set_range(&self, a: usize, b: usize) {
        if a >= b {
            return;
        }
        let (wa, wb) = (a >> 6, (b - 1) >> 6);
        let lo = u64::MAX << (a & 63);
        let hi = u64::MAX >> (63 - ((b - 1) & 63));
        let or = |w: usize, m: u64| {
            let word = &self.words[w];
            if word.load(Ordering::Relaxed) & m != m {
                word.fetch_or(m, Ordering::Relaxed);
            }
        };
        if wa == wb {
            or(wa, lo & hi);
        } else {
            or(wa, lo);
            for w in wa + 1..wb {
                // Every bit set, whatever another thread sets meanwhile.
                self.words[w].store(u64::MAX, Ordering::Relaxed);
            }
            or(wb, hi);
        }
    }

    pub(super) fn into_bitset(self) -> Bitset {
        Bitset {
            words: self.words.into_iter().map(AtomicU64::into_inner).collect(),
            len: self.len,
        }
    }
}

/// The grid over the ROI's bounding box, cells aligned to its north-west
/// corner.
pub(super) fn grid_over(roi: &MultiPolygon<f64>, res: f64) -> Result<GridSpec, CoverageError> {
    let r = roi.bounding_rect().ok_or(CoverageError::EmptyRoi)?;
    let (min, max) = (r.min(), r.max());
    let (w, h) = ((max.x - min.x) / res, (max.y - min.y) / res);
    if !(w.is_finite() && h.is_finite() && w > 0.0 && h > 0.0) {
        return Err(CoverageError::EmptyRoi);
    }
    // Beyond 2^40 cells a side nothing could be allocated anyway.
    let lim = (1u64 << 40) as f64;
    if w.ceil() > lim || h.ceil() > lim {
        return Err(CoverageError::OutOfMemory {
            estimate_bytes: u64::MAX,
        });
    }
    Ok(GridSpec {
        x0: min.x + 0.5 * res,
        y0: max.y - 0.5 * res,
        cell_m: res,
        width: w.ceil() as usize,
        height: h.ceil() as usize,
    })
}

pub(super) fn valid_cells(
    depth: &DepthModel,
    roi: &MultiPolygon<f64>,
    grid: &GridSpec,
    stage: &mut Stage,
) -> Result<Bitset, CoverageError> {
    let mut valid = Bitset::try_new(grid.cells().unwrap_or(0))?;
    let all_water = depth.stats.valid_cells == depth.width * depth.height;
    // Columns whose centres are strictly inside the depth model's sampling
    // domain; with no nodata at all, `sample` is Some for every one of them.
    let [bx0, by0, bx1, by1] = depth.bounds();
    let inside_x = |c: usize| {
        let x = grid.col_x(c);
        x > bx0 && x < bx1
    };
    let seabed = Seabed::new(depth);
    let mut cancelled = None;
    for_each_span(roi, grid, |row, a, b| {
        if cancelled.is_some() {
            return;
        }
        if let Err(e) = stage.at(row as f64 / grid.height as f64) {
            cancelled = Some(e);
            return;
        }
        let y = grid.row_y(row);
        let base = row * grid.width;
        if all_water && y > by0 && y < by1 && inside_x(a) && inside_x(b - 1) {
            valid.set_range(base + a, base + b);
        } else {
            seabed.water_runs(
                y,
                a..b,
                |c| grid.col_x(c),
                grid.cell_m,
                |c0, c1| valid.set_range(base + c0, base + c1),
            );
        }
    });
    match cancelled {
        Some(e) => Err(e),
        None => Ok(valid),
    }
}
