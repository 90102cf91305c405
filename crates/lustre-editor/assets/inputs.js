// Lustre material editor: what a colour or number parameter can be beyond a constant —
// the spectrum a colour becomes in spectral mode (plotted beside its picker, as the server's
// upsampling gives it), and a texture (checker, grid, or an image of the library's folder)
// in the scene files' texture syntax. Loaded before editor.js; shares its globals.
'use strict';

const TEXTURE_KINDS = ['checker', 'grid'];
// Numbers and reflectance colours (three-number colours beyond 1, indices of refraction,
// keep their fields: a texture of them is written in a scene file).
const takesTexture = (q) => q.textureable && (q.kind === 'float' || (q.kind === 'color' && q.max <= 1));
const isTexture = (v) => v !== null && typeof v === 'object' && !Array.isArray(v) && ('texture' in v || 'image' in v);
// Filled at start from GET /api/textures: the images a texture may name.
const TEXTURES = { images: [], folder: null };

async function loadTextureImages() {
  const r = await api('/api/textures');
  if (!r.ok) return;
  const j = await r.json();
  TEXTURES.images = j.images || [];
  TEXTURES.folder = j.folder;
}

// ---------------------------------------------------------------------------------------
// Colour: the parameters are linear sRGB; the colour picker speaks encoded sRGB hex.

const toSrgb = (x) => (x <= 0.0031308 ? 12.92 * x : 1.055 * Math.pow(x, 1 / 2.4) - 0.055);
const toLinear = (x) => (x <= 0.04045 ? x / 12.92 : Math.pow((x + 0.055) / 1.055, 2.4));
function linToHex(c) {
  return '#' + c.map((x) => Math.round(Math.min(1, Math.max(0, toSrgb(x))) * 255).toString(16).padStart(2, '0')).join('');
}
function hexToLin(h) {
  return [1, 3, 5].map((i) => +toLinear(parseInt(h.slice(i, i + 2), 16) / 255).toFixed(4));
}
const fmt = (v) => (Math.abs(v) >= 100 ? v.toFixed(0) : Math.abs(v) >= 10 ? v.toFixed(1) : (+v.toFixed(3)).toString());

// ---------------------------------------------------------------------------------------
// Spectral mode: each colour picker gets a plot of its reflectance spectrum, 360-830 nm.

const SPECTRA = new Map(); // colour as text -> the server's answer
const SPD_W = 132, SPD_H = 40;

function spectrumPlot(mat, q) {
  return el('canvas', { class: 'spd', width: SPD_W, height: SPD_H, 'data-param': q.name, role: 'img', 'aria-label': `${q.name}: reflectance spectrum` });
}

async function spectrumOf(c) {
  const key = c.join(',');
  if (SPECTRA.has(key)) return SPECTRA.get(key);
  const r = await api('/api/spectrum', { color: c });
  if (!r.ok) throw new ServerError(r.status, await errorText(r));
  const j = await r.json();
  if (SPECTRA.size > 256) SPECTRA.clear();
  SPECTRA.set(key, j);
  return j;
}

// Redraw every spectrum plot of the panel (the answers are cached per colour).
async function refreshSpectra() {
  document.body.classList.toggle('spectral', S.colorMode === 'spectral');
  if (S.colorMode !== 'spectral') return;
  const mat = sel();
  for (const c of document.querySelectorAll('#params canvas.spd')) {
    const v = mat.params[c.dataset.param];
    if (!Array.isArray(v)) continue;
    try {
      const s = await spectrumOf(v);
      if (sel() === mat && mat.params[c.dataset.param] === v) drawSpectrum(c, s);
    } catch (e) { failed(e, `${c.dataset.param}: `); }
  }
}

function drawSpectrum(canvas, s) {
  const g = canvas.getContext('2d');
  const w = canvas.width, h = canvas.height, pad = 2;
  g.clearRect(0, 0, w, h);
  const [lo, hi] = s.range_nm;
  const x = (l) => pad + ((l - lo) / (hi - lo)) * (w - 2 * pad);
  const y = (v) => h - pad - v * (h - 2 * pad);
  // The visible band, faintly, under the curve.
  for (let l = 400; l < 700; l += 10) {
    g.fillStyle = `hsla(${270 - ((l - 400) / 300) * 270}, 80%, 50%, 0.18)`;
    g.fillRect(x(l), pad, x(l + 10) - x(l) + 0.5, h - 2 * pad);
  }
  g.strokeStyle = '#555b66';
  g.strokeRect(pad - 0.5, pad - 0.5, w - 2 * pad + 1, h - 2 * pad + 1);
  g.beginPath();
  s.lambda_nm.forEach((l, i) => { const px = x(l), py = y(s.value[i]); if (i) g.lineTo(px, py); else g.moveTo(px, py); });
  g.strokeStyle = linToHex(s.color);
  g.lineWidth = 2;
  g.stroke();
  canvas.title = `reflectance spectrum used in spectral mode (${lo}–${hi} nm, ${s.kind}); ` +
    `back to RGB: ${s.round_trip.map((v) => v.toFixed(3)).join(', ')}`;
  canvas.dataset.peak = String(s.lambda_nm[s.value.indexOf(Math.max(...s.value))]);
}

// ---------------------------------------------------------------------------------------
// Textures: a textureable parameter's row offers "constant", a checker, a grid or an image;
// a textured parameter's row edits the texture's inputs instead of the constant.

