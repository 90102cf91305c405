// End-to-end tests of the material editor in headless Chromium (Debian's package), driven by
// playwright-core. Run by ./run.sh, which builds the editor and installs what is missing.
//
// Environment:
//   LUSTRE_EDITOR_BIN   the editor binary (default: target/debug/examples/serve)
//   LUSTRE_SCREENSHOTS  a folder: also write editor.png, editor-compare.png, editor-albedo.png,
//                       editor-spectrum.png, editor-texture.png,
//                       editor-slice.png, editor-lobe3d.png and editor-wipe.png there
//   LUSTRE_TIMINGS      a file: write the measured preview timings there as JSON

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, writeFileSync, mkdirSync } from 'node:fs';
import { join } from 'node:path';
import { open, pixels, slotIndex, libraryFile } from './harness.mjs';

test('select a slot, move a slider, the preview changes', async () => {
  const { page, errors } = await open();
  const i = await slotIndex(page, 'red plastic');
  assert.ok(i >= 0);
  await page.click(`.slot[data-slot="${i}"]`);
  assert.match(await page.getAttribute(`.slot[data-slot="${i}"]`, 'class'), /selected/);
  assert.equal(await page.inputValue('#model'), 'phong');
  await page.waitForTimeout(500);
  const before = await pixels(page, '#preview');
  const n0 = await page.evaluate(() => window.lustreTimings.length);
  // Drag the "ks" slider with the mouse, left to right.
  const slider = page.locator('.param[data-param="ks"] input[type=range]');
  const box = await slider.boundingBox();
  await page.mouse.move(box.x + box.width * 0.3, box.y + box.height / 2);
  await page.mouse.down();
  for (let k = 1; k <= 10; k++) {
    await page.mouse.move(box.x + box.width * (0.3 + 0.07 * k), box.y + box.height / 2);
    await page.waitForTimeout(15);
  }
  await page.mouse.up();
  await page.waitForFunction((n) => window.lustreTimings.length > n, n0, { timeout: 10000 });
  const after = await pixels(page, '#preview');
  assert.notEqual(after.h, before.h, 'the preview image changed');
  assert.ok(after.sum > before.sum, 'more specular reflection makes the sphere brighter');
  const ks = await page.evaluate((j) => window.lustreState.slots[j].params.ks, i);
  assert.ok(ks > 0.5, `ks followed the slider (${ks})`);
  assert.deepEqual(errors, []);
  await page.close();
});

test('dragging on the preview moves the light', async () => {
  const { page } = await open();
  // The default light is the studio, which a drag turns; the key light needs 'lights'.
  await page.selectOption('#environment', 'lights');
  await page.waitForTimeout(400);
  const before = await pixels(page, '#preview');
  const light0 = await page.evaluate(() => window.lustreState.light.slice());
  const box = await page.locator('#preview').boundingBox();
  await page.mouse.move(box.x + box.width * 0.3, box.y + box.height * 0.3);
  await page.mouse.down();
  for (let k = 1; k <= 8; k++) {
    await page.mouse.move(box.x + box.width * (0.3 + 0.05 * k), box.y + box.height * 0.3);
    await page.waitForTimeout(15);
  }
  await page.mouse.up();
  await page.waitForTimeout(600);
  const light1 = await page.evaluate(() => window.lustreState.light.slice());
  assert.ok(light1[0] > light0[0] + 0.3, `the light moved right: ${light0} -> ${light1}`);
  const after = await pixels(page, '#preview');
  assert.notEqual(after.h, before.h);
  await page.close();
});

test('dragging on the preview turns the studio', async () => {
  const { page } = await open();
  await page.waitForTimeout(400);
  const before = await pixels(page, '#preview');
  const box = await page.locator('#preview').boundingBox();
  await page.mouse.move(box.x + box.width * 0.3, box.y + box.height * 0.5);
  await page.mouse.down();
  for (let k = 1; k <= 8; k++) {
    await page.mouse.move(box.x + box.width * (0.3 + 0.05 * k), box.y + box.height * 0.5);
    await page.waitForTimeout(15);
  }
  await page.mouse.up();
  await page.waitForTimeout(600);
  const turn = await page.evaluate(() => window.lustreState.envRotation);
  assert.ok(turn > 30, `the studio turned: ${turn} degrees`);
  const after = await pixels(page, '#preview');
  assert.notEqual(after.h, before.h);
  await page.close();
});

