// stereonav's MCAP logs read by an independent implementation: @mcap/core (Foxglove's TypeScript
// reader), both indexed (the summary, chunk and message indexes, as Foxglove Studio seeks) and
// streamed (every record front to back with its CRCs). Run by CTest through run.sh, which records
// a short simulated mission first: STEREONAV_LOG names the log.
import assert from "node:assert/strict";
import { open, readFile } from "node:fs/promises";
import { test } from "node:test";

import { McapIndexedReader, McapStreamReader } from "@mcap/core";
import { decompress } from "fzstd";

const logPath = process.env.STEREONAV_LOG;
const decompressHandlers = { zstd: (buffer, size) => decompress(buffer, new Uint8Array(Number(size))) };

const expectedChannels = {
  "/robot/sensors": "stereonav.SensorFrame",
  "/robot/command": "stereonav.MotorCommand",
  "/camera/left": "foxglove.CompressedImage",
  "/camera/right": "foxglove.CompressedImage",
  "/pose": "foxglove.PoseInFrame",
  "/tf": "foxglove.FrameTransform",
  "/truth/pose": "foxglove.PoseInFrame",
  "/mission/cycle": "stereonav.Cycle",
  "/mission/plan": "stereonav.Plan",
  "/mission/goal": "stereonav.Goal",
  "/map": "foxglove.Grid",
};

async function indexedReader() {
  const file = await open(logPath, "r");
  const readable = {
    size: async () => BigInt((await file.stat()).size),
    read: async (offset, size) => {
      const buffer = new Uint8Array(Number(size));
      await file.read(buffer, 0, Number(size), Number(offset));
      return buffer;
    },
  };
  return { reader: await McapIndexedReader.Initialize({ readable, decompressHandlers }), file };
}

test("the indexed reader finds every channel with its schema, and the statistics match the messages", async () => {
  const { reader, file } = await indexedReader();
  try {
    const topics = {};
    for (const channel of reader.channelsById.values()) {
      const schema = reader.schemasById.get(channel.schemaId);
      topics[channel.topic] = schema.name;
      assert.equal(channel.messageEncoding, "json");
      assert.equal(schema.encoding, "jsonschema");
      JSON.parse(new TextDecoder().decode(schema.data));  // each schema is JSON
    }
    assert.deepEqual(topics, expectedChannels);
    assert.ok(reader.statistics, "a Statistics record");
    assert.ok(reader.chunkIndexes.length > 0, "chunk indexes");
    const counts = new Map();
    let previous = 0n;
    for await (const message of reader.readMessages({ validateCrcs: true })) {
      counts.set(message.channelId, (counts.get(message.channelId) ?? 0n) + 1n);
      assert.ok(message.logTime >= previous, "messages in log-time order");
      previous = message.logTime;
    }
    let total = 0n;
    for (const [id, count] of reader.statistics.channelMessageCounts) {
      assert.equal(counts.get(id) ?? 0n, count, `channel ${reader.channelsById.get(id).topic}`);
      total += count;
    }
    assert.equal(total, reader.statistics.messageCount);
    assert.ok(counts.get([...reader.channelsById.values()].find((c) => c.topic === "/camera/left").id) > 0n, "images");
    const metadata = [];
    for await (const m of reader.readMetadata()) metadata.push(m.name);
    assert.deepEqual(metadata.sort(), ["stereonav.outcome", "stereonav.run"]);
  } finally {
    await file.close();
  }
});

test("a left image decodes to the 640x480 grey PNG the robot saw, and a pose is a unit quaternion", async () => {
  const { reader, file } = await indexedReader();
  try {
    for await (const message of reader.readMessages({ topics: ["/camera/left"] })) {
      const image = JSON.parse(new TextDecoder().decode(message.data));
      assert.equal(image.format, "png");
      assert.equal(image.frame_id, "camera_left");
      const png = Buffer.from(image.data, "base64");
      assert.deepEqual([...png.subarray(0, 8)], [0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]);
      assert.equal(png.toString("ascii", 12, 16), "IHDR");
      assert.equal(png.readUInt32BE(16), 640);
      assert.equal(png.readUInt32BE(20), 480);
      assert.equal(png[25], 0, "colour type 0: grey");
      break;
    }
    for await (const message of reader.readMessages({ topics: ["/pose"] })) {
      const q = JSON.parse(new TextDecoder().decode(message.data)).pose.orientation;
      assert.ok(Math.abs(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w - 1) < 1e-9);
      break;
    }
  } finally {
    await file.close();
  }
});

test("the stream reader reads every record front to back with its CRCs", async () => {
  const stream = new McapStreamReader({ decompressHandlers, validateCrcs: true });
  stream.append(await readFile(logPath));
  let messages = 0;
  let footer = false;
  for (let record; (record = stream.nextRecord()); ) {
    if (record.type === "Message") messages++;
    if (record.type === "Footer") footer = true;
  }
  assert.ok(stream.done(), "read to the end");
  assert.ok(footer);
  const { reader, file } = await indexedReader();
  await file.close();
  assert.equal(BigInt(messages), reader.statistics.messageCount);
});
