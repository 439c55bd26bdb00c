// The page: OpenLayers map in the raster's own CRS (proj4 definitions from
// the core), panels for inputs and settings, and a worker running the wasm.
import 'ol/ol.css';
import './style.css';
import Map from 'ol/Map';
import View from 'ol/View';
import ImageLayer from 'ol/layer/Image';
import VectorLayer from 'ol/layer/Vector';
import ImageStatic from 'ol/source/ImageStatic';
import VectorSource from 'ol/source/Vector';
import GeoJSON from 'ol/format/GeoJSON';
import KML from 'ol/format/KML';
import WKT from 'ol/format/WKT';
import Feature from 'ol/Feature';
import Point from 'ol/geom/Point';
import LineString from 'ol/geom/LineString';
import Polygon from 'ol/geom/Polygon';
import LinearRing from 'ol/geom/LinearRing';
import MultiPolygon from 'ol/geom/MultiPolygon';
import { Draw, Modify, Snap } from 'ol/interaction';
import { Style, Stroke, Fill, Text, Circle as CircleStyle } from 'ol/style';
import { register } from 'ol/proj/proj4';
import { get as getProjection, toLonLat, fromLonLat } from 'ol/proj';
import { ScaleLine, defaults as defaultControls } from 'ol/control';
import { intersects } from 'ol/extent';
import proj4 from 'proj4';
import Worker from './worker.ts?worker&inline';
import { depthCanvas, coverageCanvas, regionsCanvas, apertureColour, rampCss, REGION_COLOURS, type RasterInfo, type CoverageGrid } from './render';
import { loadSession, saveSession } from './store';
import type { Commands, Command, PlanResult, Summary, SafetySummary, SwathPlanOptions } from './api';

const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;

// ---------------------------------------------------------------- worker
let worker: Worker;
let nextId = 1;
const pending = new globalThis.Map<number, { resolve: (v: never) => void; reject: (e: Error) => void; onProgress?: (s: string, f: number) => void }>();

function startWorker() {
  worker = new Worker();
  worker.onerror = (e) => setError(`the planner worker failed: ${e.message || 'could not start'}`);
  worker.onmessage = (ev: MessageEvent) => {
    const m = ev.data;
    const p = pending.get(m.id);
    if (!p) return;
    if (m.type === 'progress') p.onProgress?.(m.stage, m.fraction);
    else {
      pending.delete(m.id);
      if (m.type === 'result') p.resolve(m.result as never);
      else p.reject(new Error(m.message));
    }
  };
}
startWorker();

function call<C extends Command>(cmd: C, args: Commands[C][0], onProgress?: (s: string, f: number) => void): Promise<Commands[C][1]> {
  const id = nextId++;
  return new Promise((resolve, reject) => {
    pending.set(id, { resolve: resolve as (v: never) => void, reject, onProgress });
    worker.postMessage({ id, cmd, args });
  });
}

function cancelAll() {
  worker.terminate();
  for (const p of pending.values()) p.reject(new Error('cancelled'));
  pending.clear();
  startWorker();
}

// ---------------------------------------------------------------- state
type State = {
  dem?: Uint8Array; demName?: string; prj?: string; raster?: RasterInfo;
  start: [number, number] | null; roiName?: string; lastRoiText?: string;
  /** The no-go areas sent with the last plan (for the 'no-go as drawn' download). */
  lastAvoid?: AvoidEntry[];
  defaults: SwathPlanOptions; planners: string[]; formats: string[];
  result?: PlanResult;
};
const state: State = { start: null, defaults: {}, planners: [], formats: [] };

// ---------------------------------------------------------------- map
const roiSource = new VectorSource();
/** No-go areas: each feature one polygon, with `area` (the entry's id) and `name`. */
const avoidSource = new VectorSource();
const footprintSource = new VectorSource();
const legsSource = new VectorSource();
const gatesSource = new VectorSource();
const startSource = new VectorSource();
/** Launch points (`opt-launch`), numbered; each in its vessel's colour when there is one per vessel. */
const launchSource = new VectorSource();
const depthLayer = new ImageLayer();
const regionsLayer = new ImageLayer({ visible: true });
const coverageLayer = new ImageLayer();

const roiStyle = new Style({ stroke: new Stroke({ color: '#ff8c00', width: 2.5 }), fill: new Fill({ color: 'rgba(255,140,0,0.06)' }) });

/** Red diagonal hatching over a red tint: a no-go area, unlike the orange ROI. */
function hatch(): CanvasPattern | string {
  const c = document.createElement('canvas');
  c.width = c.height = 10;
  const ctx = c.getContext('2d');
  if (!ctx) return 'rgba(215,25,32,0.3)';
  ctx.fillStyle = 'rgba(215,25,32,0.18)';
  ctx.fillRect(0, 0, 10, 10);
  ctx.strokeStyle = 'rgba(215,25,32,0.85)';
  ctx.lineWidth = 1.5;
  ctx.beginPath();
  for (const o of [-10, 0, 10]) { ctx.moveTo(o, 10); ctx.lineTo(o + 10, 0); }
  ctx.stroke();
  return ctx.createPattern(c, 'repeat') ?? 'rgba(215,25,32,0.3)';
}
const avoidFill = new Fill({ color: hatch() });
function avoidStyle(f: any) {
  return new Style({
    stroke: new Stroke({ color: '#d71920', width: 2 }),
    fill: avoidFill,
    text: new Text({ text: `no-go: ${f.get('name') ?? ''}`, font: 'bold 12px system-ui, sans-serif', fill: new Fill({ color: '#7a0010' }), stroke: new Stroke({ color: 'rgba(255,255,255,0.9)', width: 3 }), overflow: true }),
  });
}
const map = new Map({
  target: 'map',
  controls: defaultControls({ attribution: false }).extend([new ScaleLine()]),
  layers: [
    depthLayer,
    regionsLayer,
    coverageLayer,
    new VectorLayer({ source: footprintSource, style: new Style({ stroke: new Stroke({ color: '#555', width: 1, lineDash: [6, 4] }) }) }),
    new VectorLayer({ source: legsSource, style: legStyle }),
    new VectorLayer({ source: gatesSource, style: new Style({ stroke: new Stroke({ color: '#111', width: 5 }) }) }),
    new VectorLayer({ source: roiSource, style: roiStyle }),
    new VectorLayer({ source: avoidSource, style: avoidStyle }),
    new VectorLayer({ source: startSource, style: new Style({ image: new CircleStyle({ radius: 7, fill: new Fill({ color: '#ffeb3b' }), stroke: new Stroke({ color: '#000', width: 2 }) }) }) }),
    new VectorLayer({ source: launchSource, style: launchStyle }),
  ],
  view: new View({ center: [0, 0], zoom: 2 }),
});

