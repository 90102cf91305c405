// Lustre material editor: the reflectance lab beside the preview (the polar lobe, the
// directional albedo against angle, the theta_h / theta_d slice and the 3D lobe, from the
// server's /api/lobe, /api/albedo, /api/slice and /api/lobe3d, which call the functions
// `lustre plot` draws from), their PNG and SVG export, the two comparisons of slots (a
// strip side by side, and a wipe between two slots), and the arrow keys on the preview.
// Loaded before editor.js; shares its globals.
'use strict';

const VIEW_W = 340, VIEW_H = 236;
const luminance = (c) => 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2];
const CHANNEL_STYLES = ['rgba(255,90,90,.8)', 'rgba(90,220,120,.8)', 'rgba(90,150,255,.8)'];

// The last data each view drew, for the SVG export and the tests.
const LAB = { view: 'lobe', lobe: null, albedo: null, slice: null, lobe3d: null };
window.lustreLab = LAB;

// "Nice" tick values 1, 2, 5 x 10^k from one step up to the first at or above `top`.
function ticks(top, count = 4) {
  const raw = top / count;
  const p = Math.pow(10, Math.floor(Math.log10(raw)));
  const step = [1, 2, 5, 10].map((m) => m * p).find((s) => s >= raw * 0.9999) || raw;
  const out = [];
  for (let k = 1; k <= 4 * count; k++) {
    out.push(+(k * step).toPrecision(6));
    if (k * step >= top * 0.9999) break;
  }
  return out;
}
const tickText = (v) => (v >= 100 || v < 0.01 ? v.toExponential(0) : +v.toPrecision(2) + '');

// ---------------------------------------------------------------------------------------
// The polar lobe: plane of incidence, light from the left at theta_i; radial ticks labelled
// in 1/sr (linear) or decades (log).

function lobeGeometry(d) {
  const W = VIEW_W, H = VIEW_H;
  const cx = W / 2, cy = H - 22, R = Math.min(W / 2 - 24, H - 40);
  const peak = Math.max(1e-9, ...d.f_r.flat());
  const log = S.lobeLog;
  const lo = Math.log10(peak) - 4;
  const top = log ? peak : ticks(peak).slice(-1)[0] || peak;
  const radius = (v) => (log ? Math.max(0, (Math.log10(Math.max(v, 1e-30)) - lo) / 4) * R : (v / top) * R);
  const rings = log ? [1, 2, 3, 4].map((k) => ({ r: (R * k) / 4, label: `1e${Math.round(lo + k)}` }))
    : ticks(peak).map((v) => ({ r: radius(v), label: tickText(v) }));
  return { cx, cy, R, peak, radius, rings, log };
}

// The 2D context of the lab's view canvas `id`, cleared for a new drawing.
function clearedView(id) {
  const g = $(id).getContext('2d');
  g.clearRect(0, 0, VIEW_W, VIEW_H);
  return g;
}

