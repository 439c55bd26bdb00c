//! The coverage raster as a Cloud Optimized GeoTIFF: `u16`, 256 × 256
//! Deflate tiles, internal overviews, and the layout GDAL's COG validator
//! asks for (the main image's directory at byte 8, then the overviews'
//! directories from the largest down, then the tile data from the smallest
//! overview up to the full resolution, so a reader fetches the directories
//! in one range request and a zoomed-out view in a few more).
//!
//! Written here rather than with the `tiff` crate's encoder, which puts
//! each directory after its image data and compresses only whole images
//! through `write_data`; the structure is the classic little-endian TIFF
//! of the TIFF 6.0 specification with the GeoTIFF tags, which GDAL, QGIS
//! and our own reader read (`tests/cli.rs` checks it with `gdalinfo` and
//! GDAL's `validate_cloud_optimized_geotiff.py`).
//!
//! Rows arrive a band of [`TILE_SIDE`] rows at a time and each band's tiles
//! are compressed at once, so only one band per level and the compressed
//! tiles are held, never the whole raster. Each overview halves the one
//! above (GDAL's factors 2, 4, 8, … until it fits one tile); a pixel takes
//! the fewest passes of the valid pixels beneath it (nodata only where all
//! are nodata), so a gap in the coverage stays visible at every zoom level
//! instead of vanishing as it would with nearest or mean resampling.

use super::super::{GeoTransform, RasterError};
use super::{check_write_input, format_nodata, geokey_directory};
use std::io::Write;

/// Side of the square tiles of [`write_geotiff_u16_tiled`], pixels.
pub const TILE_SIDE: usize = 256;

/// One resolution level: its size, the band of rows being filled, and its
/// compressed tiles in row-major tile order.
struct Level {
    width: usize,
    height: usize,
    band: Vec<u16>,
    rows_in_band: usize,
    bands_done: usize,
    /// A row waiting for its partner to make a row of the next level.
    pending: Option<Vec<u16>>,
    tiles: Vec<Vec<u8>>,
}

impl Level {
    fn new(width: usize, height: usize, nodata: u16) -> Level {
        Level {
            width,
            height,
            band: vec![nodata; TILE_SIDE * width],
            rows_in_band: 0,
            bands_done: 0,
            pending: None,
            tiles: Vec::with_capacity(width.div_ceil(TILE_SIDE) * height.div_ceil(TILE_SIDE)),
        }
    }

    /// Compresses the band's tiles (rows past `rows_in_band` and columns
    /// past the width padded with `nodata`), on the machine's cores: each
    /// tile is one zlib stream, so the bytes do not depend on how many.
    fn flush(&mut self, nodata: u16) -> std::io::Result<()> {
        let n = TILE_SIDE;
        let pad = nodata.to_le_bytes();
        let raw: Vec<Vec<u8>> = (0..self.width.div_ceil(n))
            .map(|tx| {
                let mut tile = vec![0u8; 2 * n * n];
                let c0 = tx * n;
                let cols = n.min(self.width - c0);
                for (r, out) in tile.chunks_exact_mut(2 * n).enumerate() {
                    let src: &[u16] = if r < self.rows_in_band {
                        &self.band[r * self.width + c0..r * self.width + c0 + cols]
                    } else {
                        &[]
                    };
                    for (k, px) in out.chunks_exact_mut(2).enumerate() {
                        px.copy_from_slice(&src.get(k).map_or(pad, |v| v.to_le_bytes()));
                    }
                }
                tile
            })
            .collect();
        let deflate = |tiles: &[Vec<u8>]| -> std::io::Result<Vec<Vec<u8>>> {
            tiles
                .iter()
                .map(|t| {
                    let mut z =
                        flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::new(6));
                    z.write_all(t)?;
                    z.finish()
                })
                .collect()
        };
        let threads = deflate_threads().min(raw.len());
        if threads <= 1 {
            self.tiles.extend(deflate(&raw)?);
        } else {
            let chunk = raw.len().div_ceil(threads);
            let parts: Vec<std::io::Result<Vec<Vec<u8>>>> = std::thread::scope(|sc| {
                let handles: Vec<_> = raw
                    .chunks(chunk)
                    .map(|c| sc.spawn(move || deflate(c)))
                    .collect();
                handles
                    .into_iter()
                    .map(|h| h.join().expect("a deflate thread panicked"))
                    .collect()
            });
            for p in parts {
                self.tiles.extend(p?);
            }
        }
        self.rows_in_band = 0;
        self.bands_done += 1;
        self.band.fill(nodata);
        Ok(())
    }
}

