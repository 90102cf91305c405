// Lustre material editor: the sample slots (add, duplicate, rename, reset, delete, reorder
// and copy by drag-and-drop, grid size), per-slot undo and redo, the "modified" state and
// the library panel. Loaded before editor.js; shares its globals (S, el, $, ...).
'use strict';

const MAX_SLOTS = 24;
const UNDO_DEPTH = 200;
// Edits closer together than this form one undo step (one slider drag is one step).
const EDIT_GROUP_MS = 500;

const snap = (m) => ({ name: m.name, model: m.model, params: structuredClone(m.params) });
const snapText = (m) => JSON.stringify(snap(m));

// Per material object: its undo history, the state last loaded or saved, its last thumbnail.
// Undo steps carry a sequence number, so that Ctrl+Z takes whichever is newer: the
// selected slot's last edit or the grid's last add, duplicate, delete or move (GRID).
const HISTORY = new WeakMap();
const BASELINE = new WeakMap();
const THUMBS = new WeakMap();

let undoSeq = 0;
// The grid's history: {op: 'insert'|'delete'|'move', mat, at, from, seq}, with `mat` the
// slot's material object itself, so a deleted slot comes back with its own history.
const GRID = { undo: [], redo: [] };

function gridStep(step) {
  GRID.undo.push({ ...step, seq: ++undoSeq });
  if (GRID.undo.length > UNDO_DEPTH) GRID.undo.shift();
  GRID.redo = [];
}

function history(mat) {
  let h = HISTORY.get(mat);
  if (!h) { h = { undo: [], redo: [], open: false, timer: 0 }; HISTORY.set(mat, h); }
  return h;
}

// Called before every change to a slot's material: the state before the first change of
// a group becomes one undo step; the redo list is dropped.
function beginEdit(mat = sel(), closeGroup = false) {
  const h = history(mat);
  if (!h.open) {
    h.undo.push({ ...snap(mat), seq: ++undoSeq });
    if (h.undo.length > UNDO_DEPTH) h.undo.shift();
    h.redo = [];
    GRID.redo = [];
    h.open = true;
  }
  clearTimeout(h.timer);
  if (closeGroup) h.open = false;
  else h.timer = setTimeout(() => { h.open = false; }, EDIT_GROUP_MS);
  queueMicrotask(refreshModified);
}

function restore(mat, state) {
  mat.name = state.name;
  mat.model = state.model;
  mat.params = structuredClone(state.params);
}

function undoRedo(redo) {
  const mat = sel();
  const h = history(mat);
  h.open = false;
  clearTimeout(h.timer);
  const pick = (list) => (list.length ? list[list.length - 1].seq : -1);
  const slotSeq = pick(redo ? h.redo : h.undo);
  const gridSeq = pick(redo ? GRID.redo : GRID.undo);
  if (slotSeq < 0 && gridSeq < 0) { status(redo ? 'Nothing to redo' : 'Nothing to undo'); return; }
  if (gridSeq > slotSeq) { gridUndoRedo(redo); return; }
  const from = redo ? h.redo : h.undo;
  const to = redo ? h.undo : h.redo;
  to.push({ ...snap(mat), seq: ++undoSeq });
  restore(mat, from.pop());
  buildPanel();
  updateSlotName();
  changed();
  status(`${redo ? 'Redone' : 'Undone'} on ${mat.name} (${h.undo.length} more to undo, ${h.redo.length} to redo)`);
}

// Undo (or redo) the grid's last step: an added slot goes, a deleted one comes back where
// it was, a moved one goes back.
function gridUndoRedo(redo) {
  const step = (redo ? GRID.redo : GRID.undo).pop();
  (redo ? GRID.undo : GRID.redo).push({ ...step, seq: ++undoSeq });
  const removing = (step.op === 'insert') !== redo;
  const present = S.slots.includes(step.mat);
  // A library loaded since leaves nothing to undo; the grid keeps its bounds.
  if (present === !removing && step.op !== 'move') { status('That slot is no longer in the grid', true); return; }
  if (!present && step.op === 'move') { status('That slot is no longer in the grid', true); return; }
  if (!removing && step.op !== 'move' && S.slots.length >= MAX_SLOTS) { status(`at most ${MAX_SLOTS} slots`, true); return; }
  if (removing && step.op !== 'move' && S.slots.length <= 1) { status('the last slot cannot be deleted', true); return; }
  if (step.op === 'move') {
    const i = S.slots.indexOf(step.mat);
    placeSlot(i, redo ? step.at : step.from);
  } else if (removing) {
    removeSlot(S.slots.indexOf(step.mat));
  } else {
    putSlot(step.mat, step.at);
  }
  const what = { insert: 'adding', delete: 'deleting', move: 'moving' }[step.op];
  status(`${redo ? 'Redone' : 'Undone'}: ${what} ${step.mat.name}`);
}
const undo = () => undoRedo(false);
const redo = () => undoRedo(true);

