// Benchmark (not a test): the wasm core under Node against the native CLI,
// plan + evaluate on the Medes Islands cove at 10 cm and the islands ROI at
// 25 cm, ratios in the same run; the single file's size; and, in Chromium,
// the time from the "Plan" click to the result drawn, against the native
// plan + evaluate of the same case.
//   node bench/bench.mjs        (after crate/wasm/build.sh and npm run build)
// env: SWATHPLAN (CLI, default target/release/swathplan), DATA (folder of
// the Medes files, default ../shared/data/medes_islands_10m), RUNS (3).
import { execFileSync } from 'node:child_process';
import { existsSync, readFileSync, mkdirSync, writeFileSync, statSync } from 'node:fs';
import { gzipSync } from 'node:zlib';
import { join, resolve } from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { createRequire } from 'node:module';

const root = resolve(fileURLToPath(new URL('.', import.meta.url)), '../..');
const data = process.env.DATA ?? resolve(root, '../shared/data/medes_islands_10m');
const cli = process.env.SWATHPLAN ?? join(root, 'target/release/swathplan');
const runs = Number(process.env.RUNS ?? 3);
const out = join(root, 'target/web-bench');
mkdirSync(out, { recursive: true });
const demPath = join(data, 'medes_islands_10m_elev.tif');
const lines = [];
const say = (s) => { console.log(s); lines.push(s); };

const html = join(root, 'web/dist/swathplan.html');
const size = statSync(html).size, gz = gzipSync(readFileSync(html), { level: 9 }).length;
say(`single file web/dist/swathplan.html: ${(size / 1e6).toFixed(2)} MB, ${(gz / 1e6).toFixed(2)} MB gzipped (targets 3 MB, 1 MB)`);
if (!existsSync(demPath)) {
  say(`Medes data not found in ${data}; skipping the timing benchmarks`);
  process.exit(0);
}

const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
const m = (xs, k) => median(xs.map((x) => x[k]));
const require = createRequire(import.meta.url);
const cores = require('node:os').cpus().length;
// The browser case (Medes islands, 25 cm) and the cove at 10 cm.
const cases = [
  { name: 'Medes cove, 10 cm', roi: 'roi_cove_wgs84.geojson', res: 0.1, shot: 'medes-cove.png' },
  { name: 'Medes islands, 25 cm', roi: 'roi_islands_wgs84.geojson', res: 0.25, shot: 'medes-islands.png' },
];
const wasm = require(join(root, 'crate/wasm/pkg-node/swathplan_wasm.js'));
const dem = readFileSync(demPath);
const ratios = [];
for (const c of cases) {
  const roiPath = join(data, c.roi);
  const args = ['--dem', demPath, '--roi', roiPath, '--resolution', String(c.res), '--beams', '256', '--depth-breaks', '15'];
  // Native: the CLI without --out (plan + evaluate, no files), summary on stdout.
  const nat = [];
  for (let i = 0; i < runs; i++) {
    const t0 = performance.now();
    const s = JSON.parse(execFileSync(cli, ['plan', ...args, '--json', '--quiet'], { encoding: 'utf8', maxBuffer: 1 << 26 }));
    nat.push({ wall: performance.now() - t0, plan: s.plan_ms, evaluate: s.evaluate_ms, cov: s.coverage_pct });
  }
  // wasm under Node: the same options through the JS API (GeoJSON export
  // only, so no autopilot thinning, like the CLI without --out).
  const roi = readFileSync(roiPath, 'utf8');
  const opts = { resolutionM: c.res, beams: 256, depthBreaks: [15], formats: ['geojson'] };
  const wa = [];
  for (let i = 0; i < runs; i++) {
    const t0 = performance.now();
    const r = wasm.plan(dem, roi, opts);
    wa.push({ wall: performance.now() - t0, plan: r.summary.plan_ms, evaluate: r.summary.evaluate_ms, cov: r.summary.coverage_pct });
  }
  say(`\n${c.name}, 256 beams, breaks at 15 m; median of ${runs} runs (this machine: ${cores} cores, shared)`);
  say('| | plan (ms) | evaluate (ms) | plan + evaluate (ms) | whole call (ms) | coverage % |');
  say('|---|---:|---:|---:|---:|---:|');
  for (const [name, xs] of [['native CLI', nat], ['wasm (Node)', wa]]) {
    say(`| ${name} | ${m(xs, 'plan').toFixed(1)} | ${m(xs, 'evaluate').toFixed(0)} | ${(m(xs, 'plan') + m(xs, 'evaluate')).toFixed(0)} | ${m(xs, 'wall').toFixed(0)} | ${xs[0].cov} |`);
  }
  const ratio = (m(wa, 'plan') + m(wa, 'evaluate')) / (m(nat, 'plan') + m(nat, 'evaluate'));
  say(`wasm / native, plan + evaluate: ${ratio.toFixed(2)}; whole call incl. reading: ${(m(wa, 'wall') / m(nat, 'wall')).toFixed(2)}`);
  say(`(native evaluates on ${require('node:os').availableParallelism?.() ?? '?'} threads, wasm on one)`);
  ratios.push({ c, nat });
}

// Chromium: "Plan" click to result drawn, from file://, against the native
// CLI's plan + evaluate of the same case (the browser / native).
const { chromium } = await import('playwright-core');
const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM ?? '/usr/bin/chromium',
  args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
try {
  for (const { c, nat } of ratios) {
    const page = await (await browser.newContext({ viewport: { width: 1400, height: 900 } })).newPage();
    await page.goto(pathToFileURL(html).href);
    await page.waitForSelector('body[data-ready="1"]', { timeout: 60_000 });
    await page.setInputFiles('#dem-file', demPath);
    await page.waitForFunction(() => document.getElementById('dem-info').textContent.startsWith('medes'), null, { timeout: 60_000 });
    await page.setInputFiles('#roi-file', join(data, c.roi));
    await page.fill('#opt-resolutionM', String(c.res));
    await page.fill('#opt-beams', '256');
    await page.fill('#opt-depthBreaks', '15');
    const times = [];
    for (let i = 0; i < runs; i++) {
      await page.evaluate(() => { delete document.getElementById('timing').dataset.ms; });
      await page.click('#run-plan');
      await page.waitForSelector('#timing[data-ms]', { timeout: 600_000 });
      times.push(Number(await page.getAttribute('#timing', 'data-ms')));
    }
    await page.screenshot({ path: join(out, c.shot) });
    const native = m(nat, 'plan') + m(nat, 'evaluate');
    say(`\nChromium, "Plan" click to result drawn (plan + evaluate + exports + drawing), ${c.name}: median ${median(times).toFixed(0)} ms of ${times.map((t) => t.toFixed(0)).join(', ')}; / native plan + evaluate ${native.toFixed(0)} ms: ${(median(times) / native).toFixed(2)}`);
    await page.close();
  }
} finally {
  await browser.close();
}
writeFileSync(join(out, 'results.md'), lines.join('\n') + '\n');
