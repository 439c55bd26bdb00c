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
import { unzip } from './unzip.mjs';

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

  // 5b. A fixed-angle sonar: every leg at 120°, the summary as the CLI's with --aperture 120.
  await page.selectOption('#opt-apertureMode', 'fixed');
  check('fixed aperture disables the limits', await page.isDisabled('#opt-apertureMinDeg') && await page.isDisabled('#opt-apertureMaxDeg') && !(await page.isDisabled('#opt-apertureDeg')));
  await page.fill('#opt-apertureDeg', '120');
  await page.click('#run-plan');
  await page.waitForFunction(() => { try { return JSON.parse(document.getElementById('summary-json').textContent).aperture_fixed_deg === 120; } catch { return false; } }, null, { timeout: 300_000 });
  const fixedSummary = JSON.parse(await page.textContent('#summary-json'));
  const cliFixed = join(out, 'cli-fixed');
  run(cli, ['plan', '--dem', tif, '--roi', roiInput, '--planner', 'mdnuc', '--resolution', '0.1', '--depth-breaks', '15', '--aperture', '120', '--out', cliFixed, '--quiet']);
  const cliFixedSummary = JSON.parse(readFileSync(join(cliFixed, 'summary.json'), 'utf8'));
  check('fixed aperture: page summary equals the CLI with --aperture 120 (timings aside)', JSON.stringify(strip(fixedSummary)) === JSON.stringify(strip(cliFixedSummary)),
    `page ${JSON.stringify(strip(fixedSummary)).slice(0, 300)} vs cli ${JSON.stringify(strip(cliFixedSummary)).slice(0, 300)}`);
  const legApertures = await page.$$eval('#legs tr td:nth-child(4)', (tds) => tds.map((t) => t.textContent));
  check('fixed aperture: every leg is set to 120°', legApertures.length === fixedSummary.legs && legApertures.every((a) => a === '120.0°'), JSON.stringify(legApertures.slice(0, 5)));
  await page.selectOption('#opt-apertureMode', 'range');

  // 5c. Sorties and a fleet of two: endurance, vessels and a launch point
  // picked on the map; the sortie list against the summary and the CLI,
  // the sorties zip against the CLI's folders, byte for byte.
  const sortieDefaults = await page.evaluate(() => window.swathplan.state.defaults);
  check('sortie inputs show the core defaults (reserve, vessels; endurance off)',
    Number(await page.inputValue('#opt-reservePct')) === sortieDefaults.reservePct && Number(await page.inputValue('#opt-vessels')) === sortieDefaults.vessels &&
    (await page.inputValue('#opt-enduranceMin')) === '' && (await page.inputValue('#opt-enduranceKm')) === '' && (await page.inputValue('#opt-launch')) === '',
    `${await page.inputValue('#opt-reservePct')} ${await page.inputValue('#opt-vessels')} vs ${JSON.stringify(sortieDefaults)}`);
  // The launch point: the first point of the last plan (on safe water), clicked on the map.
  const launchPx = await page.evaluate(() => {
    const { map, state } = window.swathplan;
    const f = state.result.legs.features.find((x) => x.properties.logging);
    const l = f.geometry.type === 'LineString' ? f.geometry.coordinates : f.geometry.coordinates[0];
    // The middle of its first segment: on the line, away from the ROI's edge.
    const c = [(l[0][0] + l[1][0]) / 2, (l[0][1] + l[1][1]) / 2];
    return map.getPixelFromCoordinate(window.swathplan.fromLonLat(c));
  });
  const mapBox = await page.locator('#map').boundingBox();
  await page.click('#pick-launch');
  await page.mouse.click(mapBox.x + launchPx[0], mapBox.y + launchPx[1]);
  await page.waitForFunction(() => document.getElementById('opt-launch').value !== '', null, { timeout: 10_000 });
  await page.click('#pick-launch'); // leave picking mode
  const launchText = await page.inputValue('#opt-launch');
  check('launch point picked on the map', /^-?\d+\.\d+,-?\d+\.\d+$/.test(launchText) && (await page.evaluate(() => window.swathplan.launchCount())) === 1, launchText);
  await page.fill('#opt-enduranceMin', '5');
  await page.fill('#opt-vessels', '2');
  await page.click('#run-plan');
  await page.waitForSelector('#sorties-section:not([hidden])', { timeout: 300_000 });
  await page.waitForSelector('#timing[data-ms]', { timeout: 60_000 });
  const splitSummary = JSON.parse(await page.textContent('#summary-json'));
  const q = splitSummary.sorties;
  const rows = await page.$$eval('#sorties tr.sortie', (trs) => trs.map((t) => [Number(t.dataset.vessel), Number(t.dataset.sortie), Number(t.dataset.legs), Number(t.dataset.duration)]));
  const vesselRows = await page.$$eval('#sorties tr.vessel', (trs) => trs.map((t) => [Number(t.dataset.vessel), Number(t.dataset.sorties), Number(t.dataset.legs)]));
  const want = q ? q.vessels.flatMap((v) => v.sorties.map((t) => [v.vessel, t.sortie, t.legs, t.duration_s])) : [];
  check('sortie list: one row per sortie of the summary, with its legs and duration',
    q && q.vessels.length === 2 && rows.length === q.sorties && q.sorties >= 3 && JSON.stringify(rows) === JSON.stringify(want),
    `${JSON.stringify(rows)} vs ${JSON.stringify(want)}`);
  check('sortie list: per vessel its sortie count and legs, and the makespan',
    JSON.stringify(vesselRows) === JSON.stringify(q.vessels.map((v) => [v.vessel, v.sorties.length, v.legs])) &&
    Number(await page.getAttribute('#sorties-info', 'data-makespan')) === q.makespan_s && /makespan/.test(await page.textContent('#sorties-info')),
    JSON.stringify(vesselRows));
  const legSorties = await page.$$eval('#legs td.sortie', (tds) => tds.map((t) => t.textContent));
  const wantLegSorties = await page.evaluate(() => window.swathplan.state.result.legs.features.map((f) => `${f.properties.vessel}/${f.properties.sortie}`));
  check('legs table: each leg\'s vessel/sortie', legSorties.length === splitSummary.legs && JSON.stringify(legSorties) === JSON.stringify(wantLegSorties), JSON.stringify(legSorties.slice(0, 5)));
  check('the legend shows the vessels', /vessel 1:.*vessel 2:/s.test(await page.textContent('#legend')));
  check('every sortie within the endurance less the reserve', q.vessels.every((v) => v.sorties.every((t) => t.duration_s <= q.budget_s + 1e-6)) && Math.abs(q.budget_s - 5 * 60 * (1 - q.reserve_pct / 100)) < 1e-6, JSON.stringify(q && q.budget_s));
  await page.locator('#sorties-section').scrollIntoViewIfNeeded();
  await page.screenshot({ path: join(out, '4b-sorties.png') });
  const roiSplit = await download('roi-input', 'roi_split.geojson');
  const cliSplit = join(out, 'cli-sorties');
  run(cli, ['plan', '--dem', tif, '--roi', roiSplit, '--planner', 'mdnuc', '--resolution', '0.1', '--depth-breaks', '15',
    '--endurance', '5', '--vessels', '2', '--launch', launchText, '--out', cliSplit, '--quiet']);
  const cliSplitSummary = JSON.parse(readFileSync(join(cliSplit, 'summary.json'), 'utf8'));
  // The sortie figures to 12 significant digits: sums over routed trips
  // differ in the last bit between wasm and the native CLI (hypot); every
  // other key, and every file, is compared exactly.
  const digits12 = (v) => (typeof v === 'number' ? Number(v.toPrecision(12)) : Array.isArray(v) ? v.map(digits12) : v && typeof v === 'object' ? Object.fromEntries(Object.entries(v).map(([k, x]) => [k, digits12(x)])) : v);
  const stripSorties = (x) => ({ ...strip(x), sorties: digits12(x.sorties) });
  check('sorties: page summary equals the CLI with --endurance 5 --vessels 2 --launch (timings aside; sortie figures to 12 digits)', JSON.stringify(stripSorties(splitSummary)) === JSON.stringify(stripSorties(cliSplitSummary)),
    `page ${JSON.stringify(splitSummary.sorties).slice(0, 300)} vs cli ${JSON.stringify(cliSplitSummary.sorties).slice(0, 300)}`);
  const zipPath = await download('sorties');
  const entries = unzip(readFileSync(zipPath));
  const names = Object.keys(entries).sort();
  const cliNames = ['sorties.csv'];
  for (const v of cliSplitSummary.sorties.vessels) for (const t of v.sorties) {
    const dir = `vessel${v.vessel}/sortie${String(t.sortie).padStart(2, '0')}`;
    for (const f of ['plan.rtz', 'plan.lnw', 'legs.csv', 'plan.waypoints', 'plan.plan']) if (existsSync(join(cliSplit, dir, f))) cliNames.push(`${dir}/${f}`);
  }
  cliNames.sort();
  check('sorties.zip: named sorties.zip, the CLI\'s vesselV/sortieSS files and sorties.csv', zipPath.endsWith('sorties.zip') && JSON.stringify(names) === JSON.stringify(cliNames) && names.length === 5 * q.sorties + 1,
    `${names.join(',')} vs ${cliNames.join(',')}`);
  const differ = names.filter((n) => !entries[n].equals(readFileSync(join(cliSplit, n))));
  check('sorties.zip members are byte-identical to the CLI files', differ.length === 0, differ.join(','));

  // Bad sortie settings: the core's one line naming the option key, no
  // result and no download left on the page.
  const refused = async (what, re) => {
    await page.click('#run-plan');
    await page.waitForFunction(() => document.getElementById('error').textContent.length > 0, null, { timeout: 300_000 });
    const e = await page.textContent('#error');
    const gone = await page.locator('#stats-section').isHidden() && (await page.evaluate(() => window.swathplan.state.result === undefined)) &&
      (await page.locator('#downloads button[data-format="sorties"]').isVisible()) === false;
    check(`${what}: one line naming the setting, nothing to download`, re.test(e) && !e.includes('\n') && /; give /.test(e) && gone, e);
    return e;
  };
  await page.fill('#opt-vessels', '0');
  await refused('vessels 0', /^vessel count 0 .*give vessels /);
  await page.fill('#opt-vessels', '2');
  await page.fill('#opt-enduranceMin', '0.2');
  await refused('endurance too short', /^endurance 0\.2 min is too short.*give enduranceMin /);
  await page.fill('#opt-enduranceMin', '5');
  await page.fill('#opt-launch', '0,0');
  await refused('launch outside the raster', /^launch point 1 is outside the raster; give launch /);
  // A launch point on land: a land cell of the raster (negative depth or no data), by its lon/lat.
  const landLonLat = await page.evaluate(() => {
    const { state, proj4 } = window.swathplan;
    const r = state.raster;
    for (let row = 0; row < r.height; row += 3) for (let col = 0; col < r.width; col += 3) {
      const d = r.depth[row * r.width + col];
      if (!(d > 0)) return proj4(`EPSG:${r.epsg}`, 'EPSG:4326', [r.x0 + (col + 0.5) * r.dx, r.y0 - (row + 0.5) * r.dy]);
    }
    return null;
  });
  if (landLonLat) {
    await page.fill('#opt-launch', `${landLonLat[0].toFixed(7)},${landLonLat[1].toFixed(7)}`);
    await refused('launch on land', /^launch point 1 is on land.*give launch /);
  } else check('launch on land (a land cell in the scene)', false, 'no land cell found');
  await page.fill('#opt-launch', 'west quay');
  await page.click('#run-plan');
  const typo = await page.textContent('#error');
  check('a launch entry that is not lon,lat: one line naming it', /^launch "west quay" is not lon,lat.*; give /.test(typo) && await page.locator('#stats-section').isHidden(), typo);
  await page.screenshot({ path: join(out, '4c-sorties-refused.png') });
  // Back to one unsplit plan for the rest (the settings are kept in the session).
  await page.click('#clear-launch');
  await page.fill('#opt-enduranceMin', '');
  await page.fill('#opt-vessels', String(sortieDefaults.vessels));
  await page.click('#run-plan');
  await page.waitForFunction(() => document.getElementById('stage').textContent.startsWith('done'), null, { timeout: 300_000 });
  check('cleared sortie settings plan one unsplit plan again', (await page.textContent('#error')) === '' && JSON.parse(await page.textContent('#summary-json')).sorties === undefined &&
    await page.locator('#sorties-section').isHidden() && (await page.locator('#downloads button[data-format="sorties"]').count()) === 0);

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

  // 8. No-go areas: a cable corridor across the harbour channel.
  await page.waitForFunction(() => /1 polygon/.test(document.getElementById('roi-info').textContent), null, { timeout: 10_000 });
  const frame = await page.evaluate(() => {
    const { state, proj4 } = window.swathplan;
    const r = state.raster;
    const code = `EPSG:${r.epsg}`;
    return { code, sw: [r.x0, r.y0 - r.height * r.dy], side: r.width * r.dx };
  });
  // Local metres from the raster's south-west corner (175 m square at scale
  // 0.5): the channel runs north–south at x ≈ 75–108 m; the corridor crosses
  // it between the drawn ROI's hole (y ≤ 70 m) and its north edge.
  const corridor = [[55, 78], [130, 78], [130, 86], [55, 86], [55, 78]];
  const toLonLat = (pts) => page.evaluate(({ pts, code, sw }) => pts.map(([x, y]) => window.swathplan.proj4(code, 'EPSG:4326', [sw[0] + x, sw[1] + y])), { pts, ...frame });
  const fc = (rings) => JSON.stringify({ type: 'FeatureCollection', features: rings.map((r) => ({ type: 'Feature', properties: {}, geometry: { type: 'Polygon', coordinates: [r] } })) });
  const nogoFile = join(out, 'channel_nogo.geojson');
  writeFileSync(nogoFile, fc([await toLonLat(corridor)]));
  const defaults = await page.evaluate(() => window.swathplan.state.defaults);
  check('avoid buffer and clearance inputs show the core defaults',
    Number(await page.inputValue('#opt-avoidBufferM')) === defaults.avoidBufferM && Number(await page.inputValue('#opt-clearanceM')) === defaults.clearanceM,
    `${await page.inputValue('#opt-avoidBufferM')} ${await page.inputValue('#opt-clearanceM')} vs ${JSON.stringify(defaults)}`);
  await page.setInputFiles('#avoid-file', nogoFile);
  await page.waitForFunction(() => document.querySelectorAll('#avoid-list li').length === 1, null, { timeout: 10_000 });
  check('no-go GeoJSON imported through the file picker', (await page.textContent('#avoid-list')).includes('channel_nogo.geojson') && (await page.textContent('#error')) === '');
  // A no-go polygon drawn with the mouse (Draw: no-go area), then removed.
  await page.check('#draw-target-avoid');
  check('hole drawing is off while drawing no-go areas', await page.isDisabled('#draw-hole'));
  await page.click('#draw-roi');
  const tri = [[0.3, 0.7], [0.4, 0.7], [0.35, 0.8]];
  for (const [fx, fy] of tri) { const [x, y] = px(fx, fy); await page.mouse.click(x, y); await page.waitForTimeout(150); }
  { const [x, y] = px(...tri[0]); await page.mouse.click(x, y); }
  await page.waitForFunction(() => document.querySelectorAll('#avoid-list li').length === 2, null, { timeout: 10_000 });
  await page.click('#draw-roi');
  await page.check('#draw-target-roi');
  const drawnName = await page.textContent('#avoid-list li:nth-child(2) .name');
  check('no-go area drawn on the map', drawnName === 'drawn no-go 1' && /1 polygon\(s\), 1 hole/.test(await page.textContent('#roi-info')), `${drawnName} | ${await page.textContent('#roi-info')}`);
  // A WKT file (in the raster's CRS) dropped on the no-go panel, then removed.
  const wkt = `POLYGON((${[[20, 20], [40, 20], [40, 30], [20, 20]].map(([x, y]) => `${frame.sw[0] + x} ${frame.sw[1] + y}`).join(',')}))`;
  await page.evaluate((text) => {
    const dt = new DataTransfer();
    dt.items.add(new File([text], 'mooring.wkt'));
    document.getElementById('avoid-list').dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true, cancelable: true }));
  }, wkt);
  await page.waitForFunction(() => document.querySelectorAll('#avoid-list li').length === 3, null, { timeout: 10_000 });
  check('no-go WKT dropped on the no-go panel', (await page.textContent('#avoid-list li:nth-child(3) .name')) === 'mooring.wkt');
  await page.click('#avoid-list li:nth-child(3) button.remove');
  await page.click('#avoid-list li:nth-child(2) button.remove');
  const left = await page.$$eval('#avoid-list li .name', (els) => els.map((e) => e.textContent));
  check('each no-go area is removable', JSON.stringify(left) === '["channel_nogo.geojson"]', JSON.stringify(left));

  // Plan with a buffer and a clearance.
  await page.fill('#opt-avoidBufferM', '2');
  await page.fill('#opt-clearanceM', '1');
  await page.click('#run-plan');
  await page.waitForSelector('#stats-section:not([hidden]) #safety tr.avoid', { timeout: 300_000 });
  await page.waitForSelector('#timing[data-ms]', { timeout: 60_000 });
  await page.screenshot({ path: join(out, '7-nogo.png') });
  const legs = await page.evaluate(({ code, sw }) => window.swathplan.state.result.legs.features.flatMap((f) => {
    const g = f.geometry;
    const lines = g.type === 'LineString' ? [g.coordinates] : g.type === 'MultiLineString' ? g.coordinates : [];
    return lines.map((l) => l.map((c) => { const [x, y] = window.swathplan.proj4('EPSG:4326', code, c); return [x - sw[0], y - sw[1]]; }));
  }), frame);
  // Every leg (survey, turn, transit) against the corridor: no vertex
  // inside, no segment crossing an edge; and the nearest distance.
  const inside = ([x, y]) => x > 55 && x < 130 && y > 78 && y < 86;
  const cross = (a, b, c, d) => {
    const o = (p, q, r) => Math.sign((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]));
    return o(a, b, c) !== o(a, b, d) && o(c, d, a) !== o(c, d, b);
  };
  const segDist = (p, a, b) => {
    const [dx, dy] = [b[0] - a[0], b[1] - a[1]];
    const t = Math.max(0, Math.min(1, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy || 1)));
    return Math.hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy);
  };
  let hits = 0, nearest = Infinity, south = 0, north = 0, vertices = 0;
  for (const l of legs) {
    for (let i = 0; i < l.length; i++) {
      vertices++;
      if (inside(l[i])) hits++;
      if (l[i][1] < 78) south++; else if (l[i][1] > 86) north++;
      if (i === 0) continue;
      for (let k = 1; k < corridor.length; k++) {
        if (cross(l[i - 1], l[i], corridor[k - 1], corridor[k])) hits++;
        nearest = Math.min(nearest, segDist(corridor[k], l[i - 1], l[i]), segDist(l[i], corridor[k - 1], corridor[k]), segDist(l[i - 1], corridor[k - 1], corridor[k]));
      }
    }
  }
  console.log(`no-go corridor: ${legs.length} lines, ${vertices} vertices (${south} south, ${north} north), nearest ${nearest.toFixed(2)} m`);
  check('no leg enters or crosses the no-go area', vertices > 0 && hits === 0, `${hits} hits`);
  check('the plan keeps the avoid buffer off the no-go area', south > 0 && nearest >= 2 - 0.05, `south ${south} north ${north} nearest ${nearest}`);
  const nogoSummary = JSON.parse(await page.textContent('#summary-json'));
  const safetyText = await page.textContent('#safety');
  check('safety summary shown (depth under keel, closest approach, no-go area, area removed)',
    /minimum depth under keel/.test(safetyText) && /closest approach/.test(safetyText) && safetyText.includes('channel_nogo.geojson') &&
    nogoSummary.avoid.length === 1 && nogoSummary.avoid[0].removed_m2 > 0 &&
    (await page.getAttribute('#safety td[data-key="avoid.0.removed_m2"]', 'data-value')) === String(nogoSummary.avoid[0].removed_m2) &&
    (await page.getAttribute('#safety td[data-key="safety.closest_approach_m"]', 'data-value')) === String(nogoSummary.safety.closest_approach_m ?? ''),
    safetyText);
  check('the legend shows the no-go area', (await page.textContent('#legend')).includes('no-go area'));
  // The CLI, given the no-go file the page downloads and the same ROI and
  // settings, writes the same summary.
  const cliAvoid = join(out, 'cli-avoid');
  mkdirSync(cliAvoid, { recursive: true });
  await download('avoid-input', 'cli-avoid/channel_nogo.geojson');
  const roi2 = await download('roi-input', 'cli-avoid/roi_input.geojson');
  execFileSync(resolve(cli), ['plan', '--dem', tif, '--roi', roi2, '--avoid', 'channel_nogo.geojson', '--avoid-buffer', '2', '--clearance', '1',
    '--planner', 'mdnuc', '--resolution', '0.1', '--depth-breaks', '15', '--out', 'bundle', '--quiet'], { cwd: cliAvoid, stdio: ['ignore', 'pipe', 'pipe'] });
  const cliNogo = JSON.parse(readFileSync(join(cliAvoid, 'bundle/summary.json'), 'utf8'));
  check('page summary with a no-go area equals the CLI with --avoid (timings aside)', JSON.stringify(strip(nogoSummary)) === JSON.stringify(strip(cliNogo)),
    `page ${JSON.stringify(strip(nogoSummary).safety)} ${JSON.stringify(strip(nogoSummary).avoid)} vs cli ${JSON.stringify(cliNogo.safety)} ${JSON.stringify(cliNogo.avoid)}`);

  // Bad avoid files: one readable line naming the file and the fix; the
  // list, the map and the last result stay as they were.
  const lineFile = join(out, 'cable_line.geojson');
  writeFileSync(lineFile, JSON.stringify({ type: 'FeatureCollection', features: [{ type: 'Feature', properties: {}, geometry: { type: 'LineString', coordinates: (await toLonLat([[0, 100], [170, 100]])) } }] }));
  await page.setInputFiles('#avoid-file', lineFile);
  await page.waitForFunction(() => document.getElementById('error').textContent.length > 0, null, { timeout: 10_000 });
  const lineErr = await page.textContent('#error');
  await page.screenshot({ path: join(out, '8-bad-avoid.png') });
  // Named, one line, and a fix after the semicolon (give …, check …).
  const oneLine = (e, name) => e.startsWith(`${name}: `) && !e.includes('\n') && /; (give|check) /.test(e);
  check('an avoid file without a polygon: one line naming the file and the fix, nothing half-imported',
    oneLine(lineErr, 'cable_line.geojson') && (await page.$$('#avoid-list li')).length === 1 && await page.locator('#stats-section').isVisible(), lineErr);
  const garbled = join(out, 'garbled.geojson');
  writeFileSync(garbled, '{"type": "FeatureCollection", "features": [');
  await page.setInputFiles('#avoid-file', garbled);
  await page.waitForFunction(() => document.getElementById('error').textContent.startsWith('garbled.geojson'), null, { timeout: 10_000 });
  const garbledErr = await page.textContent('#error');
  check('an unreadable avoid file: one line naming the file and the fix', oneLine(garbledErr, 'garbled.geojson') && (await page.$$('#avoid-list li')).length === 1, garbledErr);
  const farFile = join(out, 'far_nogo.geojson');
  writeFileSync(farFile, fc([await toLonLat([[5000, 5000], [5100, 5000], [5100, 5100], [5000, 5000]])]));
  await page.setInputFiles('#avoid-file', farFile);
  await page.waitForFunction(() => document.getElementById('error').textContent.startsWith('far_nogo.geojson'), null, { timeout: 10_000 });
  const farErr = await page.textContent('#error');
  check('a no-go area off the raster is refused on import, named', oneLine(farErr, 'far_nogo.geojson') && /outside the depth raster/.test(farErr) && (await page.$$('#avoid-list li')).length === 1, farErr);
  // One the page accepts but the core refuses (it covers the whole survey
  // area): the core's line, and no stale result left on the page.
  const allFile = join(out, 'everything_nogo.geojson');
  writeFileSync(allFile, fc([await toLonLat([[-1, -1], [frame.side + 1, -1], [frame.side + 1, frame.side + 1], [-1, frame.side + 1], [-1, -1]])]));
  await page.setInputFiles('#avoid-file', allFile);
  await page.waitForFunction(() => document.querySelectorAll('#avoid-list li').length === 2, null, { timeout: 10_000 });
  await page.click('#run-plan');
  await page.waitForFunction(() => document.getElementById('error').textContent.length > 0, null, { timeout: 300_000 });
  const coreErr = await page.textContent('#error');
  const legsLeft = await page.evaluate(() => window.swathplan.state.result === undefined);
  await page.screenshot({ path: join(out, '9-avoid-refused.png') });
  check('a no-go area the core refuses: its one line, named, and no stale result',
    oneLine(coreErr, 'everything_nogo.geojson') && /covers the whole survey area/.test(coreErr) && legsLeft && await page.locator('#stats-section').isHidden(), coreErr);
  await page.click('#avoid-list li:nth-child(2) button.remove');
  await page.click('#run-plan');
  await page.waitForSelector('#stats-section:not([hidden]) #safety tr.avoid', { timeout: 300_000 });
  check('after removing it the plan runs again', (await page.textContent('#error')) === '' && JSON.parse(await page.textContent('#summary-json')).avoid.length === 1);
  // The no-go areas survive a reload too.
  await page.reload();
  await page.waitForSelector('body[data-ready="1"]', { timeout: 60_000 });
  await page.waitForFunction(() => document.querySelectorAll('#avoid-list li').length === 1, null, { timeout: 60_000 });
  check('reload restores the no-go areas and their settings', (await page.textContent('#avoid-list li .name')) === 'channel_nogo.geojson' && (await page.inputValue('#opt-avoidBufferM')) === '2' && (await page.inputValue('#opt-clearanceM')) === '1');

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
