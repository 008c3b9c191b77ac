// Time-series plots (uPlot) with a marker at the replay time; click a plot to seek.
// Every plot shades the time intervals where something physically impossible (or cut by
// the rotors) happened; the thrust plot also draws the limits the rotors allow. When the
// links are cables, the plots where it matters (|e_y|, |e_qi|, tensions, and the cables'
// distance / length) shade where each link is slack, in its vehicle's colour, and draw
// the cable events: dashed where a link goes slack, solid where it snaps taut.

import uPlot from 'uplot';

const AXIS = { stroke: '#8d97a8', grid: { stroke: '#252d3a', width: 1 }, ticks: { stroke: '#2a3342', width: 1 } };

// What the shading means; the order is the lane order of the bars along the top edge.
export const INTERVAL_KINDS = [
  { key: 'compression', color: '#e5534b', label: 'link in compression (t_i < 0)' },
  { key: 'negative_thrust', color: '#b07cff', label: 'negative thrust (f_i < 0)' },
  { key: 'saturated', color: '#e0a43a', label: 'command cut to the rotor limits' },
];
const SHARED_LIMIT_COLOR = '#cfd6e0';
const WASH_ALPHA = 0.10; // light enough that overlapping kinds and the series stay legible
const LANE_PX = 4; // one bar per kind in a strip above the plot area, so kinds never mix
const LANE_GAP_PX = 1;
const SLACK_ALPHA = 0.13;
export const EVENT_DASH = { slack: [3, 3], taut: [] }; // CSS pixels; solid when empty

// Vehicles with equal rotor limits share one pair of lines:
// [{ key: 'all' | '1-3', vehicles: [i...], min, max, color }].
export function limitGroups(vehicles) {
  const groups = new Map();
  for (const v of vehicles) {
    if (!v.thrustLimits) continue;
    const id = v.thrustLimits.join(',');
    if (!groups.has(id)) groups.set(id, { vehicles: [], min: v.thrustLimits[0], max: v.thrustLimits[1], colors: [] });
    groups.get(id).vehicles.push(v.index);
    groups.get(id).colors.push(v.color);
  }
  return Array.from(groups.values(), (g) => ({
    key: g.vehicles.length === vehicles.length ? 'all' : g.vehicles.join('-'),
    vehicles: g.vehicles,
    min: g.min,
    max: g.max,
    color: g.vehicles.length === 1 ? g.colors[0] : SHARED_LIMIT_COLOR,
  }));
}

function groupName(g) {
  if (g.key === 'all') return 'every vehicle';
  return `vehicle${g.vehicles.length > 1 ? 's' : ''} ${g.vehicles.join(', ')}`;
}

function presentKinds(intervals) {
  return INTERVAL_KINDS.filter((k) => intervals[k.key] && intervals[k.key].length);
}

// The lanes a plot draws in its strip: one per kind of interval that occurs, then (on the
// plots that show cables) one per link that goes slack.
function lanes(intervals, cable) {
  const out = presentKinds(intervals).map((k) => ({ key: k.key, color: k.color, list: intervals[k.key], wash: k.color }));
  if (cable) {
    for (const b of cable.bands) out.push({ key: `slack${b.link}`, link: b.link, color: b.color, list: b.list, wash: b.color });
  }
  return out;
}