function drawLobe(d) {
  LAB.lobe = d;
  const g = clearedView('lobe');
  const { cx, cy, R, peak, radius, rings, log } = lobeGeometry(d);
  LAB.lobeTicks = rings.map((r) => r.label);
  g.font = '10px sans-serif';
  g.lineWidth = 1;
  for (const ring of rings) {
    g.strokeStyle = '#2c3036';
    g.beginPath(); g.arc(cx, cy, ring.r, Math.PI, 2 * Math.PI); g.stroke();
    g.fillStyle = '#8d939c';
    g.fillText(ring.label, cx + ring.r - 8, cy + 11);
  }
  for (let a = -90; a <= 90; a += 30) {
    const t = (a * Math.PI) / 180;
    g.strokeStyle = '#2c3036';
    g.beginPath(); g.moveTo(cx, cy); g.lineTo(cx + R * Math.sin(t), cy - R * Math.cos(t)); g.stroke();
  }
  g.strokeStyle = '#555b63';
  g.beginPath(); g.moveTo(cx - R - 8, cy); g.lineTo(cx + R + 8, cy); g.stroke();
  const ti = (d.theta_i_deg * Math.PI) / 180;
  g.setLineDash([4, 4]);
  g.strokeStyle = '#ffd27a';
  g.beginPath(); g.moveTo(cx, cy); g.lineTo(cx - R * Math.sin(ti), cy - R * Math.cos(ti)); g.stroke();
  g.strokeStyle = '#59606a';
  g.beginPath(); g.moveTo(cx, cy); g.lineTo(cx + R * Math.sin(ti), cy - R * Math.cos(ti)); g.stroke();
  g.setLineDash([]);
  const curve = (vals, style, fill) => {
    g.beginPath();
    g.moveTo(cx, cy);
    d.theta_o_deg.forEach((deg, k) => {
      const t = (deg * Math.PI) / 180, r = radius(vals[k]);
      g.lineTo(cx + r * Math.sin(t), cy - r * Math.cos(t));
    });
    g.closePath();
    if (fill) { g.fillStyle = fill; g.fill(); }
    g.strokeStyle = style; g.lineWidth = 1.5; g.stroke();
  };
  curve(d.f_r.map(luminance), '#f0a030', 'rgba(240,160,48,0.18)');
  CHANNEL_STYLES.forEach((c, ch) => curve(d.f_r.map((v) => v[ch]), c));
  g.fillStyle = '#8d939c';
  g.font = '11px sans-serif';
  g.fillText(`f_r /sr, θi = ${d.theta_i_deg}°, peak ${peak.toPrecision(3)}${log ? ' (log)' : ''}`, 8, 14);
  g.fillText('light', cx - R * Math.sin(ti) - 14, cy - R * Math.cos(ti) - 4);
  g.fillText('−90°', cx - R - 18, cy + 14);
  g.fillText('normal', cx + 4, cy - R + 10);
}

function lobeSvg(d) {
  const { cx, cy, R, radius, rings } = lobeGeometry(d);
  const path = (vals) => d.theta_o_deg.map((deg, k) => {
    const t = (deg * Math.PI) / 180, r = radius(vals[k]);
    return `${(cx + r * Math.sin(t)).toFixed(2)},${(cy - r * Math.cos(t)).toFixed(2)}`;
  }).join(' ');
  const parts = rings.map((ring) => `<path d="M${cx - ring.r},${cy} A${ring.r},${ring.r} 0 0 1 ${cx + ring.r},${cy}" fill="none" stroke="#999"/><text x="${cx + ring.r - 8}" y="${cy + 11}" font-size="10">${ring.label}</text>`);
  parts.push(`<line x1="${cx - R - 8}" y1="${cy}" x2="${cx + R + 8}" y2="${cy}" stroke="#666"/>`);
  parts.push(`<polygon points="${cx},${cy} ${path(d.f_r.map(luminance))}" fill="rgba(240,160,48,0.2)" stroke="#f0a030" stroke-width="1.5"/>`);
  CHANNEL_STYLES.forEach((c, ch) => parts.push(`<polygon points="${cx},${cy} ${path(d.f_r.map((v) => v[ch]))}" fill="none" stroke="${c}"/>`));
  parts.push(`<text x="8" y="14" font-size="11">f_r /sr, θi = ${d.theta_i_deg}°</text>`);
  return parts;
}

function showAlbedo(d) {
  const box = $('albedo');
  box.textContent = '';
  const row = (k, a) => {
    const sw = el('span', { class: 'sw' });
    sw.style.background = linToHex(a.map((x) => Math.min(1, x)));
    const over = Math.max(...a) > 1.0001;
    const v = el('span', { class: over ? 'over' : '' }, sw, `${a.map((x) => x.toFixed(3)).join('  ')}   (Y ${luminance(a).toFixed(3)})`);
    if (over) v.title = 'more than 1: this material reflects more light than it receives';
    box.append(el('span', { class: 'k', text: k }), v);
  };
  row(`albedo at ${d.theta_i_deg}°`, d.albedo);
  row('albedo at 0°', d.albedo_normal);
}

// ---------------------------------------------------------------------------------------
// Directional albedo against the angle of incidence, per channel, with the bound 1.