// ---------------------------------------------------------------------------------------
// Modified state: per slot against the state last loaded or saved; the library as a whole
// (slot order, added and deleted slots included).

// A library loaded replaces every slot: the grid's steps no longer apply.
function forgetGridHistory() { GRID.undo = []; GRID.redo = []; }

function setBaseline() {
  for (const m of S.slots) BASELINE.set(m, snapText(m));
  S.libraryBaseline = JSON.stringify(S.slots.map(snap));
  refreshModified();
}
const slotModified = (m) => BASELINE.get(m) !== snapText(m);
const libraryModified = () => S.libraryBaseline !== JSON.stringify(S.slots.map(snap));

function refreshModified() {
  S.slots.forEach((m, i) => {
    const e = document.querySelector(`.slot[data-slot="${i}"]`);
    if (!e) return;
    const mod = slotModified(m);
    e.classList.toggle('modified', mod);
    e.setAttribute('aria-label', `slot ${i + 1}: ${m.name}${mod ? ' (modified)' : ''}`);
  });
  const lib = libraryModified();
  document.body.classList.toggle('lib-modified', lib);
  $('lib-state').textContent = lib ? '● modified, not saved' : 'saved';
  document.title = `${lib ? '● ' : ''}Lustre Material Editor`;
  const h = S.slots.length ? history(sel()) : { undo: [], redo: [] };
  $('undo').disabled = h.undo.length === 0 && GRID.undo.length === 0;
  $('redo').disabled = h.redo.length === 0 && GRID.redo.length === 0;
  $('slot-add').disabled = $('slot-dup').disabled = S.slots.length >= MAX_SLOTS;
  $('slot-del').disabled = S.slots.length <= 1;
}

window.addEventListener('beforeunload', (ev) => {
  if (!libraryModified()) return;
  ev.preventDefault();
  ev.returnValue = '';
});

// ---------------------------------------------------------------------------------------
// The grid

function uniqueName(base) {
  const names = new Set(S.slots.map((m) => m.name));
  if (!names.has(base)) return base;
  for (let k = 2; ; k++) if (!names.has(`${base} ${k}`)) return `${base} ${k}`;
}

function slotCell(mat, i) {
  const cmp = el('button', {
    class: 'cmp' + (S.compare.has(i) ? ' on' : ''), title: 'compare this slot', text: '⇆',
    'aria-label': `compare ${mat.name}`, 'aria-pressed': String(S.compare.has(i)),
  });
  cmp.addEventListener('click', (ev) => {
    ev.stopPropagation();
    if (S.compare.has(i)) S.compare.delete(i); else S.compare.add(i);
    cmp.classList.toggle('on', S.compare.has(i));
    cmp.setAttribute('aria-pressed', String(S.compare.has(i)));
    renderCompare();
  });
  const c = el('canvas', { width: THUMB_SIZE, height: THUMB_SIZE, 'aria-hidden': 'true' });
  const thumb = el('div', { class: 'thumb loading' }, c, el('span', { class: 'ph', text: 'rendering…' }));
  const bitmap = THUMBS.get(mat);
  if (bitmap) draw(c, bitmap);
  const slot = el('div', {
    class: 'slot' + (i === S.selected ? ' selected' : ''), 'data-slot': i, title: `${mat.name} (${mat.model})`,
    tabindex: 0, role: 'button', draggable: 'true', 'aria-label': `slot ${i + 1}: ${mat.name}`,
  }, thumb, el('div', { class: 'name' }, el('span', { class: 'dot', text: '●', title: 'modified since the last save' }), `${i + 1}. ${mat.name}`), cmp);
  slot.addEventListener('click', () => select(i));
  slot.addEventListener('dblclick', () => renameSlot());
  return slot;
}

