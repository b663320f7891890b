#!/usr/bin/env python3
"""Opens every report's index.html in headless Chromium and checks what a reader sees and does.

Static checks, per page: every figure's SVG is in the DOM with a non-empty bounding box, the page
made no request at all (self-contained: a Content-Security-Policy of 'none' but inline script and
style is added to a scratch copy, and every violation or resource load is reported), and a
screenshot goes to the scratch directory (a CI artefact). The only script a page may hold is
ridelab's own: exactly one <script>, whose text is exactly crates/ridelab/src/report/interactive.js
(a page with figures that carry data must have it; any other script fails, and so does an
event-handler attribute, a link of a scheme other than http(s), or a call of
alert/confirm/prompt/eval/open: a hostile model's report is among the pages CI checks). With
scripts disabled the page must still show its static figures and nothing of the script.

Interaction checks, per figure with a data block (<metadata class="ridelab-data">, decoded here
independently: base64 little-endian float32 with struct), with real input events sent over the
Chrome DevTools Protocol (--remote-debugging-pipe):
  - hover a known sample of a series (its client position computed from the data block and the
    SVG's screen CTM): the readout's abscissa must be within a pixel of it, and for every series of
    every panel on that x axis the readout must give the nearest sample's abscissa and value,
    equal to the data as float32 and its printed text within its own rounding; the Fig. 7 panels
    of a Zhang et al. report are also checked against its data.json;
  - click a series' legend toggle: its curve is no longer drawn and its readout line is gone; a
    second click brings both back and the static figure is shown again;
  - drag across a plot: the x range shown is the dragged one (figure attributes and tick labels),
    a hover in the zoomed view reads right; the reset button brings the static figure back;
  - keyboard: with the figure focused, ArrowRight moves the readout by one sample, + zooms and
    Escape resets.
Any request besides the page itself fails; screenshots of a hovered and of a zoomed state are
kept. Exit 1 with the reasons when a page fails, 0 otherwise.

usage: browser_check.py SCRATCH_DIR REPORT_DIR...
"""
import base64
import fcntl
import html as htmllib
import json
import math
import os
import re
import select
import shutil
import struct
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "crates", "ridelab", "src", "report", "interactive.js")
PAGE_SECONDS = 60  # a page's budget; figures past it are left (at least one is always tested)
VIEWPORT = (1280, 900)

GUARD = """<script>
window.__calls = [];
for (const f of ['alert', 'confirm', 'prompt', 'eval', 'open']) {
  window[f] = (...a) => { window.__calls.push(f + '(' + a.join(',') + ')'); };
}
</script>
"""

PROBE = """
<script>
window.__violations = [];
document.addEventListener('securitypolicyviolation', e => window.__violations.push(e.blockedURI + ' (' + e.violatedDirective + ')'));
window.addEventListener('load', () => {
  const figs = [...document.querySelectorAll('svg:not(.rl-drawn)')].map((s, i) => {
    const r = s.getBoundingClientRect();
    const fig = s.closest('figure');
    return {i, id: fig ? fig.id : '', w: r.width, h: r.height,
            texts: s.querySelectorAll('text').length};
  });
  const loads = performance.getEntriesByType('resource').map(e => e.name);
  const foreign = [];
  for (const el of document.querySelectorAll('*')) {
    for (const a of el.attributes) {
      if (a.name.toLowerCase().startsWith('on')) foreign.push(el.tagName + ' ' + a.name + '=' + a.value);
    }
    if (['IFRAME', 'OBJECT', 'EMBED', 'IMG', 'FORM'].includes(el.tagName)) foreign.push('element ' + el.tagName);
  }
  for (const a of document.querySelectorAll('[href]')) {
    const h = a.getAttribute('href');
    if (!/^(#|https?:)/i.test(h.trim())) foreign.push('link ' + h);
  }
  const scripts = [...document.querySelectorAll('script')].map(s => s.textContent);  // SVG's too
  const out = document.createElement('pre');
  out.id = '__ridelab_result';
  out.hidden = true;  // read by the check, not part of the page's look
  out.textContent = JSON.stringify({figures: figs, loads, violations: window.__violations,
                                    foreign, scripts, calls: window.__calls});
  document.body.appendChild(out);
});
</script>
"""
CSP = ('<meta http-equiv="Content-Security-Policy" content="default-src \'none\'; '
       'style-src \'unsafe-inline\'; script-src \'unsafe-inline\'">')

