// The live view's HTTP interface against bad input, floods and a token: 4xx answers with a message,
// no file outside the page's own served, and the mission unaffected (its time keeps advancing).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import http from 'node:http';
import { spawnSync } from 'node:child_process';
import { mkdtempSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { serve } from './serve.mjs';

const bin = process.env.STEREONAV_BIN;
const work = mkdtempSync(join(tmpdir(), 'stereonav-http-'));
writeFileSync(join(work, 'world.yaml'),
  'bounds: [0, 0, 9, 5]\nstart: {x: 1, y: 2.5, yaw_deg: 0}\ngoal: {x: 8, y: 2.5}\n' +
  'objects:\n  - box: {center: [5.5, 1.0], size: [0.6, 0.6, 0.5], material: wood}\n');

/// A raw request (no URL normalisation by the client): resolves with {status, body}.
function raw(url, method, path, body, headers = {}) {
  const u = new URL(url);
  return new Promise((resolve, reject) => {
    let answered = false;
    const req = http.request({ host: u.hostname, port: u.port, method, path, headers, agent: false }, (res) => {
      answered = true;
      let data = '';
      res.on('data', (d) => { data += d; });
      res.on('end', () => resolve({ status: res.statusCode, body: data }));
    });
    // A server that answers a refused body before reading it may reset the connection after its answer.
    req.on('error', (e) => { if (!answered) reject(new Error(`${method} ${path}: ${e.message}`)); });
    if (body !== undefined) req.write(body);
    req.end();
  });
}

const state = async (url) => JSON.parse((await raw(url, 'GET', '/api/state')).body);

test('bad requests get a 4xx answer with a reason, and the mission goes on', async () => {
  const s = await serve(bin, ['--world', join(work, 'world.yaml'), '--out', join(work, 'run'), '--speed', '4']);
  try {
    for (let i = 0; i < 200 && (await state(s.url)).time_s === undefined; ++i) await new Promise((r) => setTimeout(r, 50));
    const post = (body) =>
      raw(s.url, 'POST', '/api/goal', body, { 'Content-Type': 'application/json', 'Content-Length': Buffer.byteLength(body) });
    const cases = [
      ['/nope', 'GET', undefined, 404, /no such page/],
      ['/../../etc/passwd', 'GET', undefined, 404, /no such page/],
      ['/%2e%2e/%2e%2e/etc/passwd', 'GET', undefined, 404, /no such page/],
      ['/web/app.js', 'GET', undefined, 404, /no such page/],
      // A path that is not UTF-8 once decoded (found by fuzz_viewer): it ended the whole program.
      ['/api/st%8A%9A', 'GET', undefined, 404, /no such page/],
    ];
    for (const [path, method, body, status, pattern] of cases) {
      const r = await raw(s.url, method, path, body);
      assert.equal(r.status, status, `${method} ${path}: ${r.body}`);
      assert.match(r.body, pattern);
      assert.doesNotMatch(r.body, /root:/);
    }
    const goals = [
      ['not json', 400, /must be JSON/],
      ['[1, 2]', 400, /must be JSON/],
      ['{"x": 1}', 400, /give/],
      ['{"x": "1", "y": 2}', 400, /give/],
      ['{"x": 50, "y": 2}', 422, /outside world/],
      ['{"x": 5.5, "y": 1.0}', 422, /inside an obstacle/],
      ['{"u": 5000, "v": 10}', 422, /outside the .* left image|no frame/],
      ['{"u": 1e300, "v": 10}', 400, /pixel coordinates/],
      ['{"x": 1e999, "y": 2}', 400, /JSON|finite/],
      [JSON.stringify({ x: 3, y: 2, pad: 'a'.repeat(5000) }), 413, /too large/],
    ];
    for (const [body, status, pattern] of goals) {
      const r = await post(body);
      assert.equal(r.status, status, `POST /api/goal ${body.slice(0, 40)}: ${r.body}`);
      assert.match(JSON.parse(r.body).error, pattern);
    }
    const chunked = await raw(s.url, 'POST', '/api/goal', '{"x": 3, "y": 2.5}', { 'Transfer-Encoding': 'chunked' });
    assert.equal(chunked.status, 411, chunked.body);
    // A flood of requests and more event streams than allowed: the surplus stream is refused.
    const t0 = (await state(s.url)).time_s;
    // (25 connections at a time: the server's accept queue is cpp-httplib's, 5 deep; past it the
    // kernel resets connections, which a burst test would count against the client, not the robot.)
    const results = [];
    for (let batch = 0; batch < 12; ++batch) {
      const flood = [];
      for (let i = 0; i < 25; ++i) flood.push(raw(s.url, 'GET', i % 2 ? '/api/state' : '/'));
      results.push(...(await Promise.all(flood)));
    }
    assert.equal(results.length, 300);
    assert.ok(results.every((r) => r.status === 200));
    const streams = [];
    const statuses = [];
    for (let i = 0; i < 9; ++i) {
      streams.push(await new Promise((resolve) => {
        const u = new URL(s.url);
        const req = http.get({ host: u.hostname, port: u.port, path: '/events', agent: false }, (res) => {
          statuses.push(res.statusCode);
          resolve(req);
        });
      }));
    }
    assert.equal(statuses.filter((c) => c === 200).length, 8, `statuses ${statuses}`);
    assert.equal(statuses.filter((c) => c === 503).length, 1);
    for (const req of streams) req.destroy();  // browsers that vanish
    await new Promise((r) => setTimeout(r, 1500));
    const t1 = (await state(s.url)).time_s;
    assert.ok(t1 > t0 + 0.5, `the mission went on (robot time ${t0} -> ${t1})`);
    assert.equal((await post('{"x": 3, "y": 2.5}')).status, 200, 'a good goal is still taken');
  } finally {
    s.child.kill('SIGKILL');
  }
});

test('with a token every request must carry it; a non-loopback address needs one', async () => {
  const s = await serve(bin, ['--world', join(work, 'world.yaml'), '--out', join(work, 'run2'), '--token', 's3cret']);
  try {
    assert.match(s.url, /\?token=s3cret$/);
    const base = s.url.replace(/\?.*$/, '');
    assert.equal((await raw(base, 'GET', '/')).status, 401);
    assert.equal((await raw(base, 'GET', '/api/state?token=wrong')).status, 401);
    assert.equal((await raw(base, 'POST', '/api/stop', '{}')).status, 401);
    assert.equal((await raw(base, 'GET', '/?token=s3cret')).status, 200);
    assert.equal((await raw(base, 'GET', '/api/state', undefined, { 'X-Stereonav-Token': 's3cret' })).status, 200);
  } finally {
    s.child.kill('SIGKILL');
  }
  const open = spawnSync(bin, ['run', '--serve', '0.0.0.0:0', '--out', join(work, 'run3')], { encoding: 'utf8' });
  assert.notEqual(open.status, 0);
  assert.match(open.stderr, /non-loopback address needs --token/);
  assert.equal(open.stderr.trim().split('\n').length, 1, open.stderr);
});
