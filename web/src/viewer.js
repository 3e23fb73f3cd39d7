// Entry point of the replay page (bundled by web/build.mjs into one IIFE).
// Reads the run from <script id="hitrack-replay">, builds the 3D view, the
// plots and the controls inside <div id="hitrack-app">, and publishes
// window.hitrackView for scripted use and the browser tests.

import { readReplay } from './data.js';
import { ReplayScene } from './scene.js';
import { Plot, plotSpecs, eventColor } from './plots.js';

const SPEEDS = [0.1, 0.25, 0.5, 1, 2];

function el(tag, attributes = {}, ...children) {
  const node = document.createElement(tag);
  for (const [key, value] of Object.entries(attributes)) {
    if (key === 'class') node.className = value;
    else if (key === 'text') node.textContent = value;
    else node.setAttribute(key, value);
  }
  node.append(...children);
  return node;
}

function formatTime(t) {
  return `${t.toFixed(3)} s`;
}

class Viewer {
  constructor(app, data) {
    this.data = data;
    this.t0 = data.t[0];
    this.t1 = data.t[data.t.length - 1];
    this.time = this.t0;
    this.speed = 1;
    this.isPlaying = false;
    this.frameRequest = 0;
    this.ready = false;
    this.firstFrameMs = null;

    document.title = `${data.scenario} · hitrack replay`;
    this.buildLayout(app);

    this.scene = new ReplayScene(this.view, data, { onWarning: (text) => this.note(text) });
    this.scene.onFirstFrame = () => {
      this.firstFrameMs = performance.now();
      this.ready = true;
    };

    this.plots = plotSpecs(data).map((spec) => new Plot(this.plotColumn, spec, data, {
      onSeek: (t) => { this.pause(); this.seek(t); },
    }));
    this.buildEvents();

    // Size everything before the first frame so that it is drawn once, right.
    this.layout();
    new ResizeObserver(() => { this.layout(); this.scene.render(); }).observe(this.view);
    new ResizeObserver(() => this.plots.forEach((p) => p.resize())).observe(this.plotColumn);
    this.seek(this.t0);
  }

  buildLayout(app) {
    const d = this.data;
    const facts = [d.controller, d.law, d.plant && `plant: ${d.plant}`].filter(Boolean).join(' · ');
    const stop = d.stopped_at !== null && d.stopped_at !== undefined
      ? el('span', { class: 'hv-stop', text: `stopped at ${formatTime(d.stopped_at)}${d.stop_reason ? ` (${d.stop_reason})` : ''}` })
      : '';
    this.header = el('header', { class: 'hv-header' },
      el('h1', { text: d.scenario || 'hitrack run' }),
      el('span', { class: 'hv-description', text: d.description || '' }),
      el('span', { class: 'hv-facts', text: facts }), stop);
    this.notes = el('div', { class: 'hv-notes' });

    this.view = el('div', { class: 'hv-view' });
    this.legend = el('div', { class: 'hv-view-legend' },
      el('span', { class: 'hv-key hv-key-trace', text: 'executed tip path' }),
      d.ee_desired ? el('span', { class: 'hv-key hv-key-desired', text: 'desired tip path' }) : '',
      d.q_desired ? el('span', { class: 'hv-key hv-key-ghost', text: 'robot at q_d (ghost)' }) : '',
      el('span', { class: 'hv-key hv-key-tip', text: `tip (${d.tip})` }));
    this.resetButton = el('button', { class: 'hv-reset', type: 'button', title: 'Reset the camera', text: 'reset view' });
    this.resetButton.addEventListener('click', () => { this.scene.resetCamera(); this.scene.render(); });
    const viewBox = el('div', { class: 'hv-view-box' }, this.view, this.legend, this.resetButton);

    this.plotColumn = el('div', { class: 'hv-plots' });
    this.eventList = el('ol', { class: 'hv-event-list' });
    const side = el('aside', { class: 'hv-side' }, this.plotColumn,
      el('section', { class: 'hv-events' }, el('h2', { text: 'events' }), this.eventList));

    this.playButton = el('button', { class: 'hv-play', type: 'button', title: 'Play / pause (space)', text: '▶' });
    this.playButton.addEventListener('click', () => (this.isPlaying ? this.pause() : this.play()));
    this.scrubber = el('input', { class: 'hv-scrubber', type: 'range', min: '0', max: '1000000', step: '1', value: '0', 'aria-label': 'time' });
    this.scrubber.addEventListener('input', () => {
      this.pause();
      this.seek(this.t0 + (Number(this.scrubber.value) / 1e6) * (this.t1 - this.t0));
    });
    this.marks = el('div', { class: 'hv-marks' });
    const timeline = el('div', { class: 'hv-timeline' }, this.marks, this.scrubber);
    this.speedSelect = el('select', { class: 'hv-speed', 'aria-label': 'playback speed' },
      ...SPEEDS.map((s) => el('option', { value: String(s), text: `${s}×` })));
    this.speedSelect.value = '1';
    this.speedSelect.addEventListener('change', () => { this.speed = Number(this.speedSelect.value); });
    this.timeDisplay = el('output', { class: 'hv-time' });
    const controls = el('div', { class: 'hv-controls' }, this.playButton, timeline, this.speedSelect, this.timeDisplay);

    app.replaceChildren(this.header, this.notes,
      el('main', { class: 'hv-main' }, el('div', { class: 'hv-left' }, viewBox, controls), side));

    document.addEventListener('keydown', (ev) => {
      if (ev.code !== 'Space' || ev.target.closest?.('input, select, textarea')) return;
      ev.preventDefault();
      if (this.isPlaying) this.pause(); else this.play();
    });
  }

