// Lustre material editor: plain JS, no framework, no build step.
//
// Everything about models (names, kinds, ranges, units, docs) comes from GET /api/models,
// which the server generates from the model registry, so a newly registered model appears
// here without a change to this file.
'use strict';

const FIRST_SIZE = 96;      // low-resolution image while a slider moves
const REFINED_SIZE = 320;   // refined image once the user pauses
const REFINE_DELAY = 140;   // ms of quiet before the refined render
const THUMB_SIZE = 96;
const COMPARE_SIZE = 192;
const DEFAULT_SLOTS = 8;

const $ = (id) => document.getElementById(id);
const el = (tag, props = {}, ...kids) => {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(props)) {
    if (k === 'class') e.className = v;
    else if (k === 'text') e.textContent = v;
    else if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
    else e.setAttribute(k, v);
  }
  for (const c of kids) e.append(c);
  return e;
};

const S = {
  models: [], byKey: {},
  slots: [], selected: 0, compare: new Set([0, 1]),
  // A built-in shape's name, or {scene, object} for an object of a scene.
  shape: 'sphere', background: 'black', backlight: false,
  // A built-in environment ('studio', 'sky') or 'lights'; its turn in degrees.
  environment: 'studio', envRotation: 0,
  shading: 'phong', convention: 'classic', colorMode: 'rgb',
  light: [-0.5, 0.55, 0.67],
  thetaI: 45, lobeLog: false,
  scenes: [],
  library: null, libraryMaterials: [], libraryBaseline: null,
  gridSize: 15, compareMode: 'strip',
};

// Timings for the docs and the browser test: slider change -> first / refined image drawn.
window.lustreTimings = [];
window.lustreState = S;

// Generations increase across page reloads too (the server remembers the newest per slot).
let lastGen = 0;
function nextGen() {
  const t = Math.floor((performance.timeOrigin + performance.now()) * 1000);
  lastGen = Math.max(lastGen + 1, t);
  return lastGen;
}

function status(msg, isError = false) {
  const s = $('status');
  s.textContent = msg;
  s.className = isError ? 'error' : '';
}

// The session token the server wrote into the page; every POST carries it (the server
// refuses a state-changing request without it, see docs/editor.md, "Security").
const TOKEN = document.querySelector('meta[name="lustre-token"]').content;

async function api(path, body, signal) {
  const opts = body === undefined ? {} : {
    method: 'POST',
    headers: { 'Content-Type': 'application/json', 'X-Lustre-Token': TOKEN },
    body: JSON.stringify(body),
  };
  if (signal) opts.signal = signal;
  return fetch(path, opts);
}

class ServerError extends Error {
  constructor(code, message) { super(message); this.code = code; }
}

// A dropped connection or a server error shows a banner with a retry; a refused request
// (400: a value the server does not take) goes to the status line.
function failed(e, prefix = '') {
  if (e.name === 'AbortError') return;
  if (e instanceof ServerError && e.code < 500) { status(prefix + e.message, true); return; }
  const lost = !(e instanceof ServerError);
  $('banner-text').textContent = lost
    ? 'The connection to the editor was lost (is `lustre editor` still running?).'
    : `The editor's server failed: ${e.message}`;
  $('banner').hidden = false;
  status(lost ? 'Connection lost' : 'Server error', true);
}

function retry() {
  $('banner').hidden = true;
  status('Retrying…');
  changed();
  renderThumbs();
}

async function errorText(r) {
  try { const j = await r.json(); return j.error || r.statusText; } catch { return r.statusText; }
}

// ---------------------------------------------------------------------------------------
// Materials and parameters

function defaultsOf(model) {
  const p = {};
  for (const q of model.params) p[q.name] = structuredClone(q.default);
  return p;
}

function inRange(q, v) {
  if (q.kind === 'float') return typeof v === 'number' && Number.isFinite(v) && v >= q.min && v <= q.max;
  if (q.kind === 'color') return Array.isArray(v) && v.length === 3 && v.every((x) => Number.isFinite(x) && x >= q.min && x <= q.max);
  if (q.kind === 'bool') return typeof v === 'boolean';
  if (q.kind === 'choice') return q.options.includes(v);
  if (q.kind === 'text') return typeof v === 'string';
  return false;
}

