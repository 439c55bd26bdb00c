// Browser tests: Debian's Chromium driven by playwright-core opens the
// single file web/dist/swathplan.html from file:// and uses it as a person
// would; the real `swathplan` CLI and GDAL's ogrinfo judge the results.
//   node tests/browser.mjs   (env: SWATHPLAN = path of the CLI binary,
//   OUT = output folder, default ../target/web-test; COUNTS = counts file)
import { chromium } from 'playwright-core';
import { execFileSync } from 'node:child_process';
import { mkdirSync, readFileSync, writeFileSync, existsSync, rmSync } from 'node:fs';
import { resolve, join } from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { inflateRawSync } from 'node:zlib';

const here = fileURLToPath(new URL('.', import.meta.url));
const root = resolve(here, '../..');
const out = resolve(process.env.OUT ?? join(root, 'target/web-test'));
const cli = process.env.SWATHPLAN ?? join(root, 'target/release/swathplan');
const html = join(root, 'web/dist/swathplan.html');
rmSync(out, { recursive: true, force: true });
mkdirSync(out, { recursive: true });

let passed = 0, failed = 0;
function check(name, ok, detail = '') {
  if (ok) { passed++; console.log(`ok   ${name}`); }
  else { failed++; console.log(`FAIL ${name}${detail ? `: ${detail}` : ''}`); }
}
const run = (cmd, args) => execFileSync(cmd, args, { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });

/** Members of a zip (our own writer: stored or deflated, no zip64). */
function unzip(buf) {
  const files = {};
  let eocd = buf.length - 22;
  while (buf.readUInt32LE(eocd) !== 0x06054b50) eocd--;
  let p = buf.readUInt32LE(eocd + 16);
  for (let n = buf.readUInt16LE(eocd + 10); n > 0; n--) {
    const method = buf.readUInt16LE(p + 10), size = buf.readUInt32LE(p + 20);
    const nameLen = buf.readUInt16LE(p + 28), extra = buf.readUInt16LE(p + 30), comment = buf.readUInt16LE(p + 32);
    const local = buf.readUInt32LE(p + 42);
    const name = buf.subarray(p + 46, p + 46 + nameLen).toString();
    const start = local + 30 + buf.readUInt16LE(local + 26) + buf.readUInt16LE(local + 28);
    const body = buf.subarray(start, start + size);
    files[name] = method === 8 ? inflateRawSync(body) : Buffer.from(body);
    p += 46 + nameLen + extra + comment;
  }
  return files;
}

// Fixtures from the CLI: the harbour scene (half size) and a broken TIFF.
const tif = join(out, 'harbour.tif');
run(cli, ['scene', 'harbour', '--scale', '0.5', '--out', tif, '--roi-out', join(out, 'harbour_roi.geojson')]);
const broken = join(out, 'broken.tif');
writeFileSync(broken, readFileSync(tif).subarray(0, 3000));

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM ?? '/usr/bin/chromium',
  args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
const context = await browser.newContext({ acceptDownloads: true, viewport: { width: 1400, height: 900 } });
const offending = [];
const local = (u) => /^(file|data|blob):/.test(u);
await context.route('**/*', (route) => {
  const u = route.request().url();
  if (local(u)) return route.continue();
  offending.push(u);
  return route.abort();
});
context.on('request', (r) => { if (!local(r.url())) offending.push(r.url()); });
const page = await context.newPage();
const consoleErrors = [];
page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
page.on('pageerror', (e) => consoleErrors.push(String(e)));

async function download(format, name) {
  const [d] = await Promise.all([page.waitForEvent('download'), page.click(`#downloads button[data-format="${format}"]`)]);
  const p = join(out, name ?? d.suggestedFilename());
  await d.saveAs(p);
  return p;
}