function albedoFrame(d) {
  const x0 = 40, x1 = VIEW_W - 12, y0 = VIEW_H - 28, y1 = 20;
  const top = Math.max(1, ...d.albedo.flat()) * 1.05;
  return { x0, x1, y0, y1, top, X: (t) => x0 + ((x1 - x0) * t) / 90, Y: (v) => y0 - ((y0 - y1) * v) / top };
}

function drawAlbedoView(d) {
  LAB.albedo = d;
  const g = clearedView('albedo-view');
  const f = albedoFrame(d);
  g.font = '10px sans-serif';
  g.strokeStyle = '#2c3036';
  g.fillStyle = '#8d939c';
  for (const v of ticks(f.top, 4).filter((t) => t <= f.top)) {
    g.beginPath(); g.moveTo(f.x0, f.Y(v)); g.lineTo(f.x1, f.Y(v)); g.stroke();
    g.fillText(tickText(v), 6, f.Y(v) + 3);
  }
  for (let t = 0; t <= 90; t += 15) {
    g.beginPath(); g.moveTo(f.X(t), f.y0); g.lineTo(f.X(t), f.y1); g.stroke();
    g.fillText(`${t}°`, f.X(t) - 8, f.y0 + 13);
  }
  g.setLineDash([5, 4]);
  g.strokeStyle = '#ff5c5c';
  g.beginPath(); g.moveTo(f.x0, f.Y(1)); g.lineTo(f.x1, f.Y(1)); g.stroke();
  g.strokeStyle = '#ffd27a';
  g.beginPath(); g.moveTo(f.X(S.thetaI), f.y0); g.lineTo(f.X(S.thetaI), f.y1); g.stroke();
  g.setLineDash([]);
  const line = (vals, style, width) => {
    g.beginPath();
    d.theta_deg.forEach((t, k) => (k ? g.lineTo(f.X(t), f.Y(vals[k])) : g.moveTo(f.X(t), f.Y(vals[k]))));
    g.strokeStyle = style; g.lineWidth = width; g.stroke(); g.lineWidth = 1;
  };
  CHANNEL_STYLES.forEach((c, ch) => line(d.albedo.map((a) => a[ch]), c, 1));
  line(d.albedo.map(luminance), '#f0a030', 2);
  g.fillStyle = '#8d939c';
  g.font = '11px sans-serif';
  g.fillText(`directional albedo against θ, ${d.theta_deg.length} angles${d.complete === false ? ', stopped early' : ''} (bound 1 dashed)`, f.x0, 13);
}

function albedoSvg(d) {
  const f = albedoFrame(d);
  const pts = (vals) => d.theta_deg.map((t, k) => `${f.X(t).toFixed(2)},${f.Y(vals[k]).toFixed(2)}`).join(' ');
  const parts = ticks(f.top, 4).filter((t) => t <= f.top).map((v) => `<line x1="${f.x0}" y1="${f.Y(v)}" x2="${f.x1}" y2="${f.Y(v)}" stroke="#ccc"/><text x="6" y="${f.Y(v) + 3}" font-size="10">${tickText(v)}</text>`);
  for (let t = 0; t <= 90; t += 15) parts.push(`<text x="${f.X(t) - 8}" y="${f.y0 + 13}" font-size="10">${t}°</text>`);
  parts.push(`<line x1="${f.x0}" y1="${f.Y(1)}" x2="${f.x1}" y2="${f.Y(1)}" stroke="#ff5c5c" stroke-dasharray="5 4"/>`);
  CHANNEL_STYLES.forEach((c, ch) => parts.push(`<polyline points="${pts(d.albedo.map((a) => a[ch]))}" fill="none" stroke="${c}"/>`));
  parts.push(`<polyline points="${pts(d.albedo.map(luminance))}" fill="none" stroke="#f0a030" stroke-width="2"/>`);
  return parts;
}

// ---------------------------------------------------------------------------------------
// The theta_h / theta_d slice (Burley 2012, phi_d = 90 degrees), log10 f_r in false colour.

