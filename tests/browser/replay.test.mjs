// Browser test of the replay page: headless Debian chromium driven by playwright-core.
//
//   node --test tests/browser/
//
// MULTILIFT_REPLAY     replay.html to test (default: one made here from a short run)
// MULTILIFT_BIN        the CLI used for that run (default: build/multilift)
// MULTILIFT_REPLAY_TEMPLATE  bundled template (default: build/viewer/replay-template.html,
//                      built with viewer/build.mjs when missing)
// MULTILIFT_SCREENSHOT where to save the screenshot (default: build/test-artifacts/replay.png)
// CHROMIUM             browser executable (default: /usr/bin/chromium)

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { createRequire } from 'node:module';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, mkdirSync, rmSync, statSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const repo = resolve(dirname(fileURLToPath(import.meta.url)), '..', '..');
const require = createRequire(join(repo, 'viewer', 'package.json'));
const { chromium } = require('playwright-core');

const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';
const FLAGS = ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
  '--disable-quic', '--no-first-run', '--disable-component-update', '--disable-sync'];
const SCREENSHOT = process.env.MULTILIFT_SCREENSHOT || join(repo, 'build', 'test-artifacts', 'replay.png');

const temps = [];
function tempDir(prefix) {
  const d = mkdtempSync(join(tmpdir(), prefix));
  temps.push(d);
  return d;
}

// A replay page of a short run (2 s, one vehicle), unless one is given.
function replayPage() {
  if (process.env.MULTILIFT_REPLAY) return resolve(process.env.MULTILIFT_REPLAY);
  const bin = process.env.MULTILIFT_BIN || join(repo, 'build', 'multilift');
  assert.ok(existsSync(bin), `${bin} not found: build the CLI first (or set MULTILIFT_REPLAY)`);
  let template = process.env.MULTILIFT_REPLAY_TEMPLATE || join(repo, 'build', 'viewer', 'replay-template.html');
  if (!existsSync(template)) {
    template = join(tempDir('multilift-template-'), 'replay-template.html');
    execFileSync(process.execPath, [join(repo, 'viewer', 'build.mjs'), template], { stdio: 'inherit' });
  }
  const run = join(tempDir('multilift-run-'), 'free-fall-check');
  execFileSync(bin, ['run', join(repo, 'scenarios', 'free-fall-check.yaml'), '-o', run], { stdio: 'pipe' });
  execFileSync('/usr/bin/python3', ['-m', 'multilift.report', run, '--template', template, '--no-figures'], {
    stdio: 'pipe',
    env: { ...process.env, PYTHONPATH: join(repo, 'python') },
  });
  return join(run, 'replay.html');
}

let context;
let page;
const problems = [];

before(async () => {
  const file = replayPage();
  assert.ok(existsSync(file), `${file} not found`);
  const profile = tempDir('multilift-chromium-');
  context = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM,
    headless: true,
    args: FLAGS,
    viewport: { width: 1400, height: 860 },
    offline: true,
  });
  page = context.pages()[0] || (await context.newPage());
  page.on('console', (msg) => {
    if (msg.type() === 'error') problems.push(`console error: ${msg.text()}`);
  });
  page.on('pageerror', (err) => problems.push(`page error: ${err.message}`));
  page.on('requestfailed', (req) => problems.push(`failed request: ${req.url()} (${req.failure()?.errorText})`));
  page.on('request', (req) => {
    const url = req.url();
    if (!url.startsWith('file:') && !url.startsWith('data:') && !url.startsWith('blob:')) {
      problems.push(`network request: ${url}`);
    }
  });
  await page.goto(pathToFileURL(file).href, { waitUntil: 'load' });
  await page.waitForFunction(() => window.multiliftReplay && window.multiliftReplay.ready, null, { timeout: 20000 });
});

after(async () => {
  if (context) await context.close();
  for (const d of temps) rmSync(d, { recursive: true, force: true });
});

// Mean and variance of the drawn 3D canvas (luminance 0..255), read back in the page.
async function canvasStats() {
  return page.evaluate(() => {
    const src = document.querySelector('#scene canvas');
    const c = document.createElement('canvas');
    c.width = 320;
    c.height = Math.max(1, Math.round((320 * src.height) / src.width));
    const ctx = c.getContext('2d', { willReadFrequently: true });
    ctx.drawImage(src, 0, 0, c.width, c.height);
    const d = ctx.getImageData(0, 0, c.width, c.height).data;
    let s = 0, s2 = 0;
    const lum = [];
    for (let k = 0; k < d.length; k += 4) {
      const y = 0.299 * d[k] + 0.587 * d[k + 1] + 0.114 * d[k + 2];
      lum.push(y);
      s += y;
      s2 += y * y;
    }
    const n = lum.length;
    return { mean: s / n, variance: s2 / n - (s / n) ** 2, lum };
  });
}

