// Tests of player/core.js: `node --test crates/taskilc-report/player/test/`.
// With TASKILC_PLAYER_FIXTURE=<file.json> (written by the Rust side) also checks every case in it.
'use strict';
const test = require('node:test');
const assert = require('node:assert/strict');
const fs = require('node:fs');
const path = require('node:path');
const core = require(path.join(__dirname, '..', 'core.js'));

const f32b64 = (values) => {
  const buf = Buffer.alloc(4 * values.length);
  values.forEach((v, k) => buf.writeFloatLE(v, 4 * k));
  return buf.toString('base64');
};
const close = (a, b, tol, what) =>
  assert.ok(Math.abs(a - b) <= tol, `${what || ''}: ${a} vs ${b} (tolerance ${tol})`);
const closePoints = (got, want, tol) => {
  assert.equal(got.length, want.length, 'number of points');
  got.forEach((p, k) => p.forEach((c, d) => close(c, want[k][d], tol, `point ${k}[${d}]`)));
};

test('decodeF32 returns the encoded float32 values exactly', () => {
  const values = [0, 1, -2.5, Math.fround(Math.PI), Math.fround(1e-7), 3.4028234663852886e38, -0];
  const got = core.decodeF32(f32b64(values));
  assert.ok(got instanceof Float32Array);
  assert.equal(got.length, values.length);
  values.forEach((v, k) => assert.ok(Object.is(got[k], v), `value ${k}: ${got[k]} vs ${v}`));
});

test('decodeF32 and decodeU8 of the empty string are empty', () => {
  assert.equal(core.decodeF32('').length, 0);
  assert.equal(core.decodeU8('').length, 0);
  assert.ok(core.decodeU8('') instanceof Uint8Array);
});

test('decodeF32 rejects a length that is not a multiple of 4', () => {
  assert.throws(() => core.decodeF32(Buffer.from([1, 2, 3]).toString('base64')));
});

test('decodeU8 returns the bytes', () => {
  const bytes = [0, 1, 1, 0, 255, 7];
  assert.deepEqual(Array.from(core.decodeU8(Buffer.from(bytes).toString('base64'))), bytes);
});

test('frameIndex inside, at frames, clamped and at the last frame', () => {
  const times = Float32Array.from([0, 0.5, 1, 1.5, 2]);
  assert.deepEqual(core.frameIndex(times, 0.75), { i: 1, frac: 0.5 });
  assert.deepEqual(core.frameIndex(times, 1), { i: 2, frac: 0 });
  assert.deepEqual(core.frameIndex(times, 0), { i: 0, frac: 0 });
  assert.deepEqual(core.frameIndex(times, -3), { i: 0, frac: 0 });
  assert.deepEqual(core.frameIndex(times, 2), { i: 4, frac: 0 });
  assert.deepEqual(core.frameIndex(times, 9), { i: 4, frac: 0 });
  const r = core.frameIndex(times, 1.9);
  assert.equal(r.i, 3);
  close(r.frac, 0.8, 1e-12);
  assert.deepEqual(core.frameIndex(Float32Array.from([0.25]), 1), { i: 0, frac: 0 });
  assert.deepEqual(core.frameIndex(new Float32Array(0), 1), { i: 0, frac: 0 });
  assert.deepEqual(core.frameIndex(times, NaN), { i: 0, frac: 0 });
});

test('frameIndex on 60 fps float32 times finds every frame', () => {
  const n = 181;
  const times = new Float32Array(n);
  for (let k = 0; k < n; k++) times[k] = k / 60;
  for (let k = 0; k < n; k++) {
    const r = core.frameIndex(times, times[k]);
    assert.equal(r.i, k);
    assert.equal(r.frac, 0);
    if (k + 1 < n) {
      const m = core.frameIndex(times, (times[k] + times[k + 1]) / 2);
      assert.equal(m.i, k);
      close(m.frac, 0.5, 1e-6);
    }
  }
});

test('lerpRow interpolates between rows and copies the last row', () => {
  const a = Float32Array.from([0, 10, 2, 20, 4, 40]); // 3 rows x 2
  assert.deepEqual(Array.from(core.lerpRow(a, 2, 0, 0.5, new Float64Array(2))), [1, 15]);
  assert.deepEqual(Array.from(core.lerpRow(a, 2, 1, 0.25, [0, 0])), [2.5, 25]);
  assert.deepEqual(Array.from(core.lerpRow(a, 2, 1, 0, [0, 0])), [2, 20]);
  assert.deepEqual(Array.from(core.lerpRow(a, 2, 2, 0.7, [0, 0])), [4, 40]);
  const out = [9, 9];
  assert.equal(core.lerpRow(a, 2, 0, 0, out), out);
});