/** A vessel's colour (1-based), the region palette as in plan.png. */
const vesselColour = (v: number) => REGION_COLOURS[(v - 1) % REGION_COLOURS.length];
/** A sortie's colour: its vessel's, sorties alternating in three shades (as plan.png). */
function sortieColour(vessel: number, sortie: number): string {
  const f = [1.0, 0.7, 1.25][(sortie - 1) % 3];
  const hex = vesselColour(vessel);
  const c = [1, 3, 5].map((i) => Math.max(0, Math.min(255, Math.round(parseInt(hex.slice(i, i + 2), 16) * f))));
  return `rgb(${c.join(',')})`;
}

function legStyle(f: any) {
  const p = f.getProperties();
  const s = state.result?.summary;
  // A plan split into sorties: each vessel's legs in its colour (transits dashed).
  if (s?.sorties && typeof p.vessel === 'number') {
    const c = sortieColour(p.vessel, typeof p.sortie === 'number' ? p.sortie : 1);
    return new Style({ stroke: p.logging ? new Stroke({ color: c, width: 2.5 }) : new Stroke({ color: c, width: 1.5, lineDash: [4, 4] }) });
  }
  if (!p.logging) return new Style({ stroke: new Stroke({ color: 'rgba(60,60,60,0.8)', width: 1.5, lineDash: [4, 4] }) });
  return new Style({ stroke: new Stroke({ color: apertureColour(p.aperture_deg, s?.aperture_min_deg ?? 10, s?.aperture_max_deg ?? 150), width: 2 }) });
}

function launchStyle(f: any) {
  const i: number = f.get('index');
  const perVessel = launchSource.getFeatures().length > 1;
  return new Style({
    image: new CircleStyle({ radius: 7, fill: new Fill({ color: perVessel ? vesselColour(i) : '#ffffff' }), stroke: new Stroke({ color: '#000', width: 2 }) }),
    text: new Text({ text: `L${i}`, offsetY: -14, font: 'bold 12px system-ui, sans-serif', fill: new Fill({ color: '#000' }), stroke: new Stroke({ color: 'rgba(255,255,255,0.9)', width: 3 }) }),
  });
}

const viewProj = () => map.getView().getProjection();

// ---------------------------------------------------------------- UI helpers
function setError(msg: string) { $('error').textContent = msg; }
function notes(list: string[]) { $('notes').textContent = list.join('\n'); }
function busy(on: boolean) {
  ($('run-plan') as HTMLButtonElement).disabled = on || !state.dem;
  ($('run-compare') as HTMLButtonElement).disabled = on || !state.dem;
  ($('cancel') as HTMLButtonElement).disabled = !on;
}
function onProgress(stage: string, f: number) {
  ($('progress') as HTMLProgressElement).value = f;
  $('stage').textContent = `${stage} ${(f * 100).toFixed(0)} %`;
}

// Inputs `opt-<key>`, key the option name; their defaults come from the core (`defaults()`).
const NUM_OPTS = ['beams', 'resolutionM', 'apertureMinDeg', 'apertureMaxDeg', 'draftM', 'tideM', 'speedMs', 'pingRateMaxHz', 'soundSpeedMs', 'bands', 'avoidBufferM', 'clearanceM', 'runInM', 'runOutM', 'turnRadiusM', 'resumeFrom', 'crosslinesPct', 'enduranceMin', 'enduranceKm', 'reservePct', 'vessels'] as const;

/** The launch points typed in `opt-launch` ("lon,lat; lon,lat"), or the
 * page's one line naming the entry that is not two numbers. Whether they
 * are on open water, on the raster and one per vessel is the core's to say. */
function parseLaunch(text = ($('opt-launch') as HTMLInputElement).value): { points: [number, number][]; error?: string } {
  const points: [number, number][] = [];
  for (const entry of text.split(/[;\n]/).map((e) => e.trim()).filter(Boolean)) {
    const n = entry.split(/[,\s]+/).filter(Boolean).map(Number);
    if (n.length !== 2 || !n.every(Number.isFinite)) {
      return { points, error: `launch "${entry}" is not lon,lat in degrees; give one lon,lat per vessel (or one for all) separated by ';', e.g. -1.9313,43.358` };
    }
    points.push([n[0], n[1]]);
  }
  return { points };
}


/** A fixed-angle sonar chosen: `apertureDeg` is sent instead of the limits (the core refuses both). */
function apertureFixed(): boolean {
  return ($('opt-apertureMode') as HTMLSelectElement).value === 'fixed';
}

/** Only the inputs of the chosen aperture kind are editable. */
function showApertureMode() {
  const fixed = apertureFixed();
  ($('opt-apertureDeg') as HTMLInputElement).disabled = !fixed;
  ($('opt-apertureMinDeg') as HTMLInputElement).disabled = fixed;
  ($('opt-apertureMaxDeg') as HTMLInputElement).disabled = fixed;
}

function readOptions(): SwathPlanOptions {
  const o: SwathPlanOptions = { planner: ($('opt-planner') as HTMLSelectElement).value as SwathPlanOptions['planner'] };
  const fixed = apertureFixed();
  for (const k of NUM_OPTS) {
    if (fixed && (k === 'apertureMinDeg' || k === 'apertureMaxDeg')) continue;
    const v = ($(`opt-${k}`) as HTMLInputElement).value.trim();
    if (v !== '') o[k] = Number(v);
  }
  // An empty fixed angle is sent as 0, which the core refuses naming apertureDeg.
  if (fixed) o.apertureDeg = Number(($('opt-apertureDeg') as HTMLInputElement).value.trim());
  const br = ($('opt-depthBreaks') as HTMLInputElement).value.trim();
  if (br !== '') { o.depthBreaks = br.split(/[,\s]+/).filter(Boolean).map(Number); delete o.bands; }
  if (state.start) o.start = state.start;
  const launch = parseLaunch();
  if (!launch.error && launch.points.length) o.launch = launch.points;
  // Line order: off unless asked (the core refuses a bad first line naming firstLine).
  if (($('opt-reverse') as HTMLInputElement).checked) o.reverse = true;
  if (($('opt-skipLanes') as HTMLInputElement).checked) o.skipLanes = true;
  const fl = ($('opt-firstLine') as HTMLInputElement).value.trim().toLowerCase();
  if (fl !== '') o.firstLine = (/^\d+$/.test(fl) ? Number(fl) : fl) as SwathPlanOptions['firstLine'];
  return o;
}

