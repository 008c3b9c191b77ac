// Reads the run data embedded in the page and prepares it for display.
//
// The stored frame is the paper's: e3 points down. For display we rotate by pi about
// e1, (x, y, z) -> (x, -y, -z), a proper rotation (z up, still right-handed). Rotations
// R (body -> inertial) become P R P with P = diag(1, -1, -1).

export const DEFAULT_COLORS = ['#1f77b4', '#ff7f0e', '#2ca02c', '#9467bd', '#8c564b',
  '#e377c2', '#17becf', '#bcbd22', '#7f7f7f', '#d62728'];

export function readEmbeddedData(doc = document) {
  const el = doc.getElementById('multilift-data');
  if (!el) throw new Error('multilift: the page has no embedded data block');
  const text = el.textContent.trim();
  if (!text.startsWith('{')) { // still the template's placeholder
    throw new Error('multilift: this is the bare replay template; no run data was embedded');
  }
  return JSON.parse(text);
}

function toFloat32(a, fill = NaN) {
  const out = new Float32Array(a ? a.length : 0);
  if (!a) return out;
  for (let k = 0; k < a.length; k++) out[k] = a[k] === null ? fill : a[k];
  return out;
}

// Flat [x0, y0, z0, x1, ...] in the stored frame -> Float32Array in the display frame.
// Frames that are not finite hold the previous point, so lines stay drawable.
function pointsToDisplay(flat) {
  const p = toFloat32(flat);
  for (let k = 0; k < p.length; k += 3) {
    if (!(Number.isFinite(p[k]) && Number.isFinite(p[k + 1]) && Number.isFinite(p[k + 2]))) {
      if (k >= 3) p.copyWithin(k, k - 3, k); else p.fill(0, 0, 3);
      continue;
    }
    p[k + 1] = -p[k + 1];
    p[k + 2] = -p[k + 2];
  }
  return p;
}

// Flat row-major 3x3 matrices -> P R P, still row-major.
const SIGN = [1, -1, -1, -1, 1, 1, -1, 1, 1];
function rotationsToDisplay(flat) {
  const r = toFloat32(flat);
  for (let k = 0; k < r.length; k += 9) {
    let finite = true;
    for (let j = 0; j < 9; j++) finite = finite && Number.isFinite(r[k + j]);
    if (!finite) { // hold the previous attitude (identity at the start)
      if (k >= 9) r.copyWithin(k, k - 9, k); else r.set([1, 0, 0, 0, 1, 0, 0, 0, 1], 0);
      continue;
    }
    for (let j = 0; j < 9; j++) r[k + j] *= SIGN[j];
  }
  return r;
}

// {kind: [[t0, t1], ...]} with only well-formed, ordered pairs; {} when absent.
function intervals(raw) {
  const out = {};
  if (!raw || typeof raw !== 'object') return out;
  for (const [kind, list] of Object.entries(raw)) {
    if (!Array.isArray(list)) continue;
    out[kind] = list
      .filter((p) => Array.isArray(p) && p.length === 2 && Number.isFinite(p[0]) && Number.isFinite(p[1]))
      .map(([a, b]) => (a <= b ? [a, b] : [b, a]));
  }
  return out;
}

// [[t0, t1], ...] of one link, well-formed and ordered; null when absent.
function pairs(raw) {
  if (!Array.isArray(raw)) return null;
  return intervals({ list: raw }).list;
}

// summary.json "cables" as embedded: {links: [{link, restitution, slack_events,
// slack_time}], events: [{t, link, kind: 'slack' | 'taut', impulse}]} sorted by time,
// malformed entries dropped; null for a run without cables.
const EVENT_KINDS = ['slack', 'taut'];
function cables(raw, n) {
  if (!raw || typeof raw !== 'object') return null;
  const num = (v) => (typeof v === 'number' && Number.isFinite(v) ? v : null);
  const link = (v) => Number.isInteger(v) && v >= 1 && v <= n;
  const links = (Array.isArray(raw.links) ? raw.links : [])
    .filter((l) => l && link(l.link))
    .map((l) => ({
      link: l.link, restitution: num(l.restitution),
      slackEvents: Number.isInteger(l.slack_events) ? l.slack_events : null, slackTime: num(l.slack_time),
    }));
  const events = (Array.isArray(raw.events) ? raw.events : [])
    .filter((e) => e && num(e.t) !== null && link(e.link) && EVENT_KINDS.includes(e.kind))
    .map((e) => ({ t: e.t, link: e.link, kind: e.kind, impulse: e.kind === 'taut' ? num(e.impulse) : null }))
    .sort((a, b) => a.t - b.t || a.link - b.link);
  return { links, events };
}

// [f_min, f_max] allowed by a vehicle's rotors (either may be null: unbounded), or null.
function limits(raw) {
  if (!Array.isArray(raw) || raw.length !== 2) return null;
  const side = (v) => (v === null || !Number.isFinite(v) ? null : v);
  const pair = [side(raw[0]), side(raw[1])];
  return pair[0] === null && pair[1] === null ? null : pair;
}

// How the flight ended, {result, reason, t}; a data block without one (written before
// outcomes existed) is completed when its status is ok, failed otherwise.
const OUTCOME_COLORS = { completed: '#3fb984', lost: '#f0883e', crashed: '#e5534b', failed: '#e5534b' };