const I3 = [1, 0, 0, 0, 1, 0, 0, 0, 1];

test('forwardKinematics of a planar 2-link arm', () => {
  const l1 = 0.3, l2 = 0.2;
  const chain = {
    joints: [
      { origin: [0, 0, 0], rotation: I3, axis: [0, 0, 1] },
      { origin: [l1, 0, 0], rotation: I3, axis: [0, 0, 1] },
    ],
    tool: [l2, 0, 0],
  };
  for (const [q1, q2] of [[0, 0], [0.3, -1.1], [2.5, 0.7], [-1.2, 3.0]]) {
    const pts = core.forwardKinematics(chain, [q1, q2]);
    closePoints(pts, [
      [0, 0, 0],
      [0, 0, 0],
      [l1 * Math.cos(q1), l1 * Math.sin(q1), 0],
      [l1 * Math.cos(q1) + l2 * Math.cos(q1 + q2), l1 * Math.sin(q1) + l2 * Math.sin(q1 + q2), 0],
    ], 1e-15);
  }
});

test('forwardKinematics with a fixed rotation and axes off z', () => {
  // joint 1 about z; joint 2 sits 0.1 up and its frame is turned +90 deg about x, so its axis
  // z (local) is world -y; the tool is 0.2 along the local x.
  const rotX90 = [1, 0, 0, 0, 0, -1, 0, 1, 0];
  const chain = {
    joints: [
      { origin: [0, 0, 0], rotation: I3, axis: [0, 0, 1] },
      { origin: [0, 0, 0.1], rotation: rotX90, axis: [0, 0, 1] },
    ],
    tool: [0.2, 0, 0],
  };
  const q1 = 0.4, q2 = 0.9;
  // after joint 2 the tool direction in joint-1 frame: rotation about -y by q2 of x:
  // (cos q2, 0, sin q2); then turned by q1 about z
  const d = [Math.cos(q2) * Math.cos(q1), Math.cos(q2) * Math.sin(q1), Math.sin(q2)];
  closePoints(core.forwardKinematics(chain, [q1, q2]), [
    [0, 0, 0], [0, 0, 0], [0, 0, 0.1], [0.2 * d[0], 0.2 * d[1], 0.1 + 0.2 * d[2]],
  ], 1e-15);
  // a joint about -y directly (as the hand-writing arm): same answer
  const chain2 = {
    joints: [
      { origin: [0, 0, 0], rotation: I3, axis: [0, 0, 1] },
      { origin: [0, 0, 0.1], rotation: I3, axis: [0, -1, 0] },
    ],
    tool: [0.2, 0, 0],
  };
  closePoints(core.forwardKinematics(chain2, [q1, q2]), core.forwardKinematics(chain, [q1, q2]), 1e-15);
  // the fixed rotation also turns the next origin
  const chain3 = {
    joints: [{ origin: [0, 0, 0], rotation: rotX90, axis: [1, 0, 0] }, { origin: [0, 0.1, 0], rotation: I3, axis: [0, 0, 1] }],
    tool: [0, 0, 0],
  };
  closePoints(core.forwardKinematics(chain3, [0, 0]), [[0, 0, 0], [0, 0, 0], [0, 0, 0.1], [0, 0, 0.1]], 1e-15);
});

test('axisRotation is a rotation about the axis', () => {
  const a = [1 / Math.sqrt(3), 1 / Math.sqrt(3), 1 / Math.sqrt(3)];
  const R = core.axisRotation(a, (2 * Math.PI) / 3); // cycles x -> y -> z
  closePoints([R.slice(0, 3), R.slice(3, 6), R.slice(6, 9)], [[0, 0, 1], [1, 0, 0], [0, 1, 0]], 1e-15);
});

test('parseHash', () => {
  assert.deepEqual(core.parseHash('#trial=3&t=1.25'), { trial: 3, t: 1.25, all: false });
  assert.deepEqual(core.parseHash('trial=3&t=1.25'), { trial: 3, t: 1.25, all: false });
  assert.deepEqual(core.parseHash('#trial=all&t=0.5'), { trial: null, t: 0.5, all: true });
  assert.deepEqual(core.parseHash('#t=2&foo=bar&trial=10'), { trial: 10, t: 2, all: false });
  assert.deepEqual(core.parseHash('#t=.5'), { trial: null, t: 0.5, all: false });
  assert.deepEqual(core.parseHash(''), { trial: null, t: null, all: false });
  assert.deepEqual(core.parseHash('#'), { trial: null, t: null, all: false });
  assert.deepEqual(core.parseHash('#trial=x&t=abc'), { trial: null, t: null, all: false });
  assert.deepEqual(core.parseHash('#trial=1.5&t=1e400'), { trial: null, t: null, all: false });
  assert.deepEqual(core.parseHash('#%zz=1&trial=%'), { trial: null, t: null, all: false });
  assert.deepEqual(core.parseHash(undefined), { trial: null, t: null, all: false });
  assert.deepEqual(core.parseHash('#garbage'), { trial: null, t: null, all: false });
});