function sliceCells(d) {
  const n = d.theta_h_deg.length;
  const size = Math.min(VIEW_H - 36, VIEW_W - 90);
  const x0 = 40, y0 = 18, cell = size / n;
  // The scale's top is the 98th percentile, not the maximum: a model singular at grazing
  // (1 / cos) would otherwise push the whole lobe to the bottom of the scale.
  if (d.top === undefined) {
    const v = d.value.filter((x) => x !== null).sort((a, b) => a - b);
    d.top = v.length ? v[Math.min(v.length - 1, Math.floor(v.length * 0.98))] : 0;
  }
  const lo = Math.log10(Math.max(d.top, 1e-12)) - 4;
  const color = (v) => {
    if (v === null) return '#000';
    const t = Math.max(0, Math.min(1, (Math.log10(Math.max(v, 1e-30)) - lo) / 4));
    return colormap(t);
  };
  return { n, size, x0, y0, cell, lo, color };
}

// A dark-blue to yellow ramp.
function colormap(t) {
  const r = Math.round(255 * Math.min(1, Math.max(0, 1.6 * t - 0.35)));
  const g = Math.round(255 * Math.min(1, Math.max(0, 1.3 * t - 0.05)) * 0.92);
  const b = Math.round(255 * Math.min(1, Math.max(0, 0.9 - Math.abs(t - 0.35) * 1.6)));
  return `rgb(${r},${g},${b})`;
}

function drawSlice(d) {
  LAB.slice = d;
  const g = clearedView('slice-view');
  const s = sliceCells(d);
  for (let j = 0; j < s.n; j++) {
    for (let i = 0; i < s.n; i++) {
      g.fillStyle = s.color(d.value[j * s.n + i]);
      // theta_h across, theta_d upward.
      g.fillRect(s.x0 + i * s.cell, s.y0 + s.size - (j + 1) * s.cell, Math.ceil(s.cell), Math.ceil(s.cell));
    }
  }
  g.fillStyle = '#8d939c';
  g.font = '10px sans-serif';
  for (const t of [0, 30, 60, 90]) {
    g.fillText(`${t}°`, s.x0 + (s.size * t) / 90 - 6, s.y0 + s.size + 12);
    g.fillText(`${t}°`, s.x0 - 24, s.y0 + s.size - (s.size * t) / 90 + 3);
  }
  g.fillText('θh', s.x0 + s.size / 2 - 6, s.y0 + s.size + 12);
  g.fillText('θd', 8, s.y0 + 8);
  // The colour scale: four decades below the maximum.
  const bx = s.x0 + s.size + 16;
  for (let k = 0; k < 100; k++) {
    g.fillStyle = colormap(k / 99);
    g.fillRect(bx, s.y0 + s.size - ((k + 1) * s.size) / 100, 12, s.size / 100 + 1);
  }
  g.fillStyle = '#8d939c';
  for (let k = 0; k <= 4; k++) g.fillText(`1e${Math.round(s.lo + k)}`, bx + 16, s.y0 + s.size - (k * s.size) / 4 + 3);
  g.font = '11px sans-serif';
  g.fillText(`f_r over (θh, θd), φd = ${d.phi_d_deg}°${d.isotropic ? '' : ' (φh = 0)'}, top: 98th percentile`, s.x0, 12);
}

function sliceSvg(d) {
  const s = sliceCells(d);
  const parts = [];
  for (let j = 0; j < s.n; j++) {
    for (let i = 0; i < s.n; i++) {
      parts.push(`<rect x="${(s.x0 + i * s.cell).toFixed(2)}" y="${(s.y0 + s.size - (j + 1) * s.cell).toFixed(2)}" width="${s.cell.toFixed(3)}" height="${s.cell.toFixed(3)}" fill="${s.color(d.value[j * s.n + i])}"/>`);
    }
  }
  parts.push(`<text x="${s.x0}" y="12" font-size="11">f_r over (θh, θd), φd = ${d.phi_d_deg}°, log10, 4 decades</text>`);
  return parts;
}

// ---------------------------------------------------------------------------------------
// The 3D lobe: r(w_o) = f_r(w_o, w_i) / max over the hemisphere (`lustre plot lobe`'s
// numbers), light from the -x side, an orthographic view turned by dragging (or the arrow
// keys on the focused plot); quads drawn far to near, coloured by r.

