// Pictures for the map, drawn into canvases: the depth colour map with a
// hillshade, the coverage grid with gaps highlighted, and the regions.
// (Per-pixel loops over typed arrays; OpenLayers shows them as static
// images in the raster's own CRS.)

import type { CoverageGrid, RasterInfo } from './api';
export type { CoverageGrid, RasterInfo };

// Shallow (light cyan) to deep (dark blue), a bathymetric ramp.
const RAMP: [number, number, number][] = [
  [222, 247, 255], [150, 216, 240], [84, 170, 220], [40, 115, 190], [22, 62, 140], [12, 28, 80],
];

export function rampColour(t: number): [number, number, number] {
  const x = Math.min(1, Math.max(0, t)) * (RAMP.length - 1);
  const i = Math.min(RAMP.length - 2, Math.floor(x));
  const f = x - i;
  const a = RAMP[i], b = RAMP[i + 1];
  return [0, 1, 2].map((k) => Math.round(a[k] + (b[k] - a[k]) * f)) as [number, number, number];
}

export function rampCss(): string {
  return `linear-gradient(to right, ${RAMP.map((c) => `rgb(${c.join(',')})`).join(', ')})`;
}

/** The depth raster as a canvas, at most `maxSide` pixels a side. */
export function depthCanvas(r: RasterInfo, maxSide = 3000): HTMLCanvasElement {
  const k = Math.max(1, Math.ceil(Math.max(r.width, r.height) / maxSide));
  const w = Math.ceil(r.width / k), h = Math.ceil(r.height / k);
  const c = document.createElement('canvas');
  c.width = w; c.height = h;
  const ctx = c.getContext('2d')!;
  const img = ctx.createImageData(w, h);
  const at = (col: number, row: number) => r.depth[Math.min(r.height - 1, Math.max(0, row)) * r.width + Math.min(r.width - 1, Math.max(0, col))];
  const span = Math.max(1e-6, r.maxM - r.minM);
  // Hillshade: sun from the north-west at 45°, vertical exaggeration 3.
  const [az, alt] = [315 * Math.PI / 180, 45 * Math.PI / 180];
  const cell = r.dx * k;
  for (let y = 0; y < h; y++) {
    for (let x = 0; x < w; x++) {
      const col = x * k, row = y * k;
      const d = at(col, row);
      const o = (y * w + x) * 4;
      if (!Number.isFinite(d)) { img.data[o + 3] = 0; continue; }
      const dl = at(col - k, row), dr = at(col + k, row), du = at(col, row - k), dd = at(col, row + k);
      const ok = (v: number, f: number) => (Number.isFinite(v) ? v : f);
      // Elevation = -depth; gradients in metres per metre.
      const gx = (-ok(dr, d) + ok(dl, d)) / (2 * cell) * 3;
      const gy = (-ok(dd, d) + ok(du, d)) / (2 * cell) * 3;
      const slope = Math.atan(Math.hypot(gx, gy));
      const aspect = Math.atan2(gy, -gx);
      const shade = Math.max(0, Math.sin(alt) * Math.cos(slope) + Math.cos(alt) * Math.sin(slope) * Math.cos(az - Math.PI / 2 - aspect));
      const [cr, cg, cb] = rampColour((d - r.minM) / span);
      const s = 0.55 + 0.45 * shade;
      img.data[o] = cr * s; img.data[o + 1] = cg * s; img.data[o + 2] = cb * s; img.data[o + 3] = 255;
    }
  }
  ctx.putImageData(img, 0, 0);
  return c;
}


/** Coverage: gaps magenta, one pass faint green, overlap faint blue. */
export function coverageCanvas(g: CoverageGrid): HTMLCanvasElement {
  const c = document.createElement('canvas');
  c.width = g.width; c.height = g.height;
  const ctx = c.getContext('2d')!;
  const img = ctx.createImageData(g.width, g.height);
  const colours: Record<number, [number, number, number, number]> = {
    1: [255, 0, 200, 255], 2: [40, 200, 90, 70], 3: [30, 90, 255, 90],
  };
  for (let i = 0; i < g.cells.length; i++) {
    const col = colours[g.cells[i]];
    if (!col) continue;
    img.data.set(col, i * 4);
  }
  ctx.putImageData(img, 0, 0);
  return c;
}

export const REGION_COLOURS = ['#e6194b', '#3cb44b', '#ffe119', '#4363d8', '#f58231', '#911eb4', '#46f0f0', '#f032e6', '#bcf60c', '#fabebe'];

/** Mesh triangles filled by region, over `extent` [minx, miny, maxx, maxy]. */
export function regionsCanvas(tri: Float64Array, faceRegion: Uint32Array, extent: number[], maxSide = 2000): HTMLCanvasElement {
  const [x0, y0, x1, y1] = extent;
  const s = maxSide / Math.max(x1 - x0, y1 - y0);
  const c = document.createElement('canvas');
  c.width = Math.max(1, Math.ceil((x1 - x0) * s)); c.height = Math.max(1, Math.ceil((y1 - y0) * s));
  const ctx = c.getContext('2d')!;
  ctx.globalAlpha = 0.28;
  for (let f = 0; f < faceRegion.length; f++) {
    ctx.fillStyle = REGION_COLOURS[faceRegion[f] % REGION_COLOURS.length];
    ctx.beginPath();
    for (let v = 0; v < 3; v++) {
      const px = (tri[f * 6 + v * 2] - x0) * s, py = (y1 - tri[f * 6 + v * 2 + 1]) * s;
      if (v === 0) ctx.moveTo(px, py); else ctx.lineTo(px, py);
    }
    ctx.closePath();
    ctx.fill();
  }
  return c;
}

/** Aperture colour: narrow (deep water) blue to wide (shallow) red. */
export function apertureColour(deg: number, min: number, max: number): string {
  const t = Math.min(1, Math.max(0, (deg - min) / Math.max(1e-6, max - min)));
  const hue = 240 - 240 * t;
  return `hsl(${hue}, 85%, 45%)`;
}