test('a named measured metal is picked from a list', { skip: false }, async () => {
  const { page } = await open();
  const i = await slotIndex(page, 'copper');
  await page.click(`.slot[data-slot="${i}"]`);
  if ((await page.inputValue('#model')) !== 'conductor') return; // model not registered
  const pick = page.locator('.param[data-param="material"] select');
  const options = await pick.locator('option').allTextContents();
  assert.ok(options.includes('Au') && options.includes('Cu'), options.join(','));
  await page.waitForTimeout(400);
  const before = await pixels(page, '#preview');
  await pick.selectOption('Au');
  await page.waitForFunction((h) => {
    const c = document.getElementById('preview');
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let x = 0;
    for (let j = 0; j < d.length; j++) x = (x * 31 + d[j]) >>> 0;
    return x !== h;
  }, before.h, { timeout: 10000 });
  assert.equal(await page.evaluate((j) => window.lustreState.slots[j].params.material, i), 'Au');
  await page.close();
});

test('an out-of-range typed value is refused at the field with the range', async () => {
  const { page } = await open();
  const i = await slotIndex(page, 'red plastic');
  await page.click(`.slot[data-slot="${i}"]`);
  const ksBefore = await page.evaluate((j) => window.lustreState.slots[j].params.ks, i);
  const field = page.locator('.param[data-param="ks"] input[type=number]');
  await field.fill('1.7');
  await field.press('Enter');
  assert.match(await field.getAttribute('class'), /invalid/);
  const err = page.locator('.param[data-param="ks"] .err');
  assert.ok(await err.isVisible());
  assert.match(await err.textContent(), /\[0, 1\]/);
  const ksAfter = await page.evaluate((j) => window.lustreState.slots[j].params.ks, i);
  assert.equal(ksAfter, ksBefore, 'the material kept its last good value');
  // A good value is taken and clears the error.
  await field.fill('0.25');
  await field.press('Enter');
  assert.doesNotMatch((await field.getAttribute('class')) || '', /invalid/);
  assert.equal(await page.evaluate((j) => window.lustreState.slots[j].params.ks, i), 0.25);
  await page.close();
});

test('save the library, reload, find the material as saved', async () => {
  const { page } = await open();
  await page.click('.slot[data-slot="2"]');
  await page.fill('#mat-name', 'e2e lacquer');
  await page.selectOption('#model', 'phong');
  const n = page.locator('.param[data-param="n"] input[type=number]');
  await n.fill('123');
  await n.press('Enter');
  const kd = page.locator('.param[data-param="kd"] input[type=number]');
  await kd.fill('0.42');
  await kd.press('Enter');
  await page.click('#save-lib');
  await page.waitForFunction(() => /Saved \d+ materials/.test(document.getElementById('status').textContent));
  const text = readFileSync(libraryFile, 'utf8');
  assert.match(text, /\[\[material\]\]\nname = "e2e lacquer"\nmodel = "phong"\n/);
  assert.match(text, /\nn = 123(\.0)?\n/);
  await page.reload();
  await page.waitForSelector('body[data-ready="1"]');
  const i = await slotIndex(page, 'e2e lacquer');
  assert.equal(i, 2, 'the saved material is back in its slot');
  await page.click(`.slot[data-slot="${i}"]`);
  assert.equal(await page.inputValue('#model'), 'phong');
  assert.equal(Number(await page.inputValue('.param[data-param="n"] input[type=number]')), 123);
  assert.equal(Number(await page.inputValue('.param[data-param="kd"] input[type=number]')), 0.42);
  await page.close();
});

test('apply a material to a scene and get an image', async () => {
  const { page } = await open();
  await page.click('.slot[data-slot="1"]');
  await page.selectOption('#apply-scene', 'default');
  await page.selectOption('#apply-object', 'teapot');
  await page.click('#apply');
  await page.waitForFunction(() => {
    const img = document.getElementById('apply-img');
    return !img.hidden && img.complete && img.naturalWidth > 0;
  }, null, { timeout: 60000 });
  const size = await page.evaluate(() => {
    const img = document.getElementById('apply-img');
    return [img.naturalWidth, img.naturalHeight];
  });
  assert.ok(size[0] >= 100 && size[1] >= 100, `image ${size}`);
  assert.match(await page.textContent('#apply-status'), /on teapot/);
  await page.close();
});