test('view3d', () => {
  const v0 = core.view3d(0, 0);
  closePoints([v0([1, 2, 3])], [[1, 3, 2]], 1e-15);
  const top = core.view3d(0, Math.PI / 2); // from above: y is up on the screen
  closePoints([top([1, 2, 3])], [[1, 2, -3]], 1e-15);
  const turned = core.view3d(Math.PI / 2, 0); // yaw 90 deg: world y points left
  closePoints([turned([0, 1, 0])], [[-1, 0, 0]], 1e-15);
});

test('fitBox maps with equal scales, centred, y up', () => {
  const f = core.fitBox([[0, 0], [2, 1]], 220, 220, 10);
  assert.equal(f.scale, 100);
  const px = (p) => [f.ox + f.scale * p[0], f.oy - f.scale * p[1]];
  closePoints([px([0, 0]), px([2, 1])], [[10, 160], [210, 60]], 1e-12);
  const one = core.fitBox([[1, 1]], 100, 50, 0);
  closePoints([[one.ox + one.scale, one.oy - one.scale]], [[50, 25]], 1e-12);
  const line = core.fitBox([[0, 0], [0, 2]], 100, 100, 0);
  assert.equal(line.scale, 50);
});

test('statusText', () => {
  assert.equal(core.statusText(3, 1.25, 3, false), 'trial 3 \u00b7 t = 1.250 s of 3.000 s');
  assert.equal(core.statusText(null, 0.5, 3, true), 'all trials \u00b7 t = 0.500 s of 3.000 s');
});

test('digest is FNV-1a 32', () => {
  assert.equal(core.digest('hello'), '4f9f2cab');
  assert.equal(core.digest(''), '811c9dc5');
  assert.notEqual(core.digest('data:image/png;base64,AAAA'), core.digest('data:image/png;base64,AAAB'));
  const fnvBytes = (bytes) => {
    let h = 0x811c9dc5;
    for (const b of bytes) h = Math.imul(h ^ b, 0x01000193);
    return (h >>> 0).toString(16).padStart(8, '0');
  };
  for (const s of ['\u00e9t\u00e9', '\u03bb_d \u00b7 \u2713', 'pen \ud83d\udd8a']) {
    assert.equal(core.digest(s), fnvBytes(Buffer.from(s, 'utf8')), s);
  }
});

// ---------------------------------------------------------------------------------------------
// cases written by the Rust side
const fixturePath = process.env.TASKILC_PLAYER_FIXTURE;
const skip = fixturePath ? false : 'TASKILC_PLAYER_FIXTURE is not set (the Rust side writes the fixture)';
const fixture = fixturePath ? JSON.parse(fs.readFileSync(fixturePath, 'utf8')) : {};

test('fixture: forward kinematics agrees with Rust to 1e-12', { skip }, () => {
  const cases = fixture.fk || [];
  assert.ok(cases.length > 0, 'no fk cases in the fixture');
  cases.forEach((c, k) => {
    const got = core.forwardKinematics(c.chain, c.q);
    assert.equal(got.length, c.points.length, `case ${k}: number of points`);
    got.forEach((p, m) => p.forEach((v, d) =>
      close(v, c.points[m][d], 1e-12, `fk case ${k} point ${m}[${d}]`)));
  });
});

test('fixture: float32 decoding is exact', { skip }, () => {
  const cases = fixture.f32 || [];
  assert.ok(cases.length > 0, 'no f32 cases in the fixture');
  cases.forEach((c, k) => {
    const got = core.decodeF32(c.b64);
    assert.equal(got.length, c.values.length, `f32 case ${k}: length`);
    c.values.forEach((v, m) => assert.ok(got[m] === v, `f32 case ${k} value ${m}: ${got[m]} vs ${v}`));
  });
});

test('fixture: frame lookup', { skip }, () => {
  const cases = fixture.frames || [];
  assert.ok(cases.length > 0, 'no frames cases in the fixture');
  cases.forEach((c, k) => {
    const r = core.frameIndex(core.decodeF32(c.times_b64), c.t);
    assert.equal(r.i, c.i, `frames case ${k} (t = ${c.t}): i`);
    close(r.frac, c.frac, 1e-6, `frames case ${k} (t = ${c.t}): frac`);
  });
});