try {
  await page.goto(pathToFileURL(html).href);
  await page.waitForSelector('body[data-ready="1"]', { timeout: 60_000 });
  const planners = await page.$$eval('#opt-planner option', (os) => os.map((o) => o.value));
  check('planner list comes from the core', ['mdnuc', 'nuc', 'bf', 'mdbf'].every((p) => planners.includes(p)), planners.join(','));

  // 1. Load the raster through the file picker.
  await page.setInputFiles('#dem-file', tif);
  await page.waitForFunction(() => document.getElementById('dem-info').textContent.startsWith('harbour.tif:'), null, { timeout: 60_000 });
  const demInfo = await page.textContent('#dem-info');
  check('raster shown in its own CRS', /EPSG:25830/.test(demInfo), demInfo);
  await page.mouse.move(700, 450);
  await page.waitForTimeout(300);
  const box = await page.locator('#map').boundingBox();
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.waitForTimeout(200);
  const cursor = await page.textContent('#cursor');
  check('depth under the cursor', /depth \d+\.\d\d m|no data/.test(cursor), cursor);
  await page.screenshot({ path: join(out, '1-loaded.png') });

  // 2. Draw the ROI with mouse clicks on the map (raster fitted with 20 px padding).
  const side = Math.min(box.width, box.height) - 40;
  const px = (fx, fy) => [box.x + box.width / 2 + (fx - 0.5) * side, box.y + box.height / 2 + (fy - 0.5) * side];
  await page.click('#draw-roi');
  const ring = [[0.2, 0.45], [0.8, 0.4], [0.85, 0.85], [0.25, 0.9]];
  for (const [fx, fy] of ring) { const [x, y] = px(fx, fy); await page.mouse.click(x, y); await page.waitForTimeout(150); }
  { const [x, y] = px(...ring[0]); await page.mouse.click(x, y); }
  await page.waitForFunction(() => /1 polygon/.test(document.getElementById('roi-info').textContent), null, { timeout: 10_000 });
  await page.click('#draw-roi'); // leave drawing mode
  check('ROI drawn through the UI', true);
  // A hole (an island to leave out), drawn the same way.
  await page.click('#draw-hole');
  const hole = [[0.45, 0.6], [0.6, 0.6], [0.55, 0.72]];
  for (const [fx, fy] of hole) { const [x, y] = px(fx, fy); await page.mouse.click(x, y); await page.waitForTimeout(150); }
  { const [x, y] = px(...hole[0]); await page.mouse.click(x, y); }
  await page.waitForFunction(() => /1 hole/.test(document.getElementById('roi-info').textContent), null, { timeout: 10_000 });
  await page.click('#draw-hole');
  check('hole drawn inside the ROI', true);

  // 3. Settings and MDNUC.
  await page.selectOption('#opt-planner', 'mdnuc');
  await page.fill('#opt-resolutionM', '0.1');
  await page.fill('#opt-depthBreaks', '15');
  await page.screenshot({ path: join(out, '2-roi.png') });
  await page.click('#run-plan');
  await page.waitForSelector('#timing[data-ms]', { timeout: 300_000 });
  await page.screenshot({ path: join(out, '3-plan.png') });
  const ms = await page.getAttribute('#timing', 'data-ms');
  console.log(`plan click to result drawn (harbour, 10 cm): ${ms} ms`);
  const pageSummary = JSON.parse(await page.textContent('#summary-json'));
  const roiInput = await download('roi-input', 'roi_input.geojson');
  const cliDir = join(out, 'cli');
  run(cli, ['plan', '--dem', tif, '--roi', roiInput, '--planner', 'mdnuc', '--resolution', '0.1', '--depth-breaks', '15', '--out', cliDir, '--quiet']);
  const cliSummary = JSON.parse(readFileSync(join(cliDir, 'summary.json'), 'utf8'));
  const strip = (s) => { const c = { ...s }; delete c.plan_ms; delete c.evaluate_ms; return c; };
  check('page summary equals the CLI summary.json (timings aside)', JSON.stringify(strip(pageSummary)) === JSON.stringify(strip(cliSummary)),
    `page ${JSON.stringify(strip(pageSummary)).slice(0, 300)} vs cli ${JSON.stringify(strip(cliSummary)).slice(0, 300)}`);
  const cells = await page.$$eval('#stats td[data-key]', (tds) => tds.map((t) => [t.dataset.key, t.dataset.value]));
  const bad = cells.filter(([k, v]) => String(cliSummary[k] ?? '') !== v);
  check(`stats panel equals the CLI figures (${cells.length} values)`, cells.length >= 10 && bad.length === 0, JSON.stringify(bad));
  check('coverage is drawn', (await page.textContent('#legend')).includes('coverage gap'));
  check('legs table lists every leg', (await page.$$('#legs tr')).length === cliSummary.legs + 1);

  // 4. Downloads: KML and the shapefile zip, judged by ogrinfo and against the CLI's bytes.
  const kml = await download('kml');
  const kmlInfo = run('ogrinfo', ['-ro', '-al', '-so', kml]);
  check('KML opens in ogrinfo', /Feature Count: \d+/.test(kmlInfo), kmlInfo.slice(0, 200));
  check('KML is byte-identical to the CLI plan.kml', readFileSync(kml).equals(readFileSync(join(cliDir, 'plan.kml'))));
  const zip = await download('shp');
  const shpInfo = run('ogrinfo', ['-ro', '-al', '-so', `/vsizip/${zip}/plan.shp`]);
  const count = Number(/Feature Count: (\d+)/.exec(shpInfo)?.[1]);
  check('shapefile zip opens in ogrinfo with one feature per leg', count === cliSummary.legs, `${count} vs ${cliSummary.legs}`);
  const members = unzip(readFileSync(zip));
  const same = ['plan.shp', 'plan.shx', 'plan.dbf', 'plan.prj', 'plan.cpg'].every((n) => members[n] && members[n].equals(readFileSync(join(cliDir, n))));
  check('shapefile members are byte-identical to the CLI files', same, Object.keys(members).join(','));
  for (const [f, name] of [['geojson', 'plan.geojson'], ['lnw', 'plan.lnw'], ['waypoints', 'plan.waypoints'], ['plan', 'plan.plan'], ['csv', 'legs.csv'], ['coverage', 'coverage.tif']]) {
    const p = await download(f, `dl_${name}`);
    check(`${name} download is byte-identical to the CLI`, readFileSync(p).equals(readFileSync(join(cliDir, name))));
  }

  // 5. Compare mode: the same table as `swathplan compare` (timings aside).
  await page.click('#run-compare');
  await page.waitForSelector('#compare-section:not([hidden])', { timeout: 300_000 });
  await page.locator('#compare-section').scrollIntoViewIfNeeded();
  await page.screenshot({ path: join(out, '4-compare.png') });
  const md = await page.getAttribute('#compare', 'data-markdown');
  const cliMd = run(cli, ['compare', '--dem', tif, '--roi', roiInput, '--resolution', '0.1', '--depth-breaks', '15', '--quiet']);
  const noTimes = (t) => t.trim().split('\n').map((l) => l.split('|').slice(1, -3).join('|'));
  check('compare table equals swathplan compare (timings aside)', JSON.stringify(noTimes(md)) === JSON.stringify(noTimes(cliMd)), `${md}\nvs\n${cliMd}`);
  check('compare shows every planner', (await page.$$('#compare tr')).length === planners.length + 1);

  // 6. A broken TIFF: one readable line, and the app keeps working.
  await page.setInputFiles('#dem-file', broken);
  await page.waitForFunction(() => document.getElementById('error').textContent.length > 0, null, { timeout: 60_000 });
  const err = await page.textContent('#error');
  await page.screenshot({ path: join(out, '5-broken.png') });
  let cliErr = '';
  try { run(cli, ['plan', '--dem', broken, '--quiet']); } catch (e) { cliErr = String(e.stderr).trim(); }
  check('broken TIFF gives the CLI message, named', err.startsWith('broken.tif: ') && !err.includes('\n') && cliErr.endsWith(err.replace(/^broken\.tif/, '')), `${err} | ${cliErr}`);
  // Cancel a run (a slow one, at 2 cm): the worker is replaced and the next run works.
  await page.fill('#opt-resolutionM', '0.02');
  await page.click('#run-plan');
  await page.waitForFunction(() => /^(mesh|regions|tour|coverage|\w+) \d+ %/.test(document.getElementById('stage').textContent) && !document.getElementById('stage').textContent.startsWith('done'), null, { timeout: 60_000 });
  await page.click('#cancel');
  await page.waitForFunction(() => document.getElementById('error').textContent === 'Cancelled.', null, { timeout: 10_000 });
  check('a running plan can be cancelled', (await page.textContent('#stage')).startsWith('cancelled') && await page.locator('#stats-section').isHidden());
  await page.fill('#opt-resolutionM', '0.1');
  await page.click('#run-plan');
  await page.waitForFunction(() => document.getElementById('stage').textContent.startsWith('done'), null, { timeout: 300_000 });
  check('the app keeps working after the error', (await page.textContent('#error')) === '' && (await page.textContent('#dem-info')).startsWith('harbour.tif:'));

  // 7. The session survives a reload (IndexedDB).
  await page.reload();
  await page.waitForSelector('body[data-ready="1"]', { timeout: 60_000 });
  await page.waitForFunction(() => document.getElementById('dem-info').textContent.startsWith('harbour.tif:'), null, { timeout: 60_000 });
  const kept = (await page.inputValue('#opt-depthBreaks')) === '15' && /1 polygon/.test(await page.textContent('#roi-info'));
  check('reload restores raster, ROI and settings from IndexedDB', kept);
  await page.screenshot({ path: join(out, '6-reloaded.png') });

  check('no network request (only file:, data:, blob:)', offending.length === 0, offending.join(', '));
  check('no errors in the page console', consoleErrors.length === 0, consoleErrors.join(' | '));
} catch (e) {
  check('browser run', false, e.stack);
  await page.screenshot({ path: join(out, 'failure.png') }).catch(() => {});
} finally {
  await browser.close();
}
console.log(`\nweb browser tests: ${passed} passed, ${failed} failed`);
if (process.env.COUNTS) writeFileSync(process.env.COUNTS, `${passed} ${failed} 0\n`);
process.exit(failed ? 1 : 0);