// Switch a material to another model, keeping every parameter that carries over (same
// name, a value the new model accepts); the rest take the new model's defaults.
function switchModel(mat, key) {
  const model = S.byKey[key];
  const params = defaultsOf(model);
  for (const q of model.params) {
    let v = mat.params[q.name];
    if (v === undefined) continue;
    if (q.kind === 'color' && typeof v === 'number') v = [v, v, v];
    if (inRange(q, v)) params[q.name] = v;
  }
  mat.model = key;
  mat.params = params;
}

// A material of a registered model with some parameters set. An unknown model, an unknown
// parameter or a value out of range is an error (the page says so and stops), so a renamed
// model or parameter cannot leave the starter slots quietly wrong.
function makeMaterial(name, key, overrides) {
  const model = S.byKey[key];
  if (!model) throw new Error(`material '${name}': model '${key}' is not offered by the server`);
  const params = defaultsOf(model);
  for (const [k, v] of Object.entries(overrides || {})) {
    const q = model.params.find((p) => p.name === k);
    if (!q) throw new Error(`material '${name}': model '${key}' has no parameter '${k}'`);
    if (!inRange(q, v)) throw new Error(`material '${name}': ${k} = ${JSON.stringify(v)} is out of range`);
    params[k] = v;
  }
  return { name, model: model.key, params };
}

function starterSlots() {
  return [
    makeMaterial('red plastic', 'phong', { color: [0.7, 0.06, 0.04], ka: 0.05, kd: 0.6, ks: 0.35, n: 60 }),
    makeMaterial('gold', 'cook_torrance', { color: [1, 0.78, 0.34], f0: [1.0, 0.76, 0.33], alpha: 0.18, kd: 0, ks: 1 }),
    makeMaterial('blue satin', 'blinn_phong', { color: [0.1, 0.2, 0.65] }),
    makeMaterial('clay', 'lambert', { color: [0.62, 0.38, 0.26] }),
    makeMaterial('brushed steel', 'cook_torrance', { f0: [0.56, 0.57, 0.58], alpha: 0.35, kd: 0, ks: 1 }),
    makeMaterial('jade', 'plastic', { color: [0.12, 0.5, 0.3], alpha: 0.08 }),
    makeMaterial('copper', 'conductor', { material: 'Cu', alpha: 0.22 }),
    makeMaterial('chalk', 'phong', { color: [0.9, 0.9, 0.86], ka: 0.1, kd: 0.85, ks: 0.05, n: 4 }),
  ];
}

const sel = () => S.slots[S.selected];

// Wide ranges (an exponent in [0, 10000]) get a cubic slider so small values stay reachable.
function sliderMap(q) {
  const wide = q.max - q.min > 100;
  return {
    toPos: (v) => (wide ? Math.cbrt((v - q.min) / (q.max - q.min)) : (v - q.min) / (q.max - q.min)) * 1000,
    toVal: (t) => {
      const u = t / 1000;
      const v = q.min + (q.max - q.min) * (wide ? u * u * u : u);
      return wide ? +v.toPrecision(3) : +v.toFixed(4);
    },
  };
}

function rangeText(q) {
  return `allowed: [${q.min}, ${q.max}]${q.unit ? ' ' + q.unit : ''}`;
}

// ---------------------------------------------------------------------------------------
// The parameter panel, generated from the selected model's parameter list.

function buildPanel() {
  const mat = sel();
  const model = S.byKey[mat.model];
  $('mat-name').value = mat.name;
  $('model').value = mat.model;
  const sum = $('model-summary');
  sum.textContent = '';
  sum.append(el('code', { text: model.key }), ' ', model.summary || '', el('br'), el('i', { text: model.citation || '' }));
  const box = $('params');
  box.textContent = '';
  for (const q of model.params) box.append(paramRow(mat, q));
  refreshActive();
}

