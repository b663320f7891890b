#!/usr/bin/env python3
"""Opens every report's index.html in headless Chromium and checks what a reader sees.

For each page: every figure's SVG is in the DOM with a non-empty bounding box, the page made no
request at all (self-contained: a Content-Security-Policy of 'none' is added to a scratch copy,
and every violation or resource load is reported), and a screenshot goes to the scratch
directory (a CI artefact). No script may run but the check's own: a page that holds a script,
an event-handler attribute or a link of a scheme other than http(s) fails, and so does one in
which alert/confirm/prompt/eval were called (a hostile model's report is among the pages CI
checks). Exit 1 with the reasons when a page fails, 0 otherwise.

usage: browser_check.py SCRATCH_DIR REPORT_DIR...
"""
import json
import os
import re
import shutil
import subprocess
import sys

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
  const figs = [...document.querySelectorAll('svg')].map((s, i) => {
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
  const scripts = document.scripts.length;
  const out = document.createElement('pre');
  out.id = '__ridelab_result';
  out.textContent = JSON.stringify({figures: figs, loads, violations: window.__violations,
                                    foreign, scripts, calls: window.__calls});
  document.body.appendChild(out);
});
</script>
"""
CSP = ('<meta http-equiv="Content-Security-Policy" content="default-src \'none\'; '
       'style-src \'unsafe-inline\'; script-src \'unsafe-inline\'">')


def chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    sys.exit("browser_check: no chromium on PATH (apt-get install chromium)")


def check(browser, scratch, page):
    name = os.path.basename(os.path.dirname(os.path.abspath(page)))
    html = open(page, encoding="utf-8").read()
    expected = len(re.findall(r"<svg[\s>]", html))
    own = len(re.findall(r"<script", html, re.I))
    probe = html.replace("<head>", "<head>\n" + CSP + "\n" + GUARD, 1).replace(
        "</body>", PROBE + "</body>", 1)
    copy = os.path.join(scratch, name + ".probe.html")
    with open(copy, "w", encoding="utf-8") as f:
        f.write(probe)
    flags = [browser, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
             "--virtual-time-budget=10000"]
    dom = subprocess.run(flags + ["--dump-dom", "file://" + copy], capture_output=True,
                         text=True, timeout=180).stdout
    m = re.search(r'<pre id="__ridelab_result">(.*?)</pre>', dom, re.S)
    if not m:
        return [f"{page}: the probe did not run (no result in the DOM)"]
    result = json.loads(m.group(1).replace("&quot;", '"').replace("&amp;", "&")
                        .replace("&lt;", "<").replace("&gt;", ">"))
    errors = []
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
    if own:
        errors.append(f"{page}: the file holds {own} <script> elements; ridelab writes none")
    if result["scripts"] != 2:
        errors.append(f"{page}: {result['scripts']} scripts in the DOM; only the check's 2 may be")
    for f in result["foreign"]:
        errors.append(f"{page}: not written by ridelab: {f}")
    for c in result["calls"]:
        errors.append(f"{page}: a script ran {c}")
    shot = os.path.join(scratch, name + ".png")
    # the probe copy (its guard keeps a hostile page's alert() from blocking the browser)
    subprocess.run(flags + ["--window-size=1400,9000", "--screenshot=" + shot, "file://" + copy],
                   capture_output=True, timeout=180)
    if not os.path.exists(shot) or os.path.getsize(shot) < 10000:
        errors.append(f"{page}: no screenshot")
    print(f"browser_check: {page}: {len(figs)} figures, {len(result['loads'])} requests, "
          f"screenshot {shot}")
    return errors


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    scratch = os.path.abspath(sys.argv[1])
    os.makedirs(scratch, exist_ok=True)
    browser = chromium()
    errors = []
    for d in sys.argv[2:]:
        page = os.path.join(d, "index.html")
        if not os.path.exists(page):
            errors.append(f"{d}: no index.html")
            continue
        errors += check(browser, scratch, page)
    for e in errors:
        print("browser_check: FAIL " + e)
    sys.exit(1 if errors else 0)


main()
