// Browser tests of the parameter inputs beyond a constant — the spectrum of a colour in
// spectral mode, textures (a checker, an image of the library's folder) previewed, saved
// and applied — and of the grid's steps (add, duplicate, delete, move) in the undo history.
// Run by ./run.sh with the other test files.

import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, writeFileSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { crc32, deflateSync } from 'node:zlib';
import { ctx, open, pixels, slotIndex, libraryFile } from './harness.mjs';

// An 8 x 8 PNG of vertical red and white stripes, written beside the library before the
// editor starts, so that the page offers it as a texture image.
function stripesPng() {
  const w = 8, h = 8;
  const raw = Buffer.alloc(h * (1 + w * 3));
  for (let y = 0; y < h; y++) {
    raw[y * (1 + w * 3)] = 0;
    for (let x = 0; x < w; x++) {
      const o = y * (1 + w * 3) + 1 + x * 3;
      const red = x % 2 === 0;
      raw[o] = 230; raw[o + 1] = red ? 20 : 230; raw[o + 2] = red ? 20 : 230;
    }
  }
  const chunk = (type, data) => {
    const len = Buffer.alloc(4); len.writeUInt32BE(data.length);
    const td = Buffer.concat([Buffer.from(type), data]);
    const crc = Buffer.alloc(4); crc.writeUInt32BE(crc32(td));
    return Buffer.concat([len, td, crc]);
  };
  const ihdr = Buffer.alloc(13);
  ihdr.writeUInt32BE(w, 0); ihdr.writeUInt32BE(h, 4);
  ihdr[8] = 8; ihdr[9] = 2; ihdr[10] = 0; ihdr[11] = 0; ihdr[12] = 0;
  return Buffer.concat([Buffer.from([137, 80, 78, 71, 13, 10, 26, 10]), chunk('IHDR', ihdr), chunk('IDAT', deflateSync(raw)), chunk('IEND', Buffer.alloc(0))]);
}
writeFileSync(join(dirname(libraryFile), 'stripes.png'), stripesPng());

const names = (page) => page.evaluate(() => window.lustreState.slots.map((s) => s.name));
const params = (page, i) => page.evaluate((j) => structuredClone(window.lustreState.slots[j].params), i);
// Wait until the preview has drawn an image asked for after this call.
const nextPreview = async (page) => {
  const n = await page.evaluate(() => window.lustreTimings.length);
  await page.waitForFunction((k) => window.lustreTimings.length > k, n, { timeout: 30000 });
};

test('adding, duplicating, deleting and moving slots are undone and redone', async () => {
  const { page, errors } = await open();
  const start = await names(page);
  // Add after the first slot: undo removes it, redo brings it back.
  await page.click('.slot[data-slot="0"]');
  await page.click('#slot-add');
  assert.equal((await names(page)).length, 9);
  await page.keyboard.press('Control+z');
  assert.deepEqual(await names(page), start, 'undo removes the added slot');
  await page.keyboard.press('Control+Shift+z');
  assert.equal((await names(page))[1], 'new material', 'redo adds it again where it was');
  await page.keyboard.press('Control+z');
  // Duplicate, then undo with the button.
  await page.click('#slot-dup');
  assert.equal((await names(page)).length, 9);
  await page.click('#undo');
  assert.deepEqual(await names(page), start);
  // Edit gold, then delete it: the first undo brings gold back where it was, with the
  // edit; the second undoes the edit (the slot's own history came back with it).
  const gold = await slotIndex(page, 'gold');
  await page.click(`.slot[data-slot="${gold}"]`);
  const before = await params(page, gold);
  await page.fill('.param[data-param="alpha"] input[type=number]', '0.6');
  await page.waitForTimeout(600);
  await page.click('#slot-del');
  assert.ok(!(await names(page)).includes('gold'));
  await page.keyboard.press('Control+z');
  assert.equal(await slotIndex(page, 'gold'), gold, 'back at its place');
  assert.equal(await page.evaluate(() => window.lustreState.selected), gold, 'and selected');
  assert.equal((await params(page, gold)).alpha, 0.6, 'with its edit');
  await page.keyboard.press('Control+z');
  assert.deepEqual(await params(page, gold), before, 'then the edit is undone');
  // Move with Alt+→, undo moves it back, redo again.
  await page.focus(`.slot[data-slot="${gold}"]`);
  await page.keyboard.press('Alt+ArrowRight');
  assert.equal(await slotIndex(page, 'gold'), gold + 1);
  await page.keyboard.press('Control+z');
  assert.equal(await slotIndex(page, 'gold'), gold);
  await page.keyboard.press('Control+y');
  assert.equal(await slotIndex(page, 'gold'), gold + 1);
  assert.deepEqual(errors, []);
  await page.close();
});

