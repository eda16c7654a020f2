#!/usr/bin/env python3
"""--report DIR's index.html in a real browser (headless Chromium).

For a report of each of optimize, tune, pareto and whatif (problems/paper-*.cfg, short runs):
  - index.html and every file it refers to (img src, a href) exist in DIR; no reference leaves
    DIR (no scheme, no absolute path), the page has no script, and neither it nor the SVGs
    name anything on the network;
  - Chromium loads the page with no request of its own to the network (its NetLog records every
    request; Chromium's own background requests, which carry no page origin, are not the
    page's), and every image decodes (a copy of the page with a checking script added, read
    back with --dump-dom);
  - the screenshot is not blank (enough ink and colours), and the page has the problem summary,
    the comparison, the plots and the result tables;
  - pareto (problems/paper-pareto.cfg as shipped): "after" is the knee, the front table of the
    page lists at most 25 designs, and in pareto.svg as Chromium lays it out (getBBox of every
    element) no two text boxes overlap and no text covers a numbered point, the knee's ring or
    the reference-point marker.
Skipped (exit 77) with a message when Chromium is not installed (apt-get install chromium).

Usage: report_html_test.py EQTUNE SOURCE_DIR [--keep DIR]
"""
import html
import html.parser
import json
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import zlib

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "common"))
import eqtest  # noqa: E402 (tests/common/eqtest.py: check, run, the tally)
from eqtest import finish  # noqa: E402


def check(name, cond, detail=""):
    return eqtest.check(cond, name + (": " + detail if detail else ""), verbose=True)


def find_chromium():
    for name in ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable"):
        path = shutil.which(name)
        if path:
            return path
    return None


CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                  "--disable-component-update", "--disable-sync", "--no-first-run",
                  "--disable-default-apps", "--no-default-browser-check", "--hide-scrollbars",
                  "--mute-audio"]


def chromium(browser, profile, args, timeout=180):
    cmd = [browser] + CHROMIUM_FLAGS + ["--user-data-dir=" + profile] + args
    return subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                          timeout=timeout)


# ---- PNG (what Chromium writes: 8-bit RGB or RGBA, not interlaced) ---------------------------

def png_pixels(path):
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG")
    pos, idat, width = 8, b"", 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if depth != 8 or colour not in (2, 6) or interlace:
                raise ValueError("PNG depth %d colour %d interlace %d" % (depth, colour, interlace))
            bpp = 3 if colour == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw = zlib.decompress(idat)
    stride = width * bpp
    prev = bytearray(stride)
    rows = []
    for y in range(height):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    return width, height, bpp, rows


def ink(path):
    """(fraction of pixels that are not white, number of distinct colours), on a sample grid."""
    width, height, bpp, rows = png_pixels(path)
    colours, dark, total = set(), 0, 0
    for y in range(0, height, 2):
        row = rows[y]
        for x in range(0, width, 2):
            px = row[x * bpp:x * bpp + 3]
            colours.add(px)
            total += 1
            if min(px) < 235:
                dark += 1
    return dark / max(total, 1), len(colours)


# ---- the page ----------------------------------------------------------------------------

class Refs(html.parser.HTMLParser):
    def __init__(self):
        super().__init__()
        self.refs, self.ids, self.tags, self.text = [], set(), [], []

    def handle_starttag(self, tag, attrs):
        self.tags.append(tag)
        for k, v in attrs:
            if k in ("src", "href", "srcset", "data", "poster", "action") and v is not None:
                self.refs.append((tag, k, v))
            if k == "id":
                self.ids.add(v)
            if k == "style" and v and "url(" in v:
                self.refs.append((tag, "style", v))

    def handle_data(self, data):
        self.text.append(data)


EXTERNAL = re.compile(r"(?i)\b(https?|ftp|wss?):|//[a-z0-9.-]+\.[a-z]{2,}/")
SVG_XMLNS = "http://www.w3.org/2000/svg"