// A parameter that applies only for some values of a choice (the model list's
// `active_when`: {param, in}) is shown disabled, with the reason, while it does not apply.
function refreshActive() {
  const mat = sel();
  const model = S.byKey[mat.model];
  for (const q of model.params) {
    const w = q.active_when;
    const row = document.querySelector(`.param[data-param="${q.name}"]`);
    if (!row) continue;
    const on = !w || w.in.includes(mat.params[w.param]);
    row.classList.toggle('inactive', !on);
    row.querySelectorAll('input, select').forEach((f) => { f.disabled = !on; });
    const why = row.querySelector('.why');
    why.textContent = on ? '' : `applies when ${w.param} = ${w.in.join(' or ')}`;
  }
}

// The step of a number field's arrow keys: a round tenth of a percent of the range (a
// hundredth of it for wide ranges); Shift multiplies by 10, Alt divides by 10.
function stepOf(q) {
  const span = q.max - q.min;
  return Math.pow(10, Math.floor(Math.log10(span / (span > 100 ? 1000 : 100))));
}

function numberKeys(num, q, take) {
  num.addEventListener('keydown', (ev) => {
    const dir = { ArrowUp: 1, ArrowDown: -1 }[ev.key];
    if (!dir) return;
    ev.preventDefault();
    const step = stepOf(q) * (ev.shiftKey ? 10 : ev.altKey ? 0.1 : 1);
    const cur = Number(num.value);
    const v = Math.min(q.max, Math.max(q.min, (Number.isFinite(cur) ? cur : q.min) + dir * step));
    num.value = fmt(+v.toPrecision(12));
    take();
  });
}

function paramRow(mat, q) {
  if (takesTexture(q) && isTexture(mat.params[q.name])) return textureRow(mat, q);
  const row = el('div', { class: 'param', 'data-param': q.name });
  const label = el('label', { title: q.doc }, q.name);
  if (q.unit) label.append(el('span', { class: 'unit', text: q.unit }));
  const unitText = q.unit ? ` ${q.unit}` : '';
  row.append(label);
  const err = el('div', { class: 'err' });
  const refuse = (field, msg) => {
    field.classList.add('invalid');
    err.textContent = msg;
    err.classList.add('show');
  };
  const accept = (field) => {
    field.classList.remove('invalid');
    err.classList.remove('show');
  };

  if (q.kind === 'float') {
    const map = sliderMap(q);
    const slider = el('input', { type: 'range', min: 0, max: 1000, step: 1, 'aria-label': `${q.name}${unitText}, ${q.min} to ${q.max}` });
    const num = el('input', { type: 'number', min: q.min, max: q.max, step: 'any', 'aria-label': `${q.name} value${unitText}`,
      title: `type a value in [${q.min}, ${q.max}]${unitText}; ↑/↓ step ${stepOf(q)} (Shift ×10, Alt ÷10)` });
    const valueText = () => slider.setAttribute('aria-valuetext', `${fmt(mat.params[q.name])}${unitText}`);
    slider.value = map.toPos(mat.params[q.name]);
    num.value = fmt(mat.params[q.name]);
    valueText();
    slider.addEventListener('input', () => {
      const v = map.toVal(+slider.value);
      beginEdit();
      mat.params[q.name] = v;
      valueText();
      num.value = fmt(v);
      accept(num);
      changed();
    });
    const typed = (commit) => {
      const v = num.value.trim() === '' ? NaN : Number(num.value);
      if (!Number.isFinite(v) || v < q.min || v > q.max) {
        refuse(num, `${num.value || 'empty'} refused — ${rangeText(q)}`);
        if (commit) { /* keep the last good value in the material */ }
        return;
      }
      accept(num);
      if (mat.params[q.name] === v) return;
      beginEdit();
      mat.params[q.name] = v;
      slider.value = map.toPos(v);
      valueText();
      changed();
    };
    num.addEventListener('input', () => typed(false));
    num.addEventListener('change', () => typed(true));
    numberKeys(num, q, () => typed(true));
    row.append(slider, num);
  } else if (q.kind === 'color') {
    const c = mat.params[q.name];
    const wrap = el('div', { class: 'rgb' });
    if (q.max <= 1) {
      const pick = el('input', { type: 'color', 'aria-label': q.name });
      pick.value = linToHex(c);
      const lin = el('span', { class: 'lin' });
      const show = () => { lin.textContent = mat.params[q.name].map(fmt).join(', '); };
      show();
      pick.addEventListener('input', () => {
        beginEdit();
        mat.params[q.name] = hexToLin(pick.value).map((x) => Math.min(q.max, Math.max(q.min, x)));
        show();
        changed();
      });
      wrap.append(pick, lin, spectrumPlot(mat, q));
    } else {
      // Values beyond 1 (indices of refraction): three number fields.
      ['r', 'g', 'b'].forEach((ch, i) => {
        const num = el('input', { type: 'number', min: q.min, max: q.max, step: 'any', 'aria-label': `${q.name} ${ch}${unitText}`,
          title: `type a value in [${q.min}, ${q.max}]${unitText}; ↑/↓ step ${stepOf(q)} (Shift ×10, Alt ÷10)` });
        num.value = fmt(c[i]);
        const take = () => {
          const v = Number(num.value);
          if (num.value.trim() === '' || !Number.isFinite(v) || v < q.min || v > q.max) {
            refuse(num, `${q.name}.${ch} = ${num.value || 'empty'} refused — ${rangeText(q)}`);
            return;
          }
          accept(num);
          if (mat.params[q.name][i] === v) return;
          beginEdit();
          mat.params[q.name] = mat.params[q.name].slice();
          mat.params[q.name][i] = v;
          changed();
        };
        num.addEventListener('input', take);
        numberKeys(num, q, take);
        wrap.append(num);
      });
    }
    row.append(wrap, el('span'));
  } else if (q.kind === 'bool') {
    const box = el('input', { type: 'checkbox', 'aria-label': q.name });
    box.checked = !!mat.params[q.name];
    box.addEventListener('change', () => { beginEdit(mat, true); mat.params[q.name] = box.checked; changed(); });
    row.append(box, el('span'));
  } else if (q.kind === 'choice' || q.kind === 'text') {
    // Choices and named measured materials (optical constants) are pickers.
    const pick = el('select', { 'aria-label': q.name });
    const opts = q.options || [];
    if (q.kind === 'text') pick.append(el('option', { value: '', text: '— none —' }));
    for (const o of opts) pick.append(el('option', { value: o, text: o }));
    if (!opts.includes(mat.params[q.name]) && mat.params[q.name] !== '') pick.append(el('option', { value: mat.params[q.name], text: mat.params[q.name] }));
    pick.value = mat.params[q.name];
    pick.addEventListener('change', () => { beginEdit(mat, true); mat.params[q.name] = pick.value; changed(); });
    row.append(pick, el('span'));
  }
  const doc = el('div', { class: 'doc' }, ...(takesTexture(q) ? [textureChooser(mat, q)] : []), q.doc);
  row.append(err, el('div', { class: 'why' }), doc);
  return row;
}

