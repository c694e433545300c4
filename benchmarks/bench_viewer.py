"""The viewer's budget, measured in headless Chromium on this machine
(software WebGL: SwiftShader): the page size of a walk (target <= 5 MB),
the time from navigation to an interactive page (target <= 2 s), and the
replay's frame rate at 640x480 while playing with the default look, side by
side with the viewer as it was at a baseline commit (default: the one
before the frame-time work), for a 10 s and a 60 s walk (target: >= 2x the
baseline; the 60 s walk as fast as the 10 s one).  The same walk's data is
replayed by both bundles, interleaved, best of --repeats.

    .venv/bin/python benchmarks/bench_viewer.py [--baseline REV] [--repeats 3] [--screenshot FILE.png]
"""
from __future__ import annotations

import argparse
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

import hexcpg

ROOT = Path(__file__).resolve().parents[1]
BUNDLE = "src/hexcpg/app/viewer/bundle.js"
NEW_STYLE = "#panels{will-change:transform}"  # a rule of the page's style the baseline did not have


def page_with_bundle(page: Path, bundle: str, out: Path, baseline: bool = False) -> Path:
    """``page`` with its inlined viewer script replaced by ``bundle``; for
    the ``baseline``, also without the style rules added since (the panels'
    own layer), so that it is the page as it was."""
    text = page.read_text(encoding="utf-8")
    if baseline:
        text = text.replace(NEW_STYLE, "")
    start = text.rindex("<script>") + len("<script>")
    end = text.rindex("</script>")
    out.write_text(text[:start] + bundle + text[end:], encoding="utf-8")
    return out


def fps(d, page: Path, seconds: float = 3.0) -> float:
    d.get(page.as_uri())
    while not d.execute_script("return !!(window.hexcpgViewer && window.hexcpgViewer.ready)"):
        time.sleep(0.01)
    d.execute_script("hexcpgViewer.seek(0); hexcpgViewer.play()")
    time.sleep(0.5)  # past the first frames (shaders compiled, textures uploaded)
    n0, t0 = d.execute_script("return hexcpgViewer.renderedFrames()"), time.perf_counter()
    time.sleep(seconds)
    n1, t1 = d.execute_script("return hexcpgViewer.renderedFrames()"), time.perf_counter()
    return (n1 - n0) / (t1 - t0)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", default="f499232", help="the commit whose viewer is the baseline")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--screenshot", type=Path, help="also save a screenshot of the page here")
    a = ap.parse_args()
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    old = subprocess.run(["git", "show", f"{a.baseline}:{BUNDLE}"], cwd=ROOT, capture_output=True, text=True,
                         check=True).stdout
    opts = webdriver.ChromeOptions()
    opts.binary_location = shutil.which("chromium")
    for arg in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--window-size=1300,1000",
                "--use-angle=swiftshader", "--enable-unsafe-swiftshader"):
        opts.add_argument(arg)
    d = webdriver.Chrome(service=Service(shutil.which("chromedriver")), options=opts)
    try:
        with tempfile.TemporaryDirectory() as tmp:
            rates = {}
            for duration in (10.0, 60.0):
                run = Path(tmp) / f"run{duration:g}"
                hexcpg.walk(run, gait="tripod", duration=duration, video=False)
                page = run / "viewer.html"
                base = page_with_bundle(page, old, run / "baseline.html", baseline=True)
                print(f"{duration:g} s tripod walk: viewer.html {page.stat().st_size / 1e6:.2f} MB (target <= 5 MB)")
                loads = []
                for _ in range(3):
                    d.get(page.as_uri())
                    while not d.execute_script("return !!(window.hexcpgViewer && window.hexcpgViewer.ready)"):
                        time.sleep(0.01)
                    loads.append(d.execute_script("return window.hexcpgViewer.loadMs") / 1e3)
                print(f"  navigation -> interactive: {min(loads):.2f} s best of 3 (target <= 2 s)")
                now, then = [], []
                for _ in range(a.repeats):  # interleaved, so that the machine's load falls on both
                    then.append(fps(d, base))
                    now.append(fps(d, page))
                rates[duration] = max(now)
                print(f"  replay at 640x480 while playing, default look: {max(now):.1f} fps now, "
                      f"{max(then):.1f} fps at {a.baseline}: {max(now) / max(then):.2f}x (target >= 2x; "
                      f"best of {a.repeats})")
                d.get(page.as_uri())
                while not d.execute_script("return !!(window.hexcpgViewer && window.hexcpgViewer.ready)"):
                    time.sleep(0.01)
                d.execute_script("hexcpgViewer.setShadows(true)")
                n0, t0 = d.execute_script("hexcpgViewer.seek(0); hexcpgViewer.play(); "
                                          "return hexcpgViewer.renderedFrames()"), time.perf_counter()
                time.sleep(3.0)
                n1, t1 = d.execute_script("return hexcpgViewer.renderedFrames()"), time.perf_counter()
                print(f"  the same with shadow maps on (not the default): {(n1 - n0) / (t1 - t0):.1f} fps")
                if a.screenshot and duration == 10.0:
                    d.execute_script("hexcpgViewer.setShadows(false); hexcpgViewer.pause(); hexcpgViewer.seek(6.0)")
                    d.save_screenshot(str(a.screenshot))
                    print(f"  wrote {a.screenshot}")
            print(f"60 s walk against 10 s walk: {rates[60.0] / rates[10.0]:.2f}x the frame rate (target ~1)")
            renderer = d.execute_script("const g = document.createElement('canvas').getContext('webgl2');"
                                        "const e = g.getExtension('WEBGL_debug_renderer_info');"
                                        "return e ? g.getParameter(e.UNMASKED_RENDERER_WEBGL) : 'unknown';")
            print(f"WebGL renderer: {renderer}")
    finally:
        d.quit()


if __name__ == "__main__":
    main()
