// Small time plots on plain 2D canvases: the curves are drawn once per size
// on a base canvas, the time cursor on a transparent canvas above it, so that
// following the scrubber costs one line per plot rather than a full redraw.

const PALETTE = ['#1f77b4', '#ff7f0e', '#2ca02c', '#d62728', '#9467bd', '#8c564b', '#e377c2',
  '#7f7f7f', '#bcbd22', '#17becf'];
const EVENT_COLORS = { rank: '#9467bd', gate: '#2ca02c', stop: '#d62728' };
const MARGIN = { left: 44, right: 8, top: 6, bottom: 18 };

export function eventColor(kind) {
  return EVENT_COLORS[kind] || '#555';
}

// The plots the replay data supports, each { title, log, step, series }.
export function plotSpecs(data) {
  const specs = [];
  const tasks = data.tasks;
  if (tasks.length) {
    specs.push({
      title: 'task error ‖e_i‖ (log)', log: true,
      series: tasks.map((task, i) => ({ label: task.name, color: PALETTE[i % 10], values: task.error })),
    });
    // Ranks of several tasks often coincide: a small offset per task keeps
    // every step visible; the axis ticks stay at the integers.
    const spread = tasks.length > 1 ? 0.3 / (tasks.length - 1) : 0;
    specs.push({
      title: 'rank of J̄_i', step: true, integerTicks: true,
      range: [-0.5, Math.max(1, ...tasks.map((task) => task.dim)) + 0.5],
      series: tasks.map((task, i) => ({
        label: task.name, color: PALETTE[i % 10], offset: (i - (tasks.length - 1) / 2) * spread, values: task.rank,
      })),
    });
    const gated = tasks.map((task, i) => ({ task, i })).filter(({ task }) => task.gate);
    if (gated.length) {
      specs.push({
        title: 'gate coefficients', range: [-0.05, 1.05],
        series: gated.map(({ task, i }) => ({ label: task.name, color: PALETTE[i % 10], values: task.gate })),
      });
    }
  }
  specs.push({
    title: 'joint torque τ (N m)',
    series: data.joint_names.map((name, j) => ({
      label: name, color: PALETTE[j % 10], values: data.tau.map((row) => row[j]),
    })),
  });
  return specs;
}

export class Plot {
  constructor(container, spec, data, { onSeek }) {
    this.spec = spec;
    this.t = data.t;
    this.events = data.events;
    this.t0 = data.t[0];
    this.t1 = data.t[data.t.length - 1] > this.t0 ? data.t[data.t.length - 1] : this.t0 + 1;
    this.yRange = spec.range || valueRange(spec);

    this.element = document.createElement('figure');
    this.element.className = 'hv-plot';
    const caption = document.createElement('figcaption');
    const title = document.createElement('span');
    title.className = 'hv-plot-title';
    title.textContent = spec.title;
    caption.appendChild(title);
    for (const s of spec.series) {
      const item = document.createElement('span');
      item.className = 'hv-legend';
      item.style.setProperty('--c', s.color);
      item.textContent = s.label;
      caption.appendChild(item);
    }
    this.element.appendChild(caption);
    const stack = document.createElement('div');
    stack.className = 'hv-plot-canvas';
    this.base = document.createElement('canvas');
    this.cursor = document.createElement('canvas');
    stack.append(this.base, this.cursor);
    this.element.appendChild(stack);
    container.appendChild(this.element);
    this.stack = stack;

    // Clicking or dragging on a plot moves the time there.
    const seekAt = (ev) => {
      const rect = stack.getBoundingClientRect();
      const frac = (ev.clientX - rect.left - MARGIN.left) / (rect.width - MARGIN.left - MARGIN.right);
      onSeek(this.t0 + Math.min(1, Math.max(0, frac)) * (this.t1 - this.t0));
    };
    stack.addEventListener('pointerdown', (ev) => {
      stack.setPointerCapture(ev.pointerId);
      seekAt(ev);
    });
    stack.addEventListener('pointermove', (ev) => { if (stack.hasPointerCapture(ev.pointerId)) seekAt(ev); });
    this.time = this.t0;
  }