// ---------------------------------------------------------------------------------------
// Rendering: the selected slot's live preview, thumbnails, compare view.

function stage() {
  return {
    shape: S.shape, shading: S.shading, convention: S.convention,
    background: S.background, light: S.light, backlight: S.backlight,
    environment: S.environment, environment_rotation: S.envRotation, color_mode: S.colorMode,
  };
}

// The request still out per slot and view: a newer one aborts it (the server would refuse
// or cancel it anyway), quietly.
const outstanding = new Map();

async function fetchImage(slot, view, size, mat, quick = false) {
  const generation = nextGen();
  const key = `${slot}/${view}`;
  if (outstanding.has(key)) outstanding.get(key).abort();
  const abort = new AbortController();
  outstanding.set(key, abort);
  let r;
  const t0 = performance.now();
  try {
    r = await api('/api/preview', {
      slot, view, generation, size, model: mat.model, params: mat.params, ...stage(), quick,
    }, abort.signal);
  } catch (e) {
    if (e.name === 'AbortError') return null;      // superseded here, before an answer
    throw e;
  } finally {
    if (outstanding.get(key) === abort) outstanding.delete(key);
  }
  if (r.status === 409) return null;               // superseded by a newer request
  if (!r.ok) throw new ServerError(r.status, await errorText(r));
  // Where the time goes: the render, the server's whole answer (encoding included), the
  // round trip to the headers, the body and the decoding into a bitmap.
  const t1 = performance.now();
  const serverMs = +(r.headers.get('X-Render-Ms') || 0);
  const blob = await r.blob();
  const t2 = performance.now();
  const bitmap = await createImageBitmap(blob);
  const parts = { serverMs, serverTotalMs: +(r.headers.get('X-Server-Ms') || 0), headersMs: t1 - t0, bodyMs: t2 - t1, decodeMs: performance.now() - t2, bytes: blob.size };
  return { bitmap, serverMs, generation, parts };
}

