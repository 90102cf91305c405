// Browser tests of the editor as a place to work: managing slots, drag and drop, undo and
// redo, parameters that apply only for some choices, the lab's views, the loading state,
// the unsaved-changes warning, keyboard use. Run by ./run.sh with editor.test.mjs.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { ctx, open, pixels, slotIndex } from './harness.mjs';

const state = (page) => page.evaluate(() => ({
  names: window.lustreState.slots.map((s) => s.name),
  selected: window.lustreState.selected,
}));
const slotParams = (page, i) => page.evaluate((j) => structuredClone(window.lustreState.slots[j]), i);

test('the loading placeholder shows before the first image, never a black slot', async () => {
  const page = await ctx.browser.newPage();
  // Hold every preview until the placeholders have been looked at.
  let release;
  const held = new Promise((ok) => { release = ok; });
  await page.route('**/api/preview', async (route) => { await held; await route.continue(); });
  await page.goto(ctx.url);
  await page.waitForFunction(() => document.querySelectorAll('.slot').length === 8, null, { timeout: 30000 });
  assert.equal(await page.locator('.slot .thumb.loading').count(), 8, 'every slot shows its placeholder');
  assert.equal(await page.locator('.preview-wrap .thumb.loading').count(), 1, 'so does the preview');
  assert.ok(await page.locator('.slot[data-slot="0"] .ph').isVisible(), 'with a "rendering" label');
  // The placeholder is a moving grey gradient behind the still empty canvas, not black.
  const look = await page.evaluate(() => {
    const c = document.querySelector('.slot[data-slot="0"] canvas');
    const st = getComputedStyle(c);
    return { image: st.backgroundImage, animation: st.animationName };
  });
  assert.match(look.image, /linear-gradient\(.*rgb\(42, 45, 50\)/);
  assert.equal(look.animation, 'shimmer');
  assert.equal(await page.locator('#thumb-progress').isVisible(), true, 'a progress bar while the slots render');
  release();
  await page.waitForSelector('body[data-ready="1"]', { timeout: 30000 });
  await page.waitForFunction(() => document.querySelectorAll('.thumb.loading').length <= 1, null, { timeout: 30000 });
  assert.equal(await page.locator('.slot .thumb.loading').count(), 0, 'the images replaced the placeholders');
  assert.equal(await page.locator('#thumb-progress').isVisible(), false);
  await page.close();
});

test('add, duplicate, rename, reset and delete a slot', async () => {
  const { page, errors } = await open();
  const s0 = await state(page);
  assert.equal(s0.names.length, 8);
  await page.click('.slot[data-slot="1"]');
  await page.click('#slot-add');
  let s = await state(page);
  assert.equal(s.names.length, 9);
  assert.equal(s.selected, 2, 'the new slot comes after the selected one and is selected');
  assert.equal(s.names[2], 'new material');
  await page.click('#slot-dup');
  s = await state(page);
  assert.equal(s.names.length, 10);
  assert.equal(s.names[3], 'new material copy');
  assert.deepEqual((await slotParams(page, 3)).params, (await slotParams(page, 2)).params);
  // Rename through the toolbar (it focuses the name field).
  await page.click('#slot-rename');
  await page.keyboard.type('lacquer');
  assert.equal((await state(page)).names[3], 'lacquer');
  assert.match(await page.textContent('.slot[data-slot="3"] .name'), /4\. lacquer/);
  // Reset: a changed parameter goes back to the model's default.
  const gold = await slotIndex(page, 'gold');
  await page.click(`.slot[data-slot="${gold}"]`);
  const before = await slotParams(page, gold);
  assert.notEqual(before.params.alpha, 0.3);
  await page.click('#slot-reset');
  const after = await slotParams(page, gold);
  assert.equal(after.params.alpha, 0.3, "cook_torrance's default alpha");
  assert.equal(after.name, 'gold');
  assert.equal(after.model, 'cook_torrance');
  // Delete the selected slot; the next one is selected.
  await page.click('.slot[data-slot="3"]');
  await page.click('#slot-del');
  s = await state(page);
  assert.equal(s.names.length, 9);
  assert.ok(!s.names.includes('lacquer'));
  assert.equal(s.selected, 3);
  assert.equal(await page.locator('.slot').count(), 9);
  assert.deepEqual(errors, []);
  await page.close();
});

test('the grid size offers 6, 15 and 24 cells', async () => {
  const { page } = await open();
  assert.deepEqual(await page.locator('#grid-size option').allTextContents(), ['6', '15', '24']);
  await page.selectOption('#grid-size', '24');
  assert.equal(await page.locator('.slot').count() + await page.locator('.slot-empty').count(), 24);
  // Eight slots do not fit six cells: refused, the grid stays.
  await page.selectOption('#grid-size', '6');
  assert.equal(await page.inputValue('#grid-size'), '24');
  assert.match(await page.textContent('#status'), /do not fit/);
  // An empty cell adds a slot.
  await page.click('.slot-empty >> nth=0');
  assert.equal(await page.locator('.slot').count(), 9);
  await page.close();
});

test('drag a slot onto another to copy it, onto its edge to move it', async () => {
  const { page } = await open();
  const names = (await state(page)).names;
  const from = names.indexOf('jade'), to = names.indexOf('clay');
  const box = await page.locator(`.slot[data-slot="${to}"]`).boundingBox();
  // Onto the middle: copy.
  await page.dragAndDrop(`.slot[data-slot="${from}"]`, `.slot[data-slot="${to}"]`, { targetPosition: { x: box.width / 2, y: box.height / 2 } });
  const copied = await slotParams(page, to);
  const jade = await slotParams(page, from);
  assert.equal(copied.model, 'plastic');
  assert.deepEqual(copied.params, jade.params);
  assert.equal((await state(page)).names.length, 8, 'a copy adds no slot');
  // Undo gives the target its own material back.
  await page.keyboard.press('Control+z');
  assert.equal((await slotParams(page, to)).name, 'clay');
  // Onto the left edge of the first slot: move there.
  const first = await page.locator('.slot[data-slot="0"]').boundingBox();
  await page.dragAndDrop(`.slot[data-slot="${from}"]`, '.slot[data-slot="0"]', { targetPosition: { x: 4, y: first.height / 2 } });
  const moved = (await state(page)).names;
  assert.equal(moved[0], 'jade');
  assert.deepEqual([...moved].sort(), [...names].sort(), 'the same slots, reordered');
  assert.equal(moved.length, 8);
  await page.close();
});

test('a library entry dragged onto a slot becomes its material', async () => {
  const { page } = await open();
  const items = page.locator('.lib-item');
  assert.ok(await items.count() >= 8, 'the built-in examples are listed');
  const entry = page.locator('.lib-item', { hasText: 'copper' }).first();
  await entry.dragTo(page.locator('.slot[data-slot="0"]'));
  const m = await slotParams(page, 0);
  assert.equal(m.model, 'conductor');
  assert.match(m.name, /^copper/);
  // The example scenes' materials, a group each: open one, put an entry into slot 1 by its
  // button (the keyboard's way).
  const group = page.locator('details.lib-group', { hasText: 'example: brushed_steel_teapot' });
  await group.locator('summary').click();
  await page.click('.slot[data-slot="1"]');
  await group.locator('.lib-item', { hasText: 'brushed_steel' }).locator('button.put').click();
  const w = await slotParams(page, 1);
  assert.equal(w.model, 'ward');
  assert.match(w.name, /^brushed_steel/);
  assert.equal(await page.inputValue('#model'), 'ward');
  await page.close();
});

test('undo and redo per slot survive a model switch', async () => {
  const { page } = await open();
  const i = await slotIndex(page, 'clay');
  await page.click(`.slot[data-slot="${i}"]`);
  const original = await slotParams(page, i);
  await page.selectOption('#model', 'phong');
  const ks = page.locator('.param[data-param="ks"] input[type=number]');
  await ks.fill('0.8');
  await ks.press('Enter');
  assert.equal((await slotParams(page, i)).params.ks, 0.8);
  // Another slot's edits have their own history.
  const j = await slotIndex(page, 'chalk');
  await page.click(`.slot[data-slot="${j}"]`);
  await page.locator('.param[data-param="n"] input[type=number]').fill('9');
  await page.click(`.slot[data-slot="${i}"]`);
  // Ctrl+Z: ks back; the button: the model switch undone, clay's Lambert parameters back.
  await page.keyboard.press('Control+z');
  let m = await slotParams(page, i);
  assert.equal(m.model, 'phong');
  assert.notEqual(m.params.ks, 0.8);
  await page.click('#undo');
  m = await slotParams(page, i);
  assert.equal(m.model, 'lambert');
  assert.deepEqual(m.params, original.params);
  assert.equal(await page.inputValue('#model'), 'lambert');
  assert.ok(await page.isDisabled('#undo'), 'nothing more to undo');
  // Redo twice (Ctrl+Shift+Z, Ctrl+Y): back to phong with ks 0.8.
  await page.keyboard.press('Control+Shift+z');
  assert.equal((await slotParams(page, i)).model, 'phong');
  await page.keyboard.press('Control+y');
  m = await slotParams(page, i);
  assert.equal(m.params.ks, 0.8);
  assert.equal(Number(await ks.inputValue()), 0.8);
  // Chalk kept its edit.
  assert.equal((await slotParams(page, j)).params.n, 9);
  await page.close();
});

test('a parameter that does not apply is disabled with the reason, and re-enabled by its choice', async () => {
  const { page } = await open();
  const i = await slotIndex(page, 'gold');
  await page.click(`.slot[data-slot="${i}"]`);
  assert.equal(await page.inputValue('.param[data-param="fresnel"] select'), 'cook');
  const eta = page.locator('.param[data-param="eta"]');
  assert.match(await eta.getAttribute('class'), /inactive/);
  assert.ok(await eta.locator('input').first().isDisabled());
  assert.equal(await eta.locator('.why').textContent(), 'applies when fresnel = conductor');
  assert.ok(await page.locator('.param[data-param="ior"] input').first().isDisabled());
  assert.ok(!(await page.locator('.param[data-param="f0"] input').first().isDisabled()));
  await page.selectOption('.param[data-param="fresnel"] select', 'conductor');
  assert.doesNotMatch(await eta.getAttribute('class'), /inactive/);
  assert.ok(!(await eta.locator('input').first().isDisabled()));
  assert.ok(await page.locator('.param[data-param="k"] input').first().isEnabled());
  assert.ok(await page.locator('.param[data-param="f0"] input').first().isDisabled());
  assert.match(await page.locator('.param[data-param="f0"] .why').textContent(), /fresnel = schlick or cook or cook_shift/);
  await page.close();
});

test('numeric fields step with the arrow keys and take typed values', async () => {
  const { page } = await open();
  const i = await slotIndex(page, 'red plastic');
  await page.click(`.slot[data-slot="${i}"]`);
  const ks = page.locator('.param[data-param="ks"] input[type=number]');
  await ks.fill('0.5');
  await ks.press('Enter');
  await ks.press('ArrowUp');
  assert.equal((await slotParams(page, i)).params.ks, 0.51);
  await ks.press('Shift+ArrowDown');
  assert.equal((await slotParams(page, i)).params.ks, 0.41);
  assert.match(await ks.getAttribute('title'), /\[0, 1\]/);
  assert.ok(await page.locator('.param[data-param="ks"] input[type=range]').getAttribute('aria-label'));
  await page.close();
});

test('the albedo and slice views update after a slider move', async () => {
  const { page } = await open();
  const i = await slotIndex(page, 'gold');
  await page.click(`.slot[data-slot="${i}"]`);
  await page.click('#tab-albedo');
  await page.waitForFunction(() => window.lustreLab.albedo !== null, null, { timeout: 30000 });
  assert.ok(await page.locator('#albedo-view').isVisible());
  const a0 = await page.evaluate(() => window.lustreLab.albedo);
  const p0 = await pixels(page, '#albedo-view');
  const slider = page.locator('.param[data-param="ks"] input[type=range]');
  await slider.focus();
  for (let k = 0; k < 300; k += 50) await slider.press('PageDown');
  await page.waitForFunction((v0) => window.lustreLab.albedo && window.lustreLab.albedo.value[0] < v0 * 0.9, a0.value[0], { timeout: 30000 });
  assert.notEqual((await pixels(page, '#albedo-view')).h, p0.h, 'the albedo plot was redrawn');
  await page.click('#tab-slice');
  await page.waitForFunction(() => window.lustreLab.slice !== null, null, { timeout: 30000 });
  const s0 = await page.evaluate(() => window.lustreLab.slice.max);
  const q0 = await pixels(page, '#slice-view');
  const alpha = page.locator('.param[data-param="alpha"] input[type=number]');
  await alpha.fill('0.6');
  await alpha.press('Enter');
  await page.waitForFunction((m) => window.lustreLab.slice.max < m * 0.5, s0, { timeout: 30000 });
  assert.notEqual((await pixels(page, '#slice-view')).h, q0.h, 'the slice was redrawn');
  // Exports: a PNG and an SVG of the view shown.
  const [png] = await Promise.all([page.waitForEvent('download'), page.click('#export-png')]);
  assert.match(png.suggestedFilename(), /gold-slice\.png$/);
  const [svg] = await Promise.all([page.waitForEvent('download'), page.click('#export-svg')]);
  assert.match(svg.suggestedFilename(), /gold-slice\.svg$/);
  await page.close();
});

test('the polar lobe has labelled radial ticks', async () => {
  const { page } = await open();
  const i = await slotIndex(page, 'red plastic');
  await page.click(`.slot[data-slot="${i}"]`);
  await page.waitForFunction(() => window.lustreLab.lobe && window.lustreLab.lobe.slot === window.lustreState.selected, null, { timeout: 10000 });
  const { ticks, peak } = await page.evaluate(() => ({ ticks: window.lustreLab.lobeTicks, peak: Math.max(...window.lustreLab.lobe.f_r.flat()) }));
  // Linear: rounded values, increasing, the outer ring at or just above the peak.
  const v = ticks.map(Number);
  assert.ok(v.length >= 2 && v.length <= 10, ticks.join(','));
  assert.ok(v.every((x, k) => k === 0 || x > v[k - 1]), ticks.join(','));
  assert.ok(v[v.length - 1] >= peak * 0.999 && v[v.length - 2] < peak, `${ticks} around the peak ${peak}`);
  // Log: one ring per decade, the outer one at the peak's decade or above.
  await page.check('#lobe-log');
  await page.waitForFunction(() => /^1e/.test(window.lustreLab.lobeTicks[0]), null, { timeout: 10000 });
  const logTicks = await page.evaluate(() => window.lustreLab.lobeTicks);
  assert.equal(logTicks.length, 4);
  await page.close();
});

test('the 3D lobe follows theta_i and turns by dragging', async () => {
  const { page } = await open();
  const i = await slotIndex(page, 'gold');
  await page.click(`.slot[data-slot="${i}"]`);
  await page.click('#tab-lobe3d');
  await page.waitForFunction(() => window.lustreLab.lobe3d !== null, null, { timeout: 30000 });
  const p0 = await pixels(page, '#lobe3d-view');
  const box = await page.locator('#lobe3d-view').boundingBox();
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width / 2 + 60, box.y + box.height / 2, { steps: 5 });
  await page.mouse.up();
  assert.notEqual((await pixels(page, '#lobe3d-view')).h, p0.h, 'the view turned');
  await page.locator('#theta-i').fill('10');
  await page.waitForFunction(() => window.lustreLab.lobe3d.theta_i_deg === 10, null, { timeout: 10000 });
  await page.close();
});

