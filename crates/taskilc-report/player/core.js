/* taskilc player: pure functions (no DOM). Works as a browser script (window.TaskilcCore)
 * and as a node module (require). */
(function (root) {
  'use strict';

  // base64 -> bytes: atob in browsers, Buffer in node
  function b64bytes(b64) {
    if (!b64) return new Uint8Array(0);
    if (typeof Buffer === 'function') {
      const b = Buffer.from(b64, 'base64');
      const out = new Uint8Array(b.length);
      out.set(b);
      return out;
    }
    const s = atob(String(b64).replace(/\s+/g, ''));
    const out = new Uint8Array(s.length);
    for (let k = 0; k < s.length; k++) out[k] = s.charCodeAt(k);
    return out;
  }

  const littleEndian = new Uint8Array(new Uint16Array([1]).buffer)[0] === 1;

  /** base64 of little-endian float32 values -> Float32Array (own, aligned buffer). */
  function decodeF32(b64) {
    const bytes = b64bytes(b64);
    if (bytes.length % 4 !== 0) throw new Error('decodeF32: ' + bytes.length + ' bytes is not a multiple of 4');
    const n = bytes.length / 4;
    if (littleEndian) return new Float32Array(bytes.buffer, 0, n);
    const dv = new DataView(bytes.buffer);
    const out = new Float32Array(n);
    for (let k = 0; k < n; k++) out[k] = dv.getFloat32(4 * k, true);
    return out;
  }

  /** base64 of bytes -> Uint8Array. */
  function decodeU8(b64) {
    return b64bytes(b64);
  }

  /** The frame at or before t (t clamped to the frame times) and the fraction to the next one. */
  function frameIndex(times, t) {
    const n = times.length;
    if (n === 0) return { i: 0, frac: 0 };
    if (!(t > times[0])) return { i: 0, frac: 0 }; // also NaN
    if (t >= times[n - 1]) return { i: n - 1, frac: 0 };
    let lo = 0, hi = n - 1; // times[lo] <= t < times[hi]
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (times[mid] <= t) lo = mid; else hi = mid;
    }
    const dt = times[hi] - times[lo];
    let frac = dt > 0 ? (t - times[lo]) / dt : 0;
    if (!(frac >= 0)) frac = 0;
    if (frac >= 1) return { i: hi, frac: 0 };
    return { i: lo, frac: frac };
  }

  /** Row i of a row-major array of `width` columns, linearly interpolated towards row i+1. */
  function lerpRow(array, width, i, frac, out) {
    const rows = Math.floor(array.length / width);
    if (!out) out = new Float64Array(width);
    if (rows === 0) { for (let c = 0; c < width; c++) out[c] = NaN; return out; }
    if (i > rows - 1) i = rows - 1;
    if (i < 0) i = 0;
    const a = i * width;
    if (i >= rows - 1 || !(frac > 0)) {
      for (let c = 0; c < width; c++) out[c] = array[a + c];
    } else {
      const b = a + width;
      for (let c = 0; c < width; c++) out[c] = array[a + c] + frac * (array[b + c] - array[a + c]);
    }
    return out;
  }

  // 3x3 row-major helpers
  function matmul(A, B) {
    const C = new Array(9);
    for (let r = 0; r < 3; r++) {
      for (let c = 0; c < 3; c++) {
        C[3 * r + c] = A[3 * r] * B[c] + A[3 * r + 1] * B[3 + c] + A[3 * r + 2] * B[6 + c];
      }
    }
    return C;
  }
  function matvec(A, v) {
    return [
      A[0] * v[0] + A[1] * v[1] + A[2] * v[2],
      A[3] * v[0] + A[4] * v[1] + A[5] * v[2],
      A[6] * v[0] + A[7] * v[1] + A[8] * v[2],
    ];
  }
  /** Rotation by angle q about the unit axis a (Rodrigues), row-major. */
  function axisRotation(a, q) {
    const s = Math.sin(q), c = Math.cos(q), t = 1 - c;
    const x = a[0], y = a[1], z = a[2];
    return [
      c + t * x * x, t * x * y - s * z, t * x * z + s * y,
      t * x * y + s * z, c + t * y * y, t * y * z - s * x,
      t * x * z - s * y, t * y * z + s * x, c + t * z * z,
    ];
  }

  /** World points of the chain at joint angles q: [base, p_1, ..., p_n, tool]. */
  function forwardKinematics(chain, q) {
    let R = [1, 0, 0, 0, 1, 0, 0, 0, 1];
    let p = [0, 0, 0];
    const pts = [[0, 0, 0]];
    const joints = chain.joints || [];
    for (let i = 0; i < joints.length; i++) {
      const j = joints[i];
      const o = matvec(R, j.origin);
      p = [p[0] + o[0], p[1] + o[1], p[2] + o[2]];
      pts.push(p);
      R = matmul(matmul(R, j.rotation || [1, 0, 0, 0, 1, 0, 0, 0, 1]), axisRotation(j.axis, +q[i] || 0));
    }
    const tv = matvec(R, chain.tool || [0, 0, 0]);
    pts.push([p[0] + tv[0], p[1] + tv[1], p[2] + tv[2]]);
    return pts;
  }

  /** URL fragment "#trial=3&t=1.25" / "#trial=all" -> {trial, t, all}; garbage -> nulls. */
  function parseHash(hash) {
    const res = { trial: null, t: null, all: false };
    if (typeof hash !== 'string') return res;
    const s = hash.charAt(0) === '#' ? hash.slice(1) : hash;
    for (const part of s.split(/[&;]/)) {
      const eq = part.indexOf('=');
      if (eq < 0) continue;
      let key, val;
      try {
        key = decodeURIComponent(part.slice(0, eq)).trim().toLowerCase();
        val = decodeURIComponent(part.slice(eq + 1).replace(/\+/g, ' ')).trim();
      } catch (e) { continue; }
      if (key === 'trial') {
        if (val.toLowerCase() === 'all') { res.all = true; res.trial = null; }
        else if (/^[+-]?\d+(\.0*)?$/.test(val)) { res.trial = Number(val); res.all = false; }
      } else if (key === 't') {
        if (/^[+-]?(\d+\.?\d*|\.\d+)(e[+-]?\d+)?$/i.test(val)) {
          const t = Number(val);
          if (isFinite(t)) res.t = t;
        }
      }
    }
    return res;
  }

  /** Orthographic orbit view: yaw about world z, then pitch about the screen horizontal.
   * Returns p -> [u (right), v (up), depth (away from the viewer)]. yaw = pitch = 0 looks
   * along +y with x to the right and z up; pitch > 0 looks down from above. */
  function view3d(yaw, pitch) {
    const cy = Math.cos(yaw), sy = Math.sin(yaw), cp = Math.cos(pitch), sp = Math.sin(pitch);
    return function (p) {
      const x1 = cy * p[0] - sy * p[1];
      const y1 = sy * p[0] + cy * p[1];
      const z = p[2];
      return [x1, cp * z + sp * y1, cp * y1 - sp * z];
    };
  }

  /** Equal-scale map of world points [[x, y], ...] into a width x height pixel box (y up in the
   * world, down on screen), centred: pixel = (ox + scale x, oy - scale y). */
  function fitBox(points2d, width, height, margin) {
    margin = margin || 0;
    let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
    for (const p of points2d) {
      const x = p[0], y = p[1];
      if (!isFinite(x) || !isFinite(y)) continue;
      if (x < x0) x0 = x;
      if (x > x1) x1 = x;
      if (y < y0) y0 = y;
      if (y > y1) y1 = y;
    }
    if (x0 > x1) { x0 = x1 = 0; y0 = y1 = 0; }
    const w = Math.max(width - 2 * margin, 1), h = Math.max(height - 2 * margin, 1);
    const dx = x1 - x0, dy = y1 - y0;
    let scale;
    if (dx <= 0 && dy <= 0) scale = 1;
    else scale = Math.min(dx > 0 ? w / dx : Infinity, dy > 0 ? h / dy : Infinity);
    return {
      scale: scale,
      ox: width / 2 - scale * (x0 + x1) / 2,
      oy: height / 2 + scale * (y0 + y1) / 2,
    };
  }

  /** "trial 3 · t = 1.250 s of 3.000 s" or "all trials · t = ...". */
  function statusText(trial, t, tEnd, all) {
    const head = all ? 'all trials' : 'trial ' + trial;
    return head + ' \u00b7 t = ' + Number(t).toFixed(3) + ' s of ' + Number(tEnd).toFixed(3) + ' s';
  }

  /** FNV-1a 32-bit of the UTF-8 bytes of a string, 8 hex digits. */
  function digest(str) {
    const s = String(str);
    let h = 0x811c9dc5;
    const bytes = /^[\x00-\x7f]*$/.test(s) ? null : new TextEncoder().encode(s);
    const n = bytes ? bytes.length : s.length;
    for (let k = 0; k < n; k++) h = Math.imul(h ^ (bytes ? bytes[k] : s.charCodeAt(k)), 0x01000193);
    return (h >>> 0).toString(16).padStart(8, '0');
  }

  const core = {
    decodeF32, decodeU8, frameIndex, lerpRow, forwardKinematics, axisRotation,
    parseHash, view3d, fitBox, statusText, digest,
  };
  if (typeof module === 'object' && module.exports) module.exports = core;
  else root.TaskilcCore = core;
})(typeof globalThis !== 'undefined' ? globalThis : this);