function draw(canvas, bitmap, smooth = true) {
  if (!canvas) return;
  // The placeholder shown before a first image goes.
  if (canvas.parentElement) canvas.parentElement.classList.remove('loading');
  const g = canvas.getContext('2d');
  g.imageSmoothingEnabled = smooth;
  g.imageSmoothingQuality = 'high';
  g.drawImage(bitmap, 0, 0, canvas.width, canvas.height);
}

// The live preview keeps at most one low-resolution request in flight: while one is out,
// newer changes only mark it dirty, and the newest values go out when it returns. The
// server still refuses or drops anything older than the newest generation per slot.
const live = { inflight: false, dirty: false, refineTimer: 0, changeAt: null, shownGen: 0, pendingTiming: null };

function changed(opts = {}) {
  const now = performance.now();
  if (live.changeAt === null) live.changeAt = now;
  live.pendingTiming = live.pendingTiming || { changeAt: now };
  live.lastChange = now;
  refreshActive();
  refreshModified();
  refreshSpectra();
  // The lobe goes out when the first image is back, not beside it: on two busy cores the
  // two requests would share them.
  live.lobeDirty = true;
  sendFirst();
  clearTimeout(live.refineTimer);
  live.refineTimer = setTimeout(refine, REFINE_DELAY);
  if (!opts.keepThumbs) scheduleSideViews();
}

async function sendFirst() {
  if (live.inflight) { live.dirty = true; return; }
  live.inflight = true;
  live.dirty = false;
  const mat = structuredClone(sel());
  const slot = S.selected;
  const sentAt = live.lastChange;
  try {
    // Quick: the environment's fit of the material takes a quarter of the samples.
    const img = await fetchImage(slot, 'preview', FIRST_SIZE, mat, true);
    if (img && img.generation > live.shownGen && slot === S.selected) {
      live.shownGen = img.generation;
      draw($('preview'), img.bitmap, true);
      $('preview-badge').textContent = `${FIRST_SIZE}px · ${img.serverMs.toFixed(1)} ms server`;
      const t = live.pendingTiming;
      if (t && t.first === undefined) {
        t.first = performance.now() - t.changeAt;
        t.firstServer = img.serverMs;
        t.firstParts = img.parts;
      }
      // Time from the change this image shows to its display.
      live.lastFirstMs = performance.now() - sentAt;
    }
    clearError();
  } catch (e) {
    failed(e);
  } finally {
    live.inflight = false;
    if (live.lobeDirty) { live.lobeDirty = false; sendLobe(); }
    if (live.dirty) sendFirst();
  }
}

async function refine() {
  sendLabViews();
  const mat = structuredClone(sel());
  const slot = S.selected;
  const sentAt = performance.now();
  try {
    const img = await fetchImage(slot, 'preview', REFINED_SIZE, mat);
    if (!img || img.generation <= live.shownGen || slot !== S.selected) return;
    live.shownGen = img.generation;
    draw($('preview'), img.bitmap, true);
    drawThumb(S.slots[slot], img.bitmap);
    $('preview-badge').textContent = `${REFINED_SIZE}px · ${img.serverMs.toFixed(1)} ms server`;
    const t = live.pendingTiming;
    if (t) {
      t.refined = performance.now() - t.changeAt;
      t.refinedRequest = performance.now() - sentAt;
      t.refinedServer = img.serverMs;
      if (t.first === undefined) t.first = t.refined;
      window.lustreTimings.push(t);
      live.pendingTiming = null;
      $('timing').textContent = `first image ${t.first.toFixed(0)} ms · refined ${t.refined.toFixed(0)} ms`;
    }
    live.changeAt = null;
    clearError();
  } catch (e) {
    failed(e);
  }
}

