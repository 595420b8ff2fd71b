// Headless-Chromium tests of the swarmfield replay page.
//
// Run from the repository root:   node --test tests/browser/
// (after `npm ci --prefix tests/browser` and `apt-get install -y chromium`).
//
// The page under test is $SWARMFIELD_REPLAY_HTML when set (CI generates it from the real
// planner); otherwise the demo page is built with
// `cargo run -p swarmfield-viz --example demo_page -- FILE`.
// Chromium is $CHROMIUM or /usr/bin/chromium. When it is missing the tests are skipped, except
// with CI=true, where a missing browser is a failure. $SWARMFIELD_SCREENSHOT=FILE.png saves a
// screenshot of the loaded page.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { createHash } from 'node:crypto';
import { existsSync, mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const repoRoot = path.resolve(here, '..', '..');
const executablePath = process.env.CHROMIUM || '/usr/bin/chromium';
const inCI = process.env.CI === 'true';

let missing = null;
if (!existsSync(executablePath)) {
  missing = `chromium not found at ${executablePath} (apt-get install -y chromium, or set CHROMIUM)`;
}
let playwright = null;
if (!missing) {
  try {
    playwright = await import('playwright-core');
  } catch (err) {
    missing = `playwright-core is not installed (npm ci --prefix tests/browser): ${err.message}`;
  }
}

if (missing && inCI) {
  test('browser prerequisites are installed (CI=true)', () => {
    assert.fail(missing);
  });
} else if (missing) {
  console.log(`skipping replay browser tests: ${missing}`);
}
const skip = missing ? `skipped: ${missing}` : false;

let browser = null;
let workDir = null;
let pageUrl = null;

before(async () => {
  if (missing) return;
  let file = process.env.SWARMFIELD_REPLAY_HTML;
  if (!file) {
    workDir = mkdtempSync(path.join(tmpdir(), 'swarmfield-replay-'));
    file = path.join(workDir, 'replay.html');
    execFileSync('cargo', ['run', '--quiet', '-p', 'swarmfield-viz', '--example', 'demo_page', '--', file], {
      cwd: repoRoot,
      stdio: ['ignore', 'ignore', 'inherit'],
      timeout: 20 * 60 * 1000,
    });
  }
  assert.ok(existsSync(file), `replay page ${file} does not exist`);
  pageUrl = pathToFileURL(path.resolve(file)).href;
  browser = await playwright.chromium.launch({
    executablePath,
    args: [
      '--no-sandbox',
      '--disable-gpu',
      '--disable-background-networking',
      '--disable-component-update',
      '--no-first-run',
      '--disable-sync',
      '--disable-quic',
    ],
  });
});

after(async () => {
  if (browser) await browser.close();
  if (workDir) rmSync(workDir, { recursive: true, force: true });
});

/** Opens the page and records console errors, page errors and every request URL. */
async function openPage() {
  const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
  const errors = [];
  const requests = [];
  page.on('console', (msg) => {
    if (msg.type() === 'error') errors.push(`console: ${msg.text()}`);
  });
  page.on('pageerror', (err) => errors.push(`pageerror: ${err.message}`));
  page.on('request', (req) => requests.push(req.url()));
  await page.goto(pageUrl, { waitUntil: 'load' });
  await page.waitForFunction(() => window.swarmfieldReplay && window.swarmfieldReplay.ready === true, null, {
    timeout: 15000,
  });
  return { page, errors, requests };
}

/** A short fingerprint of the canvas picture (sha256 of its PNG data URL). */
const canvasHash = async (page) => {
  const url = await page.evaluate(() => document.getElementById('view').toDataURL('image/png'));
  return createHash('sha256').update(url).digest('hex');
};

/** Keeps a copy of the canvas pixels under `name`, inside the page. */
const snap = (page, name) => page.evaluate((n) => {
  const c = document.getElementById('view');
  window.__snaps = window.__snaps || {};
  window.__snaps[n] = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
}, name);

/** Fraction of pixels that differ between two snapshots. */
const pixelDiff = (page, a, b) => page.evaluate(([x, y]) => {
  const p = window.__snaps[x], q = window.__snaps[y];
  if (p.length !== q.length) return 1;
  let n = 0;
  for (let i = 0; i < p.length; i += 4) {
    if (p[i] !== q[i] || p[i + 1] !== q[i + 1] || p[i + 2] !== q[i + 2]) n++;
  }
  return n / (p.length / 4);
}, [a, b]);
const readTime = async (page) => {
  const text = await page.textContent('#time-readout');
  const m = /t\s*=\s*(-?[0-9.]+)\s*s/.exec(text);
  assert.ok(m, `unexpected time readout ${JSON.stringify(text)}`);
  return Number(m[1]);
};

test('page loads from file:// without console errors or network requests', { skip }, async () => {
  const { page, errors, requests } = await openPage();
  await page.waitForTimeout(300);
  if (process.env.SWARMFIELD_SCREENSHOT) {
    await page.screenshot({ path: process.env.SWARMFIELD_SCREENSHOT });
  }
  assert.deepEqual(errors, []);
  assert.ok(requests.includes(pageUrl), `the page itself was requested: ${requests}`);
  const foreign = requests.filter((u) => !/^(file|data|blob):/.test(u));
  assert.deepEqual(foreign, [], 'every request stays on file:, data: or blob:');
  for (const id of ['view', 'play', 'slider', 'speed', 'time-readout', 'goal-readout', 'sep-readout',
    'toggle-flown', 'toggle-shortened', 'toggle-guides', 'toggle-obstacles', 'reset-view', 'legend']) {
    assert.equal(await page.locator(`#${id}`).count(), 1, `#${id} exists once`);
  }
  await page.close();
});

test('canvas shows obstacles and drones', { skip }, async () => {
  const { page, errors } = await openPage();
  const result = await page.evaluate(() => {
    const api = window.swarmfieldReplay;
    const canvas = document.getElementById('view');
    const ctx = canvas.getContext('2d');
    const { width, height } = canvas;
    const data = ctx.getImageData(0, 0, width, height).data;
    const bg = api.background;
    const differs = (i) =>
      Math.abs(data[i] - bg[0]) + Math.abs(data[i + 1] - bg[1]) + Math.abs(data[i + 2] - bg[2]) > 24;
    let painted = 0;
    for (let i = 0; i < data.length; i += 4) if (differs(i)) painted++;
    const at = (p) => {
      const q = api.project(p);
      if (!q) return null;
      const x = Math.round(q[0]), y = Math.round(q[1]);
      if (x < 0 || y < 0 || x >= width || y >= height) return null;
      return differs(4 * (y * width + x));
    };
    const scene = JSON.parse(document.getElementById('scene-data').textContent);
    const centre = (o) => o.shape === 'cylinder'
      ? [o.base[0], o.base[1], o.base[2] + o.height / 2]
      : o.center;
    const obstacleHits = scene.obstacles.map((o) => at(centre(o))).filter((v) => v !== null);
    const droneHits = scene.drones.map((d) => at(d.samples.length ? d.samples[0] : d.start))
      .filter((v) => v !== null);
    return { painted, total: width * height, obstacleHits, droneHits, obstacles: scene.obstacles.length,
      drones: scene.drones.length };
  });
  assert.ok(result.painted > result.total * 0.02, `only ${result.painted} of ${result.total} pixels painted`);
  if (result.obstacles > 0) {
    assert.ok(result.obstacleHits.length > 0, 'some obstacle centre projects into the canvas');
    assert.ok(result.obstacleHits.every(Boolean), `obstacle centres painted: ${result.obstacleHits}`);
  }
  assert.ok(result.drones > 0, 'the scene has drones');
  assert.ok(result.droneHits.length > 0 && result.droneHits.every(Boolean), `drones painted: ${result.droneHits}`);
  assert.deepEqual(errors, []);
  await page.close();
});

test('moving the slider changes the picture and the readouts', { skip }, async () => {
  const { page, errors } = await openPage();
  const duration = await page.evaluate(() => window.swarmfieldReplay.duration);
  assert.ok(duration > 0, 'the scene has a duration');
  const before = await canvasHash(page);
  await page.evaluate((t) => {
    const slider = document.getElementById('slider');
    slider.value = String(t);
    slider.dispatchEvent(new Event('input', { bubbles: true }));
  }, duration * 0.6);
  const after = await canvasHash(page);
  assert.ok(after !== before, 'the canvas changed');
  const t = await readTime(page);
  assert.ok(Math.abs(t - duration * 0.6) < 0.01, `time readout ${t} follows the slider`);
  assert.match(await page.textContent('#goal-readout'), /^at goal: \d+\/\d+$/);
  assert.match(await page.textContent('#sep-readout'), /^min sep: ([0-9.]+ m|n\/a)$/);
  assert.deepEqual(errors, []);
  await page.close();
});

test('play advances time and pause stops it', { skip }, async () => {
  const { page, errors } = await openPage();
  const t0 = await readTime(page);
  await page.click('#play');
  await page.waitForTimeout(700);
  const t1 = await readTime(page);
  assert.ok(t1 > t0, `time advanced from ${t0} to ${t1}`);
  await page.click('#play');
  const paused = await readTime(page);
  await page.waitForTimeout(300);
  assert.equal(await readTime(page), paused, 'time stands still when paused');
  assert.deepEqual(errors, []);
  await page.close();
});

test('toggles, speed, orbit and reset view redraw the canvas', { skip }, async () => {
  const { page, errors } = await openPage();
  await page.waitForTimeout(200);
  await snap(page, 'initial');
  await page.click('#toggle-obstacles');
  await page.waitForTimeout(100);
  await snap(page, 'hidden');
  const hidden = await pixelDiff(page, 'initial', 'hidden');
  assert.ok(hidden > 0.001, `hiding obstacles changes the picture (${hidden})`);
  await page.click('#toggle-obstacles');
  await page.waitForTimeout(100);
  await snap(page, 'shown');
  const restored = await pixelDiff(page, 'initial', 'shown');
  assert.ok(restored < 0.001, `showing them again restores it (${restored} of pixels differ)`);

  await page.selectOption('#speed', '8');
  const box = await page.locator('#view').boundingBox();
  await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width / 2 + 120, box.y + box.height / 2 + 40, { steps: 5 });
  await page.mouse.up();
  await page.waitForTimeout(100);
  await snap(page, 'rotated');
  const rotated = await pixelDiff(page, 'initial', 'rotated');
  assert.ok(rotated > 0.001, `dragging rotates the view (${rotated})`);
  await page.click('#reset-view');
  await page.waitForTimeout(100);
  await snap(page, 'reset');
  const reset = await pixelDiff(page, 'initial', 'reset');
  assert.ok(reset < 0.001, `reset view restores the initial camera (${reset} of pixels differ)`);
  assert.deepEqual(errors, []);
  await page.close();
});

