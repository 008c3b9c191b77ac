// Time-series plots (uPlot) with a marker at the replay time; click a plot to seek.

import uPlot from 'uplot';

const AXIS = { stroke: '#8d97a8', grid: { stroke: '#252d3a', width: 1 }, ticks: { stroke: '#2a3342', width: 1 } };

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
        title: 'load position error |e_y|', unit: 'm, log scale', log: true,
        series: run.ey ? [{ label: '|e_y|', stroke: '#e6e6e6', values: run.ey }] : null,
        missing: 'no desired trajectory in this run',
      },
      { title: 'attitude error Ψ_i', unit: 'deg', series: perVehicle('psi', 'Ψ'), missing: missing('attitude errors') },
      { title: 'link direction error |e_qi|', unit: '–', series: perVehicle('eq', 'e_q'), missing: missing('link direction errors') },
      { title: 'link tension t_i', unit: 'N (positive pulls)', series: perVehicle('tension', 'vehicle '), missing: 'no tensions logged in this run' },
      { title: 'thrust f_i', unit: 'N', series: perVehicle('thrust', 'vehicle '), missing: 'no thrusts logged in this run' },
    ];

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
      const opts = {
        width: this.width(),
        height: 150,
        pxAlign: 0,
        cursor: { sync: { key: 'multilift' }, drag: { x: false, y: false }, points: { size: 6 } },
        legend: { live: true },
        scales: { x: { time: false }, y: spec.log ? { distr: 3 } : { auto: true, range: padRange } },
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
      };
      const u = new uPlot(opts, data, box);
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
    hint.textContent = 'Click a plot to jump to that time; the yellow line marks the replay time.';
    container.appendChild(hint);
    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(container);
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