test('a wipe compares two slots on one image', async () => {
  const { page } = await open();
  await page.click('#compare-mode button[data-v="wipe"]');
  assert.ok(await page.locator('#wipe-canvas').isVisible());
  await page.waitForFunction(() => !document.querySelector('#wipe .thumb').classList.contains('loading'), null, { timeout: 30000 });
  const a = await page.inputValue('#wipe-a'), b = await page.inputValue('#wipe-b');
  assert.notEqual(a, b);
  const p0 = await pixels(page, '#wipe-canvas');
  await page.locator('#wipe-pos').fill('10');
  assert.notEqual((await pixels(page, '#wipe-canvas')).h, p0.h, 'moving the split changes the image');
  await page.close();
});

test('leaving with unsaved changes asks first; after saving it does not', async () => {
  const { page } = await open();
  assert.equal(await page.textContent('#lib-state'), 'saved');
  await page.click('.slot[data-slot="0"]');
  await page.locator('.param[data-param="ks"] input[type=number]').fill('0.9');
  assert.match(await page.getAttribute('.slot[data-slot="0"]', 'class'), /modified/);
  assert.match(await page.textContent('#lib-state'), /modified/);
  let asked = null;
  page.once('dialog', async (d) => { asked = d.type(); await d.dismiss(); });
  await page.close({ runBeforeUnload: true });
  await page.waitForTimeout(500);
  assert.equal(asked, 'beforeunload');
  assert.ok(!page.isClosed(), 'dismissing the warning keeps the page');
  // Saved: no more warning, and no slot marked.
  await page.click('#save-lib');
  await page.waitForFunction(() => /Saved/.test(document.getElementById('status').textContent));
  assert.equal(await page.locator('.slot.modified').count(), 0);
  assert.equal(await page.textContent('#lib-state'), 'saved');
  let askedAgain = false;
  page.once('dialog', async (d) => { askedAgain = true; await d.accept(); });
  await page.close({ runBeforeUnload: true });
  await new Promise((ok) => setTimeout(ok, 300));
  assert.equal(askedAgain, false);
  assert.ok(page.isClosed());
});