# The check's own helpers in the page (DOM reading only: the contract of interactive.js).
HELPERS = r"""
window.__rlt = {
  fig(id) { return document.getElementById(id); },
  shown(id) {
    const f = this.fig(id);
    return [...f.children].find(e => e.tagName.toLowerCase() === 'svg' && getComputedStyle(e).display !== 'none');
  },
  geom(id) {
    const svg = this.shown(id);
    if (!svg) return null;
    const m = svg.getScreenCTM(), vb = svg.viewBox.baseVal;
    return {drawn: svg.classList.contains('rl-drawn'), vbw: vb ? vb.width : 0,
            ctm: [m.a, m.b, m.c, m.d, m.e, m.f], vh: innerHeight, vw: innerWidth};
  },
  hits(id, x, y) {
    const e = document.elementFromPoint(x, y), svg = e && e.closest('svg');
    return !!svg && svg === this.shown(id);
  },
  center(sel) {
    const e = document.querySelector(sel);
    if (!e) return null;
    e.scrollIntoView({block: 'center'});
    const r = e.getBoundingClientRect();
    return [r.left + r.width / 2, r.top + r.height / 2];
  },
  readout(id) {
    const ro = this.fig(id).querySelector('.rl-readout');
    if (!ro) return null;
    const head = ro.querySelector('.rl-head'), note = ro.querySelector('.rl-note');
    return {x: ro.getAttribute('data-x'), role: ro.getAttribute('role'), live: ro.getAttribute('aria-live'),
            head: head ? head.textContent : '', note: note ? note.textContent : '',
            lines: [...ro.querySelectorAll('.rl-line')].map(l => ({
              panel: +l.dataset.panel, series: +l.dataset.series, index: +l.dataset.index,
              x: l.dataset.x, value: l.dataset.value, text: l.textContent,
              v: (l.querySelector('.rl-v') || {}).textContent}))};
  },
  audit() {  // after the interactions: what the script made must be as clean as the page
    const foreign = [];
    for (const el of document.querySelectorAll('*')) {
      for (const a of el.attributes) if (a.name.toLowerCase().startsWith('on')) foreign.push(el.tagName + ' ' + a.name);
      if (['IFRAME', 'OBJECT', 'EMBED', 'IMG', 'FORM'].includes(el.tagName.toUpperCase())) foreign.push('element ' + el.tagName);
    }
    return {foreign, calls: window.__calls, violations: window.__violations,
            scripts: document.querySelectorAll('script').length};
  },
  state(id) {
    const f = this.fig(id), shown = this.shown(id), drawn = f.querySelector(':scope > svg.rl-drawn');
    const stat = f.querySelector(':scope > svg:not(.rl-drawn)');
    const r = stat.getBoundingClientRect();
    return {rl: f.hasAttribute('data-rl'), tabindex: f.getAttribute('tabindex'), label: f.getAttribute('aria-label'),
            view: f.dataset.view, zoomed: f.dataset.zoomed, xlo: f.dataset.xLo, xhi: f.dataset.xHi,
            staticShown: shown === stat && r.width > 50 && r.height > 50,
            drawnShown: !!drawn && shown === drawn,
            focused: document.activeElement === f,
            toggles: [...f.querySelectorAll('.rl-toggle')].map(b => [+b.dataset.series, b.getAttribute('aria-pressed'), b.textContent]),
            reset: !!f.querySelector('.rl-reset'),
            drawnSeries: drawn ? [...drawn.querySelectorAll('g.rl-series')].filter(g => g.dataset.series !== '' &&
              g.querySelector('polyline,circle,path')).map(g => [+g.dataset.panel, +g.dataset.series]) : [],
            panels: drawn ? [...drawn.querySelectorAll('g.rl-panel')].map(g => ({
              panel: +g.dataset.panel, xlo: g.dataset.xLo, xhi: g.dataset.xHi, ylo: g.dataset.yLo, yhi: g.dataset.yHi,
              ticks: [...g.querySelectorAll('text.rl-tick-x')].map(t => t.textContent)})) : []};
  },
};
"""


def chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    sys.exit("browser_check: no chromium on PATH (apt-get install chromium)")


class CDPError(Exception):
    pass


class Browser:
    """Chromium driven over the DevTools protocol on a pipe: it reads NUL-terminated JSON
    commands from its fd 3 and writes replies and events to its fd 4."""

    def __init__(self, path, scratch):
        self.profile = tempfile.mkdtemp(prefix="browser_check.", dir=scratch)
        to_child, self.to_browser = os.pipe()
        self.from_browser, from_child = os.pipe()
        # above 10 so that the child's dup2 onto 3 and 4 cannot clobber one of them
        hi = [fcntl.fcntl(fd, fcntl.F_DUPFD_CLOEXEC, 10) for fd in (to_child, from_child)]
        os.close(to_child)
        os.close(from_child)

        def child():
            os.dup2(hi[0], 3)
            os.dup2(hi[1], 4)

        self.log = open(os.path.join(scratch, "chromium.log"), "ab")
        self.proc = subprocess.Popen(
            [path, "--headless", "--remote-debugging-pipe", "--no-sandbox", "--disable-gpu",
             "--in-process-gpu", "--hide-scrollbars", "--no-first-run", "--no-default-browser-check",
             "--disable-extensions", "--disable-background-networking", "--disable-sync",
             "--disable-component-update", "--mute-audio", "--user-data-dir=" + self.profile,
             f"--window-size={VIEWPORT[0]},{VIEWPORT[1]}", "about:blank"],
            stdin=subprocess.DEVNULL, stdout=self.log, stderr=self.log, close_fds=False,
            preexec_fn=child)
        for fd in hi:
            os.close(fd)
        self.next_id = 0
        self.buf = b""
        self.events = []

    def _read(self, timeout):
        end = time.monotonic() + timeout
        while b"\0" not in self.buf:
            left = end - time.monotonic()
            if left <= 0 or not select.select([self.from_browser], [], [], left)[0]:
                raise CDPError("no answer from chromium")
            chunk = os.read(self.from_browser, 1 << 20)
            if not chunk:
                raise CDPError("chromium closed the pipe")
            self.buf += chunk
        msg, self.buf = self.buf.split(b"\0", 1)
        return json.loads(msg)

    def send(self, method, params=None, session=None, timeout=30):
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self.to_browser, json.dumps(msg).encode() + b"\0")
        end = time.monotonic() + timeout
        while True:
            m = self._read(max(0.01, end - time.monotonic()))
            if m.get("id") == self.next_id:
                if "error" in m:
                    raise CDPError(f"{method}: {m['error'].get('message')}")
                return m.get("result", {})
            if "method" in m:
                self.events.append(m)

    def wait_event(self, method, session, timeout=30):
        end = time.monotonic() + timeout
        while True:
            for i, m in enumerate(self.events):
                if m.get("method") == method and m.get("sessionId") == session:
                    return self.events.pop(i)
            self.events.append(self._read(max(0.01, end - time.monotonic())))

    def close(self):
        try:
            self.send("Browser.close", timeout=5)
        except (CDPError, OSError):
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        for fd in (self.to_browser, self.from_browser):
            os.close(fd)
        self.log.close()
        shutil.rmtree(self.profile, ignore_errors=True)