  resize() {
    const rect = this.stack.getBoundingClientRect();
    const ratio = window.devicePixelRatio || 1;
    this.width = Math.max(rect.width, 50);
    this.height = Math.max(rect.height, 40);
    for (const canvas of [this.base, this.cursor]) {
      canvas.width = Math.round(this.width * ratio);
      canvas.height = Math.round(this.height * ratio);
      canvas.getContext('2d').setTransform(ratio, 0, 0, ratio, 0, 0);
    }
    this.drawBase();
    this.setTime(this.time);
  }

  x(t) {
    return MARGIN.left + ((t - this.t0) / (this.t1 - this.t0)) * (this.width - MARGIN.left - MARGIN.right);
  }

  y(v) {
    const [lo, hi] = this.yRange;
    const u = this.spec.log ? (Math.log10(v) - lo) / (hi - lo) : (v - lo) / (hi - lo);
    return this.height - MARGIN.bottom - u * (this.height - MARGIN.top - MARGIN.bottom);
  }

  drawBase() {
    const g = this.base.getContext('2d');
    const { width, height, spec } = this;
    g.clearRect(0, 0, width, height);
    g.font = '10px system-ui, sans-serif';
    g.lineWidth = 1;

    // y ticks and grid
    g.fillStyle = '#555';
    g.strokeStyle = '#e3e6ea';
    g.textAlign = 'right';
    g.textBaseline = 'middle';
    for (const { value, label } of yTicks(spec, this.yRange)) {
      const py = Math.round(this.y(value)) + 0.5;
      g.beginPath();
      g.moveTo(MARGIN.left, py);
      g.lineTo(width - MARGIN.right, py);
      g.stroke();
      g.fillText(label, MARGIN.left - 4, py);
    }
    // x ticks
    g.textAlign = 'center';
    g.textBaseline = 'top';
    for (const value of niceTicks(this.t0, this.t1, Math.max(2, Math.floor(width / 60)))) {
      const px = Math.round(this.x(value)) + 0.5;
      g.beginPath();
      g.moveTo(px, MARGIN.top);
      g.lineTo(px, height - MARGIN.bottom);
      g.stroke();
      g.fillText(formatNumber(value), px, height - MARGIN.bottom + 3);
    }
    // events as faint vertical lines
    g.globalAlpha = 0.45;
    for (const ev of this.events) {
      const px = Math.round(this.x(ev.t)) + 0.5;
      g.strokeStyle = eventColor(ev.kind);
      g.beginPath();
      g.moveTo(px, MARGIN.top);
      g.lineTo(px, height - MARGIN.bottom);
      g.stroke();
    }
    g.globalAlpha = 1;

    g.save();
    g.beginPath();
    g.rect(MARGIN.left, MARGIN.top - 1, width - MARGIN.left - MARGIN.right, height - MARGIN.top - MARGIN.bottom + 2);
    g.clip();
    g.lineWidth = 1.25;
    for (const s of spec.series) this.drawSeries(g, s);
    g.restore();

    g.strokeStyle = '#9aa3ad';
    g.strokeRect(MARGIN.left + 0.5, MARGIN.top + 0.5, width - MARGIN.left - MARGIN.right - 1,
      height - MARGIN.top - MARGIN.bottom - 1);
  }