function clearError() {
  $('banner').hidden = true;
  if ($('status').className === 'error') status('Ready');
}

function thumbCanvas(i) {
  return document.querySelector(`.slot[data-slot="${i}"] canvas`);
}

let sideTimer = 0;
function scheduleSideViews(all = false) {
  clearTimeout(sideTimer);
  sideTimer = setTimeout(() => { renderCompare(); if (all) renderThumbs(); }, REFINE_DELAY + 60);
}

// Every slot's thumbnail, with a progress count until the last has arrived.
async function renderThumbs() {
  const mats = S.slots.slice();
  let done = 0;
  const bar = $('thumb-progress');
  bar.max = mats.length;
  bar.value = 0;
  bar.hidden = false;
  await Promise.all(mats.map(async (mat, i) => {
    try {
      const img = await fetchImage(i, 'thumb', THUMB_SIZE, mat);
      if (img) drawThumb(mat, img.bitmap);
    } catch (e) { failed(e, `${mat.name}: `); }
    bar.value = ++done;
  }));
  bar.hidden = true;
}

function select(i) {
  S.selected = i;
  document.querySelectorAll('.slot').forEach((s) => s.classList.toggle('selected', +s.dataset.slot === i));
  buildPanel();
  refreshModified();
  if (S.compareMode === 'wipe') scheduleSideViews();
  live.shownGen = 0;
  changed({ keepThumbs: true });
}

function updateSlotName() {
  const i = S.selected;
  const n = document.querySelector(`.slot[data-slot="${i}"] .name`);
  if (n) n.lastChild.textContent = `${i + 1}. ${sel().name}`;
  refreshModified();
}

// ---------------------------------------------------------------------------------------
// Light direction: drag on the preview. The disc of the image is the hemisphere facing the
// viewer; outside it, the light goes round to the side.

function lightFromPointer(ev) {
  const r = $('preview').getBoundingClientRect();
  let x = ((ev.clientX - r.left) / r.width) * 2 - 1;
  let y = 1 - ((ev.clientY - r.top) / r.height) * 2;
  const r2 = x * x + y * y;
  let z;
  if (r2 < 1) z = Math.sqrt(1 - r2);
  else { const l = Math.sqrt(r2); x /= l; y /= l; z = 0.02; }
  S.light = [+x.toFixed(4), +y.toFixed(4), +z.toFixed(4)];
  placeLightMarker();
}

function placeLightMarker() {
  const m = $('light-marker');
  m.style.left = `${((S.light[0] + 1) / 2) * 320}px`;
  m.style.top = `${((1 - S.light[1]) / 2) * 320}px`;
}

function wireLightDrag() {
  const wrap = $('preview').closest('.preview-wrap');
  let dragging = false;
  // Under an environment a horizontal drag turns it (half a turn across the preview);
  // under the lights it places the key light.
  let startX = 0, startRotation = 0;
  const follow = (ev) => {
    if (S.environment === 'lights') lightFromPointer(ev);
    else {
      const w = $('preview').getBoundingClientRect().width || 320;
      S.envRotation = +((startRotation + ((ev.clientX - startX) / w) * 180) % 360).toFixed(2);
    }
    changed({ keepThumbs: true });
  };
  wrap.addEventListener('pointerdown', (ev) => {
    dragging = true;
    wrap.setPointerCapture(ev.pointerId);
    startX = ev.clientX;
    startRotation = S.envRotation;
    follow(ev);
  });
  wrap.addEventListener('pointermove', (ev) => {
    if (!dragging) return;
    follow(ev);
  });
  const end = () => {
    if (!dragging) return;
    dragging = false;
    scheduleSideViews(true);
  };
  wrap.addEventListener('pointerup', end);
  wrap.addEventListener('pointercancel', end);
}

// ---------------------------------------------------------------------------------------
// Library

