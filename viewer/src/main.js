// multilift replay page: wires the embedded run data to the 3D view, the plots and the
// playback controls. `window.multiliftReplay` is a small, deliberate API used by the
// browser tests (and handy from the devtools console).

import 'uplot/dist/uPlot.min.css';
import './style.css';
import { readEmbeddedData, prepare, locate } from './data.js';
import { ReplayScene } from './scene.js';
import { Plots, INTERVAL_KINDS, EVENT_DASH } from './plots.js';

const $ = (id) => document.getElementById(id);

function fmt(v, digits = 3) {
  if (v === null || v === undefined || !Number.isFinite(v)) return '–';
  return Math.abs(v) < 1e-3 && v !== 0 ? v.toExponential(2) : v.toFixed(digits);
}

function header(run) {
  document.title = `${run.name} — multilift replay`;
  $('title').textContent = run.name;
  const o = run.outcome;
  const badge = $('status');
  badge.textContent = o.result;
  badge.classList.add(OUTCOME_BADGES[o.result] || 'bad');
  badge.dataset.result = o.result;
  badge.title = outcomeText(o);
  const why = $('outcome');
  if (o.result !== 'completed' && (o.reason || o.t !== null)) {
    // the simulator's reasons usually say when already ("... at t = 0.782 s")
    const when = o.t !== null && !/\bt = /.test(o.reason) ? `t = ${o.t.toFixed(3)} s` : null;
    why.textContent = [o.reason, when].filter(Boolean).join(' · ');
    why.style.color = o.color;
    why.hidden = false;
  }
  const tEnd = run.t[run.t.length - 1];
  const parts = [
    `${run.n} vehicle${run.n === 1 ? '' : 's'}`,
    `t = ${fmt(run.t[0], 2)} … ${fmt(tEnd, 2)} s`,
    run.controller ? `controller: ${run.controller}` : null,
    run.framesShown < run.framesLogged ? `${run.framesShown} of ${run.framesLogged} logged frames shown` : `${run.framesShown} frames`,
    run.framesDropped ? `last ${run.framesDropped} logged rows not finite (not shown)` : null,
    run.cables ? cableCount(run) : null,
    run.payload ? 'rigid-body load' : null,
    run.scenarioFile || null,
    run.version ? `multilift ${run.version}` : null,
  ];
  $('meta').textContent = parts.filter(Boolean).join(' · ');
}

// "cables: 3 slack events": from the links' counts, else from the events.
function cableCount(run) {
  const counts = run.cables.links.map((l) => l.slackEvents);
  const n = counts.length && counts.every((c) => c !== null)
    ? counts.reduce((s, c) => s + c, 0)
    : run.cables.events.filter((e) => e.kind === 'slack').length;
  return `cables: ${n} slack event${n === 1 ? '' : 's'}`;
}

// The badge class of each flight result, as on the results index.
const OUTCOME_BADGES = { completed: 'ok', lost: 'lost', crashed: 'crashed', failed: 'bad' };

function outcomeText(o) {
  return [o.result, o.reason].filter(Boolean).join(': ') + (o.t !== null ? ` at t = ${o.t.toFixed(3)} s` : '');
}

// Where a lost or crashed flight ended, on the time scrubber (a click jumps there); null
// for a flight that completed or failed.
function outcomeMark(run, layer, seek) {
  const o = run.outcome;
  if (!o.marked) return null;
  const t0 = run.t[0];
  const span = run.t[run.t.length - 1] - t0;
  const mark = document.createElement('span');
  mark.className = `outcome-mark ${o.result}`;
  const at = Math.min(Math.max(o.t, t0), t0 + span);
  mark.style.left = `${span > 0 ? (100 * (at - t0)) / span : 0}%`;
  mark.style.borderColor = o.color;
  if (span > 0 && at - t0 > 0.5 * span) mark.classList.add('flip');
  mark.style.color = o.color;
  mark.title = outcomeText(o);
  mark.dataset.t = String(o.t);
  mark.dataset.result = o.result;
  mark.textContent = o.result;
  mark.addEventListener('click', () => seek(o.t));
  layer.appendChild(mark);
  layer.hidden = false;
  return mark;
}