test('a dropped connection shows a banner with a retry', async () => {
  const { page } = await open();
  // The server is unreachable while `down`; every preview request is counted.
  let down = true;
  let requests = 0;
  await page.route('**/api/preview', (route) => {
    requests++;
    return down ? route.abort('connectionrefused') : route.continue();
  });
  await page.click('.slot[data-slot="2"]');
  await page.waitForSelector('#banner:not([hidden])', { timeout: 10000 });
  assert.match(await page.textContent('#banner'), /connection/i);
  // Let the page's own follow-up requests (the refinement) fail too, then retry while the
  // server is still down: the retry asks again, and the banner comes back.
  await page.waitForTimeout(1000);
  const before = requests;
  await page.click('#retry');
  await page.waitForFunction(() => !document.getElementById('banner').hidden, null, { timeout: 10000 });
  assert.ok(requests > before, 'the retry sends the preview again');
  await page.waitForTimeout(1000);
  // Reachable again: the retry's preview arrives and the banner goes.
  down = false;
  const n = await page.evaluate(() => window.lustreTimings.length);
  await page.click('#retry');
  await page.waitForFunction((k) => window.lustreTimings.length > k, n, { timeout: 10000 });
  assert.ok(await page.locator('#banner').isHidden());
  await page.close();
});

