// Browser test of the replay pages (docs/replay.md, "Tests").
//
//   HITRACK_REPLAY_RUNS=dir1:dir2:... node --test tests/web/
//
// Each folder holds replay.html and replay.json. The page is opened from
// file:// in Debian's Chromium (software WebGL2 through SwiftShader) and
// checked against replay.json: the end-effector pose at the "checks" (which
// hitrack's C++ model computed from the logged q, not the page), the event
// markers, playback, and two screenshots. playwright-core is resolved from
// web/node_modules (npm ci in web/).

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { createRequire } from 'node:module';
import { readFileSync, writeFileSync, mkdirSync, existsSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const require = createRequire(path.join(here, '..', '..', 'web', 'package.json'));
const { chromium } = require('playwright-core');

const CHROMIUM = process.env.HITRACK_CHROMIUM || '/usr/bin/chromium';
const RUNS = (process.env.HITRACK_REPLAY_RUNS || '').split(':').filter(Boolean);
const ARTIFACTS = process.env.HITRACK_ARTIFACTS || os.tmpdir();
// The viewer's tip marker (web/src/scene.js, COLORS.tipMarker): an unlit
// sphere on the tip link, drawn over everything, so its pixels keep this colour.
const TIP_MARKER_RGB = [0xff, 0x7f, 0x0e];
const VIEWPORT = { width: 1280, height: 800 };

let browser;

before(async () => {
  assert.ok(RUNS.length, 'set HITRACK_REPLAY_RUNS to a colon-separated list of run folders');
  assert.ok(existsSync(CHROMIUM), `${CHROMIUM} is missing (apt-get install -y chromium)`);
  browser = await chromium.launch({
    executablePath: CHROMIUM,
    headless: true,
    // SwiftShader gives WebGL2 without a GPU; --enable-unsafe-swiftshader
    // opts in explicitly, which keeps Chromium from warning about the fallback.
    args: ['--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--no-sandbox', '--disable-dev-shm-usage',
      '--allow-file-access-from-files'],
  });
});

after(async () => {
  if (browser) await browser.close();
});

// Angle (rad) of Ra^T Rb, from both the symmetric and the skew part: acos of
// the trace alone loses half the digits near zero.
function rotationAngle(ra, rb) {
  const r = [[0, 0, 0], [0, 0, 0], [0, 0, 0]];
  for (let i = 0; i < 3; i++) for (let j = 0; j < 3; j++) for (let k = 0; k < 3; k++) r[i][j] += ra[k][i] * rb[k][j];
  const c = (r[0][0] + r[1][1] + r[2][2] - 1) / 2;
  const s = Math.hypot(r[2][1] - r[1][2], r[0][2] - r[2][0], r[1][0] - r[0][1]) / 2;
  return Math.atan2(s, c);
}

// Screenshot pixels are read with the browser's own PNG decoder, on a blank
// page so that the page under test is not disturbed; only small results
// cross back to node. `installDecoder` gives that page one function,
// rgbaOf(b64, rect), which both checks below use.
async function installDecoder(page) {
  await page.evaluate(() => {
    window.rgbaOf = async (b64, rect) => {
      const image = new Image();
      image.src = `data:image/png;base64,${b64}`;
      await image.decode();
      const canvas = new OffscreenCanvas(image.width, image.height);
      const g = canvas.getContext('2d');
      g.drawImage(image, 0, 0);
      return g.getImageData(rect.x, rect.y, rect.width, rect.height).data;
    };
  });
}

async function tipPixels(page, png, x, y, half) {
  return page.evaluate(async ({ b64, x, y, half, rgb }) => {
    const size = 2 * half + 1;
    const data = await window.rgbaOf(b64, { x: Math.round(x) - half, y: Math.round(y) - half, width: size, height: size });
    let hits = 0;
    for (let o = 0; o < data.length; o += 4) {
      if (Math.hypot(data[o] - rgb[0], data[o + 1] - rgb[1], data[o + 2] - rgb[2]) < 40) hits++;
    }
    const c = 4 * (half * size + half);
    return { hits, total: data.length / 4, centre: [data[c], data[c + 1], data[c + 2]] };
  }, { b64: png.toString('base64'), x, y, half, rgb: TIP_MARKER_RGB });
}

// Number of pixels that differ between two screenshots inside `rect` (the 3D
// view: the time display alone would make any two screenshots differ).
async function differingPixels(page, pngA, pngB, rect) {
  return page.evaluate(async ({ a, b, rect }) => {
    const [pa, pb] = [await window.rgbaOf(a, rect), await window.rgbaOf(b, rect)];
    let count = 0;
    for (let o = 0; o < pa.length; o += 4) {
      if (pa[o] !== pb[o] || pa[o + 1] !== pb[o + 1] || pa[o + 2] !== pb[o + 2]) count++;
    }
    return count;
  }, { a: pngA.toString('base64'), b: pngB.toString('base64'), rect });
}

for (const dir of RUNS) {
  const name = path.basename(path.resolve(dir));
  test(`replay page of ${name}`, async (t) => {
    const replay = JSON.parse(readFileSync(path.join(dir, 'replay.json'), 'utf8'));
    const context = await browser.newContext({ viewport: VIEWPORT, deviceScaleFactor: 1 });
    const page = await context.newPage();
    const problems = [];
    page.on('console', (msg) => {
      if (msg.type() === 'error' || msg.type() === 'warning') problems.push(`console ${msg.type()}: ${msg.text()}`);
    });
    page.on('pageerror', (err) => problems.push(`page error: ${err.message}`));
    page.on('request', (req) => {
      if (!req.url().startsWith('file:') && !req.url().startsWith('data:')) problems.push(`request: ${req.url()}`);
    });

    try {
      const started = Date.now();
      await page.goto(pathToFileURL(path.resolve(dir, 'replay.html')).href);
      await page.waitForFunction(() => window.hitrackView && (window.hitrackView.ready || window.hitrackView.error),
        null, { timeout: 20000 });
      const firstFrame = await page.evaluate(() => ({ ms: window.hitrackView.firstFrameMs, error: window.hitrackView.error }));
      assert.equal(firstFrame.error, undefined, `viewer error: ${firstFrame.error}`);
      const line = `${name}: first frame ${firstFrame.ms.toFixed(0)} ms after navigation start (${Date.now() - started} ms until the test saw it)`;
      t.diagnostic(line);

      await t.test('end-effector pose at the checks equals the C++ kinematics', async () => {
        assert.ok(replay.checks.length > 0, 'replay.json has no checks');
        for (const check of replay.checks) {
          const { shown, pose } = await page.evaluate((time) => {
            const shownTime = window.hitrackView.seek(time);
            return { shown: shownTime, pose: window.hitrackView.endEffectorPose() };
          }, check.t);
          assert.equal(shown, check.t, 'seek returns the time asked for');
          const dp = Math.hypot(...pose.position.map((p, i) => p - check.position[i]));
          const da = rotationAngle(pose.rotation, check.rotation);
          assert.ok(dp <= 1e-6, `t = ${check.t}: position off by ${dp} m`);
          assert.ok(da <= 1e-6, `t = ${check.t}: rotation off by ${da} rad`);
        }
      });

      await t.test('event markers are the run\'s events', async () => {
        const shown = await page.evaluate(() => window.hitrackView.events());
        assert.equal(shown.length, replay.events.length);
        shown.forEach((e, i) => assert.equal(e.t, replay.events[i].t, `event ${i}`));
        const marks = await page.locator('.hv-mark').count();
        assert.equal(marks, replay.events.length, 'one marker element per event');
      });

      // a run that stopped at its first step (the [13] baseline started at a
      // singularity) has one sample: nothing to play, one picture
      const moving = replay.t.length > 1 && replay.t[replay.t.length - 1] > replay.t[0];

      await t.test('play advances the time', { skip: !moving && 'a run of one sample' }, async () => {
        const t0 = await page.evaluate(() => { window.hitrackView.pause(); return window.hitrackView.seek(-Infinity); });
        await page.evaluate(() => window.hitrackView.play());
        await page.waitForFunction((start) => window.hitrackView.time() > start, t0, { timeout: 5000 });
        assert.equal(await page.evaluate(() => window.hitrackView.playing()), true);
        await page.evaluate(() => window.hitrackView.pause());
        assert.equal(await page.evaluate(() => window.hitrackView.playing()), false);
      });

      await t.test('screenshots show the robot at the tip and differ', { skip: !moving && 'a run of one sample' }, async () => {
        const times = [replay.t[Math.floor(replay.t.length * 0.25)], replay.t[Math.floor(replay.t.length * 0.75)]];
        mkdirSync(ARTIFACTS, { recursive: true });
        const decoder = await context.newPage();
        await installDecoder(decoder);
        const shots = [];
        for (const [i, time] of times.entries()) {
          const tip = await page.evaluate((tt) => { window.hitrackView.seek(tt); return window.hitrackView.projectedEndEffector(); }, time);
          const png = await page.screenshot();
          writeFileSync(path.join(ARTIFACTS, `replay-${name}-${i}.png`), png);
          const { hits, total, centre } = await tipPixels(decoder, png, tip.x, tip.y, 2);
          assert.ok(hits >= total / 2, `t = ${time}: ${hits} of ${total} pixels around the projected tip (${tip.x.toFixed(1)}, ${tip.y.toFixed(1)}) have the tip colour (centre: rgb ${centre.join(', ')})`);
          shots.push(png);
        }
        const box = await page.locator('#hitrack-app canvas').first().boundingBox();
        const rect = { x: Math.ceil(box.x), y: Math.ceil(box.y), width: Math.floor(box.width), height: Math.floor(box.height) };
        const changed = await differingPixels(decoder, shots[0], shots[1], rect);
        await decoder.close();
        assert.ok(changed > 100, `only ${changed} pixels of the 3D view differ between t = ${times[0]} and t = ${times[1]}`);
      });

      assert.deepEqual(problems, [], 'no console errors or warnings, no page errors, no network');
    } finally {
      await context.close();
    }
  });
}