// The constant a texture stands for (its first input), for going back to a constant.
function textureConstant(q, v) {
  const a = v.a !== undefined ? v.a : v.line;
  if (q.kind === 'color') return Array.isArray(a) ? a.slice() : typeof a === 'number' ? [a, a, a] : structuredClone(q.default);
  return typeof a === 'number' ? a : q.default;
}

function textureOf(q, kind, constant) {
  if (kind.startsWith('image:')) return { image: kind.slice(6), scale: 1 };
  // The second input: dark where the first is light and the other way round.
  const other = (x) => (x > 0.5 ? 0.1 * x : Math.min(q.max, 0.4 + x));
  const b = q.kind === 'color' ? constant.map(other) : +other(constant).toFixed(4);
  return kind === 'grid'
    ? { texture: 'grid', line: b, fill: constant, width: 0.05, scale: 8 }
    : { texture: 'checker', a: constant, b, scale: 8 };
}

function textureKindOf(v) {
  if (!isTexture(v)) return 'constant';
  return v.image !== undefined ? `image:${v.image}` : v.texture;
}

function textureChooser(mat, q) {
  const pick = el('select', { class: 'tex-kind', 'aria-label': `${q.name}: constant or texture`, title: 'a constant, or a texture over the surface (sphere UVs)' });
  pick.append(el('option', { value: 'constant', text: 'constant' }));
  for (const k of TEXTURE_KINDS) pick.append(el('option', { value: k, text: `${k} texture` }));
  for (const n of TEXTURES.images) pick.append(el('option', { value: `image:${n}`, text: `image: ${n}` }));
  const cur = textureKindOf(mat.params[q.name]);
  if (![...pick.options].some((o) => o.value === cur)) pick.append(el('option', { value: cur, text: cur }));
  pick.value = cur;
  pick.addEventListener('change', () => {
    beginEdit(mat, true);
    const v = mat.params[q.name];
    const constant = isTexture(v) ? textureConstant(q, v) : v;
    mat.params[q.name] = pick.value === 'constant' ? constant : textureOf(q, pick.value, constant);
    buildPanel();
    changed();
  });
  return el('div', { class: 'tex' }, el('span', { class: 'tex-label', text: 'texture' }), pick);
}

// One input of a texture (a, b, line, fill): a colour picker or a number field.
function textureInput(mat, q, key) {
  const tex = mat.params[q.name];
  const label = el('span', { class: 'tex-label', text: key });
  if (q.kind === 'color') {
    const v = Array.isArray(tex[key]) ? tex[key] : [tex[key], tex[key], tex[key]];
    const pick = el('input', { type: 'color', 'aria-label': `${q.name} texture ${key}` });
    pick.value = linToHex(v);
    pick.addEventListener('input', () => {
      beginEdit(mat);
      mat.params[q.name] = { ...mat.params[q.name], [key]: hexToLin(pick.value).map((x) => Math.min(q.max, Math.max(q.min, x))) };
      changed();
    });
    return el('span', { class: 'tex-in' }, label, pick);
  }
  return el('span', { class: 'tex-in' }, label, numberField(mat, q, key, q.min, q.max));
}

function numberField(mat, q, key, lo, hi) {
  const tex = mat.params[q.name];
  const num = el('input', { type: 'number', min: lo, max: hi, step: 'any', 'aria-label': `${q.name} texture ${key}`, title: `${key}: a value in [${lo}, ${hi}]` });
  num.value = fmt(typeof tex[key] === 'number' ? tex[key] : Array.isArray(tex[key]) ? tex[key][0] : 1);
  num.addEventListener('input', () => {
    const v = Number(num.value);
    if (num.value.trim() === '' || !Number.isFinite(v) || v < lo || v > hi || (key === 'scale' && v === 0)) { num.classList.add('invalid'); return; }
    num.classList.remove('invalid');
    beginEdit(mat);
    mat.params[q.name] = { ...mat.params[q.name], [key]: v };
    changed();
  });
  return num;
}

function textureRow(mat, q) {
  const tex = mat.params[q.name];
  const row = el('div', { class: 'param textured', 'data-param': q.name });
  const label = el('label', { title: q.doc }, q.name);
  if (q.unit) label.append(el('span', { class: 'unit', text: q.unit }));
  const what = tex.image !== undefined ? `image ${tex.image}` : `${tex.texture}`;
  row.append(label, el('span', { class: 'tex-what', text: `${what} over the surface's UVs` }), el('span'));
  row.append(textureChooser(mat, q));
  const fields = el('div', { class: 'tex-fields' });
  const keys = tex.texture === 'checker' ? ['a', 'b'] : tex.texture === 'grid' ? ['line', 'fill'] : [];
  for (const k of keys) fields.append(textureInput(mat, q, k));
  if (tex.texture === 'grid') fields.append(el('span', { class: 'tex-in' }, el('span', { class: 'tex-label', text: 'width' }), numberField(mat, q, 'width', 0.001, 1)));
  fields.append(el('span', { class: 'tex-in' }, el('span', { class: 'tex-label', text: 'scale' }), numberField(mat, q, 'scale', -64, 64)));
  row.append(fields, el('div', { class: 'why' }), el('div', { class: 'doc', text: q.doc }));
  return row;
}
