// Browser test of the replay page: headless Debian chromium driven by playwright-core.
//
//   node --test tests/browser/
//
// MULTILIFT_REPLAY     replay.html to test (default: one made here from a short run)
// MULTILIFT_BIN        the CLI used for that run, for the two runs with rotors that
//                      the tests of the shaded intervals, rotor limits and warnings open,
//                      and for the runs made into one with cables that go slack
//                      (tests/python/cable_fixture.py) and one whose load is a rigid body
//                      (tests/python/rigid_body_fixture.py) (default: build/multilift)
// MULTILIFT_REPLAY_TEMPLATE  bundled template (default: build/viewer/replay-template.html,
//                      built with viewer/build.mjs when missing)
// MULTILIFT_SCREENSHOT where to save the screenshot (default: build/test-artifacts/replay.png)
// CHROMIUM             browser executable (default: /usr/bin/chromium)

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { createRequire } from 'node:module';
import { execFileSync, spawnSync } from 'node:child_process';
import { existsSync, mkdtempSync, mkdirSync, readFileSync, rmSync, statSync } from 'node:fs';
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

let templatePath = null;
function template() {
  if (templatePath) return templatePath;
  templatePath = process.env.MULTILIFT_REPLAY_TEMPLATE || join(repo, 'build', 'viewer', 'replay-template.html');
  if (!existsSync(templatePath)) {
    templatePath = join(tempDir('multilift-template-'), 'replay-template.html');
    execFileSync(process.execPath, [join(repo, 'viewer', 'build.mjs'), templatePath], { stdio: 'inherit' });
  }
  return templatePath;
}

// The replay page of a run of `scenario` made here with the CLI (extra args: --set ...);
// `edit(runDir)` may change the run folder before the page is written.
function runPage(name, scenario, extra = [], edit = null) {
  const bin = process.env.MULTILIFT_BIN || join(repo, 'build', 'multilift');
  assert.ok(existsSync(bin), `${bin} not found: build the CLI first (or set MULTILIFT_REPLAY)`);
  const run = join(tempDir('multilift-run-'), name);
  execFileSync(bin, ['run', join(repo, 'scenarios', scenario), ...extra, '-o', run, '--no-report'], { stdio: 'pipe' });
  if (edit) edit(run);
  execFileSync('/usr/bin/python3', ['-m', 'multilift.report', run, '--template', template(), '--no-figures'], {
    stdio: 'pipe',
    env: { ...process.env, PYTHONPATH: join(repo, 'python') },
  });
  return join(run, 'replay.html');
}

// A replay page of a short run (2 s, one vehicle), unless one is given.
function replayPage() {
  if (process.env.MULTILIFT_REPLAY) return resolve(process.env.MULTILIFT_REPLAY);
  return runPage('free-fall-check', 'free-fall-check.yaml');
}

// 1 s of the paper's run with rotors. 'mixed': on vehicle 1 only, so it saturates while
// the others' thrusts go negative and links compress; 'shared': the same rotors on all.
const ROTORS = '{thrust_min: 0.5, thrust_max: 6, time_constant: 0.03}';
function rotorPage(kind) {
  const vehicles = kind === 'mixed' ? [1] : [1, 2, 3, 4];
  const sets = vehicles.flatMap((i) => ['--set', `vehicles.${i}.rotors=${ROTORS}`]);
  return runPage(`rotors-${kind}`, 'paper-relative-n4.yaml', ['--set', 'duration=1', ...sets]);
}

// 2 s of the three-vehicle figure-eight made into a run whose load is a rigid body: an
// equilateral triangle of side 0.6 m spinning about e3 at 1.5 rad/s from a yaw of 0.3
// rad, the links attached at its vertices.
function rigidBodyPage() {
  return runPage('rigid-body', 'figure-eight-n3.yaml', ['--set', 'duration=2'], (run) => {
    execFileSync('/usr/bin/python3', [join(repo, 'tests', 'python', 'rigid_body_fixture.py'), run,
      '--schema', '--error'], { stdio: 'pipe' });
  });
}

