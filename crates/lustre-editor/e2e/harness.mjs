// The browser tests' shared set-up: one editor (with a temporary library file) and one
// headless Chromium per test file.
import { before, after } from 'node:test';
import { spawn } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join, resolve, dirname } from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const here = dirname(fileURLToPath(import.meta.url));
export const root = resolve(here, '../../..');
const bin = process.env.LUSTRE_EDITOR_BIN || join(root, 'target/debug/examples/serve');
const work = mkdtempSync(join(tmpdir(), 'lustre-editor-e2e-'));
export const libraryFile = join(work, 'library.toml');

export const ctx = { server: null, browser: null, url: null };

before(async () => {
  ctx.server = spawn(bin, ['--port', '0', libraryFile], { stdio: ['ignore', 'pipe', 'pipe'] });
  ctx.server.stderr.on('data', () => {}); // the renderer may log; keep the pipe drained
  ctx.url = await new Promise((ok, fail) => {
    let out = '';
    const t = setTimeout(() => fail(new Error(`editor did not start: ${out}`)), 30000);
    ctx.server.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/Lustre editor at (http:\/\/\S+)/);
      if (m) { clearTimeout(t); ok(m[1]); }
    });
    ctx.server.on('exit', (c) => fail(new Error(`editor exited with ${c}: ${out}`)));
  });
  // A fresh, empty profile each run (playwright passes it as --user-data-dir).
  ctx.browser = await chromium.launchPersistentContext(join(work, 'chromium-profile'), {
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    viewport: { width: 1440, height: 1000 },
    args: [
      '--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
      '--disable-background-networking', '--disable-component-update', '--disable-sync',
    ],
  });
});

after(async () => {
  if (ctx.browser) await ctx.browser.close();
  if (ctx.server) ctx.server.kill();
  rmSync(work, { recursive: true, force: true });
});

// A new page of the editor, once its first preview has been drawn. `errors` collects
// uncaught exceptions, `console` the console's error messages.
export async function open({ waitFirst = true } = {}) {
  const page = await ctx.browser.newPage();
  const errors = [];
  const consoleErrors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  page.on('console', (m) => { if (m.type() === 'error') consoleErrors.push(m.text()); });
  await page.goto(ctx.url);
  if (waitFirst) {
    await page.waitForSelector('body[data-ready="1"]', { timeout: 30000 });
    await page.waitForFunction(() => window.lustreTimings.length > 0, null, { timeout: 30000 });
  }
  return { page, errors, console: consoleErrors };
}

// A digest of a canvas' pixels, to tell two images apart.
export const pixels = (page, selector) => page.evaluate((sel) => {
  const c = document.querySelector(sel);
  const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
  let h = 0, sum = 0;
  for (let i = 0; i < d.length; i++) { h = (h * 31 + d[i]) >>> 0; sum += d[i]; }
  return { h, sum };
}, selector);

export const slotIndex = (page, name) => page.evaluate((n) => window.lustreState.slots.findIndex((s) => s.name === n), name);