function writeOptions(o: SwathPlanOptions) {
  if (o.planner) ($('opt-planner') as HTMLSelectElement).value = o.planner;
  for (const k of NUM_OPTS) if (o[k] !== undefined && o[k] !== null) ($(`opt-${k}`) as HTMLInputElement).value = String(o[k]);
  const fixed = o.apertureDeg !== undefined && o.apertureDeg !== null;
  ($('opt-apertureMode') as HTMLSelectElement).value = fixed ? 'fixed' : 'range';
  ($('opt-apertureDeg') as HTMLInputElement).value = fixed ? String(o.apertureDeg) : '';
  showApertureMode();
  ($('opt-depthBreaks') as HTMLInputElement).value = o.depthBreaks ? o.depthBreaks.join(',') : '';
  ($('opt-reverse') as HTMLInputElement).checked = o.reverse === true;
  ($('opt-skipLanes') as HTMLInputElement).checked = o.skipLanes === true;
  ($('opt-firstLine') as HTMLInputElement).value = o.firstLine !== undefined && o.firstLine !== null ? String(o.firstLine) : '';
  ($('opt-launch') as HTMLInputElement).value = (o.launch ?? []).map((p) => p.join(',')).join('; ');
  drawLaunch();
}

function wasmOptions(avoid = avoidEntries()): SwathPlanOptions {
  return { ...readOptions(), demName: state.demName, roiName: state.roiName ?? 'drawn ROI', prj: state.prj, avoid };
}

/** The ROI as GeoJSON in WGS 84 (exactly what the core receives), or undefined. */
function roiText(): string | undefined {
  const fs = roiSource.getFeatures();
  if (fs.length === 0) return undefined;
  return new GeoJSON().writeFeatures(fs, { featureProjection: viewProj(), dataProjection: 'EPSG:4326', decimals: 8 });
}

// ---------------------------------------------------------------- no-go areas
type AvoidEntry = { name: string; text: string };
let nextArea = 1;

/** The no-go areas as the core receives them: one `{ name, text }` per
 * imported file or drawn polygon, text GeoJSON in WGS 84 (what the map shows). */
function avoidEntries(): AvoidEntry[] {
  const byArea = new globalThis.Map<number, { name: string; fs: Feature[] }>();
  for (const f of avoidSource.getFeatures()) {
    const id = f.get('area') as number;
    if (!byArea.has(id)) byArea.set(id, { name: f.get('name'), fs: [] });
    byArea.get(id)!.fs.push(new Feature(f.getGeometry()!.clone()));
  }
  return [...byArea.entries()].sort((a, b) => a[0] - b[0]).map(([, a]) => ({
    name: a.name,
    text: new GeoJSON().writeFeatures(a.fs, { featureProjection: viewProj(), dataProjection: 'EPSG:4326', decimals: 8 }),
  }));
}

/** Adds polygons as one no-go area (its name unique on the list). */
function addAvoid(name: string, polys: Feature[]) {
  const names = new Set(avoidSource.getFeatures().map((f) => f.get('name')));
  let n = name, k = 2;
  while (names.has(n)) n = `${name} (${k++})`;
  const id = nextArea++;
  for (const p of polys) { p.set('area', id); p.set('name', n); }
  avoidSource.addFeatures(polys);
}

function removeAvoid(id: number) {
  for (const f of avoidSource.getFeatures()) if (f.get('area') === id) avoidSource.removeFeature(f);
  avoidChanged();
}

function avoidChanged() {
  const areas = new globalThis.Map<number, { name: string; m2: number }>();
  for (const f of avoidSource.getFeatures()) {
    const id = f.get('area') as number;
    const a = areas.get(id) ?? { name: f.get('name'), m2: 0 };
    a.m2 += (f.getGeometry() as Polygon).getArea();
    areas.set(id, a);
  }
  const ul = $('avoid-list');
  ul.innerHTML = '';
  for (const [id, a] of [...areas.entries()].sort((x, y) => x[0] - y[0])) {
    const li = document.createElement('li');
    li.dataset.area = String(id);
    li.innerHTML = '<span class="sw"></span><span class="name"></span><span class="info"></span>';
    (li.querySelector('.name') as HTMLElement).textContent = a.name;
    (li.querySelector('.name') as HTMLElement).title = a.name;
    (li.querySelector('.info') as HTMLElement).textContent = `${a.m2 < 1e4 ? `${a.m2.toFixed(0)} m²` : `${(a.m2 / 1e4).toFixed(2)} ha`}`;
    const b = document.createElement('button');
    b.textContent = '✕'; b.title = `remove ${a.name}`; b.className = 'remove';
    b.onclick = () => removeAvoid(id);
    li.appendChild(b);
    ul.appendChild(li);
  }
  $('avoid-info').textContent = areas.size ? `${areas.size} no-go area(s): the plan keeps out of them by the buffer and the clearance.` : 'No no-go areas. Cables, moorings, restricted zones: import them or draw them (Draw: no-go area).';
  legend();
  saveSession({ avoid: avoidEntries() });
}

/** Polygons of a GeoJSON, KML or WKT file as map features; WKT is in the
 * raster's CRS and GeoJSON in WGS 84, as the core reads them. Throws one
 * line naming the file and the fix. */