// 2 s of the paper's run made into one whose links are cables: link 2 slack from 0.6 to
// 1.1 s (its distance shrinking to 0.8 l_2 and back), link 4 from 1.7 s to the end.
const CABLE_WINDOWS = ['2:0.6:1.1', '4:1.7:3'];
function cablePage() {
  return runPage('cables', 'paper-relative-n4.yaml', ['--set', 'duration=2'], (run) => {
    execFileSync('/usr/bin/python3', [join(repo, 'tests', 'python', 'cable_fixture.py'), run,
      ...CABLE_WINDOWS.flatMap((w) => ['--slack', w])], { stdio: 'pipe' });
  });
}

let context;
let page;
const rotorPages = {}; // kind -> { page, file }
const problems = [];

function watch(p) {
  p.on('console', (msg) => {
    if (msg.type() === 'error') problems.push(`console error: ${msg.text()}`);
  });
  p.on('pageerror', (err) => problems.push(`page error: ${err.message}`));
  p.on('requestfailed', (req) => problems.push(`failed request: ${req.url()} (${req.failure()?.errorText})`));
  p.on('request', (req) => {
    const url = req.url();
    if (!url.startsWith('file:') && !url.startsWith('data:') && !url.startsWith('blob:')) {
      problems.push(`network request: ${url}`);
    }
  });
}

// Opened when first needed, after the tests of the first page: each open page keeps its
// 3D view rendering, which slows the others down.
async function rotors(kind) {
  if (!rotorPages[kind]) {
    const file = rotorPage(kind);
    const p = await context.newPage();
    watch(p);
    await open(p, file);
    rotorPages[kind] = { page: p, file };
  }
  await rotorPages[kind].page.bringToFront();
  return rotorPages[kind];
}

async function open(p, file) {
  await p.goto(pathToFileURL(file).href, { waitUntil: 'load' });
  await p.waitForFunction(() => window.multiliftReplay && window.multiliftReplay.ready, null, { timeout: 20000 });
  // uPlot draws on the next frames: wait until every plot has been drawn once
  await p.waitForFunction(() => window.multiliftReplay.plotMarks().length > 0, null, { timeout: 5000 });
  await p.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
}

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
  watch(page);
  await open(page, file);
});

after(async () => {
  if (context) await context.close();
  for (const d of temps) rmSync(d, { recursive: true, force: true });
});

