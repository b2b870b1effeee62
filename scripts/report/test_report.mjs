#!/usr/bin/env node
// SPDX-License-Identifier: GPL-3.0-or-later
// Browser test of a report written by make_report.mjs (make -f Makefile.pipeline report-test).
//
//   node scripts/report/test_report.mjs REPORT_DIR [--chromium PATH] [--timeout SECONDS]
//
// Opens REPORT_DIR/index.html from disk (file://) in headless Chromium (Debian's /usr/bin/chromium,
// driven by playwright-core), waits until every 3-D view has set data-loaded, and fails (exit 1)
// when: a view reports an error or never loads, a view's picture is blank, a plot image does
// not load, the page logs a console error or throws, a request fails, or a view's clipping plane
// changes nothing. Saves the whole page and every view, whole and cut in half along x, to
// REPORT_DIR/screenshots/ (page.png, section_ID.png, view_ID.png, view_ID_cut_x.png), also when it fails.
// Exit 77 (skipped, for ctest) when Chromium or playwright-core is missing.
import fs from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const args = process.argv.slice(2);
const opt = (name, def) => { const i = args.indexOf(name); if (i < 0) return def; const v = args[i + 1]; args.splice(i, 2); return v; };
const chromium_path = opt('--chromium', process.env.CHROMIUM || '/usr/bin/chromium');
const timeout_s = Number(opt('--timeout', '120'));
if (args.length !== 1) { console.error('usage: test_report.mjs REPORT_DIR [--chromium PATH] [--timeout SECONDS]'); process.exit(2); }
const dir = path.resolve(args[0]);
const index = path.join(dir, 'index.html');
if (!fs.existsSync(index)) { console.error(`test_report: error: ${index}: no report (run make -f Makefile.pipeline report)`); process.exit(1); }
if (!fs.existsSync(chromium_path)) { console.log(`test_report: SKIPPED: no Chromium at ${chromium_path} (scripts/setup.sh --report installs it)`); process.exit(77); }
let chromium;
try {
  ({ chromium } = await import('playwright-core'));
} catch {
  console.log('test_report: SKIPPED: playwright-core is not installed (cd scripts/report && npm ci)');
  process.exit(77);
}

const problems = [];
const shots = path.join(dir, 'screenshots');
fs.rmSync(shots, { recursive: true, force: true });
fs.mkdirSync(shots, { recursive: true });
const started = Date.now();
const browser = await chromium.launch({
  executablePath: chromium_path, headless: true,
  // WebGL without a GPU: SwiftShader, software rendering.
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});
let passed = 0, total = 0;
try {
  const page = await browser.newPage({ viewport: { width: 1400, height: 1000 } });
  page.on('console', (m) => { if (m.type() === 'error') problems.push(`console error: ${m.text()}`); });
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  page.on('requestfailed', (r) => problems.push(`failed to load ${r.url()}: ${r.failure()?.errorText}`));
  await page.goto(pathToFileURL(index).href, { waitUntil: 'load' });
  const ids = await page.$$eval('.view[data-glb]', (els) => els.map((e) => e.dataset.glb));
  total = ids.length;
  if (ids.length === 0) problems.push('the report has no 3-D view');
  try {
    await page.waitForFunction(() => [...document.querySelectorAll('.view[data-glb]')].every((e) => e.dataset.loaded),
      null, { timeout: timeout_s * 1000, polling: 200 });
  } catch {
    problems.push(`views still loading after ${timeout_s} s`);
  }
  // A view that loaded must also show something: count the pixels that differ from the background.
  const states = await page.$$eval('.view[data-glb]', (els) => els.map((e) => {
    const c = e.querySelector('canvas');
    let drawn = 0;
    if (c) {
      const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      for (let i = 0; i < d.length; i += 4) if (Math.abs(d[i] - 244) + Math.abs(d[i + 1] - 244) + Math.abs(d[i + 2] - 244) > 30) ++drawn;
      drawn /= c.width * c.height;
    }
    return { id: e.dataset.glb, title: e.dataset.title, loaded: e.dataset.loaded || 'never', drawn };
  }));
  for (const s of states) {
    if (s.loaded !== 'true') problems.push(`view ${s.id} (${s.title}): ${s.loaded === 'error' ? 'failed to load' : 'never loaded'}`);
    else if (s.drawn < 0.01) problems.push(`view ${s.id} (${s.title}): loaded but blank (${(100 * s.drawn).toFixed(2)}% of the pixels drawn)`);
    else ++passed;
    const drawn = s.loaded === 'true' ? `${(100 * s.drawn).toFixed(1).padStart(5)}% drawn` : '      –     ';
    console.log(`  view ${s.id.padEnd(4)} ${s.loaded === 'true' ? 'loaded' : s.loaded.padEnd(6)} ${drawn}  ${s.title}`);
  }
  const images = await page.$$eval('img', (els) => els.map((e) => ({ src: e.getAttribute('src'), ok: e.complete && e.naturalWidth > 0 })));
  for (const im of images) if (!im.ok) problems.push(`plot ${im.src} did not load`);
  console.log(`  ${images.filter((i) => i.ok).length}/${images.length} plots loaded`);
  await page.screenshot({ path: path.join(shots, 'page.png'), fullPage: true });
  for (const id of await page.$$eval('section[id]', (els) => els.map((e) => e.id)))
    await (await page.$(`section#${id}`)).screenshot({ path: path.join(shots, `section_${id}.png`) });
  for (const id of ids) {
    const el = await page.$(`.view[data-glb="${id}"]`);
    await el.scrollIntoViewIfNeeded();
    await el.screenshot({ path: path.join(shots, `view_${id}.png`) });
  }
  // Every view cut in half along x, to show the inside (and that the cut works: it must change the picture).
  for (const s of states.filter((x) => x.loaded === 'true')) {
    const sel = `.view[data-glb="${s.id}"]`;
    const before = await page.$eval(`${sel} canvas`, (c) => c.toDataURL());
    await page.selectOption(`${sel} select`, '0');
    await page.$eval(`${sel} input`, (e) => { e.value = '0.5'; e.dispatchEvent(new Event('input')); });
    const after = await page.$eval(`${sel} canvas`, (c) => c.toDataURL());
    if (after === before) problems.push(`view ${s.id} (${s.title}): the clipping plane changes nothing`);
    await (await page.$(sel)).screenshot({ path: path.join(shots, `view_${s.id}_cut_x.png`) });
  }
} finally {
  await browser.close();
}
const seconds = ((Date.now() - started) / 1000).toFixed(1);
for (const p of problems) console.log(`test_report: FAIL: ${p}`);
console.log(`test_report: ${passed}/${total} views loaded and drawn, ${problems.length} problems, ${seconds} s; screenshots in ${shots}`);
console.log(`${problems.length === 0 ? 1 : 0} passed, ${problems.length === 0 ? 0 : 1} failed`);
process.exit(problems.length === 0 ? 0 : 1);
