// A recorded run in the live view's page: `stereonav run --record` a short mission, then
// `stereonav view LOG --serve 127.0.0.1:0` in Debian's chromium (puppeteer-core): the time slider
// seeks the recording (the page shows the recorded estimate of the moment asked for), Play moves it
// on, the page sends no goals, and the HTTP interface refuses what a recording cannot take.
// Run by CTest (tests/web/CMakeLists.txt) with STEREONAV_BIN and STEREONAV_TEST_OUT set.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, writeFileSync, readFileSync, mkdirSync, existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { openPage, waitFor, canvasPixels } from './browser.mjs';
import { start } from './serve.mjs';

const bin = process.env.STEREONAV_BIN;
const shots = process.env.STEREONAV_TEST_OUT ?? mkdtempSync(join(tmpdir(), 'stereonav-web-shots-'));

async function post(url, path, body) {
  const r = await fetch(new URL(path, url), { method: 'POST', headers: { 'Content-Type': 'application/json' }, body });
  return { status: r.status, body: await r.json() };
}

test('stereonav view: a recording in the page, sought with the time slider', async () => {
  assert.ok(bin && existsSync(bin), `STEREONAV_BIN must name the stereonav binary (got ${bin})`);
  mkdirSync(shots, { recursive: true });
  const work = mkdtempSync(join(tmpdir(), 'stereonav-view-'));
  writeFileSync(join(work, 'world.yaml'),
    'bounds: [0, 0, 7, 5]\nstart: {x: 1, y: 2.5, yaw_deg: 0}\ngoal: {x: 5.5, y: 2.5}\n' +
    'objects:\n  - box: {center: [3.5, 1.8], size: [0.6, 0.6, 0.5], material: wood}\n');
  const log = join(work, 'run.mcap');
  execFileSync(bin, ['run', '--world', join(work, 'world.yaml'), '--out', join(work, 'run'), '--record', log],
    { stdio: 'pipe', timeout: 180000 });
  // The recorded estimate of every cycle: t, est_x, est_y.
  const rows = readFileSync(join(work, 'run', 'trajectory.csv'), 'utf8').trim().split('\n').slice(1)
    .map((line) => line.split(',')).map((f) => ({ t: Number(f[0]), x: Number(f[4]), y: Number(f[5]) }));

  const server = await start(bin, ['view', log, '--serve', '127.0.0.1:0']);
  const { browser, page, errors } = await openPage(work, server.url, 1300);
  try {

    // The replay runs, then the slider opens at the recording's end.
    await waitFor(page, () => window.stereonav.timeline !== null, 'the timeline', 120000);
    await waitFor(page, () => window.stereonav.state && !window.stereonav.state.running && window.stereonav.frames > 0,
      'the end of the recording');
    const timeline = await page.evaluate(() => window.stereonav.timeline);
    assert.match(timeline.summary, /identical to the recording/, 'the replay equals the recording');
    assert.equal(timeline.end.status, 'reached');
    assert.ok(Math.abs(timeline.end_s - rows[rows.length - 1].t) < 0.01, `the slider ends at the last cycle (${timeline.end_s})`);
    assert.equal(await page.$eval('header .buttons', (b) => b.hidden), true, 'a recording has no stop buttons');
    await page.screenshot({ path: join(shots, 'view_1_end.png') });
    const atEnd = await canvasPixels(page);

    // The slider to a third of the run: the page shows that cycle's recorded estimate.
    const wanted = rows[Math.floor(rows.length / 3)].t;
    const framesBefore = await page.evaluate(() => window.stereonav.frames);
    await page.$eval('#slider', (s, t) => { s.value = String(t); s.dispatchEvent(new Event('input')); }, wanted);
    await waitFor(page, ([t, n]) => window.stereonav.state.time_s <= t + 1e-6 && window.stereonav.state.time_s > t - 0.15 &&
      window.stereonav.frames > n, 'the sought moment', 60000, [wanted, framesBefore]);
    const state = await page.evaluate(() => window.stereonav.state);
    const row = rows.find((r) => Math.abs(r.t - state.time_s) < 0.005);
    assert.ok(row, `a recorded cycle at ${state.time_s} s`);
    assert.ok(Math.abs(state.pose.x_m - row.x) < 1e-3 && Math.abs(state.pose.y_m - row.y) < 1e-3,
      `the page's pose (${state.pose.x_m}, ${state.pose.y_m}) is the recording's (${row.x}, ${row.y}) at ${row.t} s`);
    assert.ok(state.running, 'mid-run the mission is running');
    await page.screenshot({ path: join(shots, 'view_2_sought.png') });
    const atThird = await canvasPixels(page);
    ['left image', 'disparity', 'local map', 'world map'].forEach((what, i) =>
      assert.notEqual(atThird[i], atEnd[i], `the ${what} differs between the end and a third of the run`));

    // Play moves the time on; a click on the map sends no goal.
    await page.click('#play');
    await waitFor(page, (t) => window.stereonav.state.time_s > t + 1, 'playing on', 60000, state.time_s);
    await page.click('#play');
    await page.click('#world');
    await waitFor(page, () => document.getElementById('message').textContent.includes('recorded run takes no goals'),
      'the refusal of a goal');

    // The HTTP interface: no commands, only seeks within the recording.
    assert.equal((await post(server.url, '/api/goal', '{"x": 2, "y": 2}')).status, 409);
    assert.equal((await post(server.url, '/api/estop', '{}')).status, 409);
    assert.equal((await post(server.url, '/api/seek', 'not json')).status, 400);
    assert.equal((await post(server.url, '/api/seek', '{"time_s": "soon"}')).status, 400);
    const outside = await post(server.url, '/api/seek', '{"time_s": 1e9}');
    assert.equal(outside.status, 422);
    assert.match(outside.body.error, /outside the recording/);
    assert.equal((await post(server.url, '/api/seek', JSON.stringify({ time_s: wanted }))).status, 200);
    assert.deepEqual(errors, [], 'no console error on the page');

    const exited = new Promise((resolve) => server.child.on('exit', resolve));
    server.child.kill('SIGTERM');
    assert.equal(await exited, 0, `Ctrl-C ends the view cleanly: ${server.output()}`);
  } finally {
    await browser.close();
    server.child.kill('SIGKILL');
  }
});