test('in spectral mode a colour shows the spectrum the renderer uses', async () => {
  const { page, errors, console: consoleErrors } = await open();
  const i = await slotIndex(page, 'red plastic');
  await page.click(`.slot[data-slot="${i}"]`);
  const plot = '.param[data-param="color"] canvas.spd';
  assert.equal(await page.locator(plot).isVisible(), false, 'no spectrum in RGB mode');
  const rgb = await pixels(page, '#preview');
  const sent = [];
  page.on('request', (r) => { if (r.url().endsWith('/api/preview')) sent.push(JSON.parse(r.postData()).color_mode); });
  const spectrum = page.waitForResponse((r) => r.url().endsWith('/api/spectrum'));
  await page.selectOption('#color-mode', 'spectral');
  assert.equal((await spectrum).status(), 200);
  await page.waitForFunction((s) => document.querySelector(s).dataset.peak !== undefined, plot, { timeout: 10000 });
  assert.ok(await page.locator(plot).isVisible());
  const red = await page.evaluate((s) => ({ peak: +document.querySelector(s).dataset.peak, title: document.querySelector(s).title }), plot);
  assert.ok(red.peak >= 600, `a red reflects most at long wavelengths: peak ${red.peak} nm`);
  assert.match(red.title, /360–830 nm/);
  await nextPreview(page);
  assert.ok(sent.includes('spectral'), 'the previews are rendered in spectral mode');
  assert.notDeepEqual(await pixels(page, '#preview'), rgb, 'the spectral render differs from the RGB one');
  // A blue colour peaks at short wavelengths.
  await page.evaluate(() => {
    const p = document.querySelector('.param[data-param="color"] input[type=color]');
    p.value = '#1030e0';
    p.dispatchEvent(new Event('input', { bubbles: true }));
  });
  await page.waitForFunction((s) => +document.querySelector(s).dataset.peak < 500, plot, { timeout: 10000 });
  assert.deepEqual(errors, []);
  assert.deepEqual(consoleErrors, []);
  await page.close();
});

test('a colour and a roughness take textures: previewed, saved and applied to a scene', async () => {
  const { page, errors } = await open();
  const i = await slotIndex(page, 'clay');
  await page.click(`.slot[data-slot="${i}"]`);
  await nextPreview(page).catch(() => {});
  const flat = await pixels(page, '#preview');
  // A checker on the colour: the row edits the checker's inputs instead of the constant.
  await page.selectOption('.param[data-param="color"] select.tex-kind', 'checker');
  await nextPreview(page);
  const p = await params(page, i);
  assert.equal(p.color.texture, 'checker');
  assert.equal(p.color.scale, 8);
  assert.equal(await page.locator('.param[data-param="color"].textured input[type=color]').count(), 2, 'a and b');
  const checker = await pixels(page, '#preview');
  assert.notDeepEqual(checker, flat, 'the preview shows the checker');
  // Under the studio a textured sample is lit by it.
  const lit = await page.evaluate(() => {
    const c = document.getElementById('preview');
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let a = 0, b = 0;
    for (let k = 0; k < d.length; k += 4) { if (d[k] > d[k + 2] + 20) a++; else if (d[k + 2] > d[k] + 20) b++; }
    return { a, b };
  });
  // clay's colour on the a cells, a contrasting (bluish) b on the others.
  assert.ok(lit.a > 500 && lit.b > 500, JSON.stringify(lit));
  // Its scale is typed; the preview follows.
  await page.fill('.param[data-param="color"] .tex-fields input[type=number]', '3');
  await nextPreview(page);
  assert.equal((await params(page, i)).color.scale, 3);
  assert.notDeepEqual(await pixels(page, '#preview'), checker);
  // An image of the library's folder, offered by name, on another slot's colour.
  const j = await slotIndex(page, 'chalk');
  await page.click(`.slot[data-slot="${j}"]`);
  const options = await page.locator('.param[data-param="color"] select.tex-kind option').allTextContents();
  assert.ok(options.includes('image: stripes.png'), options.join(', '));
  await page.selectOption('.param[data-param="color"] select.tex-kind', 'image:stripes.png');
  await nextPreview(page);
  assert.deepEqual((await params(page, j)).color, { image: 'stripes.png', scale: 1 });
  // A number parameter takes one too.
  await page.selectOption('.param[data-param="kd"] select.tex-kind', 'grid');
  await nextPreview(page);
  assert.equal((await params(page, j)).kd.texture, 'grid');
  // Saved in the scene syntax, and read back as textures.
  await page.click('#save-lib');
  await page.waitForFunction(() => /Saved/.test(document.getElementById('status').textContent), null, { timeout: 10000 });
  const text = readFileSync(libraryFile, 'utf8');
  assert.match(text, /color = \{[^}]*texture = "checker"/);
  assert.match(text, /color = \{[^}]*image = "stripes.png"/);
  assert.match(text, /kd = \{[^}]*texture = "grid"/);
  await page.reload();
  await page.waitForSelector('body[data-ready="1"]', { timeout: 30000 });
  assert.equal((await params(page, await slotIndex(page, 'clay'))).color.scale, 3);
  assert.equal((await params(page, await slotIndex(page, 'chalk'))).color.image, 'stripes.png');
  // Apply to the default scene's teapot: the scene is loaded with the texture's image.
  await page.click(`.slot[data-slot="${await slotIndex(page, 'chalk')}"]`);
  const applied = page.waitForResponse((r) => r.url().endsWith('/api/apply'));
  await page.click('#apply');
  assert.equal((await applied).status(), 200);
  await page.waitForFunction(() => !document.getElementById('apply-img').hidden, null, { timeout: 30000 });
  // The lab's views read the textures at the surface's centre: no error.
  await page.click('#tab-albedo').catch(() => {});
  assert.deepEqual(errors, []);
  assert.doesNotMatch(await page.textContent('#status'), /error|refused/i);
  await page.close();
});