// Draws the intervals (a wash under the series, and a bar per kind in the strip above the
// plot area), the cable events and the limit lines, and records what it drew, in canvas
// pixels, for the tests.
function marksPlugin(intervals, groups, record, cable = null, end = null) {
  const kinds = lanes(intervals, cable);
  const spans = (u) => {
    const { left, width } = u.bbox;
    const out = [];
    const minWidth = 2 * (devicePixelRatio || 1); // a one-row interval stays visible
    kinds.forEach((k, lane) => {
      for (const [a, b] of k.list) {
        let x0 = Math.max(u.valToPos(a, 'x', true), left);
        let x1 = Math.min(u.valToPos(b, 'x', true), left + width);
        if (!(x1 >= x0 - minWidth)) continue; // outside the shown time range
        if (x1 - x0 < minWidth) {
          const c = 0.5 * (x0 + x1);
          x0 = Math.max(left, c - minWidth / 2);
          x1 = Math.min(left + width, x0 + minWidth);
        }
        out.push({ kind: k.key, link: k.link, color: k.color, lane, x0, x1 });
      }
    });
    return out;
  };
  return {
    hooks: {
      drawClear: [(u) => {
        const { ctx } = u;
        const { top, height } = u.bbox;
        ctx.save();
        for (const s of spans(u)) {
          ctx.globalAlpha = s.link ? SLACK_ALPHA : WASH_ALPHA;
          ctx.fillStyle = s.color;
          ctx.fillRect(s.x0, top, s.x1 - s.x0, height);
        }
        ctx.restore();
      }],
      draw: [(u) => {
        const { ctx } = u;
        const { left, top, width, height } = u.bbox;
        const px = devicePixelRatio || 1;
        const lane = LANE_PX * px;
        const pitch = (LANE_PX + LANE_GAP_PX) * px;
        record.shaded = [];
        record.slack = [];
        record.events = [];
        record.limits = [];
        ctx.save();
        for (const s of spans(u)) {
          const y0 = top - (kinds.length - s.lane) * pitch;
          ctx.fillStyle = s.color;
          ctx.fillRect(s.x0, y0, s.x1 - s.x0, lane);
          if (s.link) record.slack.push({ link: s.link, color: s.color, x0: s.x0, x1: s.x1, y0, y1: y0 + lane });
          else record.shaded.push({ kind: s.kind, x0: s.x0, x1: s.x1, y0, y1: y0 + lane });
        }
        for (const e of cable ? cable.events : []) {
          const x = Math.round(u.valToPos(e.t, 'x', true)) + 0.5;
          if (!(x >= left - 1 && x <= left + width + 1)) continue;
          ctx.strokeStyle = e.color;
          ctx.lineWidth = px;
          ctx.setLineDash(EVENT_DASH[e.kind].map((d) => d * px));
          ctx.beginPath();
          ctx.moveTo(x, top);
          ctx.lineTo(x, top + height);
          ctx.stroke();
          record.events.push({ t: e.t, link: e.link, kind: e.kind, color: e.color, x, y0: top, y1: top + height });
        }
        ctx.setLineDash([]);
        record.outcome = null;
        if (end) {
          // where a lost or crashed flight ended, in the colour of its badge
          const x = Math.round(u.valToPos(end.t, 'x', true)) + 0.5;
          if (x >= left - 1 && x <= left + width + 1) {
            ctx.strokeStyle = end.color;
            ctx.lineWidth = 2 * px;
            ctx.beginPath();
            ctx.moveTo(x, top);
            ctx.lineTo(x, top + height);
            ctx.stroke();
            record.outcome = { t: end.t, result: end.result, color: end.color, x, y0: top, y1: top + height };
          }
        }
        ctx.font = `${Math.round(10.5 * px)}px system-ui, sans-serif`;
        ctx.textAlign = 'right';
        ctx.textBaseline = 'bottom';
        for (const g of groups) {
          for (const [side, value] of [['min', g.min], ['max', g.max]]) {
            if (value === null) continue;
            const y = Math.round(u.valToPos(value, 'y', true)) + 0.5;
            if (!(y >= top - 1 && y <= top + height + 1)) continue;
            ctx.strokeStyle = g.color;
            ctx.lineWidth = 1.5 * px;
            ctx.setLineDash([6 * px, 4 * px]);
            ctx.beginPath();
            ctx.moveTo(left, y);
            ctx.lineTo(left + width, y);
            ctx.stroke();
            const whose = g.key === 'all' ? '' : ` (${groupName(g)})`;
            const text = `rotor ${side} ${+value.toPrecision(3)} N${whose}`;
            const tx = left + width - 4 * px;
            const ty = side === 'max' ? y + 13 * px : y - 2 * px; // inside the range, away from the edge
            const w = ctx.measureText(text).width;
            ctx.setLineDash([]);
            ctx.fillStyle = 'rgba(15, 19, 26, 0.75)'; // legible over the series
            ctx.fillRect(tx - w - 3 * px, ty - 11 * px, w + 6 * px, 12 * px);
            ctx.fillStyle = g.color;
            ctx.fillText(text, tx, ty);
            record.limits.push({ key: g.key, side, value, y, x0: left, x1: left + width, color: g.color });
          }
        }
        ctx.restore();
      }],
    },
  };
}

// The slack bands (per link that goes slack, in its vehicle's colour) and the events the
// cable plots draw; null for a run without cables.
export function cableMarks(run) {
  const cableLinks = run.vehicles.filter((v) => v.slack || v.slackIntervals);
  if (!cableLinks.length && !run.cables) return null;
  const color = (i) => (run.vehicles[i - 1] ? run.vehicles[i - 1].color : '#cccccc');
  return {
    bands: cableLinks.filter((v) => v.slackIntervals && v.slackIntervals.length)
      .map((v) => ({ link: v.index, color: v.color, list: v.slackIntervals })),
    events: (run.cables ? run.cables.events : []).map((e) => ({ ...e, color: color(e.link) })),
  };
}