/// Threads compressing a band's tiles: the machine's cores natively (at
/// most 8), one in wasm (no threads there).
fn deflate_threads() -> usize {
    if cfg!(target_arch = "wasm32") {
        return 1;
    }
    std::thread::available_parallelism().map_or(1, |n| n.get().min(8))
}

/// The smaller of two pass counts, `nodata` counting as none.
#[inline]
fn fewest(a: u16, b: u16, nodata: u16) -> u16 {
    match (a == nodata, b == nodata) {
        (true, _) => b,
        (_, true) => a,
        _ => a.min(b),
    }
}

/// The pyramid being built: level 0 is the full resolution.
struct Pyramid {
    levels: Vec<Level>,
    nodata: u16,
}

impl Pyramid {
    /// Adds `row` (already in level `k`'s band when `k == 0`) to level
    /// `k`'s pairing and passes halved rows on to the levels below it.
    fn down(&mut self, k: usize, row: &[u16]) -> std::io::Result<()> {
        if k + 1 >= self.levels.len() {
            return Ok(());
        }
        let nodata = self.nodata;
        match self.levels[k].pending.take() {
            None => self.levels[k].pending = Some(row.to_vec()),
            Some(above) => {
                let half = halve(&above, Some(row), self.levels[k + 1].width, nodata);
                self.push(k + 1, &half)?;
            }
        }
        Ok(())
    }

    /// Appends a row to level `k ≥ 1`.
    fn push(&mut self, k: usize, row: &[u16]) -> std::io::Result<()> {
        let nodata = self.nodata;
        let l = &mut self.levels[k];
        let at = l.rows_in_band * l.width;
        l.band[at..at + l.width].copy_from_slice(row);
        l.rows_in_band += 1;
        if l.rows_in_band == TILE_SIDE || l.bands_done * TILE_SIDE + l.rows_in_band == l.height {
            l.flush(nodata)?;
        }
        self.down(k, row)
    }

    /// After the last row: a level of odd height halves its last row on
    /// its own, top down so each level's last row reaches the next.
    fn finish(&mut self) -> std::io::Result<()> {
        for k in 0..self.levels.len().saturating_sub(1) {
            if let Some(last) = self.levels[k].pending.take() {
                let half = halve(&last, None, self.levels[k + 1].width, self.nodata);
                self.push(k + 1, &half)?;
            }
        }
        Ok(())
    }
}

/// Row of the next level from two rows (the second absent on an odd
/// height's last row): each pixel the fewest passes of up to four.
fn halve(a: &[u16], b: Option<&[u16]>, width: usize, nodata: u16) -> Vec<u16> {
    (0..width)
        .map(|c| {
            let mut v = nodata;
            for row in [Some(a), b].into_iter().flatten() {
                for &x in row.iter().skip(2 * c).take(2) {
                    v = fewest(v, x, nodata);
                }
            }
            v
        })
        .collect()
}

/// TIFF field types used here.
const SHORT: u16 = 3;
const LONG: u16 = 4;
const ASCII: u16 = 2;
const RATIONAL: u16 = 5;
const DOUBLE: u16 = 12;

/// One directory entry: tag, type, count and its value's bytes.
struct Entry {
    tag: u16,
    kind: u16,
    count: u32,
    bytes: Vec<u8>,
}