class Tab:
    """One page target of the browser, with the calls the checks need."""

    def __init__(self, browser, scripts=True):
        self.b = browser
        self.target = browser.send("Target.createTarget", {"url": "about:blank"})["targetId"]
        self.s = browser.send("Target.attachToTarget", {"targetId": self.target, "flatten": True})["sessionId"]
        for domain in ("Page", "Runtime", "Network"):
            self.cmd(domain + ".enable")
        self.cmd("Page.bringToFront")  # a tab in the background does not paint
        self.cmd("Emulation.setDeviceMetricsOverride", {"width": VIEWPORT[0], "height": VIEWPORT[1],
                                                        "deviceScaleFactor": 1, "mobile": False})
        if not scripts:
            self.cmd("Emulation.setScriptExecutionDisabled", {"value": True})

    def cmd(self, method, params=None, timeout=30):
        return self.b.send(method, params, self.s, timeout)

    def open(self, url):
        self.cmd("Page.navigate", {"url": url})
        self.b.wait_event("Page.loadEventFired", self.s)

    def js(self, expr):
        r = self.cmd("Runtime.evaluate", {"expression": expr, "returnByValue": True, "awaitPromise": True})
        if "exceptionDetails" in r:
            raise CDPError("the check's script failed: " + json.dumps(r["exceptionDetails"])[:400])
        return r["result"].get("value")

    def call(self, fn, *args):
        return self.js(f"window.__rlt.{fn}({', '.join(json.dumps(a) for a in args)})")

    def mouse(self, kind, x, y, button="none", buttons=0, clicks=0):
        self.cmd("Input.dispatchMouseEvent", {"type": kind, "x": x, "y": y, "button": button,
                                               "buttons": buttons, "clickCount": clicks})

    def click(self, x, y):
        self.mouse("mouseMoved", x, y)
        self.mouse("mousePressed", x, y, "left", 1, 1)
        self.mouse("mouseReleased", x, y, "left", 0, 1)

    def key(self, key, code, vk, text=None):
        p = {"key": key, "code": code, "windowsVirtualKeyCode": vk, "nativeVirtualKeyCode": vk}
        self.cmd("Input.dispatchKeyEvent", dict(p, type="keyDown", **({"text": text} if text else {})))
        self.cmd("Input.dispatchKeyEvent", dict(p, type="keyUp"))

    def screenshot(self, path, full=False):
        p = {"format": "png"}
        if full:
            size = self.cmd("Page.getLayoutMetrics")["cssContentSize"]
            p.update(captureBeyondViewport=True,
                     clip={"x": 0, "y": 0, "width": min(size["width"], 2000), "height": min(size["height"], 16000),
                           "scale": 1})
        data = self.cmd("Page.captureScreenshot", p, timeout=60)["data"]
        with open(path, "wb") as f:
            f.write(base64.b64decode(data))
        return os.path.getsize(path)

    def events(self):
        """(URLs the page asked for, script errors) so far: this tab's events, consumed."""
        urls, thrown, keep = [], [], []
        for m in self.b.events:
            if m.get("sessionId") == self.s and m.get("method") == "Network.requestWillBeSent":
                urls.append(m["params"]["request"]["url"])
            elif m.get("sessionId") == self.s and m.get("method") == "Runtime.exceptionThrown":
                d = m["params"]["exceptionDetails"]
                thrown.append(d.get("text", "") + " " + str(d.get("exception", {}).get("description", ""))[:300])
            else:
                keep.append(m)
        self.b.events = keep
        return urls, thrown

    def close(self):
        self.b.send("Target.closeTarget", {"targetId": self.target})


