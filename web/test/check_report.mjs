// Opens a binfuse HTML report in headless Chromium (Debian's /usr/bin/chromium, driven by
// playwright-core), offline, and checks what docs/report.md promises: no script error, every 3D
// viewer started and drew non-blank pixels, no request left the file. Saves a screenshot.
// Usage: node check_report.mjs <report.html> <screenshot.png> [min non-blank fraction]
// Exit: 0 passed, 1 failed, 77 skipped (no Chromium / no playwright-core), as ctest's SKIP_RETURN_CODE.
import fs from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const [report, screenshot, minArg] = process.argv.slice(2);
if (!report || !screenshot) {
  console.error('usage: node check_report.mjs <report.html> <screenshot.png> [min non-blank fraction]');
  process.exit(2);
}
const minNonBlank = Number(minArg || 0.02);
const chromium = process.env.BINFUSE_CHROMIUM || '/usr/bin/chromium';
if (!fs.existsSync(chromium)) {
  console.log(`SKIP: no Chromium at ${chromium} (apt-get install chromium, or set BINFUSE_CHROMIUM)`);
  process.exit(77);
}
let playwright;
try {
  playwright = await import('playwright-core');
} catch (e) {
  console.log(`SKIP: playwright-core is not installed (npm ci in web/): ${e.message}`);
  process.exit(77);
}

const failures = [];
const browser = await playwright.chromium.launch({
  executablePath: chromium,
  headless: true,
  args: ['--no-sandbox', '--disable-gpu', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
    '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update',
    '--disable-sync'],
});
try {
  const page = await browser.newPage({ viewport: { width: 1400, height: 1000 } });
  const consoleErrors = [];
  page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
  page.on('pageerror', (e) => consoleErrors.push(`page error: ${e.message}`));
  const external = [];
  await page.route('**/*', (route) => {
    const url = route.request().url();
    if (url.startsWith('file:') || url.startsWith('data:') || url.startsWith('blob:')) return route.continue();
    external.push(url);
    return route.abort();
  });
  await page.goto(pathToFileURL(path.resolve(report)).href, { waitUntil: 'load' });
  await page.waitForFunction(() => window.binfuseReport && window.binfuseReport.ready, null, { timeout: 60000 })
    .catch(() => failures.push('the viewer script never finished starting (window.binfuseReport.ready)'));
  const state = await page.evaluate(() => {
    const r = window.binfuseReport || {};
    const nonBlank = r.measure ? r.measure() : [];
    return { viewers: r.viewers || 0, errors: r.errors || [], nonBlank,
      expected: document.querySelectorAll('.binfuse-viewer').length,
      tables: document.querySelectorAll('table').length, images: document.querySelectorAll('img').length,
      brokenImages: [...document.querySelectorAll('img')].filter((i) => !i.complete || i.naturalWidth === 0).length };
  });
  await page.screenshot({ path: screenshot, fullPage: true });
  // Each viewer on its own as well: <screenshot>_viewer<i>.png.
  const viewerShots = [];
  const roots = await page.$$('.binfuse-viewer');
  for (let i = 0; i < roots.length; ++i) {
    const file = screenshot.replace(/\.png$/, '') + `_viewer${i}.png`;
    await roots[i].screenshot({ path: file });
    viewerShots.push(file);
  }
  if (state.errors.length) failures.push(`script errors: ${state.errors.join('; ')}`);
  if (consoleErrors.length) failures.push(`console errors: ${consoleErrors.join('; ')}`);
  if (external.length) failures.push(`requests outside the file: ${external.join(', ')}`);
  if (state.viewers !== state.expected) failures.push(`${state.viewers} of ${state.expected} viewers started`);
  state.nonBlank.forEach((f, i) => {
    if (!(f >= minNonBlank)) failures.push(`viewer ${i} drew ${(100 * f).toFixed(2)} % non-blank pixels (< ${100 * minNonBlank} %)`);
  });
  if (state.brokenImages) failures.push(`${state.brokenImages} images did not decode`);
  console.log(JSON.stringify({ report, screenshot, viewerShots, ...state, consoleErrors, external, failures }, null, 1));
} finally {
  await browser.close();
}
if (failures.length) {
  console.log(`FAILED: ${failures.join(' | ')}`);
  process.exit(1);
}
console.log('PASSED');