function buildSlots() {
  const box = $('slots');
  box.textContent = '';
  box.dataset.grid = S.gridSize;
  S.slots.forEach((mat, i) => box.append(slotCell(mat, i)));
  for (let k = S.slots.length; k < S.gridSize; k++) {
    const cell = el('div', { class: 'slot-empty', 'data-cell': k, tabindex: 0, role: 'button', 'aria-label': 'empty slot: add a material', title: 'add a material (or drop one here)' }, '+');
    cell.addEventListener('click', () => addSlot());
    cell.addEventListener('keydown', (ev) => { if (ev.key === 'Enter' || ev.key === ' ') { ev.preventDefault(); addSlot(); } });
    box.append(cell);
  }
  refreshModified();
}

function insertSlot(mat, at) {
  if (S.slots.length >= MAX_SLOTS) { status(`at most ${MAX_SLOTS} slots`, true); return false; }
  gridStep({ op: 'insert', mat, at });
  putSlot(mat, at);
  return true;
}

function putSlot(mat, at) {
  // Compare marks follow their slots.
  S.compare = new Set([...S.compare].map((c) => (c >= at ? c + 1 : c)));
  S.slots.splice(at, 0, mat);
  if (S.slots.length > S.gridSize) setGrid(S.slots.length <= 15 ? 15 : 24);
  buildSlots();
  select(at);
  renderSlotThumb(at);
}

function addSlot() {
  const model = S.byKey[sel() ? sel().model : 'lambert'] || S.models[0];
  insertSlot({ name: uniqueName('new material'), model: model.key, params: defaultsOf(model) }, Math.min(S.selected + 1, S.slots.length));
}

function duplicateSlot() {
  const m = sel();
  insertSlot({ ...snap(m), name: uniqueName(`${m.name} copy`) }, S.selected + 1);
}

function deleteSlot() {
  if (S.slots.length <= 1) { status('the last slot cannot be deleted', true); return; }
  const i = S.selected;
  gridStep({ op: 'delete', mat: S.slots[i], at: i });
  const gone = removeSlot(i);
  status(`Deleted ${gone.name}`);
}

function removeSlot(i) {
  const gone = S.slots.splice(i, 1)[0];
  S.compare = new Set([...S.compare].filter((c) => c !== i).map((c) => (c > i ? c - 1 : c)));
  buildSlots();
  select(Math.min(i, S.slots.length - 1));
  renderCompare();
  return gone;
}

function resetSlot() {
  const m = sel();
  beginEdit(m, true);
  m.params = defaultsOf(S.byKey[m.model]);
  buildPanel();
  changed();
  status(`${m.name}: ${m.model}'s defaults`);
}

function renameSlot() {
  const f = $('mat-name');
  f.focus();
  f.select();
}

// Move slot `from` to position `to` (the index it has after the move).
function moveSlot(from, to) {
  to = Math.max(0, Math.min(S.slots.length - 1, to));
  if (from === to) return;
  gridStep({ op: 'move', mat: S.slots[from], from, at: to });
  placeSlot(from, to);
}

function placeSlot(from, to) {
  if (from === to) return;
  const order = S.slots.map((_, k) => k);
  const [m] = S.slots.splice(from, 1);
  S.slots.splice(to, 0, m);
  order.splice(to, 0, order.splice(from, 1)[0]);
  const where = new Map(order.map((old, now) => [old, now]));
  S.compare = new Set([...S.compare].map((c) => where.get(c)));
  const selectedMat = S.slots[where.get(S.selected)];
  buildSlots();
  select(S.slots.indexOf(selectedMat === undefined ? m : selectedMat));
  renderCompare();
}

// Put a material's model, parameters and name into slot i (an undoable edit of that slot).
function copyInto(i, source) {
  const target = S.slots[i];
  beginEdit(target, true);
  const name = source.name === target.name ? source.name : uniqueName(source.name);
  restore(target, { ...source, name });
  buildSlots();
  select(i);
  renderSlotThumb(i);
  status(`Copied ${source.name} into slot ${i + 1}`);
}