function outcome(raw, status, colors) {
  const o = raw && typeof raw === 'object' && typeof raw.result === 'string' && raw.result
    ? { result: raw.result, reason: typeof raw.reason === 'string' ? raw.reason : '',
      t: Number.isFinite(raw.t) ? raw.t : null }
    : status === 'ok' ? { result: 'completed', reason: '', t: null }
      : { result: 'failed', reason: status || 'unknown', t: null };
  const palette = { ...OUTCOME_COLORS, ...(colors && typeof colors === 'object' ? colors : {}) };
  o.color = palette[o.result] || OUTCOME_COLORS.failed;
  // Only an ended flight has a time to mark; a failed run just stops logging.
  o.marked = (o.result === 'lost' || o.result === 'crashed') && o.t !== null;
  return o;
}

// A rigid-body load's shape, {box: [a, b, c]} | {bar: L} | {triangle: s} with positive
// sizes, as {kind, size}; null when absent or not one of these (then only the body axes
// and the attachment points are drawn).
const SHAPE_SIZES = { box: 3, bar: 1, triangle: 1 };
function shape(raw) {
  if (!raw || typeof raw !== 'object' || Array.isArray(raw)) return null;
  const keys = Object.keys(raw);
  if (keys.length !== 1 || !(keys[0] in SHAPE_SIZES)) return null;
  const kind = keys[0];
  let size = raw[kind];
  if (SHAPE_SIZES[kind] === 1 && Array.isArray(size) && size.length === 1) size = size[0];
  const ok = (v) => typeof v === 'number' && Number.isFinite(v) && v > 0;
  if (SHAPE_SIZES[kind] === 1) return ok(size) ? { kind, size } : null;
  return Array.isArray(size) && size.length === 3 && size.every(ok) ? { kind, size: size.slice() } : null;
}

// The load of a rigid-body run: its attitude R_0 per frame (display frame, P R_0 P), its
// shape, and the attachment points rho_i in the display body frame (P rho_i); null for a
// point load (and for data written before loads could be rigid bodies).
function payload(raw, n, frames) {
  if (!raw || typeof raw !== 'object' || raw.type !== 'rigid-body') return null;
  const list = Array.isArray(raw.attachments) ? raw.attachments : [];
  const attachments = [];
  for (let i = 0; i < n; i++) {
    const a = list[i];
    const ok = Array.isArray(a) && a.length === 3 && a.every((v) => typeof v === 'number' && Number.isFinite(v));
    attachments.push(ok ? [a[0], -a[1], -a[2]] : [0, 0, 0]);
  }
  const R = Array.isArray(raw.R) && raw.R.length === 9 * frames ? rotationsToDisplay(raw.R) : null;
  return { type: raw.type, shape: shape(raw.shape), R, attachments };
}

export function prepare(raw) {
  const t = Float64Array.from(raw.t || []);
  if (t.length === 0) throw new Error('multilift: the run has no frames');
  const n = raw.n || (raw.vehicles ? raw.vehicles.length : 0);
  const colors = raw.colors && raw.colors.length ? raw.colors : DEFAULT_COLORS;
  const vehicles = (raw.vehicles || []).map((v, k) => ({
    index: k + 1,
    color: colors[k % colors.length],
    x: pointsToDisplay(v.x),
    R: v.R ? rotationsToDisplay(v.R) : null,
    linkLength: v.link_length || 1,
    tension: v.tension || null,
    thrust: v.f || null,
    psi: v.psi || null,
    eq: v.e_q || null,
    thrustLimits: limits(v.thrust_limits),
    // cables: 1 / 0 per frame, |x_i - p_i| per frame, slack intervals from every logged row
    slack: Array.isArray(v.slack) ? toFloat32(v.slack, 0) : null,
    distance: Array.isArray(v.distance) ? v.distance : null,
    slackIntervals: pairs(v.slack_intervals),
  }));
  return {
    name: raw.name || 'run',
    status: raw.status || 'unknown',
    outcome: outcome(raw.outcome, raw.status, raw.outcome_colors),
    scenarioFile: raw.scenario_file || '',
    version: raw.multilift_version || '',
    controller: raw.controller || null,
    framesShown: t.length,
    framesLogged: raw.frames_logged || t.length,
    framesDropped: raw.frames_dropped_at_end || 0,
    t,
    y: pointsToDisplay(raw.y),
    yd: raw.yd ? pointsToDisplay(raw.yd) : null,
    ey: raw.e_y || null,
    n,
    vehicles,
    finalErrors: raw.final_errors || {},
    intervals: intervals(raw.intervals),
    // null: the run predates the checks; [] : checked, nothing impossible happened
    warnings: Array.isArray(raw.warnings) ? raw.warnings.map(String) : null,
    cables: cables(raw.cables, vehicles.length),
    payload: payload(raw.payload, vehicles.length, t.length),
  };
}

// Index k and weight a with t in [t[k], t[k+1]] (a in [0, 1]); clamps to the ends.
export function locate(t, time) {
  const last = t.length - 1;
  if (!(time > t[0])) return { k: 0, a: 0 };
  if (time >= t[last]) return { k: last, a: 0 };
  let lo = 0, hi = last;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (t[mid] <= time) lo = mid; else hi = mid;
  }
  const span = t[hi] - t[lo];
  return { k: lo, a: span > 0 ? (time - t[lo]) / span : 0 };
}