/// An entry of `count` values of field type `kind`, their bytes in order.
fn entry<const N: usize>(
    tag: u16,
    kind: u16,
    values: impl ExactSizeIterator<Item = [u8; N]>,
) -> Entry {
    Entry {
        tag,
        kind,
        count: values.len() as u32,
        bytes: values.flatten().collect(),
    }
}

fn shorts(tag: u16, v: &[u16]) -> Entry {
    entry(tag, SHORT, v.iter().map(|x| x.to_le_bytes()))
}

fn longs(tag: u16, v: &[u32]) -> Entry {
    entry(tag, LONG, v.iter().map(|x| x.to_le_bytes()))
}

fn doubles(tag: u16, v: &[f64]) -> Entry {
    entry(tag, DOUBLE, v.iter().map(|x| x.to_le_bytes()))
}

/// One RATIONAL `n / d`.
fn rational(tag: u16, n: u32, d: u32) -> Entry {
    let mut bytes = n.to_le_bytes().to_vec();
    bytes.extend(d.to_le_bytes());
    Entry {
        tag,
        kind: RATIONAL,
        count: 1,
        bytes,
    }
}

fn ascii(tag: u16, s: &str) -> Entry {
    let mut bytes = s.as_bytes().to_vec();
    bytes.push(0);
    Entry {
        tag,
        kind: ASCII,
        count: bytes.len() as u32,
        bytes,
    }
}

/// Bytes a directory of `entries` takes, its values stored after it
/// included (each value on an even offset).
fn directory_size(entries: &[Entry]) -> usize {
    let mut n = 2 + 12 * entries.len() + 4;
    for e in entries {
        if e.bytes.len() > 4 {
            n += e.bytes.len() + e.bytes.len() % 2;
        }
    }
    n
}

/// Appends the directory of `entries` at `out.len()` (even), its values
/// after it, and `next` as the offset of the next directory.
fn write_directory(out: &mut Vec<u8>, entries: &mut [Entry], next: u32) {
    entries.sort_by_key(|e| e.tag);
    let start = out.len();
    let mut value_at = start + 2 + 12 * entries.len() + 4;
    out.extend((entries.len() as u16).to_le_bytes());
    let mut values = Vec::new();
    for e in entries.iter() {
        out.extend(e.tag.to_le_bytes());
        out.extend(e.kind.to_le_bytes());
        out.extend(e.count.to_le_bytes());
        if e.bytes.len() <= 4 {
            let mut v = e.bytes.clone();
            v.resize(4, 0);
            out.extend(v);
        } else {
            out.extend((value_at as u32).to_le_bytes());
            values.extend(&e.bytes);
            if e.bytes.len() % 2 == 1 {
                values.push(0);
            }
            value_at += e.bytes.len() + e.bytes.len() % 2;
        }
    }
    out.extend(next.to_le_bytes());
    out.extend(values);
}