// Mean and variance of the drawn 3D canvas (luminance 0..255), read back in the page.
async function canvasStats(p = page) {
  return p.evaluate(() => {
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

// ---- shaded intervals, rotor limits, warnings -------------------------------------------

// RGBA of the canvas of plot k (uPlot order) at canvas pixel (x, y).
function pixel(p, k, x, y) {
  return p.evaluate(([k, x, y]) => {
    const canvas = document.querySelectorAll('#plots .uplot canvas')[k];
    return Array.from(canvas.getContext('2d').getImageData(Math.round(x), Math.round(y), 1, 1).data);
  }, [k, x, y]);
}

function hex(color) {
  const m = /^#([0-9a-f]{2})([0-9a-f]{2})([0-9a-f]{2})$/i.exec(color);
  return m.slice(1).map((h) => parseInt(h, 16));
}

function near(rgba, rgb, tol = 40) {
  return rgba[3] > 200 && rgb.every((c, j) => Math.abs(rgba[j] - c) <= tol);
}

function summaryOf(file) {
  return JSON.parse(readFileSync(join(dirname(file), 'summary.json'), 'utf8'));
}

test('a run with rotors: every plot shades the intervals, in the colours its key shows', async () => {
  const p = (await rotors('mixed')).page;
  const { intervals, kinds, marks, key } = await p.evaluate(() => ({
    intervals: window.multiliftReplay.intervals,
    kinds: window.multiliftReplay.intervalKinds,
    marks: window.multiliftReplay.plotMarks(),
    key: Array.from(document.querySelectorAll('#shading .item'), (el) => ({
      kind: el.dataset.kind, count: Number(el.dataset.intervals), text: el.textContent,
      color: getComputedStyle(el.querySelector('.sw')).backgroundColor,
    })),
  }));
  for (const kind of ['compression', 'negative_thrust', 'saturated']) {
    assert.ok(intervals[kind] && intervals[kind].length > 0, `no ${kind} interval in the data`);
  }
  assert.deepEqual(key.map((k) => k.kind), kinds.map((k) => k.key), 'the key names every kind that occurs');
  assert.ok(marks.length >= 5, `only ${marks.length} plots`);
  for (const [k, m] of marks.entries()) {
    for (const kind of kinds) {
      const drawn = m.shaded.filter((s) => s.kind === kind.key);
      assert.equal(drawn.length, intervals[kind.key].length, `${m.title}: ${kind.key} intervals drawn`);
      const item = key.find((x) => x.kind === kind.key);
      assert.equal(item.count, intervals[kind.key].length);
      assert.equal(item.color, `rgb(${hex(kind.color).join(', ')})`, 'the key shows the colour drawn');
      // the bar of the first interval, read back from the canvas
      const s = drawn[0];
      const rgba = await pixel(p, k, (s.x0 + s.x1) / 2, (s.y0 + s.y1) / 2);
      assert.ok(near(rgba, hex(kind.color)), `${m.title}: ${kind.key} bar is ${rgba}, expected ${kind.color}`);
    }
  }
  assert.match(key.find((x) => x.kind === 'compression').text, /compression/);
  assert.match(key.find((x) => x.kind === 'saturated').text, /rotor limits/);
});

test('a run with rotors: the thrust plot draws the rotor limits, 4 thrust_min and 4 thrust_max', async () => {
  const expected = (file, i) => {
    const r = summaryOf(file).scenario.vehicles[i - 1].rotors;
    return [4 * r.thrust_min, 4 * r.thrust_max];
  };
  for (const [kind, key] of [['mixed', '1'], ['shared', 'all']]) {
    const { page: p, file } = await rotors(kind);
    const marks = await p.evaluate(() => window.multiliftReplay.plotMarks());
    const k = marks.findIndex((m) => m.title.startsWith('thrust'));
    assert.ok(k >= 0, 'a thrust plot');
    marks.forEach((m, j) => { if (j !== k) assert.deepEqual(m.limits, [], `${m.title} has no limit lines`); });
    const lines = marks[k].limits;
    // one pair: vehicle 1's alone, or the pair every vehicle shares
    assert.deepEqual(lines.map((l) => [l.key, l.side, l.value]),
      [[key, 'min', expected(file, 1)[0]], [key, 'max', expected(file, 1)[1]]], `${kind}: ${JSON.stringify(lines)}`);
    assert.deepEqual(expected(file, 1), [2, 24]);
    for (const l of lines) {
      // a dashed line: many pixels of its row have its colour
      const row = await p.evaluate(([k, l]) => {
        const canvas = document.querySelectorAll('#plots .uplot canvas')[k];
        const y = Math.floor(l.y);
        return Array.from(canvas.getContext('2d').getImageData(l.x0, y, l.x1 - l.x0, 1).data);
      }, [k, l]);
      let hits = 0;
      for (let j = 0; j < row.length; j += 4) if (near(row.slice(j, j + 4), hex(l.color), 30)) hits++;
      assert.ok(hits > 0.25 * (row.length / 4), `${kind}: ${l.side} line drawn on ${hits} of ${row.length / 4} pixels`);
    }
    const note = await p.locator('#plots .plot', { hasText: 'thrust f_i' }).locator('.limits-note').innerText();
    assert.match(note, /2 … 24 N/);
    assert.match(note, kind === 'shared' ? /every vehicle/ : /vehicle 1/);
  }
});

test('a run with rotors: the warnings panel lists the summary\'s warnings', async () => {
  const { page: p, file } = await rotors('mixed');
  const warnings = summaryOf(file).warnings;
  assert.ok(warnings.length > 0, 'this run has warnings');
  const panel = p.locator('#warnings');
  assert.ok(await panel.isVisible(), 'the panel is visible');
  assert.equal(await panel.getAttribute('data-count'), String(warnings.length));
  assert.match(await panel.locator('summary').innerText(), new RegExp(`${warnings.length} warnings`));
  assert.deepEqual(await panel.locator('li').allInnerTexts(), warnings);
  const box = await panel.boundingBox();
  assert.ok(box && box.y < 860 && box.height > 20, 'the panel is on screen without scrolling');
});

test('a run without warnings, intervals or rotors looks as before', { skip: !!process.env.MULTILIFT_REPLAY }, async () => {
  const state = await page.evaluate(() => ({
    warnings: window.multiliftReplay.warnings,
    panel: document.getElementById('warnings') !== null,
    key: document.getElementById('shading') !== null,
    notes: document.querySelectorAll('.limits-note').length,
    marks: window.multiliftReplay.plotMarks(),
  }));
  assert.deepEqual(state.warnings, [], 'free-fall-check: checked, nothing impossible');
  assert.equal(state.panel, false);
  assert.equal(state.key, false);
  assert.equal(state.notes, 0);
  for (const m of state.marks) {
    assert.deepEqual(m.shaded, [], `${m.title}: nothing shaded`);
    assert.deepEqual(m.limits, [], `${m.title}: no limit lines`);
  }
  assert.deepEqual(problems, [], 'no console errors or failed requests on any page');
});

// ---- cables that go slack -----------------------------------------------------------------

let cable = null; // { page, file, summary }
async function cables() {
  if (!cable) {
    const file = cablePage();
    const p = await context.newPage();
    watch(p);
    await open(p, file);
    cable = { page: p, file, summary: summaryOf(file) };
  }
  await cable.page.bringToFront();
  return cable;
}

test('a run without cables: no event ticks, every link straight', { skip: !!process.env.MULTILIFT_REPLAY }, async () => {
  await page.bringToFront();
  const state = await page.evaluate(() => ({
    cables: window.multiliftReplay.cables,
    ticks: window.multiliftReplay.eventTicks(),
    hidden: document.getElementById('scrub-events').hidden,
    shapes: window.multiliftReplay.linkShapes(),
    marks: window.multiliftReplay.plotMarks(),
    titles: window.multiliftReplay.plotMarks().map((m) => m.title),
  }));
  assert.equal(state.cables, null);
  assert.deepEqual(state.ticks, []);
  assert.equal(state.hidden, true);
  for (const s of state.shapes) assert.ok(!s.slack && s.sag === 0, JSON.stringify(s));
  for (const m of state.marks) assert.deepEqual([m.slack, m.events], [[], []], m.title);
  assert.ok(!state.titles.some((t) => /cable/.test(t)), 'no cable plot');
});

test('a run with cables: the page opens without errors and draws', async () => {
  const { page: p, summary } = await cables();
  const api = await p.evaluate(() => ({
    webgl: window.multiliftReplay.webgl, cables: window.multiliftReplay.cables,
    meta: document.getElementById('meta').textContent,
    legend: document.getElementById('legend3d').textContent,
  }));
  assert.equal(api.webgl, true);
  assert.deepEqual(api.cables.events.map((e) => [e.t, e.link, e.kind]),
    summary.cables.events.map((e) => [e.t, e.link, e.kind]));
  assert.match(api.meta, /cables: 2 slack events/);
  assert.match(api.legend, /cable, slack/);
  const { variance } = await canvasStats(p);
  assert.ok(variance > 20, `canvas pixel variance ${variance.toFixed(2)}: blank?`);
  assert.deepEqual(problems, []);
});

test('a run with cables: a slack cable sags below its chord, a taut one is straight', async () => {
  const { page: p } = await cables();
  const at = (t) => p.evaluate((t) => { window.multiliftReplay.setTime(t); return window.multiliftReplay.linkShapes(); }, t);
  const taut = await at(0.3);
  for (const s of taut) {
    assert.ok(!s.slack && s.sag === 0 && Math.abs(s.drop) < 1e-6, `t = 0.3: ${JSON.stringify(s)}`);
    assert.equal(s.color, '#b8c0cc');
  }
  const mid = await at(0.85); // link 2 half-way through its slack window: 0.8 l_2 apart
  const s = mid[1];
  assert.ok(s.slack, 'link 2 is slack at 0.85 s');
  assert.ok(Math.abs(s.distance / s.length - 0.8) < 0.01, `distance / length ${s.distance / s.length}`);
  assert.ok(s.sag > 0.1 * s.length && s.sag < 0.5 * s.length, `sag ${s.sag}`);
  assert.ok(s.drop > 0.02 * s.length, `the midpoint hangs below the chord (display z up): ${s.drop}`);
  assert.equal(s.points, 25);
  assert.notEqual(s.color, '#b8c0cc', 'a slack cable has its own colour');
  for (const j of [0, 2, 3]) assert.ok(!mid[j].slack && mid[j].sag === 0, `link ${j + 1} is taut`);
  const end = await at(2);
  assert.ok(end[3].slack && end[3].sag > 0, 'link 4 ends slack');
  assert.ok(!end[1].slack, 'link 2 is taut again');
  // the screen shows it: the canvas changes between the straight and the sagging link
  await at(0.85);
  assert.ok((await canvasStats(p)).variance > 20);
});

test('a run with cables: events are ticks on the scrubber with a tooltip; a click seeks', async () => {
  const { page: p, summary } = await cables();
  const ticks = await p.evaluate(() => window.multiliftReplay.eventTicks());
  const events = summary.cables.events;
  assert.equal(ticks.length, events.length);
  const box = await p.locator('#scrub').boundingBox();
  const [t0, t1] = await p.evaluate(() => [window.multiliftReplay.start, window.multiliftReplay.end]);
  ticks.forEach((tick, j) => {
    const e = events[j];
    assert.deepEqual([tick.t, tick.link, tick.kind], [e.t, e.link, e.kind]);
    const what = e.kind === 'slack' ? 'goes slack' : 'snaps taut';
    assert.ok(tick.title.startsWith(`t = ${e.t.toFixed(3)} s · link ${e.link} ${what}`), tick.title);
    if (e.kind === 'taut') assert.match(tick.title, /impulse 0\.35 N s/);
    assert.equal(tick.dash, e.kind === 'slack');
    // where the slider's thumb is at that time (the track is inset by half the 16 px thumb)
    const x = box.x + 8 + ((e.t - t0) / (t1 - t0)) * (box.width - 16);
    assert.ok(Math.abs(tick.x - x) < 3, `tick at ${tick.x}, thumb at ${x}`);
    assert.ok(tick.y > box.y + box.height / 2 && tick.height > 4, 'below the middle of the track');
    if (j) assert.ok(tick.x >= ticks[j - 1].x);
  });
  const e = ticks[1];
  await p.mouse.click(e.x, e.y);
  await p.waitForTimeout(80);
  const now = await p.evaluate(() => window.multiliftReplay.getTime());
  assert.ok(Math.abs(now - e.t) < 1e-9, `click on the tick at ${e.t} s gave ${now}`);
  // and a click on the track away from the ticks still moves the slider
  await p.mouse.click(box.x + 0.3 * box.width, box.y + box.height / 2);
  await p.waitForTimeout(80);
  const later = await p.evaluate(() => window.multiliftReplay.getTime());
  assert.ok(Math.abs(later - (t0 + 0.3 * (t1 - t0))) < 0.1 * (t1 - t0), `track click gave ${later}`);
});

test('a run with cables: the plots shade each slack link in its colour and draw the events', async () => {
  const { page: p, summary } = await cables();
  const { marks, colors, key } = await p.evaluate(() => ({
    marks: window.multiliftReplay.plotMarks(),
    colors: Array.from(document.querySelectorAll('#legend3d .row .sw')).slice(0, 4).map((el) => el.style.borderColor),
    key: Array.from(document.querySelectorAll('#shading .cable-item'), (el) => el.textContent),
  }));
  const titles = marks.map((m) => m.title);
  assert.ok(titles.some((t) => t.startsWith('cable distance')), `a cable plot: ${titles}`);
  const events = summary.cables.events;
  for (const [k, m] of marks.entries()) {
    const cabled = /\|e_y\||e_qi|tension|cable/.test(m.title);
    if (!cabled) {
      assert.deepEqual([m.slack, m.events], [[], []], `${m.title}: no cable marks`);
      continue;
    }
    assert.deepEqual(m.slack.map((s) => s.link), [2, 4], `${m.title}: slack bands`);
    assert.deepEqual(m.events.map((e) => [e.t, e.link, e.kind]), events.map((e) => [e.t, e.link, e.kind]),
      `${m.title}: event lines`);
    for (const s of m.slack) {
      const rgba = await pixel(p, k, (s.x0 + s.x1) / 2, (s.y0 + s.y1) / 2);
      assert.ok(near(rgba, hex(s.color)), `${m.title}: link ${s.link} bar is ${rgba}, expected ${s.color}`);
    }
    // link 4 is slack to the end: its band reaches the right edge of the time axis
    const [b2, b4] = m.slack;
    assert.ok(b4.x1 > b2.x1 && b4.x0 > b2.x1, `${m.title}: bands in time order`);
  }
  assert.ok(colors.length === 4);
  assert.deepEqual(key.slice(0, 2).map((t) => t.split(':')[0]), ['link 2 slack', 'link 4 slack']);
  assert.ok(key.some((t) => /goes slack \(2\)/.test(t)) && key.some((t) => /snaps taut \(1\)/.test(t)), key.join(' | '));
  assert.deepEqual(problems, [], 'no console errors or failed requests on any page');
});

// ---- how the flight ended ---------------------------------------------------------------

// Thrust off, the ground 3 m below: the load lands at t = sqrt(2 * 3 / g) and the run
// stops there; `multilift run` exits 5 (crashed) having written the run folder.
function crashedPage() {
  const bin = process.env.MULTILIFT_BIN || join(repo, 'build', 'multilift');
  assert.ok(existsSync(bin), `${bin} not found: build the CLI first`);
  const run = join(tempDir('multilift-run-'), 'crashed');
  const r = spawnSync(bin, ['run', join(repo, 'scenarios', 'free-fall-check.yaml'), '--set', 'controller.thrust=[0]',
    '--set', 'environment={ground: {z: 3}}', '-o', run, '--no-report'], { encoding: 'utf8' });
  assert.equal(r.status, 5, r.stderr);
  execFileSync('/usr/bin/python3', ['-m', 'multilift.report', run, '--template', template(), '--no-figures'], {
    stdio: 'pipe', env: { ...process.env, PYTHONPATH: join(repo, 'python') },
  });
  return join(run, 'replay.html');
}

let crash = null; // { page, file, summary }
async function crashed() {
  if (!crash) {
    const file = crashedPage();
    const p = await context.newPage();
    watch(p);
    await open(p, file);
    crash = { page: p, file, summary: summaryOf(file) };
  }
  await crash.page.bringToFront();
  return crash;
}

test('a completed run: the badge says completed and nothing marks an end', { skip: !!process.env.MULTILIFT_REPLAY }, async () => {
  await page.bringToFront();
  const state = await page.evaluate(() => ({
    outcome: window.multiliftReplay.outcome,
    mark: window.multiliftReplay.outcomeMark(),
    badge: document.getElementById('status').textContent,
    cls: document.getElementById('status').className,
    reasonHidden: document.getElementById('outcome').hidden,
    plots: window.multiliftReplay.plotMarks().map((m) => m.outcome),
  }));
  assert.equal(state.outcome.result, 'completed');
  assert.equal(state.badge, 'completed');
  assert.match(state.cls, /\bok\b/);
  assert.equal(state.mark, null);
  assert.equal(state.reasonHidden, true);
  for (const o of state.plots) assert.equal(o, null);
});

test('a crashed run: red badge with the reason, a mark at t on the scrubber and every plot', async () => {
  const { page: p, summary } = await crashed();
  const t = Math.sqrt((2 * 3) / 9.81);
  const state = await p.evaluate(() => ({
    outcome: window.multiliftReplay.outcome,
    mark: window.multiliftReplay.outcomeMark(),
    badge: document.getElementById('status').textContent,
    cls: document.getElementById('status').className,
    reason: document.getElementById('outcome').textContent,
    track: document.getElementById('scrub').getBoundingClientRect(),
    end: window.multiliftReplay.end,
    plots: window.multiliftReplay.plotMarks().map((m) => [m.title, m.outcome]),
  }));
  assert.equal(summary.outcome.result, 'crashed');
  assert.equal(state.outcome.result, 'crashed');
  assert.ok(Math.abs(state.outcome.t - t) < 1e-6, `t ${state.outcome.t}`);
  assert.equal(state.badge, 'crashed');
  assert.match(state.cls, /\bcrashed\b/);
  assert.match(state.reason, /ground/);
  assert.match(state.reason, /t = 0\.782/);
  assert.ok(state.mark, 'a mark on the scrubber');
  assert.equal(state.mark.result, 'crashed');
  assert.match(state.mark.title, /crashed: .*ground/);
  // the run stopped there, so the mark sits at the right end of the track
  assert.ok(state.mark.x > state.track.left + 0.9 * state.track.width, JSON.stringify([state.mark, state.track]));
  assert.ok(state.mark.x <= state.track.right + 2, JSON.stringify([state.mark, state.track]));
  const drawn = state.plots.filter(([, o]) => o);
  assert.ok(drawn.length >= 3, JSON.stringify(state.plots));
  for (const [title, o] of drawn) {
    assert.equal(o.result, 'crashed', title);
    assert.equal(o.color, '#e5534b', title);
  }
  // a click on the mark seeks to the end of the flight
  await p.evaluate(() => window.multiliftReplay.setTime(0));
  await p.evaluate(() => document.querySelector('#scrub-outcome .outcome-mark').click());
  const now = await p.evaluate(() => window.multiliftReplay.getTime());
  assert.ok(Math.abs(now - Math.min(t, state.end)) < 1e-6, `time ${now}`);
  await p.screenshot({ path: SCREENSHOT.replace(/\.png$/, '-crashed.png') });
  assert.deepEqual(problems, []);
});

// ---- a load that is a rigid body ----------------------------------------------------------

let rigidBody = null; // { page, file, summary }
async function rigid() {
  if (!rigidBody) {
    const file = rigidBodyPage();
    const p = await context.newPage();
    watch(p);
    await open(p, file);
    rigidBody = { page: p, file, summary: summaryOf(file) };
  }
  await rigidBody.page.bringToFront();
  return rigidBody;
}

// Row k of a run's trajectory.csv as {column: value}.
function csvRow(file, k) {
  const lines = readFileSync(join(dirname(file), 'trajectory.csv'), 'utf8').trim().split('\n');
  const names = lines[0].split(',');
  const values = lines[k + 1].split(',').map(Number);
  return Object.fromEntries(names.map((n, j) => [n, values[j]]));
}

test('a point load: no rigid body drawn, links end at y', { skip: !!process.env.MULTILIFT_REPLAY }, async () => {
  await page.bringToFront();
  const state = await page.evaluate(() => ({
    payload: window.multiliftReplay.payload(),
    links: window.multiliftReplay.linkShapes(),
    legend: document.getElementById('legend3d').textContent,
    meta: document.getElementById('meta').textContent,
  }));
  assert.equal(state.payload, null);
  assert.doesNotMatch(state.legend, /attachment|body axes/);
  assert.doesNotMatch(state.meta, /rigid-body/);
  for (const l of state.links) assert.ok(Math.abs(l.distance - l.length) < 1e-3 * l.length, JSON.stringify(l));
});

test('a rigid-body load: shape, body axes and attachment points drawn; links end at y + R_0 rho_i', async () => {
  const { page: p, file, summary } = await rigid();
  const rhos = summary.scenario.vehicles.map((v) => v.attachment);
  const k = 130; // t = 1.3 s, a logged row (every 0.01 s), so no interpolation
  const row = csvRow(file, k);
  const state = await p.evaluate((t) => {
    window.multiliftReplay.setTime(t);
    return {
      payload: window.multiliftReplay.payload(), links: window.multiliftReplay.linkShapes(),
      legend: document.getElementById('legend3d').textContent,
      meta: document.getElementById('meta').textContent,
    };
  }, row.t);
  const pl = state.payload;
  assert.ok(pl, 'payload() of a rigid-body run');
  assert.equal(pl.type, 'rigid-body');
  assert.deepEqual(pl.shape, { triangle: 0.6 });
  for (const name of ['load-shape', 'load-edges', 'load-axis-1', 'load-axis-2', 'load-axis-3',
    'attachment-1', 'attachment-2', 'attachment-3']) assert.ok(pl.drawn.includes(name), `${name} in ${pl.drawn}`);
  assert.match(state.legend, /triangle, side 0\.6 m/);
  assert.match(state.meta, /rigid-body load/);
  // the attitude as drawn is the logged R_0 (a spin of 0.3 + 1.5 t about e3)
  const R = [];
  for (const r of '123') for (const c of '123') R.push(row[`R0_${r}${c}`]);
  const a = 0.3 + 1.5 * row.t;
  const spin = [Math.cos(a), -Math.sin(a), 0, Math.sin(a), Math.cos(a), 0, 0, 0, 1];
  R.forEach((v, j) => {
    assert.ok(Math.abs(pl.R[j] - v) < 1e-5, `R_0[${j}] drawn ${pl.R[j]}, logged ${v}`);
    assert.ok(Math.abs(v - spin[j]) < 1e-9, `R_0[${j}] logged ${v}, expected ${spin[j]}`);
  });
  rhos.forEach((rho, i) => {
    // p_i = y + R_0 rho_i in the stored frame, from the CSV row and the summary alone
    const pi = [0, 1, 2].map((r) => row[`y_${'xyz'[r]}`] + R[3 * r] * rho[0] + R[3 * r + 1] * rho[1] + R[3 * r + 2] * rho[2]);
    for (let c = 0; c < 3; c++) {
      assert.ok(Math.abs(pl.attachments[i][c] - pi[c]) < 1e-5, `p_${i + 1}: drawn ${pl.attachments[i]}, expected ${pi}`);
      assert.ok(Math.abs(state.links[i].end[c] - pi[c]) < 1e-5, `link ${i + 1} ends at ${state.links[i].end}, not ${pi}`);
    }
    // a rigid link: l_i from the vehicle to p_i (the fixture kept q_i and moved x_i)
    const l = state.links[i];
    assert.ok(Math.abs(l.distance - l.length) < 1e-4 * l.length, JSON.stringify(l));
    assert.ok(pl.screen[i].visible, `attachment ${i + 1} on screen`);
  });
  // the attachment spheres are apart on the page (the triangle is not seen edge-on)
  const d = Math.hypot(pl.screen[0].x - pl.screen[1].x, pl.screen[0].y - pl.screen[1].y);
  assert.ok(d > 20, `attachments 1 and 2 only ${d.toFixed(1)} px apart`);
  const { variance } = await canvasStats(p);
  assert.ok(variance > 20, `canvas pixel variance ${variance.toFixed(2)}: blank?`);
  await p.screenshot({ path: SCREENSHOT.replace(/\.png$/, '-rigid-body.png') });
  assert.deepEqual(problems, []);
});

test('a rigid-body load turns between frames and with the scrubber', async () => {
  const { page: p } = await rigid();
  const at = (t) => p.evaluate((t) => { window.multiliftReplay.setTime(t); return window.multiliftReplay.payload(); }, t);
  const a = await at(0.5);
  const b = await at(1.5);
  // yaw from the drawn R_0: 0.3 + 1.5 t
  const yaw = (pl) => Math.atan2(pl.R[3], pl.R[0]);
  const wrap = (x) => Math.atan2(Math.sin(x), Math.cos(x));
  assert.ok(Math.abs(wrap(yaw(a) - (0.3 + 0.75))) < 1e-4, `yaw at 0.5 s: ${yaw(a)}`);
  assert.ok(Math.abs(wrap(yaw(b) - (0.3 + 2.25))) < 1e-4, `yaw at 1.5 s: ${yaw(b)}`);
  const mid = await at(1.005); // half-way between two logged rows: slerp
  assert.ok(Math.abs(wrap(yaw(mid) - (0.3 + 1.5 * 1.005))) < 1e-4, `yaw at 1.005 s: ${yaw(mid)}`);
});