function eventText(e) {
  const what = e.kind === 'slack' ? 'goes slack'
    : `snaps taut${e.impulse !== null ? `, impulse ${+e.impulse.toPrecision(3)} N s` : ''}`;
  return `t = ${e.t.toFixed(3)} s · link ${e.link} ${what}`;
}

// The cable events as ticks along the time scrubber (tooltip: time, link, kind); a click
// on a tick jumps to the event.
function eventTicks(run, layer, seek) {
  const ticks = [];
  if (!run.cables || !run.cables.events.length) return ticks;
  const t0 = run.t[0];
  const span = run.t[run.t.length - 1] - t0;
  for (const e of run.cables.events) {
    if (e.t < t0 || e.t > t0 + span) continue;
    const v = run.vehicles[e.link - 1];
    const tick = document.createElement('span');
    tick.className = `tick ${e.kind}`;
    tick.style.left = `${span > 0 ? (100 * (e.t - t0)) / span : 0}%`;
    tick.style.borderLeftColor = v ? v.color : '#cccccc';
    tick.title = eventText(e);
    tick.dataset.t = String(e.t);
    tick.dataset.link = String(e.link);
    tick.dataset.kind = e.kind;
    tick.addEventListener('click', () => seek(e.t));
    layer.appendChild(tick);
    ticks.push(tick);
  }
  layer.hidden = false;
  return ticks;
}

function shapeText(sh) {
  const m = (v) => `${+v.toPrecision(3)} m`;
  if (sh.kind === 'box') return `box ${sh.size.map((v) => +v.toPrecision(3)).join(' × ')} m`;
  if (sh.kind === 'bar') return `bar ${m(sh.size)}`;
  return `triangle, side ${m(sh.size)}`;
}

function legend(run) {
  const el = $('legend3d');
  const row = (swatchClass, color, text) => {
    const r = document.createElement('div');
    r.className = 'row';
    const sw = document.createElement('span');
    sw.className = `sw ${swatchClass}`;
    sw.style.borderColor = color;
    if (swatchClass === 'dot') sw.style.background = color;
    r.appendChild(sw);
    r.appendChild(document.createTextNode(text));
    el.appendChild(r);
  };
  for (const v of run.vehicles) row('', v.color, `vehicle ${v.index}`);
  row('dot', '#f2f2f2', run.payload ? 'load centre y' : 'load');
  if (run.payload) {
    if (run.payload.shape) row('', '#c9d3e0', `load: ${shapeText(run.payload.shape)}, attitude R_0`);
    row('', '#e5534b', 'load body axes b1 (red), b2 (green), b3 (blue)');
    row('dot', '#b8c0cc', 'attachment points p_i = y + R_0 ρ_i');
  }
  if (run.yd) row('dash', '#ff5a52', 'desired load path y_d');
  row('', '#5b9cff', 'actual load path y');
  if (run.cables || run.vehicles.some((v) => v.slack)) {
    row('', '#b8c0cc', 'cable, taut');
    row('', '#e0a43a', 'cable, slack (sags)');
  }
}

// What the simulator warns of in this run (summary.json "warnings": what a real flight
// could not do, slack cables, rotors at a limit),
// where it cannot be missed: at the top of the plots. Older runs have no such list.
function warningsPanel(run, container) {
  if (!run.warnings || run.warnings.length === 0) return null;
  const panel = document.createElement('details');
  panel.id = 'warnings';
  panel.className = 'warnings';
  panel.open = true;
  panel.dataset.count = String(run.warnings.length);
  const summary = document.createElement('summary');
  const n = run.warnings.length;
  summary.textContent = `⚠ ${n} warning${n === 1 ? '' : 's'}: what a real flight could not do, or should be told of (slack cables, rotors at a limit)`;
  panel.appendChild(summary);
  const list = document.createElement('ul');
  for (const w of run.warnings) {
    const li = document.createElement('li');
    li.textContent = w;
    list.appendChild(li);
  }
  panel.appendChild(list);
  container.appendChild(panel);
  return panel;
}