function setGrid(n) {
  S.gridSize = n;
  $('grid-size').value = String(n);
}

async function renderSlotThumb(i) {
  const mat = S.slots[i];
  try {
    const img = await fetchImage(i, 'thumb', THUMB_SIZE, mat);
    if (img) drawThumb(mat, img.bitmap);
  } catch (e) { failed(e, `${mat.name}: `); }
}

function drawThumb(mat, bitmap) {
  THUMBS.set(mat, bitmap);
  const i = S.slots.indexOf(mat);
  if (i >= 0) draw(thumbCanvas(i), bitmap);
}

// ---------------------------------------------------------------------------------------
// Drag and drop: a slot dropped on the middle of another copies its material there; on
// the left or right quarter of a slot it moves there. A library entry dropped on a slot
// copies into it, on an empty cell adds a slot.

const SLOT_TYPE = 'application/x-lustre-slot';
const MATERIAL_TYPE = 'application/x-lustre-material';

function dropZone(ev, cell) {
  const r = cell.getBoundingClientRect();
  const x = (ev.clientX - r.left) / r.width;
  return x < 0.25 ? 'before' : x > 0.75 ? 'after' : 'onto';
}

function clearDropMarks() {
  document.querySelectorAll('.drop-before, .drop-after, .drop-onto').forEach((e) => e.classList.remove('drop-before', 'drop-after', 'drop-onto'));
}

function wireSlotDrag() {
  const box = $('slots');
  box.addEventListener('dragstart', (ev) => {
    const s = ev.target.closest('.slot');
    if (!s) return;
    ev.dataTransfer.setData(SLOT_TYPE, s.dataset.slot);
    ev.dataTransfer.effectAllowed = 'copyMove';
  });
  box.addEventListener('dragover', (ev) => {
    const cell = ev.target.closest('.slot, .slot-empty');
    if (!cell) return;
    ev.preventDefault();
    clearDropMarks();
    const fromSlot = ev.dataTransfer.types.includes(SLOT_TYPE);
    const zone = cell.classList.contains('slot-empty') ? 'onto' : fromSlot ? dropZone(ev, cell) : 'onto';
    cell.classList.add(`drop-${zone}`);
    ev.dataTransfer.dropEffect = zone === 'onto' ? 'copy' : 'move';
  });
  box.addEventListener('dragleave', (ev) => { if (!box.contains(ev.relatedTarget)) clearDropMarks(); });
  box.addEventListener('dragend', clearDropMarks);
  box.addEventListener('drop', (ev) => {
    const cell = ev.target.closest('.slot, .slot-empty');
    clearDropMarks();
    if (!cell) return;
    ev.preventDefault();
    const fromSlot = ev.dataTransfer.getData(SLOT_TYPE);
    const material = ev.dataTransfer.getData(MATERIAL_TYPE);
    const source = fromSlot !== '' ? snap(S.slots[+fromSlot]) : material ? JSON.parse(material) : null;
    if (!source || !S.byKey[source.model]) return;
    if (cell.classList.contains('slot-empty')) {
      insertSlot({ ...source, name: uniqueName(source.name) }, S.slots.length);
      return;
    }
    const to = +cell.dataset.slot;
    const zone = fromSlot !== '' ? dropZone(ev, cell) : 'onto';
    if (zone === 'onto') { if (fromSlot === '' || +fromSlot !== to) copyInto(to, source); return; }
    const from = +fromSlot;
    let at = zone === 'before' ? to : to + 1;
    if (from < at) at -= 1;
    moveSlot(from, at);
  });
}

// Keyboard on the grid: arrows select, Alt+arrows move the selected slot, Enter selects,
// F2 renames.
function wireSlotKeys() {
  $('slots').addEventListener('keydown', (ev) => {
    const s = ev.target.closest('.slot');
    if (!s) return;
    const i = +s.dataset.slot;
    const step = { ArrowLeft: -1, ArrowRight: 1 }[ev.key];
    if (ev.key === 'Enter' || ev.key === ' ') { ev.preventDefault(); select(i); }
    else if (ev.key === 'F2') { ev.preventDefault(); select(i); renameSlot(); }
    else if (step && ev.altKey) {
      ev.preventDefault();
      select(i);
      moveSlot(i, i + step);
      focusSlot(S.selected);
    } else if (step) {
      ev.preventDefault();
      const j = Math.max(0, Math.min(S.slots.length - 1, i + step));
      select(j);
      focusSlot(j);
    }
  });
}
const focusSlot = (i) => { const e = document.querySelector(`.slot[data-slot="${i}"]`); if (e) e.focus(); };