function note(el, text) {
  const div = document.createElement('div');
  div.className = 'note';
  div.textContent = text;
  el.appendChild(div);
}

function finiteOrNull(a, positiveOnly) {
  return Array.from(a, (v) => (v === null || !Number.isFinite(v) || (positiveOnly && !(v > 0)) ? null : v));
}

// Linear y range with a margin; a constant series gets a visible band around it.
function padRange(u, min, max) {
  if (min == null || max == null) return [0, 1];
  if (min === max) {
    const pad = Math.abs(min) * 0.1 || 1;
    return [min - pad, max + pad];
  }
  return uPlot.rangeNum(min, max, 0.1, true);
}

// Log axis ticks at whole decades only (at most ~6 of them).
function decades(u, axisIdx, min, max) {
  if (!(min > 0) || !(max > 0)) return [];
  const lo = Math.ceil(Math.log10(min) - 1e-9);
  const hi = Math.floor(Math.log10(max) + 1e-9);
  const step = Math.max(1, Math.ceil((hi - lo + 1) / 6));
  const out = [];
  for (let e = lo; e <= hi; e += step) out.push(10 ** e);
  return out;
}

export class Plots {
  constructor(container, run, onSeek) {
    this.container = container;
    this.run = run;
    this.onSeek = onSeek;
    this.plots = [];
    this.marks = [];
    this.hovering = false;
    const t = Array.from(run.t);
    const vehicles = run.vehicles;
    const openLoop = !run.controller || /open/.test(run.controller);
    const missing = (what) => (openLoop ? 'no controller errors in this run (open loop)' : `no ${what} logged in this run`);

    const perVehicle = (key, label) => vehicles.every((v) => v[key])
      ? vehicles.map((v) => ({ label: `${label}${v.index}`, stroke: v.color, values: v[key] }))
      : null;

    const specs = [
      {
        title: 'load position error |e_y|', unit: 'm, log scale', log: true, cables: true,
        series: run.ey ? [{ label: '|e_y|', stroke: '#e6e6e6', values: run.ey }] : null,
        missing: 'no desired trajectory in this run',
      },
      { title: 'attitude error Ψ_i', unit: 'deg', series: perVehicle('psi', 'Ψ'), missing: missing('attitude errors') },
      { title: 'link direction error |e_qi|', unit: '–', series: perVehicle('eq', 'e_q'), missing: missing('link direction errors'), cables: true },
      { title: 'link tension t_i', unit: 'N (positive pulls)', series: perVehicle('tension', 'vehicle '), missing: 'no tensions logged in this run', cables: true },
      { title: 'thrust f_i', unit: 'N', series: perVehicle('thrust', 'vehicle '), missing: 'no thrusts logged in this run', limits: true },
    ];
    const cable = cableMarks(run);
    if (cable) {
      const withDistance = vehicles.filter((v) => v.distance);
      specs.push({
        title: 'cable distance / length |x_i − p_i| / l_i (p_i: the attachment point, y for a point load)', unit: '– (1: taut, below: slack)', cables: true,
        series: withDistance.length ? withDistance.map((v) => ({
          label: `link ${v.index}`, stroke: v.color,
          values: Array.from(v.distance, (d) => (d === null ? null : d / v.linkLength)),
        })) : null,
        missing: 'no cable distances logged in this run',
      });
    }
    this.cable = cable;
    const groups = limitGroups(vehicles);
    const intervals = run.intervals || {};

    for (const spec of specs) {
      const box = document.createElement('div');
      box.className = 'plot';
      const h = document.createElement('h2');
      h.textContent = spec.title + ' ';
      const unit = document.createElement('span');
      unit.className = 'unit';
      unit.textContent = `[${spec.unit}]`;
      h.appendChild(unit);
      box.appendChild(h);
      const limits = spec.limits ? groups : [];
      if (limits.length) {
        const text = limits.map((g) => {
          const range = [g.min, g.max].map((v) => (v === null ? '–' : `${+v.toPrecision(3)}`)).join(' … ');
          return `${range} N (${groupName(g)})`;
        });
        const div = document.createElement('div');
        div.className = 'limits-note';
        div.textContent = `dashed: thrust the rotors allow, ${text.join('; ')}`;
        box.appendChild(div);
      }
      container.appendChild(box);
      if (!spec.series) {
        note(box, spec.missing);
        continue;
      }
      const data = [t, ...spec.series.map((s) => finiteOrNull(s.values, spec.log))];
      if (spec.log && data.slice(1).every((col) => col.every((v) => v === null))) {
        note(box, '|e_y| = 0 throughout');
        continue;
      }
      const record = { title: spec.title, shaded: [], slack: [], events: [], limits: [], outcome: null };
      const cableHere = spec.cables ? cable : null;
      const laneCount = lanes(intervals, cableHere).length;
      // The limits belong to the picture: widen the thrust axis to show them.
      const bounds = limits.flatMap((g) => [g.min, g.max]).filter((v) => v !== null);
      const range = bounds.length
        ? (u, min, max) => padRange(u, Math.min(min ?? Infinity, ...bounds), Math.max(max ?? -Infinity, ...bounds))
        : padRange;
      const opts = {
        width: this.width(),
        height: 150,
        pxAlign: 0,
        cursor: { sync: { key: 'multilift' }, drag: { x: false, y: false }, points: { size: 6 } },
        legend: { live: true },
        scales: { x: { time: false }, y: spec.log ? { distr: 3 } : { auto: true, range } },
        axes: [
          { ...AXIS, label: 't [s]', labelSize: 16, size: 34 },
          spec.log ? { ...AXIS, size: 58, splits: decades, values: (u, vals) => vals.map((v) => (v == null ? '' : v.toExponential(0).replace('e+', 'e'))) }
            : { ...AXIS, size: 58 },
        ],
        series: [
          { label: 't [s]', value: (u, v) => (v == null ? '–' : v.toFixed(3)) },
          ...spec.series.map((s) => ({
            label: s.label, stroke: s.stroke, width: 1.5, spanGaps: false,
            value: (u, v) => (v == null ? '–' : Math.abs(v) < 1e-3 && v !== 0 ? v.toExponential(2) : v.toPrecision(4)),
          })),
        ],
        plugins: [marksPlugin(intervals, limits, record, cableHere, run.outcome.marked ? run.outcome : null)],
        ...(laneCount
          ? { padding: [laneCount * (LANE_PX + LANE_GAP_PX) + 6, null, null, null] }
          : {}),
      };
      const u = new uPlot(opts, data, box);
      this.marks.push(record);
      const line = document.createElement('div');
      line.className = 'now-line';
      u.over.appendChild(line);
      u.over.addEventListener('mouseenter', () => { this.hovering = true; });
      u.over.addEventListener('mouseleave', () => { this.hovering = false; this.setTime(this.time); });
      u.over.addEventListener('click', () => {
        if (u.cursor.left == null || u.cursor.left < 0) return;
        this.onSeek(u.posToVal(u.cursor.left, 'x'));
      });
      u.over.title = 'click to jump to this time';
      this.plots.push({ u, line });
    }
    const hint = document.createElement('div');
    hint.className = 'hint';
    hint.textContent = 'Click a plot to jump to that time; the yellow line marks the replay time.'
      + (run.outcome.marked ? ` The ${run.outcome.result === 'lost' ? 'orange' : 'red'} line marks where the flight was ${run.outcome.result} (t = ${run.outcome.t.toFixed(3)} s).` : '');
    container.appendChild(hint);
    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(container);
  }

  // What the last redraw of each plot shaded and which limit lines it drew (canvas pixels).
  drawnMarks() {
    return this.marks.map((r) => ({
      title: r.title, shaded: r.shaded.map((x) => ({ ...x })), slack: r.slack.map((x) => ({ ...x })),
      events: r.events.map((x) => ({ ...x })), limits: r.limits.map((x) => ({ ...x })),
      outcome: r.outcome ? { ...r.outcome } : null,
    }));
  }

  width() {
    return Math.max(260, this.container.clientWidth - 28);
  }

  resize() {
    const w = this.width();
    for (const { u } of this.plots) {
      if (Math.abs(u.width - w) > 1) u.setSize({ width: w, height: 150 });
    }
    this.setTime(this.time);
  }

  setTime(time) {
    this.time = time;
    for (const { u, line } of this.plots) {
      const left = u.valToPos(time, 'x');
      line.style.left = `${left}px`;
      if (!this.hovering) {
        u.setCursor({ left, top: -10 }, false);
      }
    }
  }
}