// The key to the shading of the plots, for the kinds that occur in this run.
function shadingLegend(run, container) {
  const present = INTERVAL_KINDS.filter((k) => run.intervals[k.key] && run.intervals[k.key].length);
  const slack = run.vehicles.filter((v) => v.slackIntervals && v.slackIntervals.length);
  const events = run.cables ? run.cables.events : [];
  if (!present.length && !slack.length && !events.length) return null;
  const el = document.createElement('div');
  el.id = 'shading';
  el.className = 'shading-legend';
  const lead = document.createElement('span');
  lead.className = 'lead';
  lead.textContent = 'shaded:';
  el.appendChild(lead);
  for (const k of present) {
    const list = run.intervals[k.key];
    const total = list.reduce((s, [a, b]) => s + (b - a), 0);
    const item = document.createElement('span');
    item.className = 'item';
    item.dataset.kind = k.key;
    item.dataset.intervals = String(list.length);
    const sw = document.createElement('span');
    sw.className = 'sw';
    sw.style.background = k.color;
    item.appendChild(sw);
    item.appendChild(document.createTextNode(
      `${k.label}: ${list.length} interval${list.length === 1 ? '' : 's'}, ${total.toFixed(total < 0.1 ? 3 : 2)} s`));
    el.appendChild(item);
  }
  // per link, in its vehicle's colour, on the plots of |e_y|, |e_qi|, tensions and cables
  for (const v of slack) {
    const total = v.slackIntervals.reduce((s, [a, b]) => s + (b - a), 0);
    const item = document.createElement('span');
    item.className = 'cable-item';
    item.dataset.link = String(v.index);
    item.dataset.intervals = String(v.slackIntervals.length);
    const sw = document.createElement('span');
    sw.className = 'sw';
    sw.style.background = v.color;
    item.appendChild(sw);
    const n = v.slackIntervals.length;
    item.appendChild(document.createTextNode(
      `link ${v.index} slack: ${n} interval${n === 1 ? '' : 's'}, ${total.toFixed(total < 0.1 ? 3 : 2)} s`));
    el.appendChild(item);
  }
  for (const kind of ['slack', 'taut']) {
    if (!events.some((e) => e.kind === kind)) continue;
    const item = document.createElement('span');
    item.className = 'cable-item event';
    item.dataset.event = kind;
    const sw = document.createElement('span');
    sw.className = `line ${kind}`;
    item.appendChild(sw);
    const n = events.filter((e) => e.kind === kind).length;
    item.appendChild(document.createTextNode(`${kind === 'slack' ? 'goes slack' : 'snaps taut'} (${n})`));
    el.appendChild(item);
  }
  container.appendChild(el);
  return el;
}