  buildEvents() {
    const span = this.t1 - this.t0 || 1;
    this.shownEvents = [];
    this.eventItems = [];
    for (const ev of this.data.events) {
      const frac = Math.min(1, Math.max(0, (ev.t - this.t0) / span));
      const jump = () => { this.pause(); this.seek(ev.t); };
      const mark = el('button', { class: `hv-mark hv-mark-${ev.kind}`, type: 'button', title: `${formatTime(ev.t)}  ${ev.label}` });
      mark.style.setProperty('--f', String(frac));
      mark.style.setProperty('--c', eventColor(ev.kind));
      mark.addEventListener('click', jump);
      this.marks.appendChild(mark);

      const item = el('li', {}, el('button', { type: 'button' },
        el('span', { class: 'hv-event-time', text: formatTime(ev.t) }),
        el('span', { class: 'hv-event-kind', text: ev.kind }),
        el('span', { class: 'hv-event-label', text: ev.label })));
      item.style.setProperty('--c', eventColor(ev.kind));
      item.firstChild.addEventListener('click', jump);
      this.eventList.appendChild(item);
      this.eventItems.push({ t: ev.t, item });
      this.shownEvents.push({ t: ev.t, kind: ev.kind, task: ev.task ?? null, label: ev.label });
    }
    if (!this.data.events.length) this.eventList.appendChild(el('li', { class: 'hv-none', text: 'none' }));
  }

  layout() {
    const rect = this.view.getBoundingClientRect();
    this.scene.resize(Math.floor(rect.width), Math.floor(rect.height));
  }

  note(text) {
    console.warn(`hitrack replay: ${text}`);
    this.notes.appendChild(el('p', { text }));
  }

  clamp(t) {
    const value = Number(t);
    if (Number.isNaN(value)) return this.time;
    return Math.min(this.t1, Math.max(this.t0, value));
  }

  // Shows time t (clamped to the log) and renders at once.
  seek(t) {
    this.time = this.clamp(t);
    this.scene.setTime(this.time);
    this.scene.render();
    this.plots.forEach((p) => p.setTime(this.time));
    if (document.activeElement !== this.scrubber || !this.isPlaying) {
      this.scrubber.value = String(Math.round(((this.time - this.t0) / (this.t1 - this.t0 || 1)) * 1e6));
    }
    this.timeDisplay.textContent = `${formatTime(this.time)} / ${formatTime(this.t1)}`;
    for (const { t, item } of this.eventItems) item.classList.toggle('hv-past', t <= this.time);
    return this.time;
  }

  play() {
    if (this.isPlaying) return;
    if (this.time >= this.t1) this.seek(this.t0); // play at the end starts over
    this.isPlaying = true;
    this.playButton.textContent = '❚❚';
    let last = performance.now();
    const tick = (now) => {
      if (!this.isPlaying) return;
      this.seek(this.time + ((now - last) / 1000) * this.speed);
      last = now;
      if (this.time >= this.t1) this.pause();
      else this.frameRequest = requestAnimationFrame(tick);
    };
    this.frameRequest = requestAnimationFrame(tick);
  }

  pause() {
    this.isPlaying = false;
    cancelAnimationFrame(this.frameRequest);
    this.playButton.textContent = '▶';
  }
}

function showError(app, err) {
  console.error(`hitrack replay: ${err.message}`);
  const box = document.createElement('p');
  box.className = 'hv-error';
  box.textContent = `The replay cannot be shown: ${err.message}`;
  app.replaceChildren(box);
}

function start() {
  const app = document.getElementById('hitrack-app');
  if (!app) {
    console.error('hitrack replay: the page has no <div id="hitrack-app">');
    return;
  }
  let viewer;
  try {
    viewer = new Viewer(app, readReplay(document));
  } catch (err) {
    showError(app, err);
    window.hitrackView = { ready: false, error: err.message };
    return;
  }
  window.hitrackView = {
    seek: (t) => viewer.seek(t),
    time: () => viewer.time,
    play: () => viewer.play(),
    pause: () => viewer.pause(),
    playing: () => viewer.isPlaying,
    duration: () => viewer.t1 - viewer.t0,
    endEffectorPose: () => viewer.scene.endEffectorPose(),
    events: () => viewer.shownEvents.map((e) => ({ ...e })),
    projectedEndEffector: () => viewer.scene.projectedEndEffector(),
    get ready() { return viewer.ready; },
    get firstFrameMs() { return viewer.firstFrameMs; },
  };
}

if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', start);
else start();
