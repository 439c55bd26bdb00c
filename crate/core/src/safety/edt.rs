//! Exact Euclidean distance transform on a grid (Felzenszwalb &
//! Huttenlocher, "Distance Transforms of Sampled Functions", 2012): the
//! lower envelope of parabolas, one pass along rows and one along columns,
//! O(cells). Cells may be rectangular (`dx ≠ dy`).
//!
//! Hand-written because it is ~60 lines and no maintained pure-Rust crate
//! offers an anisotropic exact EDT on a plain `Vec` that also builds for
//! wasm32 without pulling in an image stack.

/// A finite stand-in for "no source" (∞ would give ∞ − ∞ in the envelope).
const FAR: f64 = 1e30;

/// Squared distance transform of one line: `out[q] = min_p w·(q−p)² + f[p]`.
fn line(f: &[f64], w: f64, out: &mut [f64], v: &mut Vec<usize>, z: &mut Vec<f64>) {
    let n = f.len();
    v.clear();
    z.clear();
    v.push(0);
    z.push(f64::NEG_INFINITY);
    z.push(f64::INFINITY);
    for q in 1..n {
        let fq = f[q] + w * (q * q) as f64;
        // z[0] = −∞, so the envelope never loses its first parabola.
        let s = loop {
            let k = v.len() - 1;
            let p = v[k];
            let s = (fq - (f[p] + w * (p * p) as f64)) / (2.0 * w * (q - p) as f64);
            if s <= z[k] {
                v.pop();
                z.pop();
            } else {
                break s;
            }
        };
        let k = v.len();
        v.push(q);
        z[k] = s;
        z.push(f64::INFINITY);
    }
    let mut k = 0;
    for (q, o) in out.iter_mut().enumerate() {
        while z[k + 1] < q as f64 {
            k += 1;
        }
        let p = v[k];
        let d = q as f64 - p as f64;
        *o = w * d * d + f[p];
    }
}

/// Distance in metres from the centre of each cell to the centre of the
/// nearest `source` cell of a `width × height` grid (row-major) with cells
/// `dx × dy` metres. With no source at all every distance is `f64::MAX`.
pub fn distance(source: &[bool], width: usize, height: usize, dx: f64, dy: f64) -> Vec<f64> {
    assert_eq!(source.len(), width * height);
    let mut g: Vec<f64> = source.iter().map(|&s| if s { 0.0 } else { FAR }).collect();
    let (mut v, mut z) = (Vec::new(), Vec::new());
    let mut buf = vec![0.0; width.max(height)];
    for r in 0..height {
        let row = &mut g[r * width..(r + 1) * width];
        line(row, dx * dx, &mut buf[..width], &mut v, &mut z);
        row.copy_from_slice(&buf[..width]);
    }
    let mut col = vec![0.0; height];
    for c in 0..width {
        for r in 0..height {
            col[r] = g[r * width + c];
        }
        line(&col, dy * dy, &mut buf[..height], &mut v, &mut z);
        for r in 0..height {
            g[r * width + c] = buf[r];
        }
    }
    g.into_iter()
        .map(|d2| if d2 >= FAR * 0.5 { f64::MAX } else { d2.sqrt() })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute(source: &[bool], w: usize, h: usize, dx: f64, dy: f64) -> Vec<f64> {
        (0..w * h)
            .map(|i| {
                let (c, r) = ((i % w) as f64, (i / w) as f64);
                (0..w * h)
                    .filter(|&j| source[j])
                    .map(|j| {
                        let (cj, rj) = ((j % w) as f64, (j / w) as f64);
                        ((c - cj) * dx).hypot((r - rj) * dy)
                    })
                    .fold(f64::MAX, f64::min)
            })
            .collect()
    }

    #[test]
    fn equals_brute_force_on_random_grids() {
        let mut state = 12345u64;
        let mut rnd = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for case in 0..200 {
            let w = 1 + (rnd() % 23) as usize;
            let h = 1 + (rnd() % 19) as usize;
            let density = 1 + rnd() % 20;
            let src: Vec<bool> = (0..w * h).map(|_| rnd() % 100 < density).collect();
            let (dx, dy) = if case % 2 == 0 {
                (1.0, 1.0)
            } else {
                (0.7, 2.3)
            };
            let fast = distance(&src, w, h, dx, dy);
            let slow = brute(&src, w, h, dx, dy);
            for (a, b) in fast.iter().zip(&slow) {
                if *b == f64::MAX {
                    assert_eq!(*a, f64::MAX);
                } else {
                    assert!((a - b).abs() < 1e-9, "case {case}: {a} vs {b}");
                }
            }
        }
    }
}
