#!/usr/bin/env python3
"""Opens every report's index.html in headless Chromium and checks what a reader sees.

For each page: every figure's SVG is in the DOM with a non-empty bounding box, the page made no
request at all (self-contained: a Content-Security-Policy of 'none' is added to a scratch copy,
and every violation or resource load is reported), and a screenshot goes to the scratch
directory (a CI artefact). Exit 1 with the reasons when a page fails, 0 otherwise.

usage: browser_check.py SCRATCH_DIR REPORT_DIR...
"""
import json
import os
import re
import shutil
import subprocess
import sys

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
  const out = document.createElement('pre');
  out.id = '__ridelab_result';
  out.textContent = JSON.stringify({figures: figs, loads, violations: window.__violations});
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
    probe = html.replace("<head>", "<head>\n" + CSP, 1).replace("</body>", PROBE + "</body>", 1)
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
    shot = os.path.join(scratch, name + ".png")
    subprocess.run(flags + ["--window-size=1400,9000", "--screenshot=" + shot, "file://" +
                            os.path.abspath(page)], capture_output=True, timeout=180)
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
