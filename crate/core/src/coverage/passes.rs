//! The passes raster, run-length encoded row by row: what the coverage
//! evaluation keeps of the swath fill after each row band is done, so the
//! full-resolution `u16` raster never exists at once.
//!
//! A row is a sequence of runs (end column, value); a swath raster changes
//! value only at footprint edges, so a row of thousands of cells holds tens
//! to hundreds of runs (6 bytes each) instead of 2 bytes a cell.

/// Swath passes per cell on the coverage grid, row-major, north row first;
/// 0 for gaps and invalid cells. Built band by band ([`PassRaster::push_row`]),
/// read by row ([`PassRaster::row`], [`PassRaster::runs`]) or by cell
/// ([`PassRaster::get`]).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PassRaster {
    width: usize,
    height: usize,
    /// Row `r`'s runs are `ends[row_start[r]..row_start[r + 1]]` (and
    /// `vals` alike); `row_start.len()` is the rows pushed so far + 1.
    row_start: Vec<usize>,
    /// Exclusive end column of each run.
    ends: Vec<u32>,
    vals: Vec<u16>,
}

impl Default for PassRaster {
    fn default() -> Self {
        PassRaster::new(0)
    }
}

impl PassRaster {
    /// An empty raster of rows `width` cells wide.
    pub fn new(width: usize) -> Self {
        PassRaster {
            width,
            height: 0,
            row_start: vec![0],
            ends: Vec::new(),
            vals: Vec::new(),
        }
    }

    /// A raster from a row-major `u16` array (`values.len()` a multiple of
    /// `width`).
    pub fn from_cells(width: usize, values: &[u16]) -> Self {
        let mut r = PassRaster::new(width);
        if width > 0 {
            for row in values.chunks_exact(width) {
                r.push_row(row);
            }
        }
        r
    }

    pub fn width(&self) -> usize {
        self.width
    }

    pub fn height(&self) -> usize {
        self.height
    }

    /// Cells, `width · height`.
    pub fn len(&self) -> usize {
        self.width * self.height
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Appends one row of `width` values.
    pub fn push_row(&mut self, row: &[u16]) {
        assert_eq!(row.len(), self.width, "row of the wrong width");
        let mut c = 0;
        while c < row.len() {
            let v = row[c];
            let mut e = c + 1;
            while e < row.len() && row[e] == v {
                e += 1;
            }
            self.ends.push(e as u32);
            self.vals.push(v);
            c = e;
        }
        self.row_start.push(self.ends.len());
        self.height += 1;
    }

    /// Appends every row of `other` (of the same width).
    pub fn append(&mut self, other: &PassRaster) {
        assert_eq!(other.width, self.width, "rasters of different widths");
        let base = self.ends.len();
        self.ends.extend_from_slice(&other.ends);
        self.vals.extend_from_slice(&other.vals);
        self.row_start
            .extend(other.row_start[1..].iter().map(|&s| s + base));
        self.height += other.height;
    }

    /// The runs of row `r`: `(columns, value)` left to right.
    pub fn runs(&self, r: usize) -> impl Iterator<Item = (std::ops::Range<usize>, u16)> + '_ {
        let (a, b) = (self.row_start[r], self.row_start[r + 1]);
        let mut c0 = 0usize;
        (a..b).map(move |k| {
            let e = self.ends[k] as usize;
            let run = (c0..e, self.vals[k]);
            c0 = e;
            run
        })
    }

    /// Row `r` decoded into `out` (`width` values).
    pub fn row(&self, r: usize, out: &mut [u16]) {
        for (cols, v) in self.runs(r) {
            out[cols].fill(v);
        }
    }

    /// Columns `cols` of row `r` into `out` (`cols.len()` values): one
    /// binary search, then the runs over `cols`.
    pub fn row_segment(&self, r: usize, cols: std::ops::Range<usize>, out: &mut [u16]) {
        let (a, b) = (self.row_start[r], self.row_start[r + 1]);
        let mut k = a + self.ends[a..b].partition_point(|&e| e as usize <= cols.start);
        let mut c = cols.start;
        while c < cols.end {
            let e = (self.ends[k] as usize).min(cols.end);
            out[c - cols.start..e - cols.start].fill(self.vals[k]);
            c = e;
            k += 1;
        }
    }

    /// Passes of cell `i = row · width + col`.
    #[inline]
    pub fn get(&self, i: usize) -> u16 {
        let (r, c) = (i / self.width, (i % self.width) as u32);
        let (a, b) = (self.row_start[r], self.row_start[r + 1]);
        let k = a + self.ends[a..b].partition_point(|&e| e <= c);
        self.vals[k]
    }

    /// Cells with at least `n` passes.
    pub fn count_at_least(&self, n: u16) -> u64 {
        let mut c0 = 0u32;
        let mut total = 0u64;
        for (&e, &v) in self.ends.iter().zip(&self.vals) {
            if v >= n {
                total += u64::from(e - c0);
            }
            c0 = if e as usize == self.width { 0 } else { e };
        }
        total
    }

    /// Every cell, row-major (tests and small grids).
    pub fn to_vec(&self) -> Vec<u16> {
        let mut out = vec![0u16; self.len()];
        if self.width > 0 {
            for (r, row) in out.chunks_exact_mut(self.width).enumerate() {
                self.row(r, row);
            }
        }
        out
    }

    /// Runs stored.
    pub fn run_count(&self) -> usize {
        self.ends.len()
    }

    /// Bytes held (capacity of the run and row arrays).
    pub fn memory_bytes(&self) -> u64 {
        (self.ends.capacity() * 4 + self.vals.capacity() * 2 + self.row_start.capacity() * 8) as u64
    }

    /// Releases spare capacity.
    pub fn shrink_to_fit(&mut self) {
        self.ends.shrink_to_fit();
        self.vals.shrink_to_fit();
        self.row_start.shrink_to_fit();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_round_trip_and_count() {
        let w = 7;
        let cells: Vec<u16> = vec![
            0, 0, 1, 1, 1, 2, 0, //
            3, 3, 3, 3, 3, 3, 3, //
            0, 1, 0, 1, 0, 1, 0,
        ];
        let r = PassRaster::from_cells(w, &cells);
        assert_eq!(r.height(), 3);
        assert_eq!(r.to_vec(), cells);
        for (i, &v) in cells.iter().enumerate() {
            assert_eq!(r.get(i), v, "cell {i}");
        }
        assert_eq!(r.run_count(), 4 + 1 + 7);
        assert_eq!(r.count_at_least(1), 4 + 7 + 3);
        assert_eq!(r.count_at_least(2), 1 + 7);
        let mut seg = [9u16; 4];
        r.row_segment(2, 2..6, &mut seg);
        assert_eq!(seg, [0, 1, 0, 1]);
        r.row_segment(0, 1..5, &mut seg);
        assert_eq!(seg, [0, 1, 1, 1]);
        let mut a = PassRaster::from_cells(w, &cells[..w]);
        a.append(&PassRaster::from_cells(w, &cells[w..]));
        assert_eq!(a, r);
    }
}
