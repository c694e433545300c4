"""The viewer's budget, measured in headless Chromium on this machine: the
page size of a 20 s walk (target <= 5 MB), the time from navigation to an
interactive page (target <= 2 s), and the replay's frame rate at 640x480
while playing (target 60 fps where the browser allows; headless Chromium
renders WebGL in software here).

    .venv/bin/python benchmarks/bench_viewer.py [--duration 20]
"""
from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path

import hexcpg


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=20.0)
    ap.add_argument("--screenshot", type=Path, help="also save a screenshot of the page here")
    a = ap.parse_args()
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    with tempfile.TemporaryDirectory() as tmp:
        run = Path(tmp) / "run"
        t0 = time.perf_counter()
        hexcpg.walk(run, gait="tripod", duration=a.duration, video=False)
        page = run / "viewer.html"
        print(f"{a.duration:g} s tripod walk: viewer.html {page.stat().st_size / 1e6:.2f} MB (target <= 5 MB); "
              f"walk and files {time.perf_counter() - t0:.1f} s")
        opts = webdriver.ChromeOptions()
        opts.binary_location = shutil.which("chromium")
        for arg in ("--headless=new", "--no-sandbox", "--disable-dev-shm-usage", "--window-size=1300,1000",
                    "--use-angle=swiftshader", "--enable-unsafe-swiftshader"):
            opts.add_argument(arg)
        d = webdriver.Chrome(service=Service(shutil.which("chromedriver")), options=opts)
        try:
            loads = []
            for _ in range(3):
                d.get(page.as_uri())
                while not d.execute_script("return !!(window.hexcpgViewer && window.hexcpgViewer.ready)"):
                    time.sleep(0.01)
                loads.append(d.execute_script("return window.hexcpgViewer.loadMs") / 1e3)
            print(f"  navigation -> interactive: {min(loads):.2f} s best of 3 ({', '.join(f'{x:.2f}' for x in loads)}; "
                  f"target <= 2 s)")
            for shadows in (True, False):
                d.execute_script(f"hexcpgViewer.setShadows({str(shadows).lower()}); hexcpgViewer.seek(0); "
                                 "hexcpgViewer.play()")
                n0, t0 = d.execute_script("return hexcpgViewer.renderedFrames()"), time.perf_counter()
                time.sleep(3.0)
                n1, t1 = d.execute_script("return hexcpgViewer.renderedFrames()"), time.perf_counter()
                print(f"  replay at 640x480 while playing, shadows {'on' if shadows else 'off'}: "
                      f"{(n1 - n0) / (t1 - t0):.1f} fps (target 60 where the browser allows)")
            renderer = d.execute_script("const g = document.createElement('canvas').getContext('webgl2');"
                                        "const e = g.getExtension('WEBGL_debug_renderer_info');"
                                        "return e ? g.getParameter(e.UNMASKED_RENDERER_WEBGL) : 'unknown';")
            print(f"  WebGL renderer: {renderer}")
            d.execute_script("hexcpgViewer.setShadows(true)")
            if a.screenshot:
                d.execute_script("hexcpgViewer.pause(); hexcpgViewer.seek(6.0)")
                d.save_screenshot(str(a.screenshot))
                print(f"  wrote {a.screenshot}")
        finally:
            d.quit()


if __name__ == "__main__":
    main()