test('a mesh of a scene becomes the sample shape', async () => {
  const { page, errors } = await open();
  await page.waitForTimeout(400);
  const before = await pixels(page, '#preview');
  // The meshes offered are the objects of the scene chosen under "Apply to scene".
  await page.selectOption('#apply-scene', 'cornell_box');
  await page.waitForFunction(() => document.getElementById('shape-mesh').dataset.scene === 'cornell_box', null, { timeout: 30000 });
  const offered = await page.locator('#shape-mesh option').allTextContents();
  assert.ok(offered.includes('cornell_box/tall_block'), offered.join(','));
  const n0 = await page.evaluate(() => window.lustreTimings.length);
  await page.selectOption('#shape-mesh', { label: 'cornell_box/tall_block' });
  assert.deepEqual(await page.evaluate(() => window.lustreState.shape), { scene: 'cornell_box', object: 'cornell_box/tall_block' });
  assert.equal(await page.locator('#shape button.on').count(), 0, 'no built-in shape is marked');
  await page.waitForFunction((n) => window.lustreTimings.length > n, n0, { timeout: 10000 });
  const after = await pixels(page, '#preview');
  assert.notEqual(after.h, before.h, 'the preview shows the block, not the sphere');
  assert.doesNotMatch(await page.textContent('#status'), /shape|unknown/i);
  // Back to a built-in shape.
  await page.click('#shape button[data-v="sphere"]');
  assert.equal(await page.evaluate(() => window.lustreState.shape), 'sphere');
  assert.equal(await page.inputValue('#shape-mesh'), '');
  assert.deepEqual(errors, []);
  await page.close();
});

test('switching model keeps the parameters that carry over', async () => {
  const { page } = await open();
  const i = await slotIndex(page, 'clay');
  await page.click(`.slot[data-slot="${i}"]`);
  const color = await page.evaluate((j) => window.lustreState.slots[j].params.color, i);
  await page.selectOption('#model', 'phong');
  const after = await page.evaluate((j) => window.lustreState.slots[j].params, i);
  assert.deepEqual(after.color, color, 'colour carried over');
  assert.ok('ks' in after && 'n' in after, 'the new model\'s own parameters appear');
  await page.close();
});

// Slider change -> first image and -> refined image, measured in the page with
// performance.now(), on a Cook-Torrance sphere at the default preview sizes, with the
// eight starting slots and with 24 (the largest grid).
const timingResults = {};
async function previewTimings(slots) {
  const { page } = await open();
  if (slots > 8) {
    await page.selectOption('#grid-size', '24');
    await page.click(`.slot[data-slot="${(await page.evaluate(() => window.lustreState.slots.length)) - 1}"]`);
    while ((await page.evaluate(() => window.lustreState.slots.length)) < slots) await page.click('#slot-dup');
    await page.waitForFunction(() => document.querySelectorAll('.slot .thumb.loading').length === 0, null, { timeout: 60000 });
  }
  assert.equal(await page.evaluate(() => window.lustreState.slots.length), slots);
  const i = await slotIndex(page, 'gold');
  await page.click(`.slot[data-slot="${i}"]`);
  assert.equal(await page.inputValue('#model'), 'cook_torrance');
  await page.waitForTimeout(400);
  const n0 = await page.evaluate(() => window.lustreTimings.length);
  const runs = 15;
  for (let k = 0; k < runs; k++) {
    // One slider step (what a keyboard arrow or a click on the track does), then a pause.
    await page.evaluate((v) => {
      const s = document.querySelector('.param[data-param="alpha"] input[type=range]');
      s.value = String(v);
      s.dispatchEvent(new Event('input', { bubbles: true }));
    }, 150 + k * 40);
    await page.waitForFunction((n) => window.lustreTimings.length > n, n0 + k, { timeout: 10000 });
    await page.waitForTimeout(120);
  }
  const t = await page.evaluate((n) => window.lustreTimings.slice(n), n0);
  const med = (xs) => { const s = [...xs].sort((a, b) => a - b); return s[Math.floor(s.length / 2)]; };
  const result = {
    model: 'cook_torrance', shape: 'sphere', slots, runs: t.length,
    first_size: 96, refined_size: 320,
    first_ms_median: med(t.map((x) => x.first)), first_ms_max: Math.max(...t.map((x) => x.first)),
    first_server_ms_median: med(t.map((x) => x.firstServer)),
    refined_ms_median: med(t.map((x) => x.refined)), refined_ms_max: Math.max(...t.map((x) => x.refined)),
    refined_server_ms_median: med(t.map((x) => x.refinedServer)),
    refined_request_ms_median: med(t.map((x) => x.refinedRequest)),
    // The first image's parts: render, whole server answer, request to headers, body,
    // decoding; the rest of `first` is waiting for a request still out and drawing.
    first_parts_median: Object.fromEntries(['serverMs', 'serverTotalMs', 'headersMs', 'bodyMs', 'decodeMs', 'bytes']
      .map((k) => [k, med(t.filter((x) => x.firstParts).map((x) => x.firstParts[k]))])),
    note: 'refined counts from the change, including the 140 ms pause the page waits for; refined_request from sending the refine request to drawing it',
  };
  console.log(`preview timings (${slots} slots):`, JSON.stringify(result));
  timingResults[`slots_${slots}`] = result;
  if (process.env.LUSTRE_TIMINGS) writeFileSync(process.env.LUSTRE_TIMINGS, JSON.stringify(timingResults, null, 2) + '\n');
  // A loose bound (the build machine is shared); the figures are in docs/bench-log.md.
  assert.ok(result.first_ms_median < 250, `first image in ${result.first_ms_median} ms`);
  await page.close();
}