async function loadLibrary() {
  const r = await api('/api/library');
  if (!r.ok) { status(await errorText(r), true); return false; }
  const lib = await r.json();
  S.library = lib.path;
  $('libpath').textContent = lib.path ? `library: ${lib.path}` : 'no library file (start with lustre editor LIBRARY.toml to save)';
  // The server sends only materials it validated against the registry, parameters as the
  // file gives them (a colour may be one number).
  const mats = (lib.materials || []).map(editable).filter(Boolean);
  S.libraryMaterials = mats.map(snap);
  buildLibraryPanel();
  if (mats.length === 0) return false;
  const starters = starterSlots();
  while (mats.length < DEFAULT_SLOTS) {
    const s = starters[mats.length];
    let name = s.name;
    while (mats.some((m) => m.name === name)) name += ' 2';
    mats.push({ ...s, name });
  }
  S.slots = mats;
  forgetGridHistory();
  if (S.slots.length > S.gridSize) setGrid(S.slots.length <= 15 ? 15 : 24);
  setBaseline();
  if ((lib.warnings || []).length) status(lib.warnings.join('; '), true);
  return true;
}

async function saveLibrary() {
  const names = new Set();
  for (const m of S.slots) {
    if (names.has(m.name)) { status(`two slots are named '${m.name}': rename one before saving`, true); return; }
    names.add(m.name);
  }
  const r = await api('/api/library', { materials: S.slots.map((m) => ({ name: m.name, model: m.model, params: m.params })) });
  if (!r.ok) { status(`Not saved: ${await errorText(r)}`, true); return; }
  const j = await r.json();
  setBaseline();
  S.libraryMaterials = S.slots.map(snap);
  buildLibraryPanel();
  status(`Saved ${j.saved} materials to ${j.path}`);
}

// ---------------------------------------------------------------------------------------
// Apply to scene

function fillObjects() {
  const sc = S.scenes.find((s) => s.name === $('apply-scene').value);
  const box = $('apply-object');
  box.textContent = '';
  for (const o of (sc ? sc.objects : [])) box.append(el('option', { value: o, text: o }));
  fillMeshes();
}

// ---------------------------------------------------------------------------------------
// Scene meshes as sample shapes: the objects of the scene chosen under "Apply to scene".

const meshKey = (scene, object) => JSON.stringify([scene, object]);

async function fillMeshes() {
  const scene = $('apply-scene').value;
  const box = $('shape-mesh');
  let list = [];
  if (scene) {
    const r = await api('/api/meshes', { scene });
    if (!r.ok) { status(await errorText(r), true); return; }
    list = (await r.json()).meshes;
  }
  if ($('apply-scene').value !== scene) return; // another scene was chosen meanwhile
  box.textContent = '';
  box.append(el('option', { value: '', text: 'scene mesh…' }));
  // A mesh of another scene that is still the slot shape stays listed.
  const cur = typeof S.shape === 'object' ? S.shape : null;
  if (cur && cur.scene !== scene) {
    box.append(el('option', { value: meshKey(cur.scene, cur.object), text: `${cur.scene}: ${cur.object}` }));
  }
  for (const m of list) {
    const o = el('option', { value: meshKey(scene, m.name), text: m.name, title: `${m.triangles} triangles` });
    if (!m.usable) o.disabled = true;
    box.append(o);
  }
  box.value = cur ? meshKey(cur.scene, cur.object) : '';
  box.dataset.scene = scene;
}

function chooseMesh() {
  const v = $('shape-mesh').value;
  if (!v) return;
  const [scene, object] = JSON.parse(v);
  S.shape = { scene, object };
  $('shape').querySelectorAll('button').forEach((x) => x.classList.remove('on'));
  changed({ keepThumbs: true });
  scheduleSideViews(true);
}

async function applyToScene() {
  const mat = sel();
  const st = $('apply-status');
  st.textContent = 'Rendering…';
  const t0 = performance.now();
  const r = await api('/api/apply', {
    scene: $('apply-scene').value, object: $('apply-object').value,
    material: { name: mat.name, model: mat.model, params: mat.params },
  });
  if (!r.ok) { st.textContent = await errorText(r); return; }
  const img = $('apply-img');
  if (img.src) URL.revokeObjectURL(img.src);
  img.src = URL.createObjectURL(await r.blob());
  img.hidden = false;
  await img.decode().catch(() => {});
  st.textContent = `${mat.name} on ${$('apply-object').value} · ${(performance.now() - t0).toFixed(0)} ms (server ${r.headers.get('X-Render-Ms')} ms)`;
  const w = r.headers.get('X-Warnings');
  if (w) st.textContent += ` · ${w}`;
}

