// The Node package against the CLI on the same scene: every export
// byte-identical, summary.json equal but for the timings.
//   node tests/node-vs-cli.mjs   (env: SWATHPLAN = CLI binary, OUT, COUNTS)
import { execFileSync } from 'node:child_process';
import { mkdirSync, readdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { unzip } from './unzip.mjs';
import { createRequire } from 'node:module';
import { join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = resolve(fileURLToPath(new URL('.', import.meta.url)), '../..');
const cli = process.env.SWATHPLAN ?? join(root, 'target/release/swathplan');
const out = resolve(process.env.OUT ?? join(root, 'target/web-node-vs-cli'));
rmSync(out, { recursive: true, force: true });
mkdirSync(out, { recursive: true });
const wasm = createRequire(import.meta.url)(join(root, 'crate/wasm/pkg-node/swathplan_wasm.js'));

let passed = 0, failed = 0;
const check = (name, ok, detail = '') => {
  if (ok) passed++; else failed++;
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${name}${ok || !detail ? '' : `: ${detail}`}`);
};

// The scene from the wasm package, planned by both at 10 cm with a launch point.
const sc = wasm.scene('harbour', 0.5, undefined);
const tif = join(out, 'harbour.tif'), roi = join(out, 'roi.geojson');
writeFileSync(tif, sc.tif);
writeFileSync(roi, sc.roi);
const cliScene = join(out, 'cli_harbour.tif');
execFileSync(cli, ['scene', 'harbour', '--scale', '0.5', '--out', cliScene]);
check('scene() writes the same GeoTIFF as swathplan scene', readFileSync(cliScene).equals(Buffer.from(sc.tif)));

const start = [-1.9345, 43.3552];
const r = wasm.plan(readFileSync(tif), sc.roi, { resolutionM: 0.1, depthBreaks: [15], start, planner: 'mdnuc' });
const dir = join(out, 'cli');
execFileSync(cli, ['plan', '--dem', tif, '--roi', roi, '--resolution', '0.1', '--depth-breaks', '15', '--start', start.join(','), '--out', dir, '--quiet']);
const files = { kml: 'plan.kml', geojson: 'plan.geojson', lnw: 'plan.lnw', rtz: 'plan.rtz', waypoints: 'plan.waypoints', plan: 'plan.plan', csv: 'legs.csv', roi: 'roi.geojson', coverage: 'coverage.tif' };
for (const [f, name] of Object.entries(files)) {
  check(`exportPlan('${f}') equals the CLI's ${name}`, Buffer.from(wasm.exportPlan(f)).equals(readFileSync(join(dir, name))));
}
const strip = (s) => { const c = { ...s }; delete c.plan_ms; delete c.evaluate_ms; return JSON.stringify(c); };
const cliSummary = JSON.parse(readFileSync(join(dir, 'summary.json'), 'utf8'));
check('plan().summary equals summary.json (timings aside)', strip(r.summary) === strip(cliSummary));
check('plan().legs equals plan.geojson', JSON.stringify(r.legs) === JSON.stringify(JSON.parse(readFileSync(join(dir, 'plan.geojson'), 'utf8'))));

// Split into sorties (5 min, two vessels, launched at the start point):
// exportPlan('sorties') holds the CLI's vesselV/sortieSS files and
// sorties.csv, each byte for byte, and nothing else.
const rs = wasm.plan(readFileSync(tif), sc.roi, { resolutionM: 0.1, depthBreaks: [15], start, planner: 'mdnuc', enduranceMin: 5, vessels: 2, noSoundings: true });
const sdir = join(out, 'cli-sorties');
execFileSync(cli, ['plan', '--dem', tif, '--roi', roi, '--resolution', '0.1', '--depth-breaks', '15', '--start', start.join(','),
  '--endurance', '5', '--vessels', '2', '--no-soundings', '--out', sdir, '--quiet']);
// The sortie figures to 12 significant digits: sums over routed trips
// differ in the last bit between wasm and the native CLI (hypot); the
// rest of the summary, and every file, is compared exactly.
const digits12 = (v) => (typeof v === 'number' ? Number(v.toPrecision(12)) : Array.isArray(v) ? v.map(digits12) : v && typeof v === 'object' ? Object.fromEntries(Object.entries(v).map(([k, x]) => [k, digits12(x)])) : v);
const stripSorties = (x) => strip({ ...x, sorties: digits12(x.sorties) });
check('split plan: plan().summary equals summary.json (timings aside; sortie figures to 12 digits)', stripSorties(rs.summary) === stripSorties(JSON.parse(readFileSync(join(sdir, 'summary.json'), 'utf8'))));
const members = unzip(Buffer.from(wasm.exportPlan('sorties')));
const onDisk = ['sorties.csv', ...readdirSync(sdir).filter((d) => d.startsWith('vessel')).flatMap((v) =>
  readdirSync(join(sdir, v)).flatMap((k) => readdirSync(join(sdir, v, k)).map((f) => `${v}/${k}/${f}`)))].sort();
const names = Object.keys(members).sort();
check(`exportPlan('sorties') has the CLI's ${onDisk.length} sortie files`, JSON.stringify(names) === JSON.stringify(onDisk) && rs.summary.sorties.sorties >= 2, `${names} vs ${onDisk}`);
check("exportPlan('sorties') members equal the CLI's files", names.every((n) => members[n].equals(readFileSync(join(sdir, n)))));

// A mission too long for the autopilot: thinned to 30 items, the thinning
// re-scored where the thinned path departs (one thread in wasm), and the
// same files as the CLI's.
const rt = wasm.plan(readFileSync(tif), sc.roi, { resolutionM: 0.25, depthBreaks: [15], planner: 'mdnuc', maxWaypoints: 30, noSoundings: true });
const tdir = join(out, 'cli-thin');
execFileSync(cli, ['plan', '--dem', tif, '--roi', roi, '--resolution', '0.25', '--depth-breaks', '15', '--max-waypoints', '30', '--no-soundings', '--out', tdir, '--quiet']);
check('thinned mission: plan().summary equals summary.json (timings aside)', strip(rt.summary) === strip(JSON.parse(readFileSync(join(tdir, 'summary.json'), 'utf8'))) && rt.summary.thinning_tolerance_m > 0);
for (const [f, name] of [['waypoints', 'plan.waypoints'], ['plan', 'plan.plan']]) {
  check(`thinned mission: exportPlan('${f}') equals the CLI's ${name}`, Buffer.from(wasm.exportPlan(f)).equals(readFileSync(join(tdir, name))));
}

console.log(`\nnode vs CLI: ${passed} passed, ${failed} failed`);
if (process.env.COUNTS) writeFileSync(process.env.COUNTS, `${passed} ${failed} 0\n`);
process.exit(failed ? 1 : 0);