def check_report(name, browser, tmp, outdir, expect_pareto):
    index = os.path.join(outdir, "index.html")
    if not check(name + ": index.html written", os.path.isfile(index)):
        return
    page = open(index, encoding="utf-8").read()
    p = Refs()
    p.feed(page)
    bad, missing = [], []
    for tag, attr, ref in p.refs:
        if ref.startswith("#"):
            if ref[1:] not in p.ids:
                missing.append(ref)
            continue
        if re.match(r"^[a-zA-Z][a-zA-Z0-9+.-]*:", ref) or ref.startswith("/") or ".." in ref:
            bad.append(ref)
            continue
        if not os.path.isfile(os.path.join(outdir, ref.split("#")[0])):
            missing.append(ref)
    check(name + ": every reference stays in DIR", not bad, " ".join(bad))
    check(name + ": every referenced file and anchor exists (%d references)" % len(p.refs),
          not missing, " ".join(missing))
    imgs = [r for t, a, r in p.refs if t == "img"]
    want = {"envelope.svg", "layout.svg"} | ({"pareto.svg"} if expect_pareto else set())
    check(name + ": the plots are on the page: " + ", ".join(sorted(want)), want <= set(imgs),
          "images: %s" % imgs)
    check(name + ": no script, no external reference in the page",
          "script" not in p.tags and not EXTERNAL.search(page.replace(SVG_XMLNS, "")))
    for svg in want:
        text = open(os.path.join(outdir, svg), encoding="utf-8").read().replace(SVG_XMLNS, "")
        check(name + ": %s names nothing on the network" % svg,
              not EXTERNAL.search(text) and "href=\"http" not in text)
    words = " ".join(p.text)
    for section in ("Problem", "Equipment", "Before and after", "Plots", "Result of eqtune"):
        check(name + ": section " + section, section in words)
    check(name + ": the result is shown as tables", page.count("<table") >= 5)

    # the browser: a screenshot and the network log
    profile = tempfile.mkdtemp(dir=tmp, prefix="profile-")
    shot = os.path.join(tmp, name + ".png")
    netlog = os.path.join(tmp, name + "-netlog.json")
    r = chromium(browser, profile, ["--window-size=1100,2400", "--screenshot=" + shot,
                                    "--log-net-log=" + netlog, "file://" + index])
    if not check(name + ": chromium took the screenshot", os.path.isfile(shot),
                 r.stderr[-500:]):
        return
    frac, colours = ink(shot)
    check(name + ": the screenshot is not blank (%.1f %% ink, %d colours)" % (100 * frac, colours),
          frac > 0.02 and colours > 30)
    page_requests, background = [], 0
    try:
        log = json.load(open(netlog))
        kinds = {v: k for k, v in log["constants"]["logEventTypes"].items()}
        for e in log["events"]:
            prm = e.get("params") or {}
            if kinds.get(e["type"]) == "URL_REQUEST_START_JOB" and "url" in prm:
                if re.match(r"^(file|data|blob|chrome|about):", prm["url"]):
                    continue
                if prm.get("initiator") == "not an origin":
                    background += 1  # Chromium's own (updates, accounts), not the page's
                else:
                    page_requests.append(prm["url"])
        check(name + ": the page makes no network request (%d of Chromium's own ignored)"
              % background, not page_requests, " ".join(page_requests))
    except (OSError, ValueError, KeyError) as exc:
        check(name + ": the network log can be read", False, str(exc))

    # every image decodes: a copy of the page with a checking script, read back from the DOM
    probe = os.path.join(outdir, "probe-index.html")
    script = ("<script>window.addEventListener('load', function () {"
              "var bad = [];"
              "for (var i of document.images) if (!i.complete || i.naturalWidth === 0) bad.push(i.src);"
              "var p = document.createElement('pre'); p.id = 'probe';"
              "p.textContent = 'IMAGES ' + document.images.length + ' BAD ' + bad.join(' ');"
              "document.body.appendChild(p); });</script>")
    with open(probe, "w", encoding="utf-8") as f:
        f.write(page.replace("</body>", script + "</body>"))
    try:
        r = chromium(browser, tempfile.mkdtemp(dir=tmp, prefix="profile-"),
                     ["--virtual-time-budget=10000", "--dump-dom", "file://" + probe])
        m = re.search(r"IMAGES (\d+) BAD ([^<]*)", r.stdout)
        check(name + ": every image loads and decodes in the browser",
              m and int(m.group(1)) == len(imgs) and not m.group(2).strip(),
              m.group(0) if m else "no probe result: " + r.stderr[-300:])
    finally:
        os.unlink(probe)


