// The pixel check's own parts, without a browser.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { deflateSync } from 'node:zlib';
import { BACKGROUND, SKELETON_COLORS, countPixels, decodePng } from './harness.mjs';

function crc32(buf) {
  let c, crc = 0xffffffff;
  for (const byte of buf) {
    c = (crc ^ byte) & 0xff;
    for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    crc = (crc >>> 8) ^ c;
  }
  return (crc ^ 0xffffffff) >>> 0;
}

function chunk(type, data) {
  const len = Buffer.alloc(4);
  len.writeUInt32BE(data.length);
  const body = Buffer.concat([Buffer.from(type, 'latin1'), data]);
  const crc = Buffer.alloc(4);
  crc.writeUInt32BE(crc32(body));
  return Buffer.concat([len, body, crc]);
}

/** An RGB PNG whose rows use filter `filter` (1 = Sub, 2 = Up, 4 = Paeth). */
function encodePng(width, height, pixel, filter) {
  const rows = [];
  let prev = Buffer.alloc(width * 3);
  for (let y = 0; y < height; y++) {
    const line = Buffer.alloc(width * 3);
    for (let x = 0; x < width; x++) line.set(pixel(x, y), x * 3);
    const out = Buffer.alloc(width * 3);
    for (let i = 0; i < line.length; i++) {
      const a = i >= 3 ? line[i - 3] : 0, b = prev[i], c = i >= 3 ? prev[i - 3] : 0;
      const p = a + b - c;
      const pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c);
      const pred = filter === 1 ? a : filter === 2 ? b : filter === 4 ? (pa <= pb && pa <= pc ? a : pb <= pc ? b : c) : 0;
      out[i] = (line[i] - pred) & 0xff;
    }
    rows.push(Buffer.from([filter]), out);
    prev = line;
  }
  const ihdr = Buffer.alloc(13);
  ihdr.writeUInt32BE(width, 0);
  ihdr.writeUInt32BE(height, 4);
  ihdr[8] = 8; ihdr[9] = 2;
  return Buffer.concat([
    Buffer.from('89504e470d0a1a0a', 'hex'),
    chunk('IHDR', ihdr),
    chunk('IDAT', deflateSync(Buffer.concat(rows))),
    chunk('IEND', Buffer.alloc(0)),
  ]);
}

test('decodePng undoes every row filter', () => {
  const pixel = (x, y) => [(x * 37 + y) & 0xff, (y * 11) & 0xff, (x ^ y) & 0xff];
  for (const filter of [0, 1, 2, 4]) {
    const img = decodePng(encodePng(9, 7, pixel, filter));
    assert.equal(img.width, 9);
    for (let y = 0; y < 7; y++) {
      for (let x = 0; x < 9; x++) {
        const i = (y * 9 + x) * 4;
        assert.deepEqual([...img.rgba.subarray(i, i + 4)], [...pixel(x, y), 255], `filter ${filter} at ${x},${y}`);
      }
    }
  }
});

test('countPixels counts skeleton colours and ignores the background', () => {
  // A 10x10 background with a 3x4 bone-coloured block and one grid pixel.
  const img = decodePng(encodePng(10, 10, (x, y) => {
    if (x < 3 && y < 4) return SKELETON_COLORS[0];
    if (x === 9 && y === 9) return [60, 65, 75];
    return BACKGROUND;
  }, 1));
  assert.deepEqual(countPixels(img), { width: 10, height: 10, nonBackground: 13, skeleton: 12 });
});
