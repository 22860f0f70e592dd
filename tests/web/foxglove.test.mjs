// The Foxglove WebSocket bridge against Foxglove's own client (@foxglove/ws-protocol, over the ws
// package): the channels are advertised with their schemas, and a subscriber receives the left
// image (a JPEG), the pose and the world grid of a running mission.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { spawn } from 'node:child_process';
import { mkdtempSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import WebSocket from 'ws';
import protocol from '@foxglove/ws-protocol';

const { FoxgloveClient } = protocol;
const bin = process.env.STEREONAV_BIN;

test('Foxglove\'s client receives the image, pose and grid channels', async () => {
  const work = mkdtempSync(join(tmpdir(), 'stereonav-foxglove-'));
  const child = spawn(bin, ['run', '--foxglove', '127.0.0.1:0', '--speed', '4', '--out', join(work, 'run')],
    { stdio: ['ignore', 'pipe', 'pipe'] });
  let out = '';
  child.stderr.on('data', (d) => { out += d; });
  try {
    const url = await new Promise((resolve, reject) => {
      const timer = setTimeout(() => reject(new Error(`no URL: ${out}`)), 20000);
      child.stdout.on('data', (d) => {
        out += d;
        const m = out.match(/Foxglove WebSocket: (ws:\/\/\S+)/);
        if (m) { clearTimeout(timer); resolve(m[1]); }
      });
    });
    const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
    const received = new Map();  // topic -> first decoded message
    const topics = new Map();    // subscription id -> topic
    let serverName = null;
    const done = new Promise((resolve, reject) => {
      const timer = setTimeout(() => reject(new Error(`received only ${[...received.keys()]}`)), 60000);
      client.on('error', reject);
      client.on('serverInfo', (info) => { serverName = info.name; });
      client.on('advertise', (channels) => {
        for (const c of channels) {
          assert.equal(c.encoding, 'json');
          assert.equal(c.schemaEncoding, 'jsonschema');
          assert.equal(JSON.parse(c.schema).title, c.schemaName);
          topics.set(client.subscribe(c.id), c.topic);
        }
      });
      client.on('message', ({ subscriptionId, timestamp, data }) => {
        const topic = topics.get(subscriptionId);
        if (!received.has(topic)) {
          received.set(topic, { timestamp, msg: JSON.parse(new TextDecoder().decode(data)) });
        }
        if (received.size === 3) { clearTimeout(timer); resolve(); }
      });
    });
    await done;
    client.close();
    assert.equal(serverName, 'stereonav');
    const image = received.get('/camera/left').msg;
    assert.equal(image.format, 'jpeg');
    const jpeg = Buffer.from(image.data, 'base64');
    assert.deepEqual([jpeg[0], jpeg[1]], [0xff, 0xd8], 'a JPEG');
    const pose = received.get('/pose').msg;
    assert.equal(pose.frame_id, 'world');
    assert.ok(Math.abs(pose.pose.position.x - 1) < 0.5 && Math.abs(pose.pose.position.y - 1) < 0.5, 'the room\'s start');
    const q = pose.pose.orientation;
    assert.ok(Math.abs(Math.hypot(q.x, q.y, q.z, q.w) - 1) < 1e-6, 'a unit quaternion');
    const grid = received.get('/map').msg;
    const cells = Buffer.from(grid.data, 'base64');
    assert.equal(cells.length, grid.column_count * (cells.length / grid.row_stride));
    assert.ok(grid.column_count > 100 && cells.some((c) => c === 1), 'passable cells in the grid');
    assert.equal(grid.fields[0].type, 1);
  } finally {
    child.kill('SIGKILL');
  }
});