function readPolygons(name: string, text: string, what: string): Feature[] {
  const kind = /\.kml$/i.test(name) || /^\s*</.test(text) ? 'KML' : /\.wkt$/i.test(name) || !/^\s*[{[]/.test(text) ? 'WKT' : 'GeoJSON';
  let feats: Feature[];
  try {
    feats = kind === 'KML' ? new KML({ extractStyles: false }).readFeatures(text, { featureProjection: viewProj() })
      : kind === 'WKT' ? new WKT().readFeatures(text, { dataProjection: viewProj(), featureProjection: viewProj() })
      : new GeoJSON().readFeatures(text, { featureProjection: viewProj() });
  } catch (e: any) {
    throw new Error(`${name}: not readable as ${kind} (${String(e?.message ?? e).split('\n')[0]}); give ${what} as GeoJSON, KML or WKT polygons`);
  }
  const out: Feature[] = [];
  for (const f of feats) {
    const g = f.getGeometry();
    if (g?.getType() === 'MultiPolygon') for (const p of (g as MultiPolygon).getPolygons()) out.push(new Feature(p));
    else if (g?.getType() === 'Polygon') out.push(new Feature(g));
  }
  if (out.length === 0) throw new Error(`${name}: no polygon in the file; give ${what} as Polygon/MultiPolygon features (GeoJSON, KML or WKT)`);
  return out;
}

/** Imports a file of no-go areas; on an error the list is left as it was. */
function importAvoid(name: string, text: string) {
  try {
    if (!state.raster) throw new Error(`${name}: load the depth raster first; the no-go areas are placed on it`);
    const polys = readPolygons(name, text, 'the no-go areas');
    const r = state.raster;
    const ext = [r.x0, r.y0 - r.height * r.dy, r.x0 + r.width * r.dx, r.y0];
    const off = polys.findIndex((p) => !intersects(p.getGeometry()!.getExtent(), ext));
    if (off >= 0) {
      const which = polys.length > 1 ? ` (polygon ${off + 1})` : '';
      throw new Error(`${name}: the no-go area${which} lies outside the depth raster; check its coordinates and CRS (GeoJSON is read as WGS 84 lon/lat, WKT in the raster's CRS EPSG:${r.epsg})`);
    }
    addAvoid(name, polys);
    avoidChanged();
    setError('');
  } catch (e: any) {
    setError(e.message);
  }
}

function roiChanged() {
  const t = roiText();
  $('roi-info').textContent = t ? `${roiSource.getFeatures().length} polygon(s), ${roiSource.getFeatures().reduce((n, f) => n + ((f.getGeometry() as Polygon).getLinearRingCount() - 1), 0)} hole(s)` : 'No ROI: the data footprint is planned.';
  saveSession({ roiGeoJson: t ?? '', roiName: state.roiName });
}

// ---------------------------------------------------------------- raster
async function openRaster(name: string, bytes: Uint8Array, prj?: string, restoring = false) {
  setError('');
  try {
    const info: RasterInfo = await call('loadRaster', { dem: bytes, options: { demName: name, prj } });
    state.dem = bytes; state.demName = name; state.prj = prj; state.raster = info;
    const code = `EPSG:${info.epsg}`;
    proj4.defs(code, info.proj4);
    register(proj4);
    const proj = getProjection(code)!;
    const extent = [info.x0, info.y0 - info.height * info.dy, info.x0 + info.width * info.dx, info.y0];
    const canvas = depthCanvas(info);
    depthLayer.setSource(new ImageStatic({ url: canvas.toDataURL(), imageExtent: extent, projection: proj, interpolate: false }));
    regionsLayer.setSource(null); coverageLayer.setSource(null);
    legsSource.clear(); gatesSource.clear();
    const oldProj = viewProj();
    const keepRoi = roiSource.getFeatures().map((f) => f.getGeometry()!.clone().transform(oldProj, proj));
    map.setView(new View({ projection: proj, center: [(extent[0] + extent[2]) / 2, (extent[1] + extent[3]) / 2] }));
    map.getView().fit(extent, { padding: [20, 20, 20, 20] });
    roiSource.clear();
    for (const g of keepRoi) roiSource.addFeature(new Feature(g));
    for (const f of avoidSource.getFeatures()) f.getGeometry()!.transform(oldProj, proj);
    footprintSource.clear();
    footprintSource.addFeatures(new GeoJSON().readFeatures(info.footprint, { dataProjection: 'EPSG:4326', featureProjection: proj }));
    if (state.start) drawStart();
    drawLaunch();
    $('dem-info').textContent = `${name}: ${info.width}×${info.height} cells of ${info.dx.toFixed(2)} m, ${info.crsName} (${code}), depth ${info.minM.toFixed(2)}–${info.maxM.toFixed(2)} m`;
    $('drop-hint').hidden = true;
    notes(info.notes);
    legend();
    busy(false);
    $('stats-section').hidden = true;
    $('compare-section').hidden = true;
    if (!restoring) saveSession({ demName: name, dem: bytes, prj });
  } catch (e: any) {
    setError(e.message);
  }
}

function legend() {
  const r = state.raster;
  if (!r) return;
  const s = state.result?.summary;
  let html = `<div><b>Depth (m)</b></div><div class="bar" style="background:${rampCss()}"></div><div style="display:flex;justify-content:space-between;width:200px"><span>${r.minM.toFixed(1)}</span><span>${r.maxM.toFixed(1)}</span></div>`;
  const areas = new Set(avoidSource.getFeatures().map((f) => f.get('area'))).size;
  if (areas) html += `<div><span class="sw" style="background:repeating-linear-gradient(45deg,#d71920 0 2px,rgba(215,25,32,.2) 2px 5px);border:1px solid #d71920"></span>no-go area${areas > 1 ? `s (${areas})` : ''}</div>`;
  if (s?.sorties) {
    html += '<div><b>Vessels</b> (sorties in shades, transits dashed)</div>';
    for (const v of s.sorties.vessels) html += `<div><span class="sw" style="background:${vesselColour(v.vessel)}"></span>vessel ${v.vessel}: ${v.sorties.length} sortie(s), ${min(v.duration_s)}</div>`;
  }
  if (s) {
    // Split into sorties the path is coloured by vessel; the aperture stays in the regions' lines.
    html += s.sorties ? '<div><b>Aperture per region</b></div>' : s.aperture_fixed_deg !== null
      ? `<div><b>Path aperture</b> (fixed ${s.aperture_fixed_deg}°)</div>`
      : `<div><b>Path aperture</b> (${s.aperture_min_deg}°–${s.aperture_max_deg}°)</div>`;
    for (const reg of s.regions) {
      html += `<div><span class="sw" style="background:${REGION_COLOURS[reg.id % REGION_COLOURS.length]};opacity:.5"></span>region ${reg.id}: ${reg.depth_min_m.toFixed(1)}–${reg.depth_max_m.toFixed(1)} m, <span style="color:${apertureColour(reg.aperture_deg, s.aperture_min_deg, s.aperture_max_deg)}">■</span> ${reg.aperture_deg.toFixed(1)}°</div>`;
    }
    html += `<div><span class="sw" style="background:#111"></span>gate <span class="sw" style="background:#ff00c8"></span>coverage gap <span class="sw" style="background:rgba(30,90,255,.5)"></span>overlap</div>`;
  }
  $('legend').innerHTML = html;
}

map.on('pointermove', (ev) => {
  const r = state.raster;
  if (!r) return;
  const [x, y] = ev.coordinate;
  const col = Math.floor((x - r.x0) / r.dx), row = Math.floor((r.y0 - y) / r.dy);
  const d = col >= 0 && row >= 0 && col < r.width && row < r.height ? r.depth[row * r.width + col] : NaN;
  const [lon, lat] = toLonLat(ev.coordinate, viewProj());
  $('cursor').textContent = `${Number.isFinite(d) ? `depth ${d.toFixed(2)} m` : 'no data'} · ${lon.toFixed(5)}, ${lat.toFixed(5)}`;
});

// ---------------------------------------------------------------- ROI drawing
let draw: Draw | null = null;
let mode: 'none' | 'roi' | 'hole' | 'start' | 'launch' = 'none';
const modify = new Modify({ source: roiSource });
modify.on('modifyend', roiChanged);
map.addInteraction(modify);
const modifyAvoid = new Modify({ source: avoidSource });
modifyAvoid.on('modifyend', avoidChanged);
map.addInteraction(modifyAvoid);
map.addInteraction(new Snap({ source: roiSource }));
map.addInteraction(new Snap({ source: avoidSource }));

/** "Draw: survey area / no-go area": what the Draw polygon button draws. */
const drawTarget = () => (($('draw-target-avoid') as HTMLInputElement).checked ? 'avoid' : 'roi');
let drawnAreas = 0;

function setMode(m: typeof mode) {
  if (draw) { map.removeInteraction(draw); draw = null; }
  mode = mode === m ? 'none' : m;
  for (const [id, k] of [['draw-roi', 'roi'], ['draw-hole', 'hole'], ['pick-start', 'start'], ['pick-launch', 'launch']] as const) $(id).classList.toggle('active', mode === k);
  if (mode === 'roi' || mode === 'hole') {
    const target = mode === 'roi' ? drawTarget() : 'hole';
    draw = new Draw({ type: 'Polygon', source: target === 'roi' ? roiSource : undefined });
    draw.on('drawend', (ev) => {
      if (target === 'avoid') {
        addAvoid(`drawn no-go ${++drawnAreas}`, [new Feature(ev.feature.getGeometry()!)]);
        setTimeout(avoidChanged, 0);
        return;
      }
      if (mode === 'hole') {
        const ring = (ev.feature.getGeometry() as Polygon).getCoordinates()[0];
        const host = roiSource.getFeatures().find((f) => f.getGeometry()!.intersectsCoordinate(ring[0]));
        if (host) (host.getGeometry() as Polygon).appendLinearRing(new LinearRing(ring));
        else setError('draw the hole inside an ROI polygon');
      }
      state.roiName = 'drawn ROI';
      setTimeout(roiChanged, 0);
    });
    map.addInteraction(draw);
  }
}
$('draw-roi').onclick = () => setMode('roi');
$('draw-hole').onclick = () => setMode('hole');
for (const id of ['draw-target-roi', 'draw-target-avoid']) {
  $(id).addEventListener('change', () => {
    ($('draw-hole') as HTMLButtonElement).disabled = drawTarget() === 'avoid';
    $('draw-roi').title = drawTarget() === 'avoid' ? 'Click the corners of a no-go area, double-click to finish' : 'Click the corners on the map, double-click to finish';
    if (mode === 'roi') { setMode('none'); setMode('roi'); } // restart drawing into the other layer
    else if (mode === 'hole' && drawTarget() === 'avoid') setMode('none');
  });
}
$('pick-start').onclick = () => setMode('start');
// Launch points: each click on the map adds one (vessel 1, 2, …) until the button is pressed again.
$('pick-launch').onclick = () => setMode('launch');
$('clear-launch').onclick = () => { ($('opt-launch') as HTMLInputElement).value = ''; launchChanged(); };
$('opt-launch').addEventListener('change', launchChanged);

function launchChanged() {
  const l = parseLaunch();
  setError(l.error ?? '');
  drawLaunch();
  saveSession({ options: readOptions() });
}

function drawLaunch() {
  launchSource.clear();
  if (!state.raster) return;
  const { points } = parseLaunch();
  points.forEach((p, i) => {
    const f = new Feature(new Point(fromLonLat(p, viewProj())));
    f.set('index', i + 1);
    launchSource.addFeature(f);
  });
}
$('clear-roi').onclick = () => { roiSource.clear(); state.roiName = undefined; roiChanged(); };

map.on('singleclick', (ev) => {
  if (mode === 'launch') {
    const [lon, lat] = toLonLat(ev.coordinate, viewProj());
    const input = $('opt-launch') as HTMLInputElement;
    const prev = input.value.trim().replace(/;\s*$/, '');
    input.value = `${prev ? `${prev}; ` : ''}${lon.toFixed(7)},${lat.toFixed(7)}`;
    launchChanged();
    return;
  }
  if (mode !== 'start') return;
  const [lon, lat] = toLonLat(ev.coordinate, viewProj());
  state.start = [Number(lon.toFixed(7)), Number(lat.toFixed(7))];
  drawStart();
  setMode('start');
  saveSession({ start: state.start });
});

function drawStart() {
  startSource.clear();
  if (!state.start) { $('start-info').textContent = 'start: a corner'; return; }
  startSource.addFeature(new Feature(new Point(fromLonLat(state.start, viewProj()))));
  $('start-info').textContent = `start: ${state.start[0].toFixed(5)}, ${state.start[1].toFixed(5)}`;
}

function importRoi(name: string, text: string) {
  try {
    const feats = readPolygons(name, text, 'the survey area');
    roiSource.clear();
    roiSource.addFeatures(feats);
    state.roiName = name;
    roiChanged();
    setError('');
  } catch (e: any) {
    setError(e.message);
  }
}

// ---------------------------------------------------------------- files
async function openFiles(files: FileList | File[]) {
  const list = Array.from(files);
  const prjFile = list.find((f) => /\.prj$/i.test(f.name));
  const prj = prjFile ? await prjFile.text() : undefined;
  for (const f of list) {
    if (/\.(tiff?|asc)$/i.test(f.name)) await openRaster(f.name, new Uint8Array(await f.arrayBuffer()), prj);
    else if (/\.(geo)?json$|\.kml$|\.wkt$/i.test(f.name)) importRoi(f.name, await f.text());
    else if (!/\.prj$/i.test(f.name)) setError(`${f.name}: not a GeoTIFF (.tif), ASCII grid (.asc), GeoJSON, KML or WKT file`);
  }
}
($('dem-file') as HTMLInputElement).onchange = (e) => openFiles((e.target as HTMLInputElement).files!);
($('roi-file') as HTMLInputElement).onchange = (e) => openFiles((e.target as HTMLInputElement).files!);

/** No-go files (picker, or dropped on the no-go panel): each one area. */
async function openAvoidFiles(files: FileList | File[]) {
  for (const f of Array.from(files)) {
    if (!/\.(geo)?json$|\.kml$|\.wkt$/i.test(f.name)) { setError(`${f.name}: not a GeoJSON, KML or WKT file; give the no-go areas as polygons in one of those`); return; }
    importAvoid(f.name, await f.text());
    if ($('error').textContent) return;
  }
}
($('avoid-file') as HTMLInputElement).onchange = async (e) => {
  const input = e.target as HTMLInputElement;
  await openAvoidFiles(input.files!);
  input.value = ''; // the same file can be picked again after removing it
};
const onAvoidPanel = (e: Event) => e.target instanceof Node && $('avoid-section').contains(e.target);
document.addEventListener('dragover', (e) => { e.preventDefault(); document.body.classList.add('dragging'); $('avoid-section').classList.toggle('dropping', onAvoidPanel(e)); });
document.addEventListener('dragleave', () => { document.body.classList.remove('dragging'); $('avoid-section').classList.remove('dropping'); });
document.addEventListener('drop', (e) => {
  e.preventDefault(); document.body.classList.remove('dragging'); $('avoid-section').classList.remove('dropping');
  if (!e.dataTransfer?.files.length) return;
  if (onAvoidPanel(e)) openAvoidFiles(e.dataTransfer.files);
  else openFiles(e.dataTransfer.files);
});

// ---------------------------------------------------------------- planning
function fmt(v: any, d = 2) { return typeof v === 'number' ? v.toFixed(d) : v == null ? '–' : String(v); }

const STATS: [keyof Summary, string, (v: any) => string][] = [
  ['planner', 'planner', String],
  ['coverage_pct', 'swath coverage', (v) => `${fmt(v)} %`],
  ['sounding_coverage_pct', 'sounding coverage', (v) => `${fmt(v)} %`],
  ['overlap_pct', 'overlap', (v) => `${fmt(v)} %`],
  ['gap_area_m2', 'gaps', (v) => `${fmt(v, 0)} m²`],
  ['path_length_m', 'path length', (v) => `${fmt(v, 0)} m`],
  ['survey_time_s', 'survey time', (v) => `${fmt(v / 60, 1)} min`],
  ['legs', 'legs', String],
  ['survey_legs', 'survey legs', String],
  ['aperture_changes', 'aperture changes', String],
  ['aperture_fixed_deg', 'fixed aperture', (v) => (v === null ? 'none (per depth)' : `${fmt(v, 1)}°`)],
  ['gates', 'gates', String],
  ['footprint_width_m', 'footprint W', (v) => `${fmt(v, 1)} m`],
  ['waypoints', 'autopilot items', (v) => fmt(v, 0)],
];

/** The safety check's figures (summary.safety) and the no-go areas (summary.avoid). */
function safetyRows(s: Summary): string {
  const f: SafetySummary = s.safety;
  const row = (key: string, label: string, value: unknown, text: string, bad = false) =>
    `<tr><td>${label}</td><td data-key="${key}" data-value="${value ?? ''}"${bad ? ' class="bad"' : ''}>${text}</td></tr>`;
  const ukc = f.min_depth_m == null ? null : f.min_depth_m - s.draft_m;
  let h = row('safety.min_depth_m', 'shallowest water on the path', f.min_depth_m, f.min_depth_m == null ? '–' : `${fmt(f.min_depth_m)} m (needs ≥ ${fmt(f.required_depth_m)} m)`, f.min_depth_m != null && f.min_depth_m < f.required_depth_m);
  h += row('safety.under_keel_m', 'minimum depth under keel', ukc, ukc == null ? '–' : `${fmt(ukc)} m (draft ${fmt(s.draft_m)} m)`);
  h += row('safety.closest_approach_m', 'closest approach to land, shallows, no-go', f.closest_approach_m,
    f.closest_approach_m == null ? 'nothing unsafe on the grid' : `${fmt(f.closest_approach_m, 1)} m (clearance ${fmt(f.clearance_m, 1)} m)`,
    f.closest_approach_m != null && f.closest_approach_m < f.clearance_m);
  h += row('safety.samples', 'samples checked', f.samples, `${f.samples} (≤ ${fmt(f.max_sample_spacing_m)} m apart)`);
  h += row('safety.runs_cut', 'repair', f.runs_cut, `${f.runs_cut} run(s) cut (${fmt(f.cut_m, 0)} m), ${f.reroutes} reroute(s), ${f.pieces_dropped} piece(s) dropped (${fmt(f.dropped_m, 0)} m)`, f.pieces_dropped > 0);
  for (const [i, a] of s.avoid.entries()) {
    h += `<tr class="avoid"><td>no-go: <span class="name"></span></td><td data-key="avoid.${i}.removed_m2" data-value="${a.removed_m2}">${fmt(a.area_m2, 0)} m², ${fmt(a.removed_m2, 0)} m² of survey area removed</td></tr>`;
  }
  if (s.avoid.length === 0) h += row('avoid', 'no-go areas', 0, 'none');
  return h;
}

const min = (s: number) => `${fmt(s / 60, 1)} min`;
const pct = (x: number) => `${fmt(100 * x, 0)} %`;

/** The sortie list of a split plan (summary.sorties): per vessel its
 * sorties (duration, legs, transit share), then the fleet's figures. */
function showSorties(s?: Summary) {
  const q = s?.sorties;
  $('sorties-section').hidden = !q;
  if (!q) { $('sorties').innerHTML = ''; $('sorties-info').textContent = ''; return; }
  const budget = [q.budget_s != null ? `${min(q.budget_s)}` : null, q.budget_m != null ? `${fmt(q.budget_m / 1000, 2)} km` : null].filter(Boolean).join(' and ');
  const info = $('sorties-info');
  info.textContent = `${q.vessels.length} vessel(s), ${q.sorties} sortie(s); makespan ${min(q.makespan_s)} (balance ${fmt(q.balance, 2)}), total ${min(q.total_s)}, transit ${pct(q.transit_share)}` +
    `${budget ? `; each sortie within ${budget} (endurance less ${fmt(q.reserve_pct, 0)} % reserve)` : ''}${q.cut_legs ? `; ${q.cut_legs} leg(s) cut at the budget` : ''}`;
  info.dataset.makespan = String(q.makespan_s);
  info.dataset.sorties = String(q.sorties);
  const share = (t: { transit_s: number; duration_s: number }) => pct(t.duration_s > 0 ? t.transit_s / t.duration_s : 0);
  let h = '<tr><th>vessel / sortie</th><th>duration</th><th title="legs (survey legs)">legs</th><th title="share of the time not logging">transit</th><th>leg ids</th></tr>';
  for (const v of q.vessels) {
    h += `<tr class="vessel" data-vessel="${v.vessel}" data-sorties="${v.sorties.length}" data-legs="${v.legs}" data-duration="${v.duration_s}"><td><span class="sw" style="background:${vesselColour(v.vessel)}"></span>vessel ${v.vessel} (${v.sorties.length})</td>` +
      `<td>${min(v.duration_s)}</td><td>${v.legs} (${v.survey_legs})</td><td>${share(v)}</td><td></td></tr>`;
    for (const t of v.sorties) {
      h += `<tr class="sortie" data-vessel="${v.vessel}" data-sortie="${t.sortie}" data-legs="${t.legs}" data-duration="${t.duration_s}" title="vessel${v.vessel}/sortie${String(t.sortie).padStart(2, '0')}/ in the sorties zip">` +
        `<td>sortie ${String(t.sortie).padStart(2, '0')}</td><td>${min(t.duration_s)}</td><td>${t.legs} (${t.survey_legs})</td><td>${share(t)}</td><td>${t.first_leg}–${t.last_leg}</td></tr>`;
    }
  }
  h += `<tr class="fleet"><td>makespan</td><td data-key="sorties.makespan_s" data-value="${q.makespan_s}">${min(q.makespan_s)}</td><td colspan="3">total ${min(q.total_s)}, unsplit ${min(q.unsplit_s)}</td></tr>`;
  $('sorties').innerHTML = h;
}

/** The no-go areas sent with the last plan, one feature each with its name. */
function avoidFileText(list: AvoidEntry[]): string {
  const features = list.flatMap((a) => (JSON.parse(a.text).features as any[]).map((f) => ({ ...f, properties: { name: a.name } })));
  return JSON.stringify({ type: 'FeatureCollection', features });
}

/** No result on the page: after an error or a cancel the last plan's
 * panel, lines and coverage no longer match the inputs. */
function clearResult() {
  state.result = undefined;
  $('stats-section').hidden = true;
  showSorties(undefined);
  legsSource.clear(); gatesSource.clear();
  regionsLayer.setSource(null); coverageLayer.setSource(null);
  notes(state.raster?.notes ?? []); // the raster's, not the last plan's
  legend();
}

function showResult(r: PlanResult, t0: number) {
  state.result = r;
  const s = r.summary;
  $('stats').innerHTML = STATS.map(([k, label, f]) => `<tr><td>${label}</td><td data-key="${k}" data-value="${s[k] ?? ''}">${s[k] === undefined ? '–' : f(s[k])}</td></tr>`).join('') +
    s.regions.map((g) => `<tr><td>region ${g.id}</td><td>${fmt(g.depth_min_m)}–${fmt(g.depth_max_m)} m, aperture ${fmt(g.aperture_deg)}°${g.clamped ? ' (clamped)' : ''}</td></tr>`).join('');
  $('safety').innerHTML = safetyRows(s);
  for (const [i, el] of Array.from($('safety').querySelectorAll('tr.avoid .name')).entries()) el.textContent = s.avoid[i].name;
  $('summary-json').textContent = JSON.stringify(s, null, 2);
  showSorties(s);
  const proj = viewProj();
  legsSource.clear();
  legsSource.addFeatures(new GeoJSON().readFeatures(r.legs, { dataProjection: 'EPSG:4326', featureProjection: proj }));
  gatesSource.clear();
  const g = r.regions.gates;
  for (let i = 0; i + 3 < g.length; i += 4) gatesSource.addFeature(new Feature(new LineString([[g[i], g[i + 1]], [g[i + 2], g[i + 3]]])));
  const ext = legsSource.getExtent();
  const tri = r.regions.triangles;
  const rext = [Infinity, Infinity, -Infinity, -Infinity];
  for (let i = 0; i < tri.length; i += 2) { rext[0] = Math.min(rext[0], tri[i]); rext[1] = Math.min(rext[1], tri[i + 1]); rext[2] = Math.max(rext[2], tri[i]); rext[3] = Math.max(rext[3], tri[i + 1]); }
  regionsLayer.setSource(tri.length ? new ImageStatic({ url: regionsCanvas(tri, r.regions.faceRegion, rext).toDataURL(), imageExtent: rext, projection: proj }) : null);
  const c: CoverageGrid | null = r.coverage;
  coverageLayer.setSource(c ? new ImageStatic({ url: coverageCanvas(c).toDataURL(), imageExtent: [c.x0, c.y0 - c.height * c.cellM, c.x0 + c.width * c.cellM, c.y0], projection: proj, interpolate: false }) : null);
  // Split into sorties: a last column, vessel/sortie of each leg.
  const split = !!s.sorties;
  $('legs').innerHTML = `<tr><th>leg</th><th>kind</th><th>region</th><th>set aperture</th><th>depth (m)</th><th>length (m)</th><th>heading</th>${split ? '<th title="vessel/sortie">sortie</th>' : ''}</tr>` +
    r.legs.features.map((f) => { const p = f.properties; return `<tr><td>${p.leg_id}</td><td>${p.logging ? 'survey' : 'transit'}</td><td>${p.region ?? '–'}</td><td>${fmt(p.aperture_deg, 1)}°</td><td>${fmt(p.depth_min_m, 1)}–${fmt(p.depth_max_m, 1)}</td><td>${fmt(p.length_m, 0)}</td><td>${fmt(p.heading_deg, 1)}°</td>${split ? `<td class="sortie">${p.vessel ?? '–'}/${p.sortie ?? '–'}</td>` : ''}</tr>`; }).join('');
  $('downloads').innerHTML = '';
  for (const f of state.formats) {
    const b = document.createElement('button');
    b.textContent = f; b.dataset.format = f;
    b.onclick = () => download(f);
    $('downloads').appendChild(b);
  }
  if (s.sorties) {
    const z = document.createElement('button');
    z.textContent = 'sorties (zip)'; z.dataset.format = 'sorties';
    z.title = `${s.sorties.sorties} sortie(s): vesselV/sortieSS/ route and autopilot files and sorties.csv, as swathplan plan --out writes them`;
    z.onclick = () => download('sorties');
    $('downloads').appendChild(z);
  }
  const b = document.createElement('button');
  b.textContent = 'roi as drawn'; b.dataset.format = 'roi-input';
  b.onclick = () => save(new TextEncoder().encode(state.lastRoiText ?? ''), 'roi_input.geojson');
  $('downloads').appendChild(b);
  const avoid = state.lastAvoid ?? [];
  if (avoid.length) {
    const a = document.createElement('button');
    a.textContent = 'no-go as drawn'; a.dataset.format = 'avoid-input';
    a.title = `${avoid.length} no-go area(s) as the planner received them (GeoJSON, WGS 84)`;
    a.onclick = () => save(new TextEncoder().encode(avoidFileText(avoid)), 'avoid_input.geojson');
    $('downloads').appendChild(a);
  }
  $('stats-section').hidden = false;
  notes(r.notes);
  legend();
  // Zoom to the planned area.
  const area = new VectorSource({ features: new GeoJSON().readFeatures(r.roi, { dataProjection: 'EPSG:4326', featureProjection: proj }) }).getExtent();
  const fitTo = area && Number.isFinite(area[0]) ? area : ext;
  if (fitTo && Number.isFinite(fitTo[0])) map.getView().fit(fitTo, { padding: [40, 40, 40, 40] });
  map.once('rendercomplete', () => {
    const ms = performance.now() - t0;
    $('timing').textContent = `plan click to drawn: ${ms.toFixed(0)} ms`;
    $('timing').dataset.ms = ms.toFixed(0);
  });
  map.render();
}

const FILE_NAMES: Record<string, string> = { shp: 'plan_shp.zip', kml: 'plan.kml', geojson: 'plan.geojson', lnw: 'plan.lnw', rtz: 'plan.rtz', waypoints: 'plan.waypoints', plan: 'plan.plan', csv: 'legs.csv', sorties: 'sorties.zip', summary: 'summary.json', roi: 'roi.geojson', coverage: 'coverage.tif', png: 'plan.png' };

function save(bytes: Uint8Array, name: string) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(new Blob([bytes as BlobPart]));
  a.download = name;
  a.click();
  setTimeout(() => URL.revokeObjectURL(a.href), 10_000);
}

async function download(format: string) {
  try {
    save(await call('export', { format }), FILE_NAMES[format] ?? `plan.${format}`);
  } catch (e: any) { setError(e.message); }
}

async function runPlan() {
  if (!state.dem) return;
  const t0 = performance.now();
  const launch = parseLaunch();
  if (launch.error) { clearResult(); setError(launch.error); return; }
  setError(''); busy(true);
  const roi = roiText();
  const avoid = avoidEntries();
  saveSession({ options: readOptions(), start: state.start });
  try {
    const r = await call('plan', { dem: state.dem, roi, options: wasmOptions(avoid) }, onProgress);
    onProgress('done', 1);
    state.lastRoiText = roi; state.lastAvoid = avoid;
    showResult(r, t0);
  } catch (e: any) {
    clearResult();
    if (e.message !== 'cancelled') onProgress('failed', 0);
    setError(e.message === 'cancelled' ? 'Cancelled.' : e.message);
  } finally { busy(false); }
}

async function runCompare() {
  if (!state.dem) return;
  setError(''); busy(true);
  try {
    const r = await call('compare', { dem: state.dem, roi: roiText(), options: wasmOptions() }, onProgress);
    onProgress('done', 1);
    const lines = r.table.trim().split('\n').filter((l, i) => i !== 1);
    const cells = (l: string) => l.split('|').slice(1, -1).map((c) => c.trim());
    $('compare').innerHTML = lines.map((l, i) => `<tr>${cells(l).map((c) => (i === 0 ? `<th>${c}</th>` : `<td>${c}</td>`)).join('')}</tr>`).join('');
    $('compare').dataset.markdown = r.table;
    $('compare-section').hidden = false;
  } catch (e: any) {
    setError(e.message === 'cancelled' ? 'Cancelled.' : e.message);
  } finally { busy(false); }
}

$('run-plan').onclick = runPlan;
$('run-compare').onclick = runCompare;
// The worker is stopped and a fresh one started; the last result lived in
// the old one, so its panel (and downloads) go too.
$('cancel').onclick = () => { cancelAll(); busy(false); onProgress('cancelled', 0); clearResult(); };
$('opt-apertureMode').addEventListener('change', showApertureMode);
for (const el of document.querySelectorAll('#side input, #side select')) el.addEventListener('change', () => saveSession({ options: readOptions() }));

// ---------------------------------------------------------------- start
(async () => {
  const info = await call('info', {});
  state.planners = info.planners; state.formats = info.formats; state.defaults = info.defaults;
  const sel = $('opt-planner') as HTMLSelectElement;
  for (const p of info.capabilities.planners) { const o = new Option(p.label, p.name); o.title = p.description; sel.add(o); }
  writeOptions(info.defaults);
  const s = await loadSession();
  if (s.options) writeOptions({ ...info.defaults, ...s.options });
  state.start = s.start ?? null;
  if (s.dem && s.demName) await openRaster(s.demName, s.dem, s.prj, true);
  if (s.roiGeoJson) { state.roiName = s.roiName; importRoi(s.roiName ?? 'saved ROI', s.roiGeoJson); }
  if (s.avoid?.length && state.raster) {
    for (const a of s.avoid) { try { addAvoid(a.name, readPolygons(a.name, a.text, 'the no-go areas')); } catch { /* a stale entry is dropped */ } }
    avoidChanged();
  }
  document.body.dataset.ready = '1';
})().catch((e) => setError(String(e?.message ?? e)));


// For the browser tests and the benchmark: read-only hooks into the page.
(window as any).swathplan = { map, state, lonLat: (c: number[]) => toLonLat(c, viewProj()), fromLonLat: (c: number[]) => fromLonLat(c, viewProj()), launchCount: () => launchSource.getFeatures().length, proj4 };
