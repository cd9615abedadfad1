/* taskilc player: the page. Reads the JSON in #taskilc-data, builds the player inside
 * #taskilc-player and draws the requested frame synchronously (headless --dump-dom never runs
 * requestAnimationFrame). Playback: one trial stops at its end (play again restarts it); "all
 * trials overlaid" loops. Needs TaskilcCore (core.js) loaded before it. */
(function () {
'use strict';
const doc = document;
const rootEl = doc.getElementById('taskilc-player') || doc.body;
const errPre = doc.createElement('pre');
errPre.id = 'taskilc-errors';
errPre.hidden = true;
rootEl.appendChild(errPre);
function reportError(msg) {
  errPre.textContent += (errPre.textContent ? '\n' : '') + msg;
  errPre.hidden = false;
}
window.addEventListener('error', (e) => {
  const message = e.message || (e.error && e.error.message) || 'unknown';
  // the browser's note that a resize was put off to the next frame is not an error
  if (/ResizeObserver loop/.test(message)) return;
  reportError('error: ' + message);
});
window.addEventListener('unhandledrejection', (e) => reportError('error: ' + String(e.reason)));
try { main(); } catch (e) { reportError('error: ' + ((e && e.stack) || String(e))); }

function main() {
  const C = window.TaskilcCore;
  if (!C) throw new Error('TaskilcCore (core.js) is missing');
  const PALETTE = ['#d62728', '#1f77b4', '#2ca02c', '#9467bd', '#ff7f0e', '#17becf', '#8c564b', '#e377c2', '#7f7f7f', '#8c8c00'];
  const FONT = 'system-ui, -apple-system, "Segoe UI", Roboto, sans-serif';
  const data = JSON.parse(doc.getElementById('taskilc-data').textContent);

  // --- data
  const times = C.decodeF32(data.times);
  const N = times.length;
  if (N === 0) throw new Error('the run has no frames');
  const t0 = times[0], tLast = times[N - 1];
  const tEnd = isFinite(data.t_end_s) ? +data.t_end_s : tLast;
  const desired = C.decodeF32(data.desired);
  const penDown = data.pen_down ? C.decodeU8(data.pen_down) : null;
  const chain = data.chain;
  const dof = data.dof || chain.joints.length;
  const planar = !!data.planar;
  const paperZ = data.paper_height_m == null ? null : +data.paper_height_m;
  const contactExp = paperZ !== null;
  const trials = (data.trials || []).map((tr, k) => ({
    trial: tr.trial, rms: tr.rms_error_m, color: PALETTE[k % PALETTE.length],
    q: C.decodeF32(tr.q), x: C.decodeF32(tr.x),
    lambda: tr.lambda ? C.decodeF32(tr.lambda) : null,
    contact: tr.contact ? C.decodeU8(tr.contact) : null,
  }));
  const conv = (data.convergence || []).filter((c) => isFinite(c.trial));
  const hasForce = contactExp && trials.some((tr) => tr.lambda);
  let lamD = +data.lambda_d_n;
  let fMax = 2 * lamD;
  if (!(fMax > 0)) {
    fMax = 0;
    trials.forEach((tr) => { if (tr.lambda) tr.lambda.forEach((v) => { if (v > fMax) fMax = v; }); });
    fMax = fMax > 0 ? fMax * 1.1 : 1;
    lamD = NaN;
  }
  const q = new Float64Array(dof), xv = new Float64Array(3);
  const frameStep = N > 1 ? (tLast - t0) / (N - 1) : 1;

  // --- state
  const st = {
    sel: trials.length ? trials.length - 1 : -1, // index into trials, -1 = all overlaid
    t: tLast, playing: false, speed: 1, yaw: 0, pitch: 0.5,
  };
  // default orbit: the base on the left, the path to the right and a little behind
  let cx = 0, cy = 0;
  for (let k = 0; k < N; k++) { cx += desired[3 * k]; cy += desired[3 * k + 1]; }
  st.yaw = 0.6 - (cx * cx + cy * cy > 1e-12 ? Math.atan2(cy, cx) : 0);
  // writing on paper reads best from above and in front: x to the right, y away
  if (data.paper_height_m !== null && data.paper_height_m !== undefined) {
    st.yaw = 0;
    st.pitch = 0.9;
  }
  const yaw0 = st.yaw, pitch0 = st.pitch;

  // --- DOM
  function el(tag, attrs, kids) {
    const e = doc.createElement(tag);
    for (const k in attrs || {}) {
      if (k === 'text') e.textContent = attrs[k];
      else if (k === 'class') e.className = attrs[k];
      else e.setAttribute(k, attrs[k]);
    }
    (kids || []).forEach((c) => c && e.appendChild(c));
    return e;
  }
  const armCv = el('canvas', { id: 'taskilc-arm', class: 'tp-arm', role: 'img', 'aria-label': 'arm, desired path and endpoint trace' });
  const convCv = el('canvas', { id: 'taskilc-conv', class: 'tp-conv', role: 'img', 'aria-label': 'RMS error per trial' });
  const legend = el('div', { class: 'tp-legend' });
  const playBtn = el('button', { id: 'taskilc-play', type: 'button', class: 'tp-play', title: 'play / pause (space)' });
  const prevBtn = el('button', { type: 'button', class: 'tp-step', title: 'previous frame (\u2190)', 'aria-label': 'previous frame', text: '\u2039' });
  const nextBtn = el('button', { type: 'button', class: 'tp-step', title: 'next frame (\u2192)', 'aria-label': 'next frame', text: '\u203a' });
  const slider = el('input', {
    id: 'taskilc-time', type: 'range', class: 'tp-time', min: String(t0), max: String(tLast),
    step: 'any', 'aria-label': 'time (s)',
  });
  const speedSel = el('select', { id: 'taskilc-speed', 'aria-label': 'speed' });
  [0.25, 0.5, 1, 2, 4].forEach((s) => speedSel.appendChild(el('option', { value: String(s), text: s + '\u00d7' })));
  speedSel.value = '1';
  const trialSel = el('select', { id: 'taskilc-trial', 'aria-label': 'trial' });
  trials.forEach((tr, k) => trialSel.appendChild(el('option', {
    value: String(k), text: 'trial ' + tr.trial + (Number.isFinite(tr.rms) ? ' \u00b7 ' + fmtMm(tr.rms) : ''),
  })));
  trialSel.appendChild(el('option', { value: '-1', text: 'all trials overlaid' }));
  const status = el('output', { id: 'taskilc-status', class: 'tp-status', 'aria-live': 'off' });

  const meta = [
    dof + ' joints', planar ? 'planar' : 'spatial', 'task ' + (data.task || []).join(', '),
    conv.length + ' trials, ' + (Number.isFinite(data.recorded) ? data.recorded : trials.length) + ' recorded',
  ];
  if (data.note) meta.push(data.note);
  if (contactExp) meta.push('paper z = ' + paperZ.toFixed(3) + ' m');
  if (isFinite(lamD)) meta.push('\u03bb_d = ' + lamD.toFixed(2) + ' N');
  const armBox = el('figure', { class: 'tp-armbox' }, [armCv, legend]);
  const convBox = el('figure', { class: 'tp-convbox' }, [convCv,
    el('figcaption', { text: 'RMS tracking error per trial (log scale)' })]);
  const ui = el('div', { class: 'tp-wrap' }, [
    el('header', { class: 'tp-head' }, [
      el('h1', { text: data.title || 'taskilc run' }),
      data.subtitle ? el('p', { class: 'tp-sub', text: data.subtitle }) : null,
      el('p', { class: 'tp-meta', text: meta.join(' \u00b7 ') }),
    ]),
    el('div', { class: 'tp-body' }, [armBox, convBox]),
    el('div', { class: 'tp-controls' }, [
      playBtn,
      el('div', { class: 'tp-scrub' }, [prevBtn, slider, nextBtn]),
      el('label', { class: 'tp-field' }, [doc.createTextNode('speed '), speedSel]),
      el('label', { class: 'tp-field' }, [doc.createTextNode('show '), trialSel]),
      status,
    ]),
    el('p', { class: 'tp-hint', text: 'space: play / pause \u00b7 \u2190 \u2192: step a frame' +
      (planar ? '' : ' \u00b7 drag the drawing to orbit, double-click to reset') + ' \u00b7 click a dot on the right to pick a trial' }),
  ]);
  rootEl.insertBefore(ui, errPre);
  if (!planar) armCv.classList.add('tp-orbit');

  function fmtMm(m) {
    const mm = m * 1000;
    return (mm >= 10 ? mm.toFixed(1) : mm >= 1 ? mm.toFixed(2) : mm.toPrecision(2)) + ' mm';
  }

  // --- geometry
  function fkAt(tr, i, frac) {
    C.lerpRow(tr.q, dof, i, frac, q);
    return C.forwardKinematics(chain, q);
  }
  // every point the drawing may show (desired, traces, the arm at its recorded postures)
  const allPts = [[0, 0, 0]];
  for (let k = 0; k < N; k++) allPts.push([desired[3 * k], desired[3 * k + 1], desired[3 * k + 2]]);
  const pathPts = allPts.slice(1);
  const stride = Math.max(1, Math.floor(N / 300));
  trials.forEach((tr) => {
    for (let k = 0; k < N; k++) pathPts.push([tr.x[3 * k], tr.x[3 * k + 1], tr.x[3 * k + 2]]);
    for (let k = 0; k < N; k += stride) fkAt(tr, k, 0).forEach((p) => allPts.push(p));
    fkAt(tr, N - 1, 0).forEach((p) => allPts.push(p));
  });
  pathPts.slice(N).forEach((p) => allPts.push(p));
  function niceStep(span, n) {
    const raw = span / n, e = Math.pow(10, Math.floor(Math.log10(raw)));
    const f = raw / e;
    return (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * e;
  }
  function bbox(pts, pad) {
    let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
    pts.forEach((p) => {
      if (!isFinite(p[0]) || !isFinite(p[1])) return;
      x0 = Math.min(x0, p[0]); x1 = Math.max(x1, p[0]); y0 = Math.min(y0, p[1]); y1 = Math.max(y1, p[1]);
    });
    if (!(x1 >= x0)) { x0 = y0 = -0.1; x1 = y1 = 0.1; }
    const d = Math.max(pad * Math.max(x1 - x0, y1 - y0), 0.01);
    return { x0: x0 - d, x1: x1 + d, y0: y0 - d, y1: y1 + d };
  }
  // the sheet of paper (or a floor grid for spatial arms), snapped to a grid step
  const sheet = (function () {
    const b = contactExp ? bbox(pathPts, 0.15) : bbox(allPts, 0.08);
    const step = niceStep(Math.max(b.x1 - b.x0, b.y1 - b.y0), 10);
    const r = {
      x0: Math.floor(b.x0 / step) * step, x1: Math.ceil(b.x1 / step) * step,
      y0: Math.floor(b.y0 / step) * step, y1: Math.ceil(b.y1 / step) * step,
      z: contactExp ? paperZ : 0, step: step,
    };
    return r;
  })();
  if (contactExp || !planar) {
    [[sheet.x0, sheet.y0], [sheet.x1, sheet.y0], [sheet.x0, sheet.y1], [sheet.x1, sheet.y1]]
      .forEach((c) => allPts.push([c[0], c[1], sheet.z]));
  }

  // --- canvases
  const dpr = () => Math.max(1, Math.min(window.devicePixelRatio || 1, 3));
  function sizeCanvas(cv, w, h) {
    const r = dpr();
    cv.style.height = h + 'px';
    cv.width = Math.round(w * r);
    cv.height = Math.round(h * r);
    const ctx = cv.getContext('2d');
    ctx.setTransform(r, 0, 0, r, 0, 0);
    return ctx;
  }
  let armCtx, convCtx, AW = 0, AH = 0, CW = 0, CH = 0, fit = null, fitKey = '';
  const bwAll = trials.length <= 5 ? 7 : 4; // force bars in "all trials" mode
  const barW = hasForce ? Math.max(62, 48 + trials.length * (bwAll + 2)) : 0;
  const MARGIN = 26;
  const widths = () => [Math.floor(armCv.clientWidth || armBox.clientWidth || 600), Math.floor(convCv.clientWidth || convBox.clientWidth || 300)];
  function layout() {
    // sizing the canvases may bring a scrollbar and rewrap the boxes: measure until it settles
    for (let pass = 0; pass < 3; pass++) {
      const [aw, cw] = widths();
      if (pass && aw === AW && cw === CW) break;
      AW = Math.max(200, aw);
      const maxH = Math.max(260, Math.min(680, 0.78 * (window.innerHeight || 800)));
      if (planar) {
        const b = bbox(allPts, 0);
        const aspect = (b.y1 - b.y0) / Math.max(b.x1 - b.x0, 1e-9);
        AH = Math.round(Math.min(maxH, Math.max(240, (AW - barW - 2 * MARGIN) * aspect + 2 * MARGIN + 20)));
      } else {
        AH = Math.round(Math.min(maxH, Math.max(260, 0.72 * AW)));
      }
      armCtx = sizeCanvas(armCv, AW, AH);
      CW = Math.max(180, cw);
      CH = Math.round(Math.min(300, Math.max(170, 0.62 * CW)));
      convCtx = sizeCanvas(convCv, CW, CH);
    }
    fitKey = '';
    convKey = '';
  }
  function project() {
    const key = AW + 'x' + AH + ':' + (planar ? '' : st.yaw.toFixed(4) + ',' + st.pitch.toFixed(4));
    if (key === fitKey) return fit;
    const v = planar ? (p) => [p[0], p[1], 0] : C.view3d(st.yaw, st.pitch);
    const f = C.fitBox(allPts.map(v), AW - barW, AH - 20, MARGIN);
    f.oy += 14; // leave the top line for the label
    fit = { f: f, v: v, P: (p) => { const w = v(p); return [f.ox + f.scale * w[0], f.oy - f.scale * w[1]]; } };
    fitKey = key;
    return fit;
  }

  // --- drawing helpers
  function runs(ctx, pts, keyOf, styles) {
    const n = pts.length;
    let k = 0;
    while (k < n - 1) {
      const key = keyOf(k);
      let m = k;
      while (m < n - 1 && keyOf(m) === key) m++;
      ctx.beginPath();
      ctx.moveTo(pts[k][0], pts[k][1]);
      for (let j = k + 1; j <= m; j++) ctx.lineTo(pts[j][0], pts[j][1]);
      styles[key](ctx);
      ctx.stroke();
      k = m;
    }
    ctx.setLineDash([]);
  }
  function poly(ctx, pts, close) {
    ctx.beginPath();
    pts.forEach((c, k) => (k ? ctx.lineTo(c[0], c[1]) : ctx.moveTo(c[0], c[1])));
    if (close) ctx.closePath();
  }
  function line(ctx, a, b) { ctx.beginPath(); ctx.moveTo(a[0], a[1]); ctx.lineTo(b[0], b[1]); ctx.stroke(); }
  function dot(ctx, p, r, fill, stroke, lw) {
    ctx.beginPath(); ctx.arc(p[0], p[1], r, 0, 2 * Math.PI);
    if (fill) { ctx.fillStyle = fill; ctx.fill(); }
    if (stroke) { ctx.strokeStyle = stroke; ctx.lineWidth = lw || 1; ctx.stroke(); }
  }
  function text(ctx, s, x, y, color, align, base, size, weight) {
    ctx.font = (weight || '') + ' ' + (size || 12) + 'px ' + FONT;
    ctx.fillStyle = color || '#333';
    ctx.textAlign = align || 'left';
    ctx.textBaseline = base || 'alphabetic';
    ctx.fillText(s, x, y);
  }
  function rgb(h) { return [1, 3, 5].map((k) => parseInt(h.slice(k, k + 2), 16)); }
  const RAMP = [rgb('#fde68a'), rgb('#f59e0b'), rgb('#b91c1c')];
  function forceColor(lam, on) {
    if (!on || !(lam > 0)) return '#9a9a9a';
    let s = Math.min(1, lam / fMax) * 2;
    const k = s >= 1 ? 1 : 0;
    s -= k;
    const a = RAMP[k], b = RAMP[k + 1];
    return 'rgb(' + [0, 1, 2].map((c) => Math.round(a[c] + s * (b[c] - a[c]))).join(',') + ')';
  }
  function arrow(ctx, a, b, color, label) {
    ctx.strokeStyle = color; ctx.fillStyle = color; ctx.lineWidth = 1.5;
    line(ctx, a, b);
    const dx = b[0] - a[0], dy = b[1] - a[1], L = Math.hypot(dx, dy);
    if (L < 4) return;
    const ux = dx / L, uy = dy / L;
    ctx.beginPath();
    ctx.moveTo(b[0], b[1]);
    ctx.lineTo(b[0] - 7 * ux - 3.5 * uy, b[1] - 7 * uy + 3.5 * ux);
    ctx.lineTo(b[0] - 7 * ux + 3.5 * uy, b[1] - 7 * uy - 3.5 * ux);
    ctx.closePath(); ctx.fill();
    text(ctx, label, b[0] + 9 * ux, b[1] + 9 * uy, color, 'center', 'middle', 12, 'bold');
  }

  // --- the arm view
  function drawSheet(ctx, P) {
    const s = sheet, z = s.z;
    const corners = [[s.x0, s.y0, z], [s.x1, s.y0, z], [s.x1, s.y1, z], [s.x0, s.y1, z]].map(P);
    poly(ctx, corners, true);
    if (contactExp) { ctx.fillStyle = '#fbf7ea'; ctx.fill(); }
    ctx.strokeStyle = contactExp ? '#e8dfc6' : '#ececec';
    ctx.lineWidth = 1;
    const eps = s.step * 1e-6;
    for (let x = s.x0; x <= s.x1 + eps; x += s.step) line(ctx, P([x, s.y0, z]), P([x, s.y1, z]));
    for (let y = s.y0; y <= s.y1 + eps; y += s.step) line(ctx, P([s.x0, y, z]), P([s.x1, y, z]));
    poly(ctx, corners, true);
    ctx.strokeStyle = contactExp ? '#cbbb90' : '#d8d8d8';
    ctx.stroke();
  }
  function drawAxes(ctx, P, scale) {
    const L = 40 / scale; // about 40 px long; spatial: at a corner of the sheet, off the arm
    const c = planar ? [0, 0, 0] : [sheet.x0, sheet.y0, sheet.z], o = P(c);
    arrow(ctx, o, P([c[0] + L, c[1], c[2]]), '#b0413e', 'x');
    arrow(ctx, o, P([c[0], c[1] + L, c[2]]), '#3d8b3d', 'y');
    if (!planar) arrow(ctx, o, P([c[0], c[1], c[2] + L]), '#3b5ba5', 'z');
  }
  function drawBase(ctx, P, scale) {
    const b = P([0, 0, 0]);
    if (planar) {
      ctx.fillStyle = '#8a8a8a'; ctx.strokeStyle = '#333'; ctx.lineWidth = 1.5;
      ctx.beginPath(); ctx.rect(b[0] - 9, b[1] - 9, 18, 18); ctx.fill(); ctx.stroke();
      dot(ctx, b, 4, '#fff', '#333', 1.5);
    } else {
      const r = 12 / scale, ring = [];
      for (let k = 0; k < 32; k++) ring.push(P([r * Math.cos(k * Math.PI / 16), r * Math.sin(k * Math.PI / 16), 0]));
      poly(ctx, ring, true);
      ctx.fillStyle = '#9a9a9a'; ctx.fill();
      ctx.strokeStyle = '#444'; ctx.lineWidth = 1.5; ctx.stroke();
    }
  }
  function drawArmAt(ctx, pts, color, faint) {
    if (faint) {
      ctx.lineCap = 'round'; ctx.lineJoin = 'round';
      ctx.strokeStyle = color; ctx.globalAlpha = 0.55; ctx.lineWidth = 3.5;
      poly(ctx, pts); ctx.stroke();
      ctx.globalAlpha = 1;
      for (let k = 1; k < pts.length - 1; k++) dot(ctx, pts[k], 2.5, '#fff', color, 1.2);
      return;
    }
    ctx.lineCap = 'round'; ctx.lineJoin = 'round';
    const last = pts.length - 2; // the tool segment is drawn thinner (the pen)
    [['#2f2f2f', 9, 5], ['#707070', 5.5, 2.5]].forEach(([c, w, wt]) => {
      ctx.strokeStyle = c;
      for (let k = 0; k < pts.length - 1; k++) {
        ctx.lineWidth = k === last ? wt : w;
        line(ctx, pts[k], pts[k + 1]);
      }
    });
    for (let k = 1; k < pts.length - 1; k++) dot(ctx, pts[k], 4, '#fff', '#2f2f2f', 2);
  }
  function traceUpTo(tr, fi, P) {
    const pts = [];
    for (let k = 0; k <= fi.i; k++) pts.push(P([tr.x[3 * k], tr.x[3 * k + 1], tr.x[3 * k + 2]]));
    if (fi.frac > 0) { C.lerpRow(tr.x, 3, fi.i, fi.frac, xv); pts.push(P(xv)); }
    return pts;
  }
  function contactAt(tr, i) { return tr.contact ? tr.contact[Math.min(i, tr.contact.length - 1)] !== 0 : true; }
  function lambdaAt(tr, fi) {
    if (!tr.lambda) return NaN;
    const a = tr.lambda[fi.i], b = tr.lambda[Math.min(fi.i + 1, tr.lambda.length - 1)];
    return a + fi.frac * (b - a);
  }
  function drawTrace(ctx, tr, fi, P, width) {
    const pts = traceUpTo(tr, fi, P);
    runs(ctx, pts, (k) => (contactAt(tr, k) && contactAt(tr, k + 1) ? 'on' : 'air'), {
      on: (c) => { c.setLineDash([]); c.strokeStyle = tr.color; c.lineWidth = width; c.lineCap = 'round'; c.lineJoin = 'round'; },
      air: (c) => { c.setLineDash([5, 4]); c.strokeStyle = tr.color; c.lineWidth = width * 0.8; c.lineCap = 'butt'; },
    });
  }
  function drawForceBars(ctx, fi) {
    const shown = st.sel < 0 ? trials : [trials[st.sel]];
    const x0 = AW - barW + 14, top = 34, bot = AH - 34, h = bot - top;
    const bw = st.sel < 0 ? bwAll : 14, gap = 2;
    const y = (f) => bot - (Math.max(0, Math.min(f, fMax)) / fMax) * h;
    text(ctx, 'pen force', x0 - 4, 14, '#333', 'left', 'middle', 11, 'bold');
    text(ctx, '\u03bb (N)', x0 - 4, 26, '#666', 'left', 'middle', 11);
    const w = shown.length * (bw + gap) - gap;
    ctx.fillStyle = '#f3f3f3'; ctx.fillRect(x0, top, w, h);
    shown.forEach((tr, k) => {
      const lam = lambdaAt(tr, fi), on = contactAt(tr, fi.frac > 0.5 ? fi.i + 1 : fi.i);
      if (!(lam > 0)) return;
      ctx.fillStyle = st.sel < 0 ? tr.color : forceColor(lam, on);
      const yy = y(lam);
      ctx.fillRect(x0 + k * (bw + gap), yy, bw, bot - yy);
      if (lam > fMax) text(ctx, '\u25b2', x0 + k * (bw + gap) + bw / 2, top - 2, '#b91c1c', 'center', 'bottom', 9);
    });
    ctx.strokeStyle = '#999'; ctx.lineWidth = 1; ctx.strokeRect(x0 + 0.5, top + 0.5, w - 1, h - 1);
    const lx = x0 + w + 4;
    const ticks = isFinite(lamD) ? [[0, '0'], [lamD, lamD.toFixed(2)], [fMax, fMax.toFixed(2)]] : [[0, '0'], [fMax, fMax.toFixed(2)]];
    ticks.forEach(([f, s]) => text(ctx, s, lx, y(f), '#555', 'left', 'middle', 10));
    if (isFinite(lamD)) {
      ctx.strokeStyle = '#111'; ctx.lineWidth = 1.5; ctx.setLineDash([3, 2]);
      line(ctx, [x0 - 4, y(lamD)], [x0 + w + 2, y(lamD)]);
      ctx.setLineDash([]);
      text(ctx, '\u03bb_d', x0 - 6, y(lamD), '#111', 'right', 'middle', 10);
    }
    if (st.sel >= 0) {
      const lam = lambdaAt(shown[0], fi);
      text(ctx, isFinite(lam) ? lam.toFixed(2) + ' N' : '\u2013', x0 + bw / 2, bot + 14, '#333', 'center', 'middle', 11);
    }
  }
  function drawScaleBar(ctx, scale) {
    const step = niceStep(90 / scale, 1);
    const L = step * scale, x = 12, y = AH - 12;
    ctx.strokeStyle = '#444'; ctx.lineWidth = 1.5;
    line(ctx, [x, y], [x + L, y]); line(ctx, [x, y - 4], [x, y + 1]); line(ctx, [x + L, y - 4], [x + L, y + 1]);
    const s = step >= 1 ? step + ' m' : step >= 0.01 ? Math.round(step * 100) + ' cm' : Math.round(step * 1000) + ' mm';
    text(ctx, s, x + L + 6, y, '#444', 'left', 'middle', 11);
  }
  function drawArmView() {
    const ctx = armCtx, fi = C.frameIndex(times, st.t);
    const { f, P } = project();
    ctx.setTransform(dpr(), 0, 0, dpr(), 0, 0);
    ctx.fillStyle = '#fff'; ctx.fillRect(0, 0, AW, AH);
    // ground: paper or floor grid; axes
    if (contactExp || !planar) drawSheet(ctx, P);
    drawAxes(ctx, P, f.scale);
    drawBase(ctx, P, f.scale);
    // traces and arms
    const shown = st.sel < 0 ? trials.map((tr, k) => k) : [st.sel];
    shown.forEach((k) => drawTrace(ctx, trials[k], fi, P, st.sel < 0 ? 1.8 : 2.6));
    // desired path, over the traces (its dashes let them show)
    const dp = [];
    for (let k = 0; k < N; k++) dp.push(P([desired[3 * k], desired[3 * k + 1], desired[3 * k + 2]]));
    runs(ctx, dp, (k) => (!penDown || (penDown[k] && penDown[Math.min(k + 1, N - 1)]) ? 'down' : 'up'), {
      down: (c) => { c.setLineDash([7, 5]); c.strokeStyle = '#111'; c.lineWidth = 1.4; c.lineCap = 'butt'; },
      up: (c) => { c.setLineDash([1, 4]); c.strokeStyle = '#8c8c8c'; c.lineWidth = 1.8; c.lineCap = 'round'; },
    });
    dot(ctx, dp[0], 3.5, '#fff', '#111', 1.5); // start of the path
    shown.forEach((k) => {
      const tr = trials[k];
      const pts = fkAt(tr, fi.i, fi.frac).map(P);
      drawArmAt(ctx, pts, tr.color, st.sel < 0);
      const on = contactAt(tr, fi.frac > 0.5 ? fi.i + 1 : fi.i);
      const tip = pts[pts.length - 1];
      const fill = hasForce && tr.lambda && st.sel >= 0 ? forceColor(lambdaAt(tr, fi), on) : tr.color;
      dot(ctx, tip, st.sel < 0 ? 3.5 : 5.5, fill, '#222', 1.5);
    });
    if (hasForce) drawForceBars(ctx, fi);
    drawScaleBar(ctx, f.scale);
    // label: what is drawn
    const tr = st.sel >= 0 ? trials[st.sel] : null;
    let x = 10;
    if (tr) { dot(ctx, [x + 5, 13], 5, tr.color); x += 15; }
    const phase = st.t > (isFinite(data.motion_end_s) ? data.motion_end_s : Infinity) + 1e-9 ? '  (holding the end point)' : '';
    text(ctx, C.statusText(tr ? tr.trial : null, st.t, tEnd, !tr) + phase, x, 13, '#222', 'left', 'middle', 12);
  }

  // --- convergence
  let convKey = '', convMap = null;
  function drawConv() {
    const key = st.sel + ':' + CW + 'x' + CH;
    if (key === convKey) return;
    convKey = key;
    const ctx = convCtx;
    ctx.setTransform(dpr(), 0, 0, dpr(), 0, 0);
    ctx.fillStyle = '#fff'; ctx.fillRect(0, 0, CW, CH);
    const pts = conv.filter((c) => c.rms_error_m > 0 && isFinite(c.rms_error_m));
    const L = 48, R = 12, T = 30, B = 30, w = CW - L - R, h = CH - T - B;
    text(ctx, 'RMS error (mm)', 6, 10, '#333', 'left', 'middle', 11, 'bold');
    if (!pts.length) { text(ctx, 'no convergence data', CW / 2, CH / 2, '#888', 'center', 'middle'); return; }
    let lo = Infinity, hi = -Infinity, n0 = Infinity, n1 = -Infinity;
    pts.forEach((c) => {
      const l = Math.log10(c.rms_error_m);
      lo = Math.min(lo, l); hi = Math.max(hi, l); n0 = Math.min(n0, c.trial); n1 = Math.max(n1, c.trial);
    });
    const pad = Math.max(0.06 * (hi - lo), 0.15);
    lo -= pad; hi += pad;
    if (n1 === n0) { n0 -= 1; n1 += 1; }
    const X = (n) => L + 10 + ((n - n0) / (n1 - n0)) * (w - 20), Y = (l) => T + ((hi - l) / (hi - lo)) * h;
    // y grid: decades, with 2 and 5 when the range is short
    ctx.lineWidth = 1;
    const span = hi - lo, decades = Math.floor(hi) - Math.ceil(lo) + 1;
    for (let d = Math.floor(lo); d <= Math.ceil(hi); d++) {
      [1, 2, 3, 4, 5, 6, 7, 8, 9].forEach((m) => {
        const l = d + Math.log10(m);
        if (l < lo || l > hi) return;
        const major = m === 1, labelled = major || ((span < 1.6 || decades < 2) && (m === 2 || m === 5));
        if (!major && span > 4) return;
        ctx.strokeStyle = major ? '#dcdcdc' : '#f1f1f1';
        line(ctx, [L, Y(l)], [L + w, Y(l)]);
        if (labelled) {
          const v = m * Math.pow(10, d + 3); // mm
          text(ctx, v >= 1 ? String(+v.toPrecision(3)) : String(+v.toPrecision(1)), L - 5, Y(l), '#555', 'right', 'middle', 10);
        }
      });
    }
    // x ticks: trial numbers
    const xs = niceStep(Math.max(1, n1 - n0), Math.min(8, Math.max(2, Math.floor(w / 40))));
    const xstep = Math.max(1, Math.round(xs));
    for (let n = Math.ceil(n0 / xstep) * xstep; n <= n1; n += xstep) {
      if (n < 1 && n0 >= 0) continue;
      ctx.strokeStyle = '#999'; line(ctx, [X(n), T + h], [X(n), T + h + 4]);
      text(ctx, String(n), X(n), T + h + 13, '#555', 'center', 'middle', 10);
    }
    text(ctx, 'trial', L + w, CH - 5, '#555', 'right', 'alphabetic', 10);
    ctx.strokeStyle = '#999'; ctx.lineWidth = 1;
    line(ctx, [L, T], [L, T + h]); line(ctx, [L, T + h], [L + w, T + h]);
    // the curve
    ctx.strokeStyle = '#9a9a9a'; ctx.lineWidth = 1.5;
    ctx.beginPath();
    pts.forEach((c, k) => { const p = [X(c.trial), Y(Math.log10(c.rms_error_m))]; k ? ctx.lineTo(p[0], p[1]) : ctx.moveTo(p[0], p[1]); });
    ctx.stroke();
    convMap = [];
    pts.forEach((c) => dot(ctx, [X(c.trial), Y(Math.log10(c.rms_error_m))], 2.2, '#777'));
    trials.forEach((tr, k) => {
      const c = pts.find((p) => p.trial === tr.trial) || (tr.rms > 0 ? { trial: tr.trial, rms_error_m: tr.rms } : null);
      if (!c) return;
      const p = [X(c.trial), Y(Math.log10(c.rms_error_m))];
      convMap.push({ k: k, x: p[0], y: p[1] });
      dot(ctx, p, 3.6, tr.color);
      if (st.sel < 0 || st.sel === k) dot(ctx, p, st.sel < 0 ? 6 : 8, null, tr.color, st.sel < 0 ? 1.5 : 2.5);
      if (st.sel === k) {
        const right = p[0] < L + w * 0.6;
        text(ctx, 'trial ' + tr.trial + ': ' + fmtMm(c.rms_error_m), p[0] + (right ? 12 : -12), p[1] - 11, tr.color, right ? 'left' : 'right', 'middle', 11, 'bold');
      }
    });
  }

  // --- legend
  function swatch(style, label, color) {
    return el('span', { class: 'tp-li' }, [el('span', { class: 'tp-sw', style: style }),
      el('span', { text: label, style: color ? 'color:' + color : '' })]);
  }
  function buildLegend() {
    legend.textContent = '';
    legend.appendChild(swatch('border-top:2px dashed #111', 'desired path'));
    if (penDown) legend.appendChild(swatch('border-top:2px dotted #8c8c8c', 'travel move (pen up)'));
    if (st.sel >= 0) {
      const tr = trials[st.sel];
      legend.appendChild(swatch('border-top:3px solid ' + tr.color, 'trial ' + tr.trial + ' endpoint'));
    } else {
      trials.forEach((tr) => legend.appendChild(swatch('border-top:3px solid ' + tr.color, 'trial ' + tr.trial, tr.color)));
    }
    if (trials.some((tr) => tr.contact)) legend.appendChild(swatch('border-top:2px dashed #666', 'pen in the air'));
    if (hasForce && st.sel >= 0) legend.appendChild(swatch('height:10px;border-radius:5px;background:linear-gradient(90deg,#fde68a,#f59e0b,#b91c1c)', 'tip: force 0 \u2192 2\u03bb_d'));
  }

  // --- draw + state
  let lastDigest = 0;
  function draw() {
    drawArmView();
    drawConv();
    const tr = st.sel >= 0 ? trials[st.sel] : null;
    status.textContent = C.statusText(tr ? tr.trial : null, st.t, tEnd, !tr);
    status.value = status.textContent;
    if (!sliding) slider.value = String(st.t);
    playBtn.textContent = st.playing ? '\u275a\u275a pause' : '\u25b6 play';
    playBtn.setAttribute('aria-pressed', st.playing ? 'true' : 'false');
    doc.body.dataset.trial = tr ? String(tr.trial) : 'all';
    doc.body.dataset.t = st.t.toFixed(3);
    // the digest needs a PNG encoding (several ms): at once for the first picture (a page
    // captured at a seek position), then once the view has rested for 200 ms
    if (!lastDigest) {
      armCv.dataset.digest = C.digest(armCv.toDataURL());
      lastDigest = 1;
    } else {
      clearTimeout(digestTimer);
      digestTimer = setTimeout(() => { armCv.dataset.digest = C.digest(armCv.toDataURL()); }, 200);
    }
  }
  let digestTimer = 0;
  let pending = false;
  function requestDraw() {
    if (pending) return;
    pending = true;
    window.requestAnimationFrame(() => { pending = false; if (!st.playing) draw(); });
  }
  // the URL follows what is shown (debounced: replaceState is slow in some browsers)
  let hashTimer = 0;
  function writeHash() {
    clearTimeout(hashTimer);
    hashTimer = setTimeout(() => {
      const tr = st.sel >= 0 ? trials[st.sel] : null;
      const h = '#trial=' + (tr ? tr.trial : 'all') + '&t=' + st.t.toFixed(3);
      try { if (location.hash !== h) history.replaceState(null, '', h); } catch (e) { /* not allowed here */ }
    }, 300);
  }
  function clampT(t) { return Math.min(tLast, Math.max(t0, t)); }
  function select(k) {
    st.sel = k;
    trialSel.value = String(k);
    buildLegend();
  }

  // playback: real time x speed
  let raf = 0, lastTs = null;
  function tick(ts) {
    raf = 0;
    if (!st.playing) return;
    if (lastTs !== null) {
      st.t += Math.min(0.25, (ts - lastTs) / 1000) * st.speed;
      if (st.t >= tLast) {
        if (st.sel < 0 && tLast > t0) st.t = t0 + ((st.t - t0) % (tLast - t0)); // all trials: loop
        else { st.t = tLast; st.playing = false; }
      }
    }
    lastTs = ts;
    draw();
    if (st.playing) raf = window.requestAnimationFrame(tick);
    else writeHash();
  }
  function play() {
    if (st.playing) return;
    if (st.t >= tLast - 1e-9) st.t = t0;
    st.playing = true;
    lastTs = null;
    draw();
    raf = window.requestAnimationFrame(tick);
  }
  function pause() {
    if (raf) window.cancelAnimationFrame(raf);
    raf = 0;
    const was = st.playing;
    st.playing = false;
    if (was) { draw(); writeHash(); }
  }
  function toggle() { if (st.playing) pause(); else play(); }
  function step(dir) {
    pause();
    const fi = C.frameIndex(times, st.t);
    const i = dir < 0 ? (fi.frac > 0 ? fi.i : fi.i - 1) : fi.i + 1;
    st.t = times[Math.max(0, Math.min(N - 1, i))];
    draw();
    writeHash();
  }

  // --- events
  playBtn.addEventListener('click', toggle);
  prevBtn.addEventListener('click', () => step(-1));
  nextBtn.addEventListener('click', () => step(1));
  let sliding = false;
  slider.addEventListener('input', () => { sliding = true; st.t = clampT(+slider.value); lastTs = null; draw(); sliding = false; });
  slider.addEventListener('change', () => { if (!st.playing) writeHash(); });
  speedSel.addEventListener('change', () => { st.speed = +speedSel.value || 1; });
  trialSel.addEventListener('change', () => { select(+trialSel.value); draw(); writeHash(); });
  doc.addEventListener('keydown', (e) => {
    if (e.ctrlKey || e.metaKey || e.altKey) return;
    const tag = (e.target && e.target.tagName) || '';
    if (tag === 'SELECT' || tag === 'TEXTAREA' || (tag === 'INPUT' && e.target.type !== 'range')) return;
    if (e.key === ' ' || e.key === 'Spacebar') {
      if (tag === 'BUTTON') return; // the button's own click toggles
      e.preventDefault(); toggle();
    } else if (e.key === 'ArrowLeft' || e.key === 'ArrowRight') {
      e.preventDefault(); step(e.key === 'ArrowLeft' ? -1 : 1);
    }
  });
  convCv.addEventListener('click', (e) => {
    if (!convMap) return;
    const r = convCv.getBoundingClientRect(), x = e.clientX - r.left, y = e.clientY - r.top;
    let best = null, bd = 16;
    convMap.forEach((m) => { const d = Math.hypot(m.x - x, m.y - y); if (d < bd) { bd = d; best = m; } });
    if (best) { select(best.k); if (!st.playing) draw(); writeHash(); }
  });
  // orbit (spatial arms): mouse, pen and touch through pointer events
  let dragging = null;
  if (!planar) {
    armCv.addEventListener('pointerdown', (e) => {
      dragging = { x: e.clientX, y: e.clientY, yaw: st.yaw, pitch: st.pitch };
      try { armCv.setPointerCapture(e.pointerId); } catch (err) { /* ignore */ }
      e.preventDefault();
    });
    armCv.addEventListener('pointermove', (e) => {
      if (!dragging) return;
      st.yaw = dragging.yaw + (e.clientX - dragging.x) * 0.01;
      st.pitch = Math.max(-0.2, Math.min(1.55, dragging.pitch + (e.clientY - dragging.y) * 0.01));
      requestDraw();
    });
    const end = () => { if (dragging) { dragging = null; if (!st.playing) draw(); } };
    armCv.addEventListener('pointerup', end);
    armCv.addEventListener('pointercancel', end);
    armCv.addEventListener('dblclick', () => { st.yaw = yaw0; st.pitch = pitch0; if (!st.playing) draw(); });
  }
  let resizePending = false;
  const onResize = () => {
    if (resizePending) return;
    resizePending = true;
    window.requestAnimationFrame(() => {
      resizePending = false;
      const [aw, cw] = widths();
      if (aw !== AW || cw !== CW) { layout(); draw(); }
    });
  };
  window.addEventListener('resize', onResize);
  if (window.ResizeObserver) new ResizeObserver(onResize).observe(rootEl);
  function applyHash() {
    const h = C.parseHash(location.hash);
    pause();
    if (h.all) select(-1);
    else if (h.trial !== null) {
      const k = trials.findIndex((tr) => tr.trial === h.trial);
      if (k >= 0) select(k);
    }
    if (h.t !== null) st.t = clampT(h.t);
    draw();
  }
  window.addEventListener('hashchange', applyHash);

  // --- embedded (a notebook's <iframe srcdoc>, same origin): the frame takes the page's height
  let host = null;
  try { host = window.frameElement; } catch (e) { host = null; }
  if (host) {
    const fit = () => {
      // the body's own extent: the document's would never shrink below the frame
      const b = document.body;
      const h = Math.ceil(b.getBoundingClientRect().bottom +
        parseFloat(window.getComputedStyle(b).marginBottom || '0')) + 2;
      if (host.style.height !== h + 'px') host.style.height = h + 'px';
    };
    window.addEventListener('load', fit);
    // after the observer's delivery, not in it: the frame's new height lays the page out again
    if (window.ResizeObserver) new ResizeObserver(() => window.setTimeout(fit, 0)).observe(document.body);
  }

  // --- first frame, now
  select(st.sel);
  layout();
  applyHash();
}
})();