test('the guide routes toggle shows and hides the routes, and is off without any', { skip }, async () => {
  const { page, errors } = await openPage();
  await page.waitForTimeout(200);
  const { hasGuides, routes } = await page.evaluate(() => {
    const scene = JSON.parse(document.getElementById('scene-data').textContent);
    return {
      hasGuides: window.swarmfieldReplay.hasGuides,
      routes: scene.drones.filter((d) => (d.guide || []).length > 1).length,
    };
  });
  assert.equal(hasGuides, routes > 0, 'the page knows whether the scene has guide routes');
  const toggle = page.locator('#toggle-guides');
  if (!hasGuides) {
    assert.ok(await toggle.isDisabled(), 'without routes the toggle is disabled');
    await page.close();
    return;
  }
  assert.ok(await toggle.isChecked(), 'routes are shown at first');
  await snap(page, 'with');
  await page.click('#toggle-guides');
  await page.waitForTimeout(100);
  await snap(page, 'without');
  const hidden = await pixelDiff(page, 'with', 'without');
  assert.ok(hidden > 0.0005, `hiding the guide routes changes the picture (${hidden})`);
  await page.click('#toggle-guides');
  await page.waitForTimeout(100);
  await snap(page, 'again');
  const restored = await pixelDiff(page, 'with', 'again');
  assert.ok(restored < 0.001, `showing them again restores it (${restored} of pixels differ)`);
  assert.deepEqual(errors, []);
  await page.close();
});
