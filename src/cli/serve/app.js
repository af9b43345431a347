// The page of `polebench serve`. It draws and asks; it never simulates: every state it shows is
// one the server's plant computed (`/api/episode`), and every map cell one `compare.json` holds.
'use strict';

const $ = id => document.getElementById(id);
const SIDES = ['left', 'right'];
const COLOUR = { both: '#009e73', left: '#0072b2', right: '#e69f00', neither: '#e6e6e6', ink: '#282828' };
const TRACK = 2.4; // m: CartPole-v1's termination at |x| > 2.4
const state = { cat: null, start: null, runs: null, frame: null, pole: 1 };

async function getJson(url) {
  const response = await fetch(url);
  const body = await response.json();
  if (!response.ok) throw new Error(body.error || response.statusText);
  return body;
}

const controller = side => state.cat.controllers.find(c => c.id === $(side).value);

async function init() {
  const cat = state.cat = await getJson('/api/catalogue');
  $('source').textContent = `Maps from ${cat.source}.`;
  const span = v => `[${v[0]}, ${v[v.length - 1]}]`;
  $('x-range').textContent = span(cat.xs);
  $('y-range').textContent = span(cat.ys);
  SIDES.forEach((side, k) => {
    const select = $(side);
    cat.controllers.forEach(c => select.add(new Option(c.label, c.id)));
    select.value = cat.controllers[Math.min(k, cat.controllers.length - 1)].id;
    select.addEventListener('change', () => { drawMap(); if (state.start) run(); });
  });
  buildKnobs(cat.knobs);
  $('map').addEventListener('click', pick);
  drawMap();
  document.body.dataset.ready = 'yes';
}

function grid() {
  const c = $('map');
  const nx = state.cat.xs.length, ny = state.cat.ys.length;
  return { nx, ny, w: c.width / nx, h: c.height / ny };
}

// Cell (i, j) is θ̇₀ = xs[i], ẋ₀ = ys[j]; rows are drawn upward, as the report draws them.
function drawMap() {
  const ctx = $('map').getContext('2d');
  const g = grid();
  const left = controller('left').survive, right = controller('right').survive;
  for (let j = 0; j < g.ny; j++) {
    for (let i = 0; i < g.nx; i++) {
      const l = left[j][i] === '1', r = right[j][i] === '1';
      ctx.fillStyle = COLOUR[l && r ? 'both' : l ? 'left' : r ? 'right' : 'neither'];
      ctx.fillRect(i * g.w, (g.ny - 1 - j) * g.h, g.w, g.h);
    }
  }
  if (state.start) {
    ctx.strokeStyle = COLOUR.ink;
    ctx.lineWidth = 2;
    ctx.strokeRect(state.start.i * g.w + 1, (g.ny - 1 - state.start.j) * g.h + 1, g.w - 2, g.h - 2);
  }
  SIDES.forEach(side => { $(side + '-name').textContent = controller(side).label; });
}

function pick(event) {
  const box = $('map').getBoundingClientRect();
  const g = grid();
  const i = Math.floor((event.clientX - box.left) / box.width * g.nx);
  const j = g.ny - 1 - Math.floor((event.clientY - box.top) / box.height * g.ny);
  if (i < 0 || i >= g.nx || j < 0 || j >= g.ny) return;
  state.start = { i, j, theta_dot0: state.cat.xs[i], x_dot0: state.cat.ys[j] };
  drawMap();
  run();
}

function buildKnobs(knobs) {
  for (const k of knobs) {
    const label = document.createElement('label');
    const input = Object.assign(document.createElement('input'),
      { type: 'range', id: 'knob-' + k.id, min: k.min, max: k.max, step: k.step, value: k.default });
    const shown = document.createElement('output');
    shown.textContent = k.default;
    input.addEventListener('input', () => { shown.textContent = input.value; });
    input.addEventListener('change', () => { if (state.start) run(); });
    label.append(k.label, input, shown);
    $('knobs').append(label);
  }
}

async function run() {
  const s = state.start;
  $('error').textContent = '';
  $('start').textContent = `Start: θ̇₀ = ${s.theta_dot0} rad/s, ẋ₀ = ${s.x_dot0} m/s.`;
  const knobs = Object.fromEntries(state.cat.knobs.map(k => [k.id, $('knob-' + k.id).value]));
  const url = side => '/api/episode?' +
    new URLSearchParams({ c: $(side).value, theta_dot0: s.theta_dot0, x_dot0: s.x_dot0, ...knobs });
  try {
    const [left, right] = await Promise.all(SIDES.map(side => getJson(url(side))));
    state.runs = { left, right };
    state.pole = Number(knobs.length);
  } catch (e) {
    $('error').textContent = e.message;
    return;
  }
  drawTraces();
  play();
}