test('keyboard: slots, tabs and the preview are reachable and show their focus', async () => {
  const { page, errors, console: consoleErrors } = await open();
  await page.focus('.slot[data-slot="0"]');
  await page.keyboard.press('ArrowRight');
  assert.equal((await state(page)).selected, 1);
  const focused = await page.evaluate(() => document.activeElement.dataset.slot);
  assert.equal(focused, '1');
  const outline = await page.evaluate(() => getComputedStyle(document.activeElement).outlineStyle);
  assert.notEqual(outline, 'none', 'a visible focus ring');
  await page.keyboard.press('Alt+ArrowRight');
  assert.equal((await state(page)).selected, 2, 'Alt+arrow moves the slot');
  // The focused preview: an arrow turns the studio by 15 degrees.
  const turn0 = await page.evaluate(() => window.lustreState.envRotation);
  await page.focus('.preview-wrap');
  await page.keyboard.press('ArrowRight');
  assert.equal(await page.evaluate(() => window.lustreState.envRotation), (turn0 + 15) % 360);
  // Tab reaches every control without a trap: count the distinct stops of one round.
  const stops = new Set();
  for (let k = 0; k < 220; k++) {
    await page.keyboard.press('Tab');
    stops.add(await page.evaluate(() => document.activeElement.id || document.activeElement.getAttribute('aria-label') || document.activeElement.tagName));
  }
  for (const id of ['slot-add', 'slot-reset', 'grid-size', 'tab-lobe', 'export-png', 'theta-i', 'save-lib', 'model']) assert.ok(stops.has(id), `${id} is reachable by Tab`);
  await page.waitForTimeout(500);
  assert.deepEqual(errors, []);
  assert.deepEqual(consoleErrors, [], 'no console errors (favicon, superseded requests)');
  await page.close();
});