function start() {
  let run;
  try {
    run = prepare(readEmbeddedData());
  } catch (err) {
    $('title').textContent = 'no run data';
    $('scene').innerHTML = '';
    const p = document.createElement('p');
    p.className = 'no-webgl';
    p.textContent = String(err.message || err);
    $('scene').appendChild(p);
    return;
  }
  header(run);
  legend(run);

  const t0 = run.t[0];
  const t1 = run.t[run.t.length - 1];
  const scrub = $('scrub');
  scrub.min = String(t0);
  scrub.max = String(t1);
  scrub.value = String(t0);

  let view = null;
  try {
    view = new ReplayScene($('scene'), run);
  } catch (err) {
    const p = document.createElement('p');
    p.className = 'no-webgl';
    p.textContent = `The 3D view needs WebGL, which is not available here (${err.message || err}). The plots still work.`;
    $('scene').appendChild(p);
  }

  const state = { time: t0, playing: false, speed: 1, last: null };
  warningsPanel(run, $('plots'));
  shadingLegend(run, $('plots'));
  const plots = new Plots($('plots'), run, (t) => setTime(t));
  const ticks = eventTicks(run, $('scrub-events'), (t) => { setPlaying(false); setTime(t); });
  const endMark = outcomeMark(run, $('scrub-outcome'), (t) => { setPlaying(false); setTime(t); });

  function setTime(t) {
    state.time = Math.min(Math.max(t, t0), t1);
    if (view) view.setTime(state.time);
    plots.setTime(state.time);
    scrub.value = String(state.time);
    const { k } = locate(run.t, state.time);
    $('time').textContent = `t = ${state.time.toFixed(3)} s / ${t1.toFixed(3)} s`;
    $('time').dataset.frame = String(k);
  }

  function setPlaying(on) {
    if (on && state.time >= t1) setTime(t0);
    state.playing = on;
    state.last = null;
    $('play').textContent = on ? '❚❚ Pause' : '▶ Play';
  }

  $('play').addEventListener('click', () => setPlaying(!state.playing));
  scrub.addEventListener('input', () => {
    setPlaying(false);
    setTime(parseFloat(scrub.value));
  });
  $('speed').addEventListener('change', (e) => { state.speed = parseFloat(e.target.value); });
  $('follow').addEventListener('change', (e) => { if (view) view.setFollow(e.target.checked); });
  $('trail').addEventListener('change', (e) => {
    if (!view) return;
    const v = e.target.value;
    view.setTrail(v === 'all' ? Infinity : parseFloat(v));
    view.render();
  });
  $('reset').addEventListener('click', () => { if (view) view.resetView(); });
  document.addEventListener('keydown', (e) => {
    // focused controls keep their own keys (space on a button clicks it, arrows move the slider)
    if (e.target && ['BUTTON', 'SELECT', 'INPUT', 'TEXTAREA'].includes(e.target.tagName)) return;
    if (e.key === ' ') { e.preventDefault(); setPlaying(!state.playing); }
    if (e.key === 'ArrowRight' || e.key === 'ArrowLeft') {
      e.preventDefault();
      const { k } = locate(run.t, state.time);
      const next = Math.min(Math.max(k + (e.key === 'ArrowRight' ? 1 : -1), 0), run.t.length - 1);
      setPlaying(false);
      setTime(run.t[next]);
    }
  });

  function frame(now) {
    if (state.playing) {
      if (state.last !== null) {
        const dt = Math.min((now - state.last) / 1000, 0.25);
        const t = state.time + dt * state.speed;
        setTime(t);
        if (t >= t1) setPlaying(false);
      }
      state.last = now;
    } else if (view) {
      view.render(); // orbit-control damping
    }
    requestAnimationFrame(frame);
  }
  setTime(t0);
  requestAnimationFrame(frame);

  window.multiliftReplay = {
    ready: true,
    name: run.name,
    vehicles: run.n,
    frames: run.t.length,
    start: t0,
    end: t1,
    webgl: view !== null,
    setTime,
    getTime: () => state.time,
    play: () => setPlaying(true),
    pause: () => setPlaying(false),
    isPlaying: () => state.playing,
    vehicleScreenPosition: (i) => (view ? view.vehicleScreenPosition(i) : null),
    loadScreenPosition: () => (view ? view.loadScreenPosition() : null),
    warnings: run.warnings ? run.warnings.slice() : null,
    outcome: { result: run.outcome.result, reason: run.outcome.reason, t: run.outcome.t },
    outcomeMark: () => {
      if (!endMark) return null;
      const o0 = run.outcome;
      const r = endMark.getBoundingClientRect();
      return {
        t: Number(endMark.dataset.t), result: endMark.dataset.result, title: endMark.title,
        x: endMark.classList.contains('flip') ? r.right : r.left, y: r.top + r.height / 2,
        color: o0.color,
      };
    },
    intervals: JSON.parse(JSON.stringify(run.intervals)),
    intervalKinds: INTERVAL_KINDS.map((k) => ({ ...k })),
    plotMarks: () => plots.drawnMarks(),
    cables: run.cables ? JSON.parse(JSON.stringify(run.cables)) : null,
    linkShapes: () => (view ? view.linkShapes() : null),
    payload: () => (view ? view.payloadState() : null),
    eventTicks: () => ticks.map((el) => {
      const r = el.getBoundingClientRect();
      return {
        t: Number(el.dataset.t), link: Number(el.dataset.link), kind: el.dataset.kind, title: el.title,
        x: r.left + r.width / 2, y: r.top + r.height / 2, width: r.width, height: r.height,
        dash: EVENT_DASH[el.dataset.kind].length > 0,
      };
    }),
  };
}

if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', start);
else start();