# ---- the data, decoded here, independently of the page's script ----

def f32(b64):
    raw = base64.b64decode(b64)
    return list(struct.unpack("<%df" % (len(raw) // 4), raw))


def float32(v):
    return struct.unpack("<f", struct.pack("<f", v))[0]


def abscissa(a):
    if isinstance(a, str):
        return f32(a)
    return [a["start"] + k * a["step"] for k in range(a["n"])]


def data_figures(html):
    """[(figure id, panels)] of the figures with a data block, each panel with its series'
    (label, key, x, y, of) decoded; key numbers the labelled series as the legend does."""
    out = []
    for m in re.finditer(r'<figure id="([^"]*)">(.*?)</figure>', html, re.S):
        d = re.search(r'<metadata class="ridelab-data">(.*?)</metadata>', m.group(2), re.S)
        if not d:
            continue
        meta = json.loads(htmllib.unescape(d.group(1)))
        keys = {}
        for p in meta["panels"]:
            shared = abscissa(p["xs"]) if "xs" in p else None
            for s in p["series"]:
                s["y"] = f32(s["y"])
                s["x"] = shared if shared is not None else abscissa(s["x"])
                s["key"] = keys.setdefault(s["label"], len(keys)) if s["label"] else -1
        out.append((htmllib.unescape(m.group(1)), meta))
    return out


def unit(label):
    u = re.findall(r"\[([^\]]*)\]", label)
    return "" if not u or u[-1] in ("-", "1") else u[-1]


def quantity(label):
    """The axis label without its (last) [unit]: what the readout names the abscissa."""
    u = re.findall(r"\[[^\]]*\]", label)
    return label.replace(u[-1], "", 1).rstrip() if u else label


def t(ax, v):
    return math.log10(v) if ax["log"] else v


def to_px(ax, lo, hi, a, b, v):
    return a + (t(ax, v) - t(ax, lo)) / (t(ax, hi) - t(ax, lo)) * (b - a)


def from_frac(ax, lo, hi, f):
    v = t(ax, lo) + f * (t(ax, hi) - t(ax, lo))
    return 10 ** v if ax["log"] else v


def rounding(text):
    """Half a unit of the last digit printed in text, and the number it reads."""
    s = text.strip().replace("\u2212", "-")
    m = re.fullmatch(r"-?(\d+)(?:\.(\d+))?(?:e([-+]?\d+))?", s)
    if not m:
        return None, None
    dec = len(m.group(2) or "")
    exp = int(m.group(3) or 0)
    return float(s), 0.5 * 10.0 ** (exp - dec)


def nearest_set(x, X):
    d = [abs(v - X) if math.isfinite(v) else math.inf for v in x]
    best = min(d) if d else math.inf
    return {i for i, e in enumerate(d) if e == best}


def same(a, b):
    return a == b or (math.isnan(a) and math.isnan(b))


class FigureCheck:
    """The interaction checks of one figure; errors go to self.errors."""

    def __init__(self, tab, page, fid, meta, shot, datajson):
        self.tab, self.page, self.fid, self.meta, self.shot = tab, page, fid, meta, shot
        self.datajson = datajson
        self.datajson_checked = False
        self.errors = []

    def fail(self, what):
        self.errors.append(f"{self.page}: figure {self.fid}: {what}")

    def client(self, geom, px, py):
        """Client position of a point in displayed px of the data block, through the SVG's CTM."""
        k = geom["vbw"] / self.meta["size"][0] if geom["vbw"] else 1
        a, b, c, d, e, f = geom["ctm"]
        u, v = px * k, py * k
        return a * u + c * v + e, b * u + d * v + f

    def px_per_unit(self, geom):
        k = geom["vbw"] / self.meta["size"][0] if geom["vbw"] else 1
        return geom["ctm"][0] * k

    def target(self, p, view, yview=None):
        """(series, k, px, py): a sample of the first labelled series of panel p inside the x
        view, on its curve when the y range (yview) is known, else at the plot's middle height."""
        pn = self.meta["panels"][p]
        lo, hi = view
        for s in pn["series"]:
            if s["key"] < 0:
                continue
            inside = [i for i, v in enumerate(s["x"]) if math.isfinite(v) and lo <= v <= hi
                      and math.isfinite(s["y"][i])]
            if not inside:
                continue
            k = inside[len(inside) // 3]
            x0, y0, x1, y1 = pn["plot"]
            px = to_px(pn["x"], lo, hi, x0, x1, s["x"][k])
            py = (y0 + y1) / 2
            if yview and not (pn["y"]["log"] and s["y"][k] <= 0):
                py = min(y1 - 3, max(y0 + 3, to_px(pn["y"], *yview, y1, y0, s["y"][k])))
            return s, k, px, py
        return None

    def hover(self, p, px, py):
        """Scrolls the point to the middle of the viewport and moves the mouse there."""
        g = self.tab.call("geom", self.fid)
        cx, cy = self.client(g, px, py)
        self.tab.js(f"window.scrollBy(0, {cy - g['vh'] / 2})")
        g = self.tab.call("geom", self.fid)
        cx, cy = self.client(g, px, py)
        if not self.tab.call("hits", self.fid, cx, cy):
            self.fail(f"the point ({cx:.0f}, {cy:.0f}) of panel {p} is covered by something else")
        self.tab.mouse("mouseMoved", cx + 7, cy)  # arrive from the side: a real move
        self.tab.mouse("mouseMoved", cx, cy)
        return g, cx, cy

    def check_readout(self, p, g, view, want_x=None, visible=None, what="hover"):
        """The readout against the data: abscissa within a pixel of want_x (when given), and each
        shown series' nearest sample, exactly, with its text within its rounding."""
        ro = self.tab.call("readout", self.fid)
        if not ro or ro["x"] is None:
            self.fail(f"{what}: no readout")
            return None
        if ro["role"] != "status" or ro["live"] != "polite":
            self.fail("the readout is not a polite live status")
        X = float(ro["x"])
        panels = self.meta["panels"]
        pn = panels[p]
        scale = self.px_per_unit(g) * (pn["plot"][2] - pn["plot"][0])  # client px of the plot width
        if want_x is not None:
            off = abs(t(pn["x"], X) - t(pn["x"], want_x)) / abs(t(pn["x"], view[1]) - t(pn["x"], view[0])) * scale
            if off > 1.0:
                self.fail(f"{what}: readout abscissa {X} is {off:.1f} px off the hovered {want_x}")
        name = quantity(pn["x"]["label"])
        head = ro["head"][len(name):].split() if ro["head"].startswith(name) else []
        num, half = rounding(head[0] if head else "")
        if num is None or abs(num - X) > half * 1.000001:
            self.fail(f"{what}: abscissa text {ro['head']!r} does not read {X}")
        xu = unit(pn["x"]["label"])
        if xu and xu not in ro["head"]:
            self.fail(f"{what}: abscissa text {ro['head']!r} lacks the unit {xu}")
        lines = {(l["panel"], l["series"]): l for l in ro["lines"]}
        want = 0
        for q, qn in enumerate(panels):
            if qn["x"]["label"] != pn["x"]["label"]:
                continue
            for s in qn["series"]:
                if s["key"] < 0 or (visible is not None and s["key"] not in visible):
                    continue
                want += 1
                line = lines.get((q, s["key"]))
                if not line:
                    self.fail(f"{what}: no readout line for {s['label']!r} of panel {q}")
                    continue
                cands = nearest_set(s["x"], X)
                i = line["index"]
                value, xv = float(line["value"]), float(line["x"])
                if i not in cands:
                    self.fail(f"{what}: {s['label']!r} (panel {q}) shows sample {i}, the nearest to "
                              f"{X} is {sorted(cands)}")
                elif not same(value, s["y"][i]) or not same(xv, s["x"][i]):
                    self.fail(f"{what}: {s['label']!r} (panel {q}) sample {i} reads ({xv}, {value}), "
                              f"the data say ({s['x'][i]}, {s['y'][i]})")
                num, half = rounding(line["v"] or "")
                if math.isnan(value) and line["v"] == "NaN":
                    pass
                elif num is None or not abs(num - value) <= half * 1.000001:
                    self.fail(f"{what}: {s['label']!r} printed {line['v']!r} for {value}")
                yu = unit(qn["y"]["label"])
                if yu and yu not in line["text"]:
                    self.fail(f"{what}: {s['label']!r}'s line {line['text']!r} lacks the unit {yu}")
                if s["label"] not in line["text"]:
                    self.fail(f"{what}: line {line['text']!r} lacks the label {s['label']!r}")
                if s["of"] > len(s["y"]) and "decimated" not in ro["note"]:
                    self.fail(f"{what}: {s['label']!r} keeps {len(s['y'])} of {s['of']} samples "
                              "and the readout does not say so")
                self.check_datajson(s, q, line)
        if len(ro["lines"]) != want:
            self.fail(f"{what}: {len(ro['lines'])} readout lines, {want} shown series")
        return ro

    def check_datajson(self, s, q, line):
        """Zhang et al.'s Fig. 7 panels: the value is the report's own transmissibility."""
        m = re.fullmatch(r"fig7[a-f]_(\w+)", self.fid)
        if not m or not self.datajson:
            return
        cmp = self.datajson.get("comparison", {})
        freq = {float32(f): i for i, f in enumerate(cmp.get("freq_hz", []))}
        design = next((d for d in cmp.get("designs", []) if d.get("label") == s["label"]), None)
        index = design and next((ix for ix in design["indexes"] if ix["key"] == m.group(1)), None)
        i = freq.get(float(line["x"]))
        if index is None or i is None:
            self.fail(f"data.json has no {m.group(1)} of {s['label']!r} at {line['x']} Hz")
        elif float32(index["values"][i]) != float(line["value"]):
            self.fail(f"{s['label']!r} at {line['x']} Hz reads {line['value']}, data.json says "
                      f"{index['values'][i]}")
        else:
            self.datajson_checked = True

    def run(self):
        st = self.tab.call("state", self.fid)
        if not st["rl"] or st["tabindex"] != "0" or not st["label"] or not st["reset"]:
            self.fail("the script did not make it interactive (data-rl, tabindex=0, aria-label, reset)")
            return
        keys = sorted({s["key"] for pn in self.meta["panels"] for s in pn["series"] if s["key"] >= 0})
        if sorted(k for k, _, _ in st["toggles"]) != keys:
            self.fail(f"toggles {st['toggles']} for the labelled series {keys}")
        p = 0
        pn = self.meta["panels"][p]
        full = (pn["x"]["lo"], pn["x"]["hi"])
        tgt = self.target(p, full, (pn["y"]["lo"], pn["y"]["hi"]))
        if not tgt:
            self.fail("no sample to hover in panel 0")
            return
        s, k, px, py = tgt
        # 1. hover a known sample
        g, cx, cy = self.hover(p, px, py)
        self.check_readout(p, g, full, s["x"][k], what=f"hover at {s['label']!r} sample {k}")
        self.shot("hover")
        # 2. the series' toggle off and on again
        sel = f'figure[id="{self.fid}"] .rl-toggle[data-series="{s["key"]}"]'
        at = self.tab.js(f"window.__rlt.center({json.dumps(sel)})")
        self.tab.click(*at)
        st = self.tab.call("state", self.fid)
        if st["view"] != "drawn" or not st["drawnShown"] or st["staticShown"]:
            self.fail("a hidden series did not bring up the drawn figure")
        if any(key == s["key"] for _, key in st["drawnSeries"]):
            self.fail(f"{s['label']!r} is still drawn after its toggle")
        if dict((key, pr) for key, pr, _ in st["toggles"]).get(s["key"]) != "false":
            self.fail("the toggle is not aria-pressed=false")
        others = [x for x in keys if x != s["key"]]
        if others and not st["drawnSeries"]:
            self.fail("the drawn figure draws none of the other series")
        ro = self.tab.call("readout", self.fid)
        if any(l["series"] == s["key"] for l in ro["lines"]):
            self.fail(f"{s['label']!r} is still in the readout after its toggle")
        self.tab.click(*self.tab.js(f"window.__rlt.center({json.dumps(sel)})"))
        st = self.tab.call("state", self.fid)
        if st["view"] != "static" or not st["staticShown"]:
            self.fail("every series on, not zoomed, and the static figure is not back")
        ro = self.tab.call("readout", self.fid)
        if not any(l["series"] == s["key"] for l in ro["lines"]):
            self.fail(f"{s['label']!r} is not back in the readout")
        # 3. zoom by a drag across the middle third of panel p
        x0, y0, x1, y1 = pn["plot"]
        fa, fb = 0.3, 0.62
        g = self.tab.call("geom", self.fid)
        self.tab.js(f"window.scrollBy(0, {self.client(g, x0, (y0 + y1) / 2)[1] - g['vh'] / 2})")
        g = self.tab.call("geom", self.fid)
        ax, ay = self.client(g, x0 + fa * (x1 - x0), (y0 + y1) / 2)
        bx, by = self.client(g, x0 + fb * (x1 - x0), (y0 + y1) / 2)
        self.tab.mouse("mouseMoved", ax, ay)
        self.tab.mouse("mousePressed", ax, ay, "left", 1, 1)
        for f in (0.25, 0.5, 0.75, 1.0):
            self.tab.mouse("mouseMoved", ax + f * (bx - ax), ay, "left", 1)
        self.tab.mouse("mouseReleased", bx, by, "left", 0, 1)
        st = self.tab.call("state", self.fid)
        lo, hi = from_frac(pn["x"], *full, fa), from_frac(pn["x"], *full, fb)
        plot_px = self.px_per_unit(g) * (x1 - x0)
        if st["zoomed"] != "true" or st["view"] != "drawn" or not st["drawnShown"]:
            self.fail(f"a drag did not zoom (data-zoomed={st['zoomed']}, view={st['view']})")
            return
        zlo, zhi = float(st["xlo"]), float(st["xhi"])
        span = t(pn["x"], full[1]) - t(pn["x"], full[0])
        for got, want in ((zlo, lo), (zhi, hi)):
            if abs(t(pn["x"], got) - t(pn["x"], want)) / span * plot_px > 1.0:
                self.fail(f"zoomed to [{zlo}, {zhi}], dragged [{lo}, {hi}]")
                break
        panel = next((q for q in st["panels"] if q["panel"] == p), None)
        ticks = [rounding(x)[0] for x in (panel["ticks"] if panel else [])]
        if len(ticks) < 2 or None in ticks or not all(zlo - 1e-9 * abs(zhi - zlo) <= v <= zhi + 1e-9 * abs(zhi - zlo)
                                                      for v in ticks):
            self.fail(f"the zoomed x ticks {panel and panel['ticks']} are not inside [{zlo}, {zhi}]")
        for q in st["panels"]:
            if self.meta["panels"][q["panel"]]["x"]["label"] == pn["x"]["label"] and \
                    (q["xlo"], q["xhi"]) != (st["xlo"], st["xhi"]):
                self.fail(f"panel {q['panel']} did not follow the zoom")
        # a hover in the zoomed view, through the drawn figure's own mapping
        tgt = self.target(p, (zlo, zhi), panel and (float(panel["ylo"]), float(panel["yhi"])))
        if tgt:
            s2, k2, px2, py2 = tgt
            g2, _, _ = self.hover(p, px2, py2)
            self.check_readout(p, g2, (zlo, zhi), s2["x"][k2], what=f"zoomed hover at {s2['label']!r} sample {k2}")
        self.shot("zoom")
        # 4. reset
        self.tab.click(*self.tab.js(f"window.__rlt.center({json.dumps(f'figure[id={json.dumps(self.fid)}] .rl-reset')})"))
        st = self.tab.call("state", self.fid)
        if st["zoomed"] != "false" or st["view"] != "static" or not st["staticShown"] or st["drawnShown"]:
            self.fail(f"reset did not bring the static figure back ({st['view']}, zoomed={st['zoomed']})")
        if (float(st["xlo"]), float(st["xhi"])) != (float(full[0]), float(full[1])):
            self.fail(f"reset left the x range [{st['xlo']}, {st['xhi']}]")
        # 5. keyboard: ArrowRight moves one sample along the first shown series of the panel
        g, _, _ = self.hover(p, px, py)
        before = self.tab.call("readout", self.fid)
        self.tab.js(f"document.getElementById({json.dumps(self.fid)}).focus({{preventScroll: true}})")
        if not self.tab.call("state", self.fid)["focused"]:
            self.fail("the figure does not take the focus")
        self.tab.key("ArrowRight", "ArrowRight", 39)
        after = self.check_readout(p, g, full, what="ArrowRight")
        ref = next(x for x in pn["series"] if x["key"] >= 0)
        steps = sorted({v for v in ref["x"] if math.isfinite(v)})
        old = next((l for l in before["lines"] if l["panel"] == p and l["series"] == ref["key"]), None)
        new = after and next((l for l in after["lines"] if l["panel"] == p and l["series"] == ref["key"]), None)
        if old and new:
            i = steps.index(float(old["x"]))
            if i + 1 < len(steps) and float(new["x"]) != steps[i + 1]:
                self.fail(f"ArrowRight moved {ref['label']!r} from {old['x']} to {new['x']}, not to "
                          f"the next sample {steps[i + 1]}")
            if ref["x"] == sorted(ref["x"]) and i + 1 < len(steps) and new["index"] != old["index"] + 1:
                self.fail(f"ArrowRight moved from sample {old['index']} to {new['index']}")
        self.tab.key("+", "Equal", 187, "+")
        st = self.tab.call("state", self.fid)
        if st["zoomed"] != "true" or not (float(st["xhi"]) - float(st["xlo"]) < (full[1] - full[0]) * 0.75):
            self.fail(f"+ did not zoom in ({st['xlo']}, {st['xhi']})")
        self.tab.key("Escape", "Escape", 27)
        st = self.tab.call("state", self.fid)
        if st["zoomed"] != "false" or st["view"] != "static":
            self.fail("Escape did not reset the zoom")
        self.tab.mouse("mouseMoved", 1, 1)


def static_checks(html, page, result, own_js, has_data):
    errors = []
    expected = len(re.findall(r"<svg[\s>]", html))
    figs = result["figures"]
    if len(figs) != expected or expected == 0:
        errors.append(f"{page}: {len(figs)} SVG figures in the DOM, {expected} in the file")
    for f in figs:
        if f["w"] < 50 or f["h"] < 50 or f["texts"] == 0:
            errors.append(f"{page}: figure {f['i']} ({f['id']}) is {f['w']:.0f}x{f['h']:.0f} px "
                          f"with {f['texts']} texts")
    for url in result["loads"]:
        errors.append(f"{page}: the page loaded {url}")
    for v in result["violations"]:
        errors.append(f"{page}: the page asked for {v}")
    # the only script a page may hold is ridelab's, verbatim, once, just before </body>
    opened = len(re.findall(r"<script", html, re.I))
    ours = "<script>\n" + own_js + "</script>\n</body>"
    if opened > 1:
        errors.append(f"{page}: the file holds {opened} <script> elements; ridelab writes one")
    elif opened == 1 and html.count(ours) != 1:
        errors.append(f"{page}: its <script> is not {os.path.relpath(SCRIPT)} as it is now, verbatim "
                      "before </body> (a page made by an older build, or a script ridelab did not write)")
    if has_data and opened == 0:
        errors.append(f"{page}: figures with data but no script (interactive.js)")
    # in the DOM: the check's guard (head) and probe (end), and in between nothing but ridelab's
    scripts = result["scripts"]
    if len(scripts) != 2 + opened:
        errors.append(f"{page}: {len(scripts)} scripts in the DOM; only the check's 2 and "
                      "interactive.js may be")
    for f in result["foreign"]:
        errors.append(f"{page}: not written by ridelab: {f}")
    for c in result["calls"]:
        errors.append(f"{page}: a script ran {c}")
    return errors


def check(browser, scratch, page, own_js):
    started = time.monotonic()
    name = os.path.basename(os.path.dirname(os.path.abspath(page)))
    html = open(page, encoding="utf-8").read()
    figures = data_figures(html)
    datajson = None
    dj = os.path.join(os.path.dirname(page), "data.json")
    if os.path.exists(dj) and re.search(r'<figure id="fig7[a-f]_', html):
        with open(dj, encoding="utf-8") as f:
            datajson = json.load(f)
    probe = html.replace("<head>", "<head>\n" + CSP + "\n" + GUARD, 1).replace(
        "</body>", PROBE + "</body>", 1)
    copy = os.path.join(scratch, name + ".probe.html")
    with open(copy, "w", encoding="utf-8") as f:
        f.write(probe)
    url = "file://" + copy
    errors = []
    # scripts off: the static figures are the page
    tab = Tab(browser, scripts=False)
    tab.open(url)
    off = tab.js("[document.querySelectorAll('figure > svg').length, document.querySelectorAll('.rl-controls, .rl-drawn').length,"
                 " [...document.querySelectorAll('figure > svg')].filter(s => s.getBoundingClientRect().width > 50).length]")
    if off[0] != len(re.findall(r"<figure[^>]*>\s*<svg[\s>]", html)) or off[1] or off[2] != off[0]:
        errors.append(f"{page}: with scripts off, {off[2]} of {off[0]} figures show, and {off[1]} "
                      "elements of the script")
    urls, _ = tab.events()
    errors += [f"{page}: with scripts off, the page asked for {u}" for u in urls if u != url]
    tab.close()

    tab = Tab(browser)
    tab.open(url)
    result = None
    for _ in range(100):
        result = tab.js("(e => e && e.textContent)(document.getElementById('__ridelab_result'))")
        if result:
            break
        time.sleep(0.05)
    if not result:
        tab.close()
        return [f"{page}: the probe did not run (no result in the DOM)"]
    result = json.loads(result)
    errors += static_checks(html, page, result, own_js, bool(figures))
    shot = os.path.join(scratch, name + ".png")
    if tab.screenshot(shot, full=True) < 10000:
        errors.append(f"{page}: no screenshot")
    tested, shots, against_json = 0, [], False
    if figures and len(result["scripts"]) == 3 and result["scripts"][1].lstrip("\n") == own_js:
        tab.js(HELPERS)
        for fid, meta in figures:
            if tested and time.monotonic() - started > PAGE_SECONDS - 15:
                break

            def shoot(state, fid=fid):
                safe = re.sub(r"[^\w.-]", "_", fid)
                path = os.path.join(scratch, f"{name}.{safe}.{state}.png")
                if tab.screenshot(path) < 5000:
                    errors.append(f"{page}: no screenshot of {fid} ({state})")
                shots.append(path)
            fc = FigureCheck(tab, page, fid, meta, shoot, datajson)
            try:
                fc.run()
            except (CDPError, KeyError, TypeError, ValueError, StopIteration) as e:
                fc.fail(f"the interaction check broke: {e!r}")
            errors += fc.errors
            against_json |= fc.datajson_checked
            tested += 1
        if datajson is not None and not against_json:
            errors.append(f"{page}: no Fig. 7 readout was checked against data.json")
        after = tab.call("audit")
        errors += [f"{page}: after the interactions, not written by ridelab: {f}" for f in after["foreign"]]
        errors += [f"{page}: after the interactions, a script ran {c}" for c in after["calls"]]
        errors += [f"{page}: after the interactions, the page asked for {v}"
                   for v in after["violations"][len(result["violations"]):]]
        if after["scripts"] != 3:
            errors.append(f"{page}: {after['scripts']} scripts in the DOM after the interactions")
    urls, thrown = tab.events()
    errors += [f"{page}: the page asked for {u}" for u in urls if u != url]
    errors += [f"{page}: a script error: {e}" for e in thrown]
    tab.close()
    print(f"browser_check: {page}: {len(result['figures'])} figures, {len(figures)} with data, "
          f"{tested} driven, {len(result['loads'])} requests, {time.monotonic() - started:.1f} s, "
          f"screenshots {shot} and {len(shots)} more")
    return errors


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    scratch = os.path.abspath(sys.argv[1])
    os.makedirs(scratch, exist_ok=True)
    with open(SCRIPT, encoding="utf-8") as f:
        own_js = f.read()
    browser = Browser(chromium(), scratch)
    errors = []
    try:
        for d in sys.argv[2:]:
            page = os.path.join(d, "index.html")
            if not os.path.exists(page):
                errors.append(f"{d}: no index.html")
                continue
            for attempt in (1, 2):  # a browser that dies (not a page that fails) gets a second go
                try:
                    errors += check(browser, scratch, page, own_js)
                    break
                except CDPError as e:
                    browser.close()
                    browser = Browser(chromium(), scratch)
                    if attempt == 2:
                        errors.append(f"{page}: the browser failed: {e}")
                    else:
                        print(f"browser_check: {page}: the browser failed ({e}), once more")
    finally:
        browser.close()
    for e in errors:
        print("browser_check: FAIL " + e)
    sys.exit(1 if errors else 0)


main()