// ---------------------------------------------------------------------------------------
// The library panel: the library file's materials and the built-in examples, each dragged
// into a slot (or put into the selected slot with its button).

// A material as a file gives it (only some parameters, a colour as one number) as the page
// edits it: every parameter of its model, colours as [r, g, b]. Null for a model the
// server does not offer.
function editable(m) {
  const model = S.byKey[m.model];
  if (!model) return null;
  const params = defaultsOf(model);
  for (const q of model.params) {
    let v = m.params[q.name];
    if (v === undefined) continue;
    if (q.kind === 'color' && typeof v === 'number') v = [v, v, v];
    params[q.name] = v;
  }
  return { name: m.name, model: m.model, params };
}

function libraryEntry(m) {
  const put = el('button', { class: 'put', text: '→ slot', title: 'put into the selected slot', 'aria-label': `put ${m.name} into the selected slot` });
  put.addEventListener('click', () => copyInto(S.selected, structuredClone(m)));
  const item = el('div', { class: 'lib-item', draggable: 'true', title: `${m.name}: ${m.model} (drag onto a slot)` },
    el('span', { class: 'lib-name', text: m.name }), el('span', { class: 'lib-model', text: m.model }), put);
  item.addEventListener('dragstart', (ev) => {
    ev.dataTransfer.setData(MATERIAL_TYPE, JSON.stringify(m));
    ev.dataTransfer.effectAllowed = 'copy';
  });
  return item;
}

// The library file's materials and the starting materials listed open; each example
// scene's materials in a group of its own, closed until opened.
function buildLibraryPanel() {
  const box = $('library-list');
  box.textContent = '';
  const group = (title, mats, open) => {
    const d = el('details', { class: 'lib-group' }, el('summary', { text: `${title} (${mats.length})` }));
    d.open = open;
    if (mats.length === 0) d.append(el('div', { class: 'hint', text: 'none' }));
    for (const m of mats) d.append(libraryEntry(m));
    box.append(d);
  };
  group(S.library ? 'library file' : 'library file: none given', S.libraryMaterials, true);
  group('starting materials', starterSlots().map(snap), true);
  for (const sc of S.examples || []) group(`example: ${sc.scene}`, sc.materials, false);
}

async function loadExamples() {
  const r = await api('/api/examples');
  if (!r.ok) return;
  S.examples = (await r.json()).scenes.map((sc) => ({ scene: sc.scene, materials: sc.materials.map(editable).filter(Boolean) }));
  buildLibraryPanel();
}

function wireSlots() {
  $('slot-add').addEventListener('click', addSlot);
  $('slot-dup').addEventListener('click', duplicateSlot);
  $('slot-del').addEventListener('click', deleteSlot);
  $('slot-reset').addEventListener('click', resetSlot);
  $('slot-rename').addEventListener('click', renameSlot);
  $('undo').addEventListener('click', undo);
  $('redo').addEventListener('click', redo);
  $('grid-size').addEventListener('change', () => {
    const n = +$('grid-size').value;
    if (n < S.slots.length) {
      status(`${S.slots.length} slots do not fit a grid of ${n}: delete some first`, true);
      $('grid-size').value = String(S.gridSize);
      return;
    }
    S.gridSize = n;
    buildSlots();
  });
  document.addEventListener('keydown', (ev) => {
    if (!(ev.ctrlKey || ev.metaKey)) return;
    const k = ev.key.toLowerCase();
    if (k === 'z' && !ev.shiftKey) { ev.preventDefault(); undo(); }
    else if ((k === 'z' && ev.shiftKey) || k === 'y') { ev.preventDefault(); redo(); }
  });
  wireSlotDrag();
  wireSlotKeys();
}