test('page opens from file:// without errors or network requests', async () => {
  const api = await page.evaluate(() => ({
    name: window.multiliftReplay.name, frames: window.multiliftReplay.frames,
    vehicles: window.multiliftReplay.vehicles, webgl: window.multiliftReplay.webgl,
    title: document.getElementById('title').textContent,
  }));
  assert.equal(api.webgl, true, 'the 3D view needs WebGL');
  assert.ok(api.frames > 1 && api.frames <= 5000, `frames: ${api.frames}`);
  assert.ok(api.vehicles >= 1);
  assert.equal(api.title, api.name, 'the scenario name is the page title');
  assert.deepEqual(problems, []);
});

test('3D canvas is not blank', async () => {
  const { variance } = await canvasStats();
  assert.ok(variance > 20, `canvas pixel variance ${variance.toFixed(2)} is too low: blank?`);
});

test('time-series plots are drawn with a legend naming the vehicles', async () => {
  const count = await page.locator('#plots .uplot').count();
  assert.ok(count >= 3, `only ${count} plots`);
  const legend = await page.locator('#plots .uplot .u-legend').first().innerText();
  assert.ok(legend.length > 0);
  const tension = await page.locator('#plots .plot', { hasText: 'link tension' }).innerText();
  assert.match(tension, /vehicle 1/);
});

test('moving the scrubber moves the drawn vehicle', async () => {
  // camera follows the load (the default): the vehicle moves on screen as its link swings
  await page.locator('#follow').check();
  await page.evaluate(() => window.multiliftReplay.setTime(window.multiliftReplay.start));
  const state = () => page.evaluate(() => ({
    t: window.multiliftReplay.getTime(),
    p: window.multiliftReplay.vehicleScreenPosition(1),
    readout: document.getElementById('time').textContent,
    scrub: parseFloat(document.getElementById('scrub').value),
    start: window.multiliftReplay.start,
    end: window.multiliftReplay.end,
  }));
  const before = await state();
  assert.ok(before.p.visible, 'vehicle 1 is in view at the start');
  const pixelsBefore = (await canvasStats()).lum;

  // real pointer clicks on the range input, at several places along its track
  const box = await page.locator('#scrub').boundingBox();
  let best = 0;
  let last = before;
  for (const f of [0.3, 0.55, 0.8]) {
    await page.mouse.click(box.x + f * box.width, box.y + box.height / 2);
    await page.waitForTimeout(80);
    const now = await state();
    const expected = before.start + f * (before.end - before.start);
    assert.ok(Math.abs(now.t - expected) < 0.1 * (before.end - before.start),
      `click at ${f * 100} % of the track gave t = ${now.t}, expected about ${expected}`);
    assert.ok(Math.abs(now.scrub - now.t) < 1e-9, 'slider and replay time agree');
    assert.notEqual(now.readout, last.readout, 'time readout follows the slider');
    assert.ok(now.p.visible, `vehicle 1 is in view at t = ${now.t}`);
    best = Math.max(best, Math.hypot(now.p.x - before.p.x, now.p.y - before.p.y));
    last = now;
  }
  assert.ok(best > 5, `vehicle 1 moved only ${best.toFixed(2)} px on screen`);

  const pixelsAfter = (await canvasStats()).lum;
  let changed = 0;
  for (let k = 0; k < pixelsAfter.length; k++) if (Math.abs(pixelsAfter[k] - pixelsBefore[k]) > 8) changed++;
  assert.ok(changed > 50, `only ${changed} canvas pixels changed`);

  // keyboard on the focused slider moves it too
  await page.locator('#scrub').focus();
  await page.keyboard.press('Home');
  await page.waitForTimeout(50);
  const home = await page.evaluate(() => window.multiliftReplay.getTime());
  assert.ok(home < last.t, 'Home key on the slider goes back');

  // with the camera fixed, the falling vehicle moves on screen as well
  await page.locator('#follow').uncheck();
  const a = await page.evaluate(() => window.multiliftReplay.vehicleScreenPosition(1));
  await page.mouse.click(box.x + 0.3 * box.width, box.y + box.height / 2);
  await page.waitForTimeout(80);
  const b = await page.evaluate(() => window.multiliftReplay.vehicleScreenPosition(1));
  assert.ok(Math.hypot(b.x - a.x, b.y - a.y) > 5, 'fixed camera: vehicle moved on screen');
  await page.locator('#follow').check();
});

test('play advances time', async () => {
  await page.evaluate(() => window.multiliftReplay.setTime(window.multiliftReplay.start));
  await page.locator('#play').click();
  await page.waitForTimeout(600);
  const { t, playing } = await page.evaluate(() => ({
    t: window.multiliftReplay.getTime(), playing: window.multiliftReplay.isPlaying(),
  }));
  await page.locator('#play').click();
  assert.ok(t > 0.1, `after 0.6 s of play, t = ${t}`);
  assert.ok(playing || t > 0.5);
});

test('screenshot saved as a test artifact', async () => {
  await page.locator('#follow').check();
  await page.evaluate(() => window.multiliftReplay.setTime(0.6 * window.multiliftReplay.end));
  await page.waitForTimeout(100);
  mkdirSync(dirname(SCREENSHOT), { recursive: true });
  await page.screenshot({ path: SCREENSHOT });
  assert.ok(statSync(SCREENSHOT).size > 20000, 'screenshot is suspiciously small');
  assert.deepEqual(problems, [], 'no console errors or failed requests during the test');
});
