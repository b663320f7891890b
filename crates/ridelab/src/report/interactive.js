// ridelab's page script: hover readouts, series toggles and axis zoom on every figure that
// carries its numbers (<metadata class="ridelab-data">, see plot/figure_data.rs).
//
// Without this script (or with scripts off) the page is its static SVG figures; with it, each
// figure with data gets a control bar beneath it. Everything shown comes from the data block,
// never from the drawn SVG coordinates. Page text (labels, titles) only ever reaches the DOM as
// textContent or attribute values: a hostile model's labels stay text.
//
// DOM contract (.ci/browser_check.py drives it; keep it stable):
//   figure[data-rl]            tabindex=0; data-view="static"|"drawn", data-zoomed="true"|"false",
//                              data-x-lo / data-x-hi: the x range shown by panel 0
//   .rl-controls .rl-toggle[data-series=k][aria-pressed]  one per labelled series (k numbers the
//                distinct labels in order of appearance), .rl-reset (resets the zoom)
//   .rl-readout[role=status][data-x]  the cursor's abscissa; children .rl-head (abscissa text) and
//     .rl-line[data-panel][data-series][data-index][data-x][data-value] (the sample's own
//     float32 abscissa and value, full precision) with a .rl-v child holding the rounded value
//   svg.rl-drawn               the script's own drawing (after a toggle or a zoom), with
//     g.rl-panel[data-panel][data-x-lo][data-x-hi][data-y-lo][data-y-hi], g.rl-series[data-panel]
//     [data-series] per drawn series (a hidden series is not drawn) and text.rl-tick-x/-y labels.
// Zoom sets an x range on every panel that shares the x axis; y is re-fitted to the visible
// data while zoomed, and is the report's own range when not zoomed (a toggle never moves it).
(function () {
  'use strict';
  const NS = 'http://www.w3.org/2000/svg';
  const CSS = '.rl-controls{background:rgba(255,255,255,.96);border-top:1px solid #ddd;padding:4px 2px;' +
    'font:12px/1.4 sans-serif}.rl-sticky{position:sticky;bottom:0;z-index:1}' +
    '.rl-bar{display:flex;flex-wrap:wrap;gap:4px;align-items:center}' +
    '.rl-bar button{font:inherit;border:1px solid #bbb;border-radius:3px;background:#fff;' +
    'padding:1px 6px;cursor:pointer}' +
    '.rl-toggle[aria-pressed=false]{opacity:.45;text-decoration:line-through}' +
    '.rl-swatch{display:inline-block;width:18px;height:0;border-top:3px solid;vertical-align:middle;' +
    'margin-right:4px}' +
    '.rl-readout{display:grid;grid-template-columns:repeat(auto-fill,minmax(230px,1fr));gap:0 12px;' +
    'min-height:1.4em;font-variant-numeric:tabular-nums}' +
    '.rl-name,.rl-label{unicode-bidi:isolate}.rl-head{grid-column:1/-1;font-weight:bold}' +
    '.rl-note,.rl-help{color:#666}.rl-note{grid-column:1/-1}' +
    'figure[data-rl]:focus{outline:2px solid #1f77b4;outline-offset:2px}';

  function el(tag, attrs, text, ns) {
    const e = ns ? document.createElementNS(NS, tag) : document.createElement(tag);
    for (const k in attrs || {}) e.setAttribute(k, attrs[k]);
    if (text != null) e.textContent = text;
    return e;
  }
  const svgEl = (tag, attrs, text) => el(tag, attrs, text, true);

  // base64 little-endian float32 (the data block's compact numbers) to exact doubles
  function f32(b64) {
    const bin = atob(b64);
    const dv = new DataView(new ArrayBuffer(bin.length));
    for (let i = 0; i < bin.length; i++) dv.setUint8(i, bin.charCodeAt(i));
    const out = new Array(bin.length >> 2);
    for (let i = 0; i < out.length; i++) out[i] = dv.getFloat32(4 * i, true);
    return out;
  }
  function abscissa(a) {
    if (typeof a === 'string') return f32(a);
    const out = [];
    if (a && typeof a === 'object') for (let k = 0; k < a.n; k++) out.push(a.start + k * a.step);
    return out;
  }
  // sorted distinct finite values: the abscissas the keyboard cursor steps through
  const unique = a => a.filter(isFinite).sort((p, q) => p - q).filter((v, i, b) => !i || v !== b[i - 1]);
  const color = c => (/^#[0-9a-f]{3,8}$/i.test(c) ? c : '#000000');
  // "body_accel [m/s^2]" -> name "body_accel", unit "m/s^2" ("-" and "1" mean no unit)
  function unitOf(label) {
    const all = String(label).match(/\[[^\]]*\]/g);
    const unit = all ? all[all.length - 1].slice(1, -1) : '';
    const name = all ? String(label).replace(all[all.length - 1], '').replace(/\s+$/, '') : String(label);
    return { name, unit: unit === '-' || unit === '1' ? '' : unit };
  }

  // axis space: log10 for log axes, the value itself otherwise
  const tr = (ax, v) => (ax.log ? Math.log10(v) : v);
  const untr = (ax, t) => (ax.log ? Math.pow(10, t) : t);
  function toPx(ax, lo, hi, a, b, v) {
    return a + ((tr(ax, v) - tr(ax, lo)) / (tr(ax, hi) - tr(ax, lo))) * (b - a);
  }
  const xPx = (pn, v) => toPx(pn.x, pn.view.xlo, pn.view.xhi, pn.plot[0], pn.plot[2], v);
  const yPx = (pn, v) => toPx(pn.y, pn.view.ylo, pn.view.yhi, pn.plot[3], pn.plot[1], v);
  function pxToX(pn, px) {
    const a = tr(pn.x, pn.view.xlo), b = tr(pn.x, pn.view.xhi);
    return untr(pn.x, a + ((px - pn.plot[0]) / (pn.plot[2] - pn.plot[0])) * (b - a));
  }

  // numbers for people: 5 significant digits (the report's tables'), exponent when tiny or huge
  function fmtV(v) {
    if (!isFinite(v)) return String(v);
    if (v === 0) return '0';
    const a = Math.abs(v);
    return a < 1e-3 || a >= 1e6 ? v.toExponential(4) : v.toPrecision(5);
  }
  // an abscissa to a resolution of about a thousandth of the span shown
  function fmtX(ax, v, lo, hi) {
    if (!isFinite(v)) return String(v);
    if (ax.log) return v.toPrecision(4); // a resolution relative to the value
    const dec = Math.max(0, Math.min(12, Math.ceil(-Math.log10(Math.abs(hi - lo) / 1000 || 1))));
    return Math.abs(v) >= 1e6 || (v !== 0 && Math.abs(v) < 1e-6) ? v.toExponential(4) : v.toFixed(dec);
  }
  // the sample of s nearest x (the lower one on a tie), -1 if none
  function nearest(s, x) {
    const xs = s.x, n = s.n;
    if (!n) return -1;
    if (s.sorted) {
      let lo = 0, hi = n; // first index with xs >= x
      while (lo < hi) { const m = (lo + hi) >> 1; if (xs[m] < x) lo = m + 1; else hi = m; }
      if (lo === 0) return 0;
      if (lo === n) return n - 1;
      return x - xs[lo - 1] <= xs[lo] - x ? lo - 1 : lo;
    }
    let best = -1, d = Infinity;
    for (let i = 0; i < n; i++) { const e = Math.abs(xs[i] - x); if (e < d) { d = e; best = i; } }
    return best;
  }

  function setup(fig, svg, meta, figIndex) {
    const labels = [], byLabel = new Map();
    const panels = meta.panels.map((p, pi) => {
      const shared = 'xs' in p ? abscissa(p.xs) : null;
      const series = p.series.map(s => {
        const y = f32(s.y), x = shared || abscissa(s.x);
        const n = Math.min(x.length, y.length);
        let sorted = true;
        for (let i = 1; i < n && sorted; i++) sorted = x[i] >= x[i - 1];
        const out = { label: String(s.label || ''), color: color(s.color), mark: s.mark || 'line',
          dash: Array.isArray(s.dash) ? s.dash.map(Number) : null, x, y, n, of: s.of || n, sorted,
          steps: unique(x.slice(0, n)), key: -1, panel: pi };
        if (out.label) {
          if (!byLabel.has(out.label)) {
            byLabel.set(out.label, labels.length);
            labels.push({ label: out.label, color: out.color, dash: out.dash, mark: out.mark, on: true });
          }
          out.key = byLabel.get(out.label);
        }
        return out;
      });
      return { plot: p.plot.map(Number), x: p.x, y: p.y, series,
        view: { xlo: p.x.lo, xhi: p.x.hi, ylo: p.y.lo, yhi: p.y.hi } };
    });
    const vb = svg.viewBox && svg.viewBox.baseVal;
    const st = { fig, svg, meta, panels, labels, figIndex, drawn: null, cursor: null, active: 0,
      drag: null, last: null, k: vb && vb.width ? vb.width / meta.size[0] : 1 };
    const title = svg.querySelector('text');
    fig.setAttribute('data-rl', '');
    fig.tabIndex = 0;
    fig.setAttribute('aria-label', (title ? title.textContent.trim() + '. ' : '') +
      'Interactive figure: hover or use the arrow keys to read values, drag across a plot or ' +
      'press + and - to zoom, 0 or Escape to reset.');
    st.overlayStatic = overlay(svg, st.k);

    const bar = el('div', { class: 'rl-controls' });
    const row = el('div', { class: 'rl-bar', role: 'group', 'aria-label': 'Series shown' });
    labels.forEach((l, k) => {
      const b = el('button', { type: 'button', class: 'rl-toggle', 'data-series': k, 'aria-pressed': 'true' });
      const sw = el('span', { class: 'rl-swatch', 'aria-hidden': 'true' });
      sw.style.borderTopColor = l.color;
      if (l.mark === 'crosses') {
        Object.assign(sw.style, { width: 'auto', height: 'auto', border: '0', color: l.color, fontWeight: 'bold' });
      } else if (l.mark !== 'line') {
        Object.assign(sw.style, { width: '8px', height: '8px', border: '2px solid ' + l.color,
          borderRadius: '50%', background: l.mark === 'dots' ? l.color : 'transparent' });
      }
      else if (l.dash) sw.style.borderTopStyle = l.dash[0] < 4 ? 'dotted' : 'dashed';
      if (l.mark === 'crosses') sw.textContent = '\u00d7';
      b.append(sw, el('span', { class: 'rl-label' }, l.label));
      b.addEventListener('click', () => {
        l.on = !l.on;
        b.setAttribute('aria-pressed', String(l.on));
        render(st);
      });
      row.append(b);
    });
    const reset = el('button', { type: 'button', class: 'rl-reset' }, 'reset zoom');
    reset.addEventListener('click', () => resetZoom(st));
    row.append(reset, el('span', { class: 'rl-help' },
      'drag to zoom \u00b7 double-click, 0 or Esc resets \u00b7 \u2190/\u2192 step'));
    st.readout = el('div', { class: 'rl-readout', role: 'status', 'aria-live': 'polite' });
    bar.append(row, st.readout);
    svg.after(bar);
    st.bar = bar;

    fig.addEventListener('pointermove', e => onMove(st, e));
    fig.addEventListener('pointerdown', e => onDown(st, e));
    fig.addEventListener('pointerup', e => onUp(st, e));
    fig.addEventListener('pointerleave', () => { if (!st.drag) paint(st, false); });
    fig.addEventListener('dblclick', e => { if (locate(st, e)) resetZoom(st); });
    fig.addEventListener('keydown', e => onKey(st, e));
    render(st);
    return st;
  }
  // a figure taller than most of the window keeps its controls in sight (at the window's foot)
  function stick(st) {
    st.bar.classList.toggle('rl-sticky', shown(st).getBoundingClientRect().height > 0.6 * window.innerHeight);
  }

  // a layer for the crosshair, markers and drag band, in displayed px of the data block
  function overlay(svg, k) {
    const g = svgEl('g', { class: 'rl-overlay', 'pointer-events': 'none', transform: 'scale(' + k + ')' });
    svg.append(g);
    return g;
  }
  const shown = st => (st.drawn && st.drawn.style.display !== 'none' ? st.drawn : st.svg);

  // client point -> {panel, px, py} in displayed px of the data block (the svg is CSS-scaled:
  // go through its screen CTM), if over a plot area
  function locate(st, e) {
    const svg = shown(st), m = svg.getScreenCTM();
    if (!m) return null;
    const pt = svg.createSVGPoint();
    pt.x = e.clientX; pt.y = e.clientY;
    const p = pt.matrixTransform(m.inverse()), k = svg === st.svg ? st.k : 1;
    const px = p.x / k, py = p.y / k;
    if (st.drag) return { panel: st.drag.panel, px, py };
    for (let i = 0; i < st.panels.length; i++) {
      const r = st.panels[i].plot;
      if (px >= r[0] && px <= r[2] && py >= r[1] && py <= r[3]) return { panel: i, px, py };
    }
    return null;
  }

  function onMove(st, e) {
    // Chromium repeats the last pointer position after layout changes: not a move of the reader's
    if (st.last && st.last[0] === e.clientX && st.last[1] === e.clientY) return;
    st.last = [e.clientX, e.clientY];
    if (st.drag) {
      const at = locate(st, e);
      if (at) { st.drag.px1 = Math.max(st.drag.r[0], Math.min(st.drag.r[2], at.px)); paint(st, true); }
      return;
    }
    const at = shown(st).contains(e.target) && locate(st, e);
    if (!at) { paint(st, false); return; }
    st.active = at.panel;
    st.cursor = pxToX(st.panels[at.panel], at.px);
    update(st);
  }
  function onDown(st, e) {
    if (e.button !== 0 || !shown(st).contains(e.target)) return;
    const at = locate(st, e);
    if (!at) return;
    st.fig.focus({ preventScroll: true });
    st.drag = { panel: at.panel, px0: at.px, px1: at.px, r: st.panels[at.panel].plot, cx: e.clientX };
    st.fig.setPointerCapture(e.pointerId);
    e.preventDefault(); // no text selection while dragging
  }
  function onUp(st, e) {
    const d = st.drag;
    if (!d) return;
    st.drag = null;
    if (st.fig.hasPointerCapture(e.pointerId)) st.fig.releasePointerCapture(e.pointerId);
    if (Math.abs(e.clientX - d.cx) < 5) { paint(st, false); return update(st); } // a click, not a drag
    const pn = st.panels[d.panel];
    zoomTo(st, d.panel, pxToX(pn, Math.min(d.px0, d.px1)), pxToX(pn, Math.max(d.px0, d.px1)));
  }

  function onKey(st, e) {
    if (e.target !== st.fig || e.altKey || e.ctrlKey || e.metaKey) return; // buttons keep their keys
    const pn = st.panels[st.active];
    const right = e.key === 'ArrowRight';
    if (right || e.key === 'ArrowLeft') step(st, right ? 1 : -1, e.shiftKey ? 10 : 1);
    else if (e.key === '+' || e.key === '=') zoomBy(st, 0.5);
    else if (e.key === '-' || e.key === '_') zoomBy(st, 2);
    else if (e.key === '0' || e.key === 'Escape') resetZoom(st);
    else if (e.key === 'Home' || e.key === 'End') {
      st.cursor = e.key === 'Home' ? pn.view.xlo : pn.view.xhi;
      step(st, 0, 0);
    }
    else return;
    e.preventDefault();
  }
  // the cursor moves sample by sample along the first shown series of the active panel
  function step(st, dir, count) {
    const pn = st.panels[st.active];
    const ref = pn.series.find(s => s.key >= 0 && st.labels[s.key].on) || pn.series[0];
    const xs = ref && ref.steps;
    if (!xs || !xs.length) return;
    const v = pn.view;
    let i;
    if (st.cursor == null) i = dir >= 0 ? xs.findIndex(x => x >= v.xlo) : xs.findLastIndex(x => x <= v.xhi);
    else i = nearest({ x: xs, n: xs.length, sorted: true }, st.cursor) + dir * count;
    if (!dir) i += xs[i] > v.xhi ? -1 : xs[i] < v.xlo ? 1 : 0; // Home/End: the sample inside the view
    i = Math.max(0, Math.min(xs.length - 1, i));
    st.cursor = xs[i];
    if (st.cursor < v.xlo || st.cursor > v.xhi) { // keep the cursor in sight: pan the zoomed view
      const a = tr(pn.x, v.xlo), b = tr(pn.x, v.xhi), c = tr(pn.x, st.cursor);
      const shift = c < a ? c - a : c - b;
      return zoomTo(st, st.active, untr(pn.x, a + shift), untr(pn.x, b + shift));
    }
    update(st);
  }
  function zoomBy(st, f) {
    const pn = st.panels[st.active], v = pn.view;
    const a = tr(pn.x, v.xlo), b = tr(pn.x, v.xhi);
    const c = st.cursor != null && st.cursor >= v.xlo && st.cursor <= v.xhi ? tr(pn.x, st.cursor) : (a + b) / 2;
    zoomTo(st, st.active, untr(pn.x, c - (c - a) * f), untr(pn.x, c + (b - c) * f));
  }
  // x range [lo, hi] on every panel with panel p's x axis, kept inside the report's range
  // (shifted, not cut, so that panning and zooming out keep the span)
  function zoomTo(st, p, lo, hi) {
    const ax = st.panels[p].x, f0 = tr(ax, ax.lo), f1 = tr(ax, ax.hi);
    let a = tr(ax, lo), b = tr(ax, hi);
    if (b - a >= f1 - f0) { a = f0; b = f1; }
    else if (a < f0) { b += f0 - a; a = f0; }
    else if (b > f1) { a -= b - f1; b = f1; }
    if (!(b - a > (f1 - f0) * 1e-6)) return; // nothing left to show
    const full = a <= f0 && b >= f1;
    for (const pn of st.panels) {
      if (pn.x.label !== ax.label) continue;
      pn.view.xlo = full ? pn.x.lo : untr(ax, a);
      pn.view.xhi = full ? pn.x.hi : untr(ax, b);
    }
    render(st);
  }
  function resetZoom(st) {
    for (const pn of st.panels) pn.view = { xlo: pn.x.lo, xhi: pn.x.hi, ylo: pn.y.lo, yhi: pn.y.hi };
    render(st);
  }

  // the static SVG while it shows what the reader asked for, else the script's own drawing
  function render(st) {
    const isZoomed = pn => pn.view.xlo !== pn.x.lo || pn.view.xhi !== pn.x.hi;
    const zoomed = st.panels.some(isZoomed);
    const custom = zoomed || st.labels.some(l => !l.on);
    for (const pn of st.panels) fitY(st, pn, isZoomed(pn));
    if (st.drawn) { st.drawn.remove(); st.drawn = null; }
    if (custom) {
      st.drawn = draw(st);
      st.svg.after(st.drawn);
    }
    st.svg.style.display = custom ? 'none' : '';
    const f = st.fig, p0 = st.panels[0].view;
    f.setAttribute('data-view', custom ? 'drawn' : 'static');
    f.setAttribute('data-zoomed', String(zoomed));
    f.setAttribute('data-x-lo', String(p0.xlo));
    f.setAttribute('data-x-hi', String(p0.xhi));
    update(st);
  }
  // y re-fitted to the shown samples inside the x range while zoomed; the report's range if not
  function fitY(st, pn, zoomed) {
    pn.view.ylo = pn.y.lo; pn.view.yhi = pn.y.hi;
    if (!zoomed) return;
    let lo = Infinity, hi = -Infinity;
    for (const s of pn.series) {
      if (s.key >= 0 && !st.labels[s.key].on) continue;
      for (let i = 0; i < s.n; i++) {
        const x = s.x[i], y = s.y[i];
        if (x < pn.view.xlo || x > pn.view.xhi || !isFinite(y) || (pn.y.log && y <= 0)) continue;
        const t = tr(pn.y, y);
        if (t < lo) lo = t;
        if (t > hi) hi = t;
      }
    }
    if (!(hi >= lo)) return;
    const pad = hi > lo ? (hi - lo) * 0.05 : Math.abs(hi) * 0.05 || 1;
    pn.view.ylo = untr(pn.y, lo - pad); pn.view.yhi = untr(pn.y, hi + pad);
  }

  function niceStep(x) {
    const e = Math.pow(10, Math.floor(Math.log10(x))), f = x / e;
    return (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * e;
  }
  // tick values and their labels over [lo, hi]: decades (or 1-2-5) on log axes when there are
  // enough of them, else evenly spaced round numbers
  function ticks(ax, lo, hi, count) {
    const out = [];
    if (ax.log) {
      const a = Math.floor(Math.log10(lo)), b = Math.ceil(Math.log10(hi));
      for (const ms of b - a > 3 ? [[1]] : [[1], [1, 2, 5]]) {
        out.length = 0;
        for (let e = a; e <= b; e++) for (const m of ms) {
          const v = m * Math.pow(10, e);
          if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) out.push([v, fmtV(v).replace(/\.?0+(e|$)/, '$1')]);
        }
        if (out.length >= 3) return out;
      }
    }
    const stp = niceStep((hi - lo) / count);
    if (!(stp > 0 && isFinite(stp))) return out;
    const dec = Math.max(0, -Math.floor(Math.log10(stp) + 1e-9));
    const big = stp >= 1e6 || stp < 1e-6;
    for (let i = Math.ceil(lo / stp - 1e-9), v; (v = i * stp) <= hi + stp * 1e-9; i++) {
      out.push([v, (big ? v.toExponential(1) : v.toFixed(dec)).replace('-', '\u2212')]);
    }
    return out;
  }

  function draw(st) {
    const [W, H] = st.meta.size;
    const svg = svgEl('svg', { class: 'rl-drawn', width: W, height: H, viewBox: '0 0 ' + W + ' ' + H,
      role: 'img', 'aria-label': st.fig.getAttribute('aria-label') });
    svg.style.userSelect = 'none';
    svg.append(svgEl('rect', { width: W, height: H, fill: '#ffffff' }));
    // the report's title lines (texts above each panel that are not legend entries) as they were
    const head = svgEl('g', { transform: 'scale(' + 1 / st.k + ')' });
    const names = new Set(st.labels.map(l => l.label));
    for (const t of st.svg.querySelectorAll('text')) {
      const y = Number(t.getAttribute('y')) / st.k;
      const above = st.panels.some((pn, i) => y < pn.plot[1] - 2 && (i === 0 || y > st.panels[i - 1].plot[3] + 45));
      if (above && !names.has(t.textContent.trim())) head.append(t.cloneNode(true));
    }
    svg.append(head);
    st.panels.forEach((pn, pi) => {
      const [x0, y0, x1, y1] = pn.plot, v = pn.view;
      const g = svgEl('g', { class: 'rl-panel', 'data-panel': pi, 'data-x-lo': v.xlo, 'data-x-hi': v.xhi,
        'data-y-lo': v.ylo, 'data-y-hi': v.yhi, 'font-family': 'sans-serif', 'font-size': 12 });
      const id = 'rl-clip-' + st.figIndex + '-' + pi;
      const clip = svgEl('clipPath', { id });
      clip.append(svgEl('rect', { x: x0, y: y0, width: x1 - x0, height: y1 - y0 }));
      g.append(clip);
      const grid = [], tickMarks = [];
      for (const [t, text] of ticks(pn.x, v.xlo, v.xhi, 6)) {
        const px = xPx(pn, t);
        grid.push('M' + px + ' ' + y0 + 'V' + y1);
        tickMarks.push('M' + px + ' ' + y1 + 'v5');
        g.append(svgEl('text', { class: 'rl-tick-x', x: px, y: y1 + 10, dy: '0.76em', 'text-anchor': 'middle' }, text));
      }
      for (const [t, text] of ticks(pn.y, v.ylo, v.yhi, 4)) {
        const py = yPx(pn, t);
        grid.push('M' + x0 + ' ' + py + 'H' + x1);
        tickMarks.push('M' + (x0 - 5) + ' ' + py + 'h5');
        g.append(svgEl('text', { class: 'rl-tick-y', x: x0 - 10, y: py, dy: '0.35em', 'text-anchor': 'end' }, text));
      }
      g.append(svgEl('path', { d: grid.join(''), stroke: '#e4e4e4', fill: 'none' }));
      g.append(svgEl('path', { d: tickMarks.join('') + 'M' + x0 + ' ' + y0 + 'V' + y1 + 'H' + x1,
        stroke: '#3c3c3c', fill: 'none' }));
      g.append(svgEl('text', { x: (x0 + x1) / 2, y: y1 + 40, dy: '-0.5ex', 'text-anchor': 'middle',
        'font-size': 13 }, pn.x.label));
      const cy = (y0 + y1) / 2;
      g.append(svgEl('text', { x: 8, y: cy, dy: '0.76em', 'text-anchor': 'middle', 'font-size': 13,
        transform: 'rotate(270 8 ' + cy + ')' }, pn.y.label));
      const data = svgEl('g', { 'clip-path': 'url(#' + id + ')' });
      for (const s of pn.series) if (s.key < 0 || st.labels[s.key].on) data.append(drawSeries(pn, s));
      g.append(data);
      const dec = pn.series.filter(s => s.of > s.n && (s.key < 0 || st.labels[s.key].on));
      if (dec.length) g.append(svgEl('text', { x: x1, y: y0 - 4, 'text-anchor': 'end', 'font-size': 11, fill: '#666' },
        decimated(dec)));
      svg.append(g);
    });
    st.overlayDrawn = overlay(svg, 1);
    return svg;
  }
  function drawSeries(pn, s) {
    const g = svgEl('g', { class: 'rl-series', 'data-panel': s.panel, 'data-series': s.key >= 0 ? s.key : '' });
    const pts = [];
    for (let i = 0; i < s.n; i++) {
      const ok = isFinite(s.x[i]) && isFinite(s.y[i]) && !(pn.y.log && s.y[i] <= 0) && !(pn.x.log && s.x[i] <= 0);
      pts.push(ok ? [xPx(pn, s.x[i]), yPx(pn, s.y[i])] : null);
    }
    if (s.mark === 'line') {
      // a gap (a value that cannot be drawn) breaks the line rather than bridging it
      let run = [];
      const flush = () => {
        if (run.length) g.append(svgEl('polyline', { points: run.join(' '), fill: 'none', stroke: s.color,
          'stroke-width': 2, 'stroke-dasharray': s.dash ? s.dash.join(',') : 'none', 'stroke-linejoin': 'round' }));
        run = [];
      };
      for (const p of pts) if (p) run.push(p[0].toFixed(2) + ',' + p[1].toFixed(2)); else flush();
      flush();
      return g;
    }
    for (const p of pts) {
      if (!p) continue;
      if (s.mark === 'crosses') g.append(svgEl('path', { d: 'M' + (p[0] - 4) + ' ' + (p[1] - 4) + 'l8 8m0 -8l-8 8',
        stroke: s.color, 'stroke-width': 2 }));
      else g.append(svgEl('circle', { cx: p[0], cy: p[1], r: s.mark === 'dots' ? 3 : 4,
        fill: s.mark === 'dots' ? s.color : 'none', stroke: s.color, 'stroke-width': 1.5 }));
    }
    return g;
  }
  function decimated(list) {
    const kept = list.map(s => s.n), of = list.map(s => s.of);
    const lo = Math.min(...kept), hi = Math.max(...kept), n1 = Math.min(...of), n2 = Math.max(...of);
    return 'decimated: ' + (lo === hi ? lo : lo + '\u2013' + hi) + ' of ' + (n1 === n2 ? n1 : n1 + '\u2013' + n2) +
      ' samples (first, min, max, last of each run kept)';
  }

  // the readout and the crosshair for the cursor's abscissa, over every panel sharing its x axis
  function update(st) {
    const ro = st.readout, X = st.cursor;
    if (X == null) {
      ro.removeAttribute('data-x');
      ro.replaceChildren(el('div', { class: 'rl-head' }, 'hover a curve, or focus the figure and press \u2192'));
      return paint(st, false);
    }
    const act = st.panels[st.active], xu = unitOf(act.x.label);
    ro.setAttribute('data-x', String(X));
    const lines = [el('div', { class: 'rl-head' },
      xu.name + ' ' + fmtX(act.x, X, act.view.xlo, act.view.xhi) + (xu.unit ? ' ' + xu.unit : ''))];
    const dec = [];
    st.hits = [];
    st.panels.forEach((pn, pi) => {
      if (pn.x.label !== act.x.label) return;
      const yu = unitOf(pn.y.label);
      for (const s of pn.series) {
        if (s.key < 0 || !st.labels[s.key].on) continue;
        const i = nearest(s, X);
        if (i < 0) continue;
        const xv = s.x[i], v = s.y[i];
        st.hits.push({ pn, s, xv, v });
        if (s.of > s.n) dec.push(s);
        const line = el('div', { class: 'rl-line', 'data-panel': pi, 'data-series': s.key, 'data-index': i,
          'data-x': String(xv), 'data-value': String(v) });
        line.append(el('span', { class: 'rl-name' }, (st.panels.length > 1 ? yu.name + ' \u00b7 ' : '') + s.label),
          ': ', el('span', { class: 'rl-v' }, fmtV(v)));
        if (yu.unit) line.append(' ', el('span', { class: 'rl-unit' }, yu.unit));
        // say where the sample is when it is off the cursor by more than ~1/200 of the view
        if (Math.abs(tr(pn.x, xv) - tr(pn.x, X)) > Math.abs(tr(pn.x, pn.view.xhi) - tr(pn.x, pn.view.xlo)) / 200)
          line.append(el('span', { class: 'rl-at' }, ' (at ' + fmtX(pn.x, xv, pn.view.xlo, pn.view.xhi) +
            (xu.unit ? ' ' + xu.unit : '') + ')'));
        lines.push(line);
      }
    });
    if (dec.length) lines.push(el('div', { class: 'rl-note' }, decimated(dec)));
    ro.replaceChildren(...lines);
    paint(st, true);
  }
  // crosshair, markers and the drag band in the overlay of the SVG shown
  function paint(st, on) {
    const g = shown(st) === st.svg ? st.overlayStatic : st.overlayDrawn;
    g.replaceChildren();
    if (!on) return;
    if (st.drag) {
      const r = st.drag.r, a = Math.min(st.drag.px0, st.drag.px1);
      g.append(svgEl('rect', { class: 'rl-band', x: a, y: r[1], width: Math.abs(st.drag.px1 - st.drag.px0),
        height: r[3] - r[1], fill: '#1f77b4', 'fill-opacity': 0.15, stroke: '#1f77b4' }));
      return;
    }
    if (st.cursor == null) return;
    const act = st.panels[st.active];
    for (const pn of st.panels) {
      if (pn.x.label !== act.x.label || st.cursor < pn.view.xlo || st.cursor > pn.view.xhi) continue;
      const px = xPx(pn, st.cursor);
      g.append(svgEl('path', { class: 'rl-cross', d: 'M' + px + ' ' + pn.plot[1] + 'V' + pn.plot[3],
        stroke: '#444', 'stroke-dasharray': '4,3', fill: 'none' }));
    }
    for (const h of st.hits || []) {
      const v = h.pn.view;
      if (!(h.xv >= v.xlo && h.xv <= v.xhi && h.v >= Math.min(v.ylo, v.yhi) && h.v <= Math.max(v.ylo, v.yhi))) continue;
      g.append(svgEl('circle', { class: 'rl-marker', cx: xPx(h.pn, h.xv), cy: yPx(h.pn, h.v), r: 4,
        fill: h.s.color, stroke: '#fff', 'stroke-width': 1.5 }));
    }
  }

  function start() {
    const style = document.createElement('style');
    style.textContent = CSS;
    document.head.append(style);
    const all = [];
    document.querySelectorAll('figure').forEach((fig, i) => {
      const svg = fig.querySelector(':scope > svg');
      const md = svg && svg.querySelector('metadata.ridelab-data');
      if (!md) return; // a drawing without numbers (mode shapes, plan views) stays as it is
      try {
        const meta = JSON.parse(md.textContent);
        if (meta.v === 1 && Array.isArray(meta.panels) && meta.panels.length) all.push(setup(fig, svg, meta, i));
      } catch (err) {
        console.warn('ridelab: figure ' + fig.id + ' left static:', err); // the static figure stands
      }
    });
    all.forEach(stick);
    window.addEventListener('resize', () => all.forEach(stick));
  }
  if (document.readyState === 'loading') document.addEventListener('DOMContentLoaded', start);
  else start();
})();