const ORBIT = { az: -60, el: 25 };

function lobe3dQuads(d) {
  const rad = Math.PI / 180;
  const [ca, sa, ce, se] = [Math.cos(ORBIT.az * rad), Math.sin(ORBIT.az * rad), Math.cos(ORBIT.el * rad), Math.sin(ORBIT.el * rad)];
  const cam = [ce * ca, ce * sa, se], right = [-sa, ca, 0], up = [-se * ca, -se * sa, ce];
  const dot = (p, q) => p[0] * q[0] + p[1] * q[1] + p[2] * q[2];
  const S = 0.46 * Math.min(VIEW_W, VIEW_H), cx = VIEW_W / 2, cy = VIEW_H * 0.62;
  const screen = (p) => [cx + S * dot(p, right), cy - S * dot(p, up), dot(p, cam)];
  const max = d.max > 0 ? d.max : 1;
  const point = (a, b) => {
    const t = d.theta_o_deg[a] * rad, f = d.phi_o_deg[b] * rad, r = d.value[a][b] / max;
    return screen([r * Math.sin(t) * Math.cos(f), r * Math.sin(t) * Math.sin(f), r * Math.cos(t)]);
  };
  const quads = [];
  for (let a = 0; a + 1 < d.theta_o_deg.length; a++) {
    for (let b = 0; b + 1 < d.phi_o_deg.length; b++) {
      const q = [point(a, b), point(a + 1, b), point(a + 1, b + 1), point(a, b + 1)];
      const r = (d.value[a][b] + d.value[a + 1][b] + d.value[a + 1][b + 1] + d.value[a][b + 1]) / (4 * max);
      quads.push({ q, r, depth: (q[0][2] + q[1][2] + q[2][2] + q[3][2]) / 4 });
    }
  }
  quads.sort((x, y) => x.depth - y.depth);
  const ti = d.theta_i_deg * rad, pi = d.phi_i_deg * rad;
  const light = screen([Math.sin(ti) * Math.cos(pi), Math.sin(ti) * Math.sin(pi), Math.cos(ti)]);
  const disc = [];
  for (let k = 0; k <= 64; k++) disc.push(screen([Math.cos((k / 64) * 2 * Math.PI), Math.sin((k / 64) * 2 * Math.PI), 0]));
  return { quads, light, disc, origin: screen([0, 0, 0]), normal: screen([0, 0, 1.05]) };
}

function drawLobe3d(d) {
  LAB.lobe3d = d;
  const g = clearedView('lobe3d-view');
  const m = lobe3dQuads(d);
  g.strokeStyle = '#555b63';
  g.beginPath();
  m.disc.forEach((p, k) => (k ? g.lineTo(p[0], p[1]) : g.moveTo(p[0], p[1])));
  g.stroke();
  for (const { q, r } of m.quads) {
    g.beginPath();
    q.forEach((p, k) => (k ? g.lineTo(p[0], p[1]) : g.moveTo(p[0], p[1])));
    g.closePath();
    g.fillStyle = colormap(Math.sqrt(Math.max(0, Math.min(1, r))));
    g.fill();
    g.strokeStyle = 'rgba(0,0,0,0.25)';
    g.stroke();
  }
  g.setLineDash([4, 4]);
  g.strokeStyle = '#ffd27a';
  g.beginPath(); g.moveTo(m.origin[0], m.origin[1]); g.lineTo(m.light[0], m.light[1]); g.stroke();
  g.strokeStyle = '#8d939c';
  g.beginPath(); g.moveTo(m.origin[0], m.origin[1]); g.lineTo(m.normal[0], m.normal[1]); g.stroke();
  g.setLineDash([]);
  g.fillStyle = '#8d939c';
  g.font = '11px sans-serif';
  g.fillText(`f_r / max (max ${d.max.toPrecision(3)} /sr), θi = ${d.theta_i_deg}° · drag to turn`, 8, 14);
  g.fillText('light', m.light[0] - 10, m.light[1] - 4);
}

