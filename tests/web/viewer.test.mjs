// The live view in a real browser: Debian's chromium, driven by puppeteer-core, against
// `stereonav run --serve` on a free loopback port. Run by CTest (tests/web/CMakeLists.txt):
//   node --test viewer.test.mjs   with STEREONAV_BIN and STEREONAV_TEST_OUT set.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, writeFileSync, readFileSync, mkdirSync, existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { openPage, waitFor, canvasPixels } from './browser.mjs';
import { serve } from './serve.mjs';

const bin = process.env.STEREONAV_BIN;
const shots = process.env.STEREONAV_TEST_OUT ?? mkdtempSync(join(tmpdir(), 'stereonav-web-shots-'));

/// Clicks the world-map canvas at world point (x, y).
async function clickWorld(page, x, y) {
  const at = await page.evaluate(([wx, wy]) => {
    const c = document.getElementById('world');
    const [u, v] = window.stereonav.worldToCanvas(wx, wy);
    const r = c.getBoundingClientRect();
    return [r.left + (u * r.width) / c.width, r.top + (v * r.height) / c.height];
  }, [x, y]);
  await page.mouse.click(at[0], at[1]);
}

test('the page shows the mission live, a map click drives the robot there, the emergency stop holds it at once', async () => {
  assert.ok(bin && existsSync(bin), `STEREONAV_BIN must name the stereonav binary (got ${bin})`);
  mkdirSync(shots, { recursive: true });
  const work = mkdtempSync(join(tmpdir(), 'stereonav-web-'));
  writeFileSync(join(work, 'world.yaml'),
    'bounds: [0, 0, 9, 5]\nstart: {x: 1, y: 2.5, yaw_deg: 0}\ngoal: {x: 8, y: 2.5}\n' +
    'objects:\n  - box: {center: [5.5, 1.0], size: [0.6, 0.6, 0.5], material: wood}\n');
  const server = await serve(bin, ['--world', join(work, 'world.yaml'), '--out', join(work, 'run'), '--speed', '3']);
  const { browser, page, errors } = await openPage(work, server.url, 1250);
  try {

    // Live: frames and the map arrive while the robot turns in place, waiting for a goal.
    await waitFor(page, () => window.stereonav.frames >= 1 && window.stereonav.maps >= 1, 'the first frame and map');
    const before = await canvasPixels(page);
    await page.screenshot({ path: join(shots, 'viewer_1_waiting.png') });
    await waitFor(page, () => window.stereonav.state && window.stereonav.state.layer === 'wait', 'waiting for a goal');

    // A click on the map: a metric goal; the robot drives there and waits for the next.
    await clickWorld(page, 3.5, 2.5);
    await waitFor(page, () => window.stereonav.state.goal !== null, 'the goal taken up');
    const goal = await page.evaluate(() => window.stereonav.state.goal);
    assert.ok(Math.abs(goal[0] - 3.5) < 0.1 && Math.abs(goal[1] - 2.5) < 0.1, `goal ${goal} is where the click was`);
    await waitFor(page, () => window.stereonav.state.goals_reached >= 1, 'the first goal reached', 120000);
    await page.screenshot({ path: join(shots, 'viewer_2_reached.png') });
    // The robot has moved 2.5 m: what it sees, its local map and the world map all changed.
    const after = await canvasPixels(page);
    ['left image', 'disparity', 'local map', 'world map'].forEach((what, i) =>
      assert.notEqual(after[i], before[i], `the ${what} canvas changed between the two screenshots`));

    // A second goal; while the robot drives, the emergency stop button holds it within one cycle.
    await clickWorld(page, 7.5, 3.5);
    await waitFor(page, () => window.stereonav.state.command.v_mps > 0.1, 'driving to the second goal', 120000);
    const answer = page.waitForResponse((r) => r.url().includes('/api/estop'));
    await page.click('#estop');
    const estop = await (await answer).json();
    await waitFor(page, () => window.stereonav.state.layer === 'hold', 'the hold');
    const seen = await page.evaluate((t) => window.stereonav.history.filter((h) => h.time_s > t + 1e-6), estop.after_time_s);
    assert.ok(seen.length > 0 && seen.every((h) => h.v_mps === 0 && h.omega_radps === 0), 'the page shows the robot standing');
    await page.screenshot({ path: join(shots, 'viewer_3_held.png') });

    // Stop: the mission ends, the reports are written, the binary exits 0.
    const exited = new Promise((resolve) => server.child.on('exit', resolve));
    await page.click('#stop');
    const code = await exited;
    assert.equal(code, 0, server.output());
    const report = JSON.parse(readFileSync(join(work, 'run', 'report.json'), 'utf8'));
    assert.equal(report.status, 'stopped');
    // Every cycle is in trajectory.csv (the page sees only the newest state): the first cycle after
    // the last one finished before the click holds, with zero speeds.
    const rows = readFileSync(join(work, 'run', 'trajectory.csv'), 'utf8').trim().split('\n').slice(1)
      .map((line) => line.split(',')).map((f) => ({ t: Number(f[0]), v: Number(f[7]), omega: Number(f[8]), layer: f[9] }));
    const next = rows.find((r) => r.t > estop.after_time_s + 1e-6);
    assert.ok(next, `a cycle after ${estop.after_time_s} s`);
    assert.ok(next.t <= estop.after_time_s + 0.1 + 1e-6, `the next cycle (${next.t} s) is one cycle later`);
    assert.deepEqual([next.layer, next.v, next.omega], ['hold', 0, 0], 'the next cycle holds: within one control cycle');
    assert.deepEqual(errors, [], 'no console error on the page');
  } finally {
    await browser.close();
    server.child.kill('SIGKILL');
  }
});
