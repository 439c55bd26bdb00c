// The hostile-input catalogue (crate/testkit, the same manifest the
// CLI and QGIS tests run) through the wasm API under Node: every bad case
// throws one readable line naming the problem (never a wasm trap), every
// good one plans, with the expected note.
//   node tests/node-hostile.mjs   (env: HOSTILE = swathplan-hostile binary, OUT, COUNTS)
import { execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = resolve(fileURLToPath(new URL('.', import.meta.url)), '../..');
const gen = process.env.HOSTILE ?? join(root, 'target/release/swathplan-hostile');
const out = resolve(process.env.OUT ?? join(root, 'target/web-node-hostile'));
rmSync(out, { recursive: true, force: true });
mkdirSync(out, { recursive: true });
execFileSync(gen, [out]);
const { cases } = JSON.parse(readFileSync(join(out, 'manifest.json'), 'utf8'));
const wasm = createRequire(import.meta.url)(process.env.PKG_NODE ?? join(root, 'crate/wasm/pkg-node/swathplan_wasm.js'));

// CLI flag → wasm option (the CLI's flags in camelCase).
const num = Number;
const flags = {
  '--resolution': ['resolutionM', num],
  '--beams': ['beams', num],
  '--aperture-min': ['apertureMinDeg', num],
  '--aperture-max': ['apertureMaxDeg', num],
  '--aperture': ['apertureDeg', num],
  '--depth-breaks': ['depthBreaks', (v) => v.split(',').map(num)],
  '--min-depth': ['minDepthM', num],
  '--ping-rate-max': ['pingRateMaxHz', num],
  '--sound-speed': ['soundSpeedMs', num],
  '--run-in': ['runInM', num],
  '--run-out': ['runOutM', num],
  '--resume-from': ['resumeFrom', num],
  '--first-line': ['firstLine', (v) => (/^\d+$/.test(v) ? num(v) : v)],
  '--start': ['start', (v) => v.split(',').map(num)],
  '--crosslines': ['crosslinesPct', num],
  '--endurance': ['enduranceMin', num],
  '--vessels': ['vessels', num],
  '--reserve': ['reservePct', num],
  '--launch': ['launch', (v) => [v.split(',').map(num)]],
  '--values': ['values', String],
  '--crs': ['crs', String],
};

let passed = 0, failed = 0;
const check = (name, ok, detail = '') => {
  if (ok) passed++; else failed++;
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${name}${ok || !detail ? '' : `: ${detail}`}`);
};

for (const c of cases) {
  // The page passes the file names, so messages name the file like the CLI's.
  const options = { formats: ['geojson'], noSoundings: true, demName: c.dem, ...(c.roi ? { roiName: c.roi } : {}) };
  for (let i = 0; i < c.args.length; i += 2) {
    const [key, conv] = flags[c.args[i]];
    options[key] = conv(c.args[i + 1]);
  }
  // No-go areas go in as texts named like the files, as the page passes them.
  if (c.avoid?.length) options.avoid = c.avoid.map((f) => ({ name: f, text: readFileSync(join(out, f), 'utf8') }));
  const dem = readFileSync(join(out, c.dem));
  const roi = c.roi ? readFileSync(join(out, c.roi), 'utf8') : undefined;
  const needle = c.needle.toLowerCase();
  try {
    const r = wasm.plan(dem, roi, options);
    const notes = r.notes.join('\n').toLowerCase();
    check(`${c.name}: plans`, c.expect === 'ok' && r.summary.legs > 0 && notes.includes(needle),
      c.expect === 'ok' ? `notes ${JSON.stringify(r.notes)} lack '${c.needle}'` : 'planned, expected an error');
  } catch (e) {
    const msg = String(e?.message ?? e);
    const readable = !msg.includes('\n') && !/unreachable|panicked|RuntimeError/.test(msg);
    check(`${c.name}: ${msg.slice(0, 90)}`, c.expect === 'error' && readable && msg.toLowerCase().includes(needle),
      c.expect === 'error' ? `message lacks '${c.needle}' or is not one line` : `threw: ${msg}`);
  }
}
// The module still works after every failure above.
const sc = wasm.scene('harbour', 0.5, undefined);
check('the module still plans after the catalogue', wasm.plan(sc.tif, sc.roi, { noSoundings: true }).summary.legs > 0);

console.log(`\nwasm hostile catalogue: ${passed} passed, ${failed} failed`);
if (process.env.COUNTS) writeFileSync(process.env.COUNTS, `${passed} ${failed} 0\n`);
process.exit(failed ? 1 : 0);