test('preview timings (Cook-Torrance sphere, 8 slots)', () => previewTimings(8));
test('preview timings (Cook-Torrance sphere, 24 slots)', () => previewTimings(24));

test('screenshots', { skip: !process.env.LUSTRE_SCREENSHOTS }, async () => {
  const dir = process.env.LUSTRE_SCREENSHOTS;
  mkdirSync(dir, { recursive: true });
  const { page } = await open();
  const renamed = await slotIndex(page, 'e2e lacquer');
  if (renamed >= 0) {
    await page.click(`.slot[data-slot="${renamed}"]`);
    await page.fill('#mat-name', 'blue lacquer');
  }
  const gold = await slotIndex(page, 'gold');
  await page.click(`.slot[data-slot="${gold}"]`);
  await page.click('#background button[data-v="checker"]');
  await page.check('#backlight');
  await page.waitForTimeout(400);
  // Compare four slots side by side.
  for (const name of ['red plastic', 'brushed steel', 'jade']) {
    const j = await slotIndex(page, name);
    const on = await page.evaluate((k) => window.lustreState.compare.has(k), j);
    if (!on) await page.click(`.slot[data-slot="${j}"] .cmp`);
  }
  await page.selectOption('#apply-scene', 'default');
  await page.selectOption('#apply-object', 'teapot');
  await page.click('#apply');
  await page.waitForFunction(() => document.getElementById('apply-img').naturalWidth > 0, null, { timeout: 60000 });
  await page.waitForTimeout(800);
  await page.screenshot({ path: join(dir, 'editor.png'), fullPage: true });
  // The compare strip on a scene mesh: Phong's goblet from the goblet scene.
  await page.selectOption('#apply-scene', 'goblet');
  await page.waitForFunction(() => document.getElementById('shape-mesh').dataset.scene === 'goblet', null, { timeout: 30000 });
  await page.selectOption('#shape-mesh', { label: 'goblet' });
  await page.waitForTimeout(1500);
  await page.locator('.compare-panel').screenshot({ path: join(dir, 'editor-compare.png') });
  // The lab's views of the gold slot, and a wipe between gold and steel, on the sphere.
  await page.click('#shape button[data-v="sphere"]');
  await page.click(`.slot[data-slot="${gold}"]`);
  for (const view of ['albedo', 'slice', 'lobe3d']) {
    await page.click(`#tab-${view}`);
    await page.waitForFunction((v) => window.lustreLab[v] !== null, view, { timeout: 30000 });
    await page.waitForTimeout(300);
    await page.locator('.lobe-wrap').screenshot({ path: join(dir, `editor-${view}.png`) });
  }
  await page.click('#compare-mode button[data-v="wipe"]');
  await page.selectOption('#wipe-b', String(await slotIndex(page, 'brushed steel')));
  await page.waitForTimeout(1500);
  await page.locator('.compare-panel').screenshot({ path: join(dir, 'editor-wipe.png') });
  // A checker on clay's colour; then, in spectral mode, gold's colours with their spectra.
  await page.click('#compare-mode button[data-v="strip"]');
  await page.click(`.slot[data-slot="${await slotIndex(page, 'clay')}"]`);
  const n = await page.evaluate(() => window.lustreTimings.length);
  await page.selectOption('.param[data-param="color"] select.tex-kind', 'checker');
  await page.waitForFunction((k) => window.lustreTimings.length > k, n, { timeout: 60000 });
  await page.locator('.preview-panel').screenshot({ path: join(dir, 'editor-texture.png') });
  await page.click(`.slot[data-slot="${gold}"]`);
  await page.selectOption('#color-mode', 'spectral');
  await page.waitForFunction(() => document.querySelector('.param[data-param="f0"] canvas.spd').dataset.peak !== undefined, null, { timeout: 30000 });
  const box = await page.locator('#params').boundingBox();
  await page.screenshot({ path: join(dir, 'editor-spectrum.png'), clip: { x: box.x, y: box.y, width: box.width, height: 250 } });
  await page.close();
});