// ---------------------------------------------------------------------------------------
// Start

function wireSeg(id, key) {
  $(id).addEventListener('click', (ev) => {
    const b = ev.target.closest('button');
    if (!b) return;
    S[key] = b.dataset.v;
    $(id).querySelectorAll('button').forEach((x) => x.classList.toggle('on', x === b));
    if (id === 'shape') $('shape-mesh').value = '';
    changed({ keepThumbs: true });
    scheduleSideViews(true);
  });
}

async function main() {
  const r = await api('/api/models');
  S.models = (await r.json()).models;
  for (const m of S.models) S.byKey[m.key] = m;
  // The title alone fits the panel; the key is in the option's tooltip and the summary.
  for (const m of S.models) $('model').append(el('option', { value: m.key, text: m.title, title: m.key }));

  await loadTextureImages();
  if (!(await loadLibrary())) { S.slots = starterSlots(); setBaseline(); }
  buildSlots();
  wireSlots();
  loadExamples();
  wireLab();
  wireCompare();
  wireKeyboard();
  buildPanel();
  placeLightMarker();

  $('model').addEventListener('change', () => { beginEdit(sel(), true); switchModel(sel(), $('model').value); buildPanel(); changed(); });
  $('mat-name').addEventListener('input', () => { beginEdit(); sel().name = $('mat-name').value.trim() || 'unnamed'; updateSlotName(); scheduleSideViews(); });
  $('retry').addEventListener('click', retry);
  wireSeg('shape', 'shape');
  wireSeg('background', 'background');
  $('color-mode').addEventListener('change', () => { S.colorMode = $('color-mode').value; changed({ keepThumbs: true }); scheduleSideViews(true); });
  for (const id of ['shading', 'convention']) {
    $(id).addEventListener('change', () => { S[id] = $(id).value; changed({ keepThumbs: true }); scheduleSideViews(true); });
  }
  $('environment').addEventListener('change', () => { S.environment = $('environment').value; changed(); scheduleSideViews(true); });
  $('backlight').addEventListener('change', () => { S.backlight = $('backlight').checked; changed({ keepThumbs: true }); scheduleSideViews(true); });
  $('theta-i').addEventListener('input', () => {
    S.thetaI = +$('theta-i').value;
    $('theta-i-val').textContent = `${S.thetaI}°`;
    $('theta-i').setAttribute('aria-valuetext', `${S.thetaI} degrees`);
    sendLobe();
    if (LAB.albedo) drawAlbedoView(LAB.albedo);
    if (LAB.view === 'lobe3d') sendLobe3d();
  });
  $('lobe-log').addEventListener('change', () => { S.lobeLog = $('lobe-log').checked; sendLobe(); });
  $('save-lib').addEventListener('click', saveLibrary);
  $('reload-lib').addEventListener('click', async () => {
    if (libraryModified() && !window.confirm('Loading the library drops the changes not saved. Load it?')) return;
    if (await loadLibrary()) { S.selected = Math.min(S.selected, S.slots.length - 1); buildSlots(); select(S.selected); renderThumbs(); status('Library loaded'); }
    else status('The library is empty or missing');
  });
  wireLightDrag();

  const sc = await (await api('/api/scenes')).json();
  S.scenes = sc.scenes;
  for (const s of S.scenes) $('apply-scene').append(el('option', { value: s.name, text: s.name, title: s.description }));
  $('apply-scene').value = S.scenes.some((s) => s.name === 'default') ? 'default' : (S.scenes[0] || {}).name;
  fillObjects();
  $('apply-scene').addEventListener('change', fillObjects);
  $('shape-mesh').addEventListener('change', chooseMesh);
  $('apply').addEventListener('click', applyToScene);

  changed({ keepThumbs: true });
  sendLabViews();
  status('Rendering the slots…');
  await renderThumbs();
  renderCompare();
  status('Ready');
  document.body.dataset.ready = '1';
}

// Every script has run by DOMContentLoaded (slots.js and lab.js come before this file).
const start = () => main().catch((e) => { status(`Cannot start: ${e.message}`, true); failed(e); });
if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', start);
else start();