// Both episodes from step 0 at the plant's time: step k shows at k·τ seconds.
function play() {
  if (state.frame) cancelAnimationFrame(state.frame);
  const t0 = performance.now();
  const frame = now => {
    let going = false;
    for (const side of SIDES) {
      const r = state.runs[side];
      const last = r.states.length - 1;
      // A frame's timestamp can precede the moment `play` was called: clamp to step 0.
      const k = Math.max(0, Math.min(last, Math.floor((now - t0) / 1000 / r.tau)));
      drawCart($(side + '-cart'), r.states[k], side);
      const out = $(side + '-result');
      Object.assign(out.dataset, { frame: k, failedAt: r.failed_at ?? '', survived: r.survived });
      const end = r.failed_at ? ` · fails at step ${r.failed_at}` : ` · survives all ${last} steps`;
      out.textContent = `step ${k} of ${last}${end}`;
      going = going || k < last;
    }
    state.frame = going ? requestAnimationFrame(frame) : null;
  };
  state.frame = requestAnimationFrame(frame);
}

function drawCart(canvas, s, side) {
  const ctx = canvas.getContext('2d');
  const W = canvas.width, H = canvas.height;
  const scale = W / (2 * TRACK + 0.8);
  const ground = H - 30;
  ctx.clearRect(0, 0, W, H);
  ctx.strokeStyle = COLOUR.ink;
  ctx.lineWidth = 1;
  ctx.beginPath();
  ctx.moveTo(W / 2 - TRACK * scale, ground);
  ctx.lineTo(W / 2 + TRACK * scale, ground);
  ctx.stroke();
  const x = W / 2 + s[0] * scale;
  ctx.fillStyle = COLOUR[side];
  ctx.fillRect(x - 25, ground - 24, 50, 24);
  // The pole: 1 m (twice CartPole-v1's half-length) times the length knob, θ from upright,
  // positive to the right.
  const pole = state.pole * scale;
  ctx.strokeStyle = COLOUR.ink;
  ctx.lineWidth = 5;
  ctx.beginPath();
  ctx.moveTo(x, ground - 24);
  ctx.lineTo(x + Math.sin(s[2]) * pole, ground - 24 - Math.cos(s[2]) * pole);
  ctx.stroke();
}

// θ (rad) over the step in the upper half, x (m) in the lower, each side in its colour; a dashed
// line marks the step at which a side fails.
function drawTraces() {
  const canvas = $('traces');
  const ctx = canvas.getContext('2d');
  const W = canvas.width, H = canvas.height, left = 60, half = (H - 30) / 2;
  const steps = Math.max(...SIDES.map(side => state.runs[side].states.length - 1), 1);
  ctx.clearRect(0, 0, W, H);
  ctx.font = '13px sans-serif';
  [[2, 'θ (rad)', 0.21], [0, 'x (m)', TRACK]].forEach(([component, name, limit], panel) => {
    const top = 10 + panel * (half + 10);
    const range = Math.max(limit, ...SIDES.flatMap(side => state.runs[side].states.map(v => Math.abs(v[component]))));
    const px = k => left + (W - left - 10) * k / steps;
    const py = v => top + half / 2 - v / range * (half / 2);
    ctx.fillStyle = COLOUR.ink;
    ctx.fillText(name, 4, top + 14);
    ctx.fillText(`±${range.toFixed(2)}`, 4, top + 30);
    ctx.strokeStyle = '#bebebe';
    ctx.lineWidth = 1;
    ctx.strokeRect(left, top, W - left - 10, half);
    for (const side of SIDES) {
      const r = state.runs[side];
      ctx.strokeStyle = COLOUR[side];
      ctx.lineWidth = 2;
      ctx.setLineDash([]);
      ctx.beginPath();
      r.states.forEach((v, k) => (k ? ctx.lineTo(px(k), py(v[component])) : ctx.moveTo(px(k), py(v[component]))));
      ctx.stroke();
      if (r.failed_at) {
        ctx.setLineDash([5, 4]);
        ctx.beginPath();
        ctx.moveTo(px(r.failed_at), top);
        ctx.lineTo(px(r.failed_at), top + half);
        ctx.stroke();
        ctx.setLineDash([]);
        if (panel === 0) ctx.fillText(`fails at ${r.failed_at}`, Math.min(px(r.failed_at) + 4, W - 90), top + 14 + 16 * SIDES.indexOf(side));
      }
    }
  });
  ctx.fillStyle = COLOUR.ink;
  ctx.fillText(`step (0 to ${steps})`, left, H - 6);
}

init().catch(e => { $('error').textContent = e.message; });