function lobe3dSvg(d) {
  const m = lobe3dQuads(d);
  const pts = (q) => q.map((p) => `${p[0].toFixed(2)},${p[1].toFixed(2)}`).join(' ');
  const parts = [`<polyline points="${pts(m.disc)}" fill="none" stroke="#999"/>`];
  for (const { q, r } of m.quads) parts.push(`<polygon points="${pts(q)}" fill="${colormap(Math.sqrt(Math.max(0, Math.min(1, r))))}" stroke="rgba(0,0,0,0.25)"/>`);
  parts.push(`<line x1="${m.origin[0]}" y1="${m.origin[1]}" x2="${m.light[0]}" y2="${m.light[1]}" stroke="#c90" stroke-dasharray="4 4"/>`);
  return parts;
}

function wireOrbit() {
  const cv = $('lobe3d-view');
  let from = null;
  const turn = (daz, del) => {
    ORBIT.az = (ORBIT.az + daz + 540) % 360 - 180;
    ORBIT.el = Math.max(-5, Math.min(89, ORBIT.el + del));
    if (LAB.lobe3d) drawLobe3d(LAB.lobe3d);
  };
  cv.addEventListener('pointerdown', (ev) => { from = [ev.clientX, ev.clientY]; cv.setPointerCapture(ev.pointerId); });
  cv.addEventListener('pointermove', (ev) => {
    if (!from) return;
    turn(-(ev.clientX - from[0]) * 0.6, (ev.clientY - from[1]) * 0.4);
    from = [ev.clientX, ev.clientY];
  });
  cv.addEventListener('pointerup', () => { from = null; });
  cv.addEventListener('keydown', (ev) => {
    const d = { ArrowLeft: [10, 0], ArrowRight: [-10, 0], ArrowUp: [0, 5], ArrowDown: [0, -5] }[ev.key];
    if (!d) return;
    ev.preventDefault();
    turn(d[0], d[1]);
  });
}

// ---------------------------------------------------------------------------------------
// Requests: each view keeps at most one request in flight; newer changes mark it dirty.

function viewRequester(path, extra, onData) {
  let inflight = false, dirty = false;
  const send = async () => {
    if (inflight) { dirty = true; return; }
    inflight = true;
    dirty = false;
    const mat = sel();
    const slot = S.selected;
    try {
      const r = await api(path, { model: mat.model, params: mat.params, slot, generation: nextGen(), ...extra() });
      if (r.ok) onData(await r.json(), slot);
      else if (r.status !== 409) status(await errorText(r), true);
    } catch (e) {
      failed(e);
    } finally {
      inflight = false;
      if (dirty) send();
    }
  };
  return send;
}

const sendLobe = viewRequester('/api/lobe', () => ({ theta_i_deg: S.thetaI }), (data, slot) => {
  drawLobe({ ...data, slot });
  showAlbedo(data);
  $('warnings').textContent = (data.warnings || []).join(' ');
});
const sendAlbedo = viewRequester('/api/albedo', () => ({ steps: 18 }), drawAlbedoView);
const sendSlice = viewRequester('/api/slice', () => ({ resolution: 45, phi_d_deg: 90 }), drawSlice);
const sendLobe3d = viewRequester('/api/lobe3d', () => ({ theta_i_deg: S.thetaI }), drawLobe3d);

// The lobe follows every change (it costs under a millisecond); the albedo curve and the
// slice, which cost tens to hundreds of milliseconds, are computed only while their tab is
// shown, and sent when the sliders rest (with the refined preview), so that they never
// delay the first image.
function sendLabViews() {
  if (LAB.view === 'albedo') sendAlbedo();
  if (LAB.view === 'slice') sendSlice();
  if (LAB.view === 'lobe3d') sendLobe3d();
}

function showView(name) {
  LAB.view = name;
  document.querySelectorAll('#lab-tabs [role=tab]').forEach((t) => {
    const on = t.dataset.view === name;
    t.setAttribute('aria-selected', String(on));
    t.tabIndex = on ? 0 : -1;
    $(t.getAttribute('aria-controls')).hidden = !on;
  });
  if (S.slots.length) sendLabViews();
}