/// Writes a `u16` GeoTIFF tile by tile, as a Cloud Optimized GeoTIFF with
/// internal overviews (module documentation): `TILE_SIDE`² tiles (edge
/// tiles padded with `nodata`), each Deflate-compressed (zlib, level 6, no
/// predictor) as soon as its band of rows is known. `rows(r0, band)` fills
/// `band` with rows `r0..r0 + band.len() / width` (row-major), so only one
/// band of `TILE_SIDE` rows per level and the compressed file are held,
/// never the whole raster.
pub fn write_geotiff_u16_tiled(
    width: usize,
    height: usize,
    transform: &GeoTransform,
    epsg: Option<u32>,
    nodata: u16,
    rows: &mut dyn FnMut(usize, &mut [u16]),
) -> Result<Vec<u8>, RasterError> {
    let bad = |m: String| RasterError::WriteInput(m);
    check_write_input(width, height, transform)?;
    let t = transform;
    let geokeys = geokey_directory(epsg)?;
    let nodata_text = format_nodata(f64::from(nodata));
    let n = TILE_SIDE;

    // Levels: halve until the level fits one tile.
    let mut levels = vec![Level::new(width, height, nodata)];
    while {
        let l = levels.last().expect("level 0");
        l.width > n || l.height > n
    } {
        let l = levels.last().expect("level 0");
        let (lw, lh) = (l.width.div_ceil(2), l.height.div_ceil(2));
        levels.push(Level::new(lw, lh, nodata));
    }
    let mut pyramid = Pyramid { levels, nodata };
    let io = |e: std::io::Error| bad(e.to_string());
    for ty in 0..height.div_ceil(n) {
        let r0 = ty * n;
        let rows_here = n.min(height - r0);
        let l0 = &mut pyramid.levels[0];
        l0.band.fill(nodata);
        rows(r0, &mut l0.band[..rows_here * width]);
        l0.rows_in_band = rows_here;
        let band = std::mem::take(&mut l0.band);
        for r in 0..rows_here {
            pyramid
                .down(0, &band[r * width..(r + 1) * width])
                .map_err(io)?;
        }
        let l0 = &mut pyramid.levels[0];
        l0.band = band;
        l0.flush(nodata).map_err(io)?;
    }
    pyramid.finish().map_err(io)?;
    let levels = pyramid.levels;

    // Directories: the main image's (with the georeferencing), then each
    // overview's; tile offsets are known once the directories' sizes are.
    let entries = |k: usize, offsets: &[u32], counts: &[u32]| -> Vec<Entry> {
        let l = &levels[k];
        let mut e = vec![
            longs(256, &[l.width as u32]),
            longs(257, &[l.height as u32]),
            shorts(258, &[16]),
            shorts(259, &[8]), // Deflate (Adobe)
            shorts(262, &[1]), // BlackIsZero
            shorts(277, &[1]),
            shorts(284, &[1]),
            shorts(322, &[n as u16]),
            shorts(323, &[n as u16]),
            longs(324, offsets),
            longs(325, counts),
            shorts(339, &[1]), // unsigned integer
            ascii(42113, &nodata_text),
        ];
        if k == 0 {
            e.push(rational(282, 1, 1));
            e.push(rational(283, 1, 1));
            e.push(shorts(296, &[1])); // no resolution unit
            e.push(doubles(33550, &[t.dx, t.dy, 0.0]));
            e.push(doubles(33922, &[0.0, 0.0, 0.0, t.x0, t.y0, 0.0]));
            e.push(shorts(34735, &geokeys));
        } else {
            e.push(longs(254, &[1])); // reduced-resolution image
        }
        e
    };
    let placeholder: Vec<Vec<u32>> = levels.iter().map(|l| vec![0; l.tiles.len()]).collect();
    let dir_sizes: Vec<usize> = (0..levels.len())
        .map(|k| directory_size(&entries(k, &placeholder[k], &placeholder[k])))
        .collect();
    let dirs_end = 8 + dir_sizes.iter().sum::<usize>();
    let data_len: usize = levels.iter().flat_map(|l| &l.tiles).map(Vec::len).sum();
    if dirs_end + data_len > u32::MAX as usize {
        return Err(bad(
            "the compressed coverage GeoTIFF would exceed 4 GB".to_string()
        ));
    }
    // Data from the smallest overview to the full resolution.
    let mut offsets: Vec<Vec<u32>> = vec![Vec::new(); levels.len()];
    let mut at = dirs_end;
    for k in (0..levels.len()).rev() {
        for tile in &levels[k].tiles {
            offsets[k].push(at as u32);
            at += tile.len();
        }
    }
    let mut out = Vec::with_capacity(at);
    out.extend(b"II*\0");
    out.extend(8u32.to_le_bytes());
    let mut dir_at = 8;
    for k in 0..levels.len() {
        let counts: Vec<u32> = levels[k].tiles.iter().map(|t| t.len() as u32).collect();
        let next = if k + 1 < levels.len() {
            (dir_at + dir_sizes[k]) as u32
        } else {
            0
        };
        write_directory(&mut out, &mut entries(k, &offsets[k], &counts), next);
        dir_at += dir_sizes[k];
        debug_assert_eq!(out.len(), dir_at);
    }
    for l in levels.iter().rev() {
        for tile in &l.tiles {
            out.extend(tile);
        }
    }
    debug_assert_eq!(out.len(), at);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::raster::{read_raster, RasterOptions};

    fn transform() -> GeoTransform {
        GeoTransform {
            x0: 500_000.0,
            y0: 4_650_000.0,
            dx: 0.25,
            dy: 0.25,
        }
    }

    fn write(width: usize, height: usize, value: impl Fn(usize, usize) -> u16) -> Vec<u8> {
        write_geotiff_u16_tiled(
            width,
            height,
            &transform(),
            Some(25831),
            65535,
            &mut |r0, band| {
                for (k, line) in band.chunks_exact_mut(width).enumerate() {
                    for (c, v) in line.iter_mut().enumerate() {
                        *v = value(c, r0 + k);
                    }
                }
            },
        )
        .unwrap()
    }

    #[test]
    fn the_main_image_reads_back_exactly() {
        // 3 × 2 tiles with partial edge tiles, 2 overview levels.
        let (w, h) = (600, 300);
        let value = |c: usize, r: usize| {
            if (c + r).is_multiple_of(97) {
                65535
            } else {
                ((c * 7 + r * 3) % 11) as u16
            }
        };
        let bytes = write(w, h, value);
        let r = read_raster(&bytes, &RasterOptions::default()).unwrap();
        assert_eq!((r.width, r.height), (w, h));
        assert_eq!(r.transform, transform());
        assert_eq!(r.epsg, Some(25831));
        for row in 0..h {
            for col in 0..w {
                let want = value(col, row);
                let got = r.get(col, row);
                if want == 65535 {
                    assert!(got.is_nan(), "nodata at {col},{row}");
                } else {
                    assert_eq!(got, f32::from(want), "at {col},{row}");
                }
            }
        }
    }

    #[test]
    fn overviews_keep_the_fewest_passes() {
        let row = [3u16, 1, 65535, 65535, 2];
        let below = [4u16, 5, 65535, 0];
        assert_eq!(halve(&row, Some(&below), 3, 65535), vec![1, 0, 2]);
        assert_eq!(halve(&row, None, 3, 65535), vec![1, 65535, 2]);
    }

    #[test]
    fn directories_come_first_and_data_smallest_overview_first() {
        let bytes = write(1100, 520, |c, r| ((c + r) % 5) as u16);
        assert_eq!(&bytes[..8], b"II*\0\x08\0\0\0");
        // Walk the directory chain: sizes halve, offsets rise, and every
        // tile lies after the last directory.
        let u16_at = |i: usize| u16::from_le_bytes([bytes[i], bytes[i + 1]]);
        let u32_at = |i: usize| u32::from_le_bytes(bytes[i..i + 4].try_into().unwrap());
        let mut at = 8usize;
        let mut sizes = Vec::new();
        let mut first_tile = Vec::new();
        while at != 0 {
            let n = u16_at(at) as usize;
            let field = |tag: u16| {
                (0..n)
                    .map(|k| at + 2 + 12 * k)
                    .find(|&e| u16_at(e) == tag)
                    .map(|e| (u32_at(e + 4), e + 8))
            };
            let width = u32_at(field(256).unwrap().1);
            let (count, off) = field(324).unwrap();
            let first = if count == 1 {
                u32_at(off)
            } else {
                u32_at(u32_at(off) as usize)
            };
            sizes.push(width);
            first_tile.push(first as usize);
            at = u32_at(at + 2 + 12 * n) as usize;
        }
        assert_eq!(sizes, vec![1100, 550, 275, 138]);
        for w in first_tile.windows(2) {
            assert!(w[0] > w[1], "data of a larger level before a smaller one");
        }
    }
}