def svg_boxes(browser, tmp, svg_path):
    """Chromium's boxes of pareto.svg's elements: [(kind, text, x0, y0, x1, y1)], kind "text" or
    "marker" (a numbered front point, a ring, the reference point's cross)."""
    svg = open(svg_path, encoding="utf-8").read()
    svg = re.sub(r"^<\?xml[^>]*>", "", svg)
    script = ("<script>window.addEventListener('load', function () {"
              "var out = [];"
              "function add(kind, e) { var b = e.getBBox();"
              " out.push([kind, e.textContent, b.x, b.y, b.x + b.width, b.y + b.height]); }"
              "document.querySelectorAll('svg > text').forEach(function (e) { add('text', e); });"
              "document.querySelectorAll('svg > circle').forEach(function (e) {"
              " if (parseFloat(e.getAttribute('r')) >= 4) add('marker', e); });"
              "document.querySelectorAll('svg > g').forEach(function (e) {"
              " var t = e.querySelector('title');"
              " if (t && t.textContent.indexOf('reference point') === 0) add('marker', e); });"
              "var p = document.createElement('pre'); p.id = 'boxes';"
              "p.textContent = 'BOXES ' + JSON.stringify(out) + ' END';"
              "document.body.appendChild(p); });</script>")
    probe = os.path.join(tmp, "probe-pareto.html")
    with open(probe, "w", encoding="utf-8") as f:
        f.write("<!DOCTYPE html><html><body style=\"margin:0\">" + svg + script + "</body></html>")
    r = chromium(browser, tempfile.mkdtemp(dir=tmp, prefix="profile-"),
                 ["--virtual-time-budget=10000", "--dump-dom", "file://" + probe])
    m = re.search(r'<pre id="boxes">BOXES (.*?) END</pre>', r.stdout, re.S)
    return json.loads(html_unescape(m.group(1))) if m else None


def html_unescape(text):
    return html.unescape(text)


def overlap(a, b, margin):
    return (min(a[4], b[4]) - max(a[2], b[2]) > margin and
            min(a[5], b[5]) - max(a[3], b[3]) > margin)


def check_pareto(browser, tmp, outdir):
    page = open(os.path.join(outdir, "index.html"), encoding="utf-8").read()
    doc = json.load(open(os.path.join(outdir, "result.json")))
    check("pareto: after is the knee (design %s)" % doc.get("knee"),
          "after</span>: the knee of the front, design %d " % doc["knee"] in page)
    m = re.search(r'id="result-front".*?<tbody>(.*?)</tbody>', page, re.S)
    rows = m.group(1).count("<tr>") if m else 0
    check("pareto: the front table lists the shown designs, at most 25 (%d of %d)"
          % (rows, len(doc["front"])), m and 2 <= rows <= 25
          and rows == sum(p["shown"] for p in doc["front"]))
    boxes = svg_boxes(browser, tmp, os.path.join(outdir, "pareto.svg"))
    if not check("pareto.svg: Chromium's text boxes read back", boxes is not None):
        return
    texts = [b for b in boxes if b[0] == "text" and b[1].strip()]
    markers = [b for b in boxes if b[0] == "marker"]
    check("pareto.svg: the knee is labelled", any(t[1] == "%d knee" % doc["knee"] for t in texts),
          " ".join(t[1] for t in texts))
    clashes = ["%r / %r" % (a[1], b[1]) for i, a in enumerate(texts) for b in texts[i + 1:]
               if overlap(a, b, 0.5)]
    check("pareto.svg: no two of %d text boxes overlap" % len(texts), not clashes, "; ".join(clashes))
    covered = ["%r on a marker at (%.0f, %.0f)" % (t[1], 0.5 * (m[2] + m[4]), 0.5 * (m[3] + m[5]))
               for t in texts for m in markers if overlap(t, m, 1.0)]
    check("pareto.svg: no text covers one of %d markers (points, ring, reference)" % len(markers),
          not covered, "; ".join(covered))


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    eqtune, src = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    keep = sys.argv[4] if len(sys.argv) > 4 and sys.argv[3] == "--keep" else None
    browser = find_chromium()
    if not browser:
        print("SKIP: Chromium is not installed (apt-get install chromium); index.html not opened")
        return 77
    tmp = tempfile.mkdtemp(prefix="eqtune-report-html-")
    try:
        quick = ["--set", "optimize.algorithm.max_evaluations=200"]
        cases = [
            ("optimize", ["optimize", "problems/paper-layout.cfg"] + quick, False),
            ("tune", ["tune", "problems/paper-tune.cfg"] + quick, False),
            ("pareto", ["pareto", "problems/paper-pareto.cfg"], True),
            ("whatif", ["whatif", "problems/paper.cfg", "--set", "equipment.eq1.position_m=17",
                        "--set", "equipment.eq2.frequency_Hz=6"], False),
        ]
        for name, args, pareto in cases:
            outdir = os.path.join(keep or tmp, name)
            r = subprocess.run([eqtune] + args + ["--report", outdir, "--quiet"], cwd=src,
                               stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
            if check("eqtune %s --report exits 0" % " ".join(args), r.returncode == 0,
                     r.stderr.strip()):
                check_report(name, browser, tmp, outdir, pareto)
                if pareto:
                    check_pareto(browser, tmp, outdir)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    return finish()


if __name__ == "__main__":
    sys.exit(main())