function download(name, blob) {
  const a = el('a', { href: URL.createObjectURL(blob), download: name });
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

const VIEW_CANVAS = { lobe: 'lobe', albedo: 'albedo-view', slice: 'slice-view', lobe3d: 'lobe3d-view' };
const VIEW_SVG = { lobe: lobeSvg, albedo: albedoSvg, slice: sliceSvg, lobe3d: lobe3dSvg };

function exportView(kind) {
  const view = LAB.view;
  const base = `${sel().name.replace(/[^\w.-]+/g, '_')}-${view}`;
  if (kind === 'png') {
    $(VIEW_CANVAS[view]).toBlob((b) => download(`${base}.png`, b), 'image/png');
  } else {
    const d = LAB[view];
    if (!d) return;
    const svg = `<svg xmlns="http://www.w3.org/2000/svg" width="${VIEW_W}" height="${VIEW_H}" viewBox="0 0 ${VIEW_W} ${VIEW_H}" font-family="sans-serif"><rect width="100%" height="100%" fill="#fff"/>${VIEW_SVG[view](d).join('')}</svg>\n`;
    download(`${base}.svg`, new Blob([svg], { type: 'image/svg+xml' }));
  }
}

function wireLab() {
  const tabs = [...document.querySelectorAll('#lab-tabs [role=tab]')];
  tabs.forEach((t, k) => {
    t.addEventListener('click', () => showView(t.dataset.view));
    t.addEventListener('keydown', (ev) => {
      const step = { ArrowLeft: -1, ArrowRight: 1 }[ev.key];
      if (!step) return;
      const n = tabs[(k + step + tabs.length) % tabs.length];
      showView(n.dataset.view);
      n.focus();
    });
  });
  wireOrbit();
  $('export-png').addEventListener('click', () => exportView('png'));
  $('export-svg').addEventListener('click', () => exportView('svg'));
  showView('lobe');
}

// ---------------------------------------------------------------------------------------
// Comparison: the marked slots side by side, or a wipe between two slots on one image.

function renderCompare() {
  return S.compareMode === 'wipe' ? renderWipe() : renderStrip();
}

async function renderStrip() {
  $('compare').hidden = false;
  $('wipe').hidden = true;
  const box = $('compare');
  const chosen = [...S.compare].filter((i) => i < S.slots.length).sort((a, b) => a - b);
  if (box.children.length !== chosen.length || [...box.children].some((f, k) => +f.dataset.slot !== chosen[k])) {
    box.textContent = '';
    if (chosen.length === 0) box.append(el('div', { class: 'empty', text: 'Mark slots with ⇆ to compare them here.' }));
    for (const i of chosen) {
      const c = el('canvas', { width: COMPARE_SIZE, height: COMPARE_SIZE });
      box.append(el('figure', { 'data-slot': i }, el('div', { class: 'thumb loading' }, c, el('span', { class: 'ph', text: 'rendering…' })), el('figcaption')));
    }
  }
  await Promise.all(chosen.map(async (i) => {
    const fig = box.querySelector(`figure[data-slot="${i}"]`);
    const mat = S.slots[i];
    fig.querySelector('figcaption').textContent = `${i + 1}. ${mat.name} — ${mat.model}`;
    // A slot whose material and stage are those of its image is not rendered again: a
    // slider moves one slot, and the others' renders would compete with its preview.
    const key = JSON.stringify([mat.model, mat.params, stage()]);
    if (fig.dataset.shown === key) return;
    try {
      const img = await fetchImage(i, 'compare', COMPARE_SIZE, mat);
      if (img) { draw(fig.querySelector('canvas'), img.bitmap); fig.dataset.shown = key; }
    } catch (e) { failed(e, `${mat.name}: `); }
  }));
}

const WIPE = { a: null, b: null };
function fillWipeChoices() {
  for (const id of ['wipe-a', 'wipe-b']) {
    const box = $(id), v = box.value;
    box.textContent = '';
    S.slots.forEach((m, i) => box.append(el('option', { value: i, text: `${i + 1}. ${m.name}` })));
    if (v !== '' && +v < S.slots.length) box.value = v;
  }
  if ($('wipe-a').value === $('wipe-b').value && S.slots.length > 1) {
    const marked = [...S.compare].filter((i) => i < S.slots.length && i !== S.selected);
    $('wipe-a').value = String(S.selected);
    $('wipe-b').value = String(marked.length ? marked[0] : (S.selected + 1) % S.slots.length);
  }
}

function drawWipe() {
  const cv = $('wipe-canvas');
  const g = cv.getContext('2d');
  const x = Math.round((+$('wipe-pos').value / 100) * cv.width);
  g.clearRect(0, 0, cv.width, cv.height);
  if (WIPE.a) g.drawImage(WIPE.a, 0, 0, cv.width, cv.height);
  if (WIPE.b) {
    g.save();
    g.beginPath(); g.rect(x, 0, cv.width - x, cv.height); g.clip();
    g.drawImage(WIPE.b, 0, 0, cv.width, cv.height);
    g.restore();
  }
  g.fillStyle = '#f0a030';
  g.fillRect(x - 1, 0, 2, cv.height);
}

async function renderWipe() {
  $('compare').hidden = true;
  $('wipe').hidden = false;
  fillWipeChoices();
  const a = +$('wipe-a').value, b = +$('wipe-b').value;
  const size = $('wipe-canvas').width;
  try {
    // Views of their own, so that the strip and the wipe never cancel each other.
    const [ia, ib] = await Promise.all([fetchImage(a, 'wipe-a', size, S.slots[a]), fetchImage(b, 'wipe-b', size, S.slots[b])]);
    if (ia) WIPE.a = ia.bitmap;
    if (ib) WIPE.b = ib.bitmap;
    $('wipe').querySelector('.thumb').classList.remove('loading');
    drawWipe();
  } catch (e) { failed(e); }
}

function wireCompare() {
  $('compare-mode').addEventListener('click', (ev) => {
    const btn = ev.target.closest('button');
    if (!btn) return;
    S.compareMode = btn.dataset.v;
    $('compare-mode').querySelectorAll('button').forEach((x) => {
      x.classList.toggle('on', x === btn);
      x.setAttribute('aria-pressed', String(x === btn));
    });
    renderCompare();
  });
  $('wipe-pos').addEventListener('input', drawWipe);
  for (const id of ['wipe-a', 'wipe-b']) $(id).addEventListener('change', renderWipe);
  const cv = $('wipe-canvas');
  let dragging = false;
  const follow = (ev) => {
    const r = cv.getBoundingClientRect();
    $('wipe-pos').value = String(Math.round(((ev.clientX - r.left) / r.width) * 100));
    drawWipe();
  };
  cv.addEventListener('pointerdown', (ev) => { dragging = true; cv.setPointerCapture(ev.pointerId); follow(ev); });
  cv.addEventListener('pointermove', (ev) => { if (dragging) follow(ev); });
  cv.addEventListener('pointerup', () => { dragging = false; });
}

// ---------------------------------------------------------------------------------------
// The preview under the keyboard: arrows turn the environment (or move the key light).
function wireKeyboard() {
  $('preview').closest('.preview-wrap').addEventListener('keydown', (ev) => {
    const d = { ArrowLeft: [-1, 0], ArrowRight: [1, 0], ArrowUp: [0, 1], ArrowDown: [0, -1] }[ev.key];
    if (!d) return;
    ev.preventDefault();
    if (S.environment === 'lights') {
      const [x, y] = [S.light[0] + 0.1 * d[0], S.light[1] + 0.1 * d[1]];
      const r2 = x * x + y * y;
      S.light = r2 < 1 ? [+x.toFixed(4), +y.toFixed(4), +Math.sqrt(1 - r2).toFixed(4)] : S.light;
      placeLightMarker();
    } else if (d[0]) {
      S.envRotation = +((S.envRotation + 15 * d[0] + 360) % 360).toFixed(2);
    }
    changed({ keepThumbs: true });
    scheduleSideViews(true);
  });
}