  // Draws one series. With more samples than pixel columns, each column gets
  // its minimum and maximum, so that short spikes (a torque peak at a
  // singular instant) survive the decimation.
  drawSeries(g, s) {
    const { t, spec } = this;
    const offset = s.offset || 0;
    const valid = (v) => v !== null && Number.isFinite(v) && (!spec.log || v > 0);
    const yOf = (v) => this.y(v) - offset * (this.height - MARGIN.top - MARGIN.bottom) / (this.yRange[1] - this.yRange[0]);
    g.strokeStyle = s.color;
    g.beginPath();
    let pen = false;
    const columns = this.width - MARGIN.left - MARGIN.right;
    if (t.length > 2 * columns && !spec.step) {
      let column = -1;
      let lo = 0;
      let hi = 0;
      const flush = () => {
        if (column < 0) return;
        const px = MARGIN.left + column + 0.5;
        if (pen) g.lineTo(px, yOf(hi)); else g.moveTo(px, yOf(hi));
        g.lineTo(px, yOf(lo));
        pen = true;
      };
      for (let k = 0; k < t.length; k++) {
        const v = s.values[k];
        if (!valid(v)) { flush(); column = -1; pen = false; continue; }
        const c = Math.floor(this.x(t[k]) - MARGIN.left);
        if (c !== column) { flush(); column = c; lo = v; hi = v; } else { lo = Math.min(lo, v); hi = Math.max(hi, v); }
      }
      flush();
    } else {
      let previous = null;
      for (let k = 0; k < t.length; k++) {
        const v = s.values[k];
        if (!valid(v)) { pen = false; previous = null; continue; }
        const px = this.x(t[k]);
        if (!pen) g.moveTo(px, yOf(v));
        else if (spec.step && previous !== v) { g.lineTo(px, yOf(previous)); g.lineTo(px, yOf(v)); }
        else if (!spec.step) g.lineTo(px, yOf(v));
        pen = true;
        previous = v;
      }
      if (pen && spec.step) g.lineTo(this.x(t[t.length - 1]), yOf(previous));
    }
    g.stroke();
  }

  setTime(time) {
    this.time = time;
    if (!this.width) return;
    const g = this.cursor.getContext('2d');
    g.clearRect(0, 0, this.width, this.height);
    const px = Math.round(this.x(time)) + 0.5;
    g.strokeStyle = '#111';
    g.lineWidth = 1;
    g.beginPath();
    g.moveTo(px, MARGIN.top);
    g.lineTo(px, this.height - MARGIN.bottom);
    g.stroke();
  }
}

function valueRange(spec) {
  let lo = Infinity;
  let hi = -Infinity;
  for (const s of spec.series) {
    for (const v of s.values) {
      if (v === null || !Number.isFinite(v) || (spec.log && v <= 0)) continue;
      if (v < lo) lo = v;
      if (v > hi) hi = v;
    }
  }
  if (!(hi >= lo)) return spec.log ? [-3, 0] : [-1, 1];
  if (spec.log) {
    // Decades spanned, at most 12 below the largest value: errors that reach
    // machine precision would otherwise flatten everything else.
    const top = Math.ceil(Math.log10(hi));
    return [Math.max(Math.floor(Math.log10(lo)), top - 12), top === Math.floor(Math.log10(lo)) ? top + 1 : top];
  }
  const pad = hi > lo ? 0.06 * (hi - lo) : Math.max(1, Math.abs(hi)) * 0.1;
  return [lo - pad, hi + pad];
}

function yTicks(spec, [lo, hi]) {
  if (spec.log) {
    const every = Math.max(1, Math.ceil((hi - lo) / 5));
    const ticks = [];
    for (let d = Math.ceil(lo); d <= hi; d += every) ticks.push({ value: 10 ** d, label: `1e${d}` });
    return ticks;
  }
  if (spec.integerTicks) {
    const ticks = [];
    const every = Math.max(1, Math.ceil((hi - lo) / 5));
    for (let v = Math.ceil(lo); v <= hi; v += every) ticks.push({ value: v, label: String(v) });
    return ticks;
  }
  return niceTicks(lo, hi, 4).map((value) => ({ value, label: formatNumber(value) }));
}

function niceTicks(lo, hi, count) {
  const raw = (hi - lo) / count;
  const magnitude = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 2.5, 5, 10].map((f) => f * magnitude).find((s) => s >= raw) || 10 * magnitude;
  const ticks = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) ticks.push(Math.abs(v) < 1e-12 * step ? 0 : v);
  return ticks;
}

function formatNumber(v) {
  if (v === 0) return '0';
  const a = Math.abs(v);
  if (a >= 1e4 || a < 1e-2) return v.toExponential(0);
  return String(Number(v.toPrecision(3)));
}
