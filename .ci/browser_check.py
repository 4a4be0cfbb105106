"""Load the built documentation in headless Chromium and check that every picture loads.

Usage: ``python .ci/browser_check.py SITE_DIR SCREENSHOT_DIR`` (``make test-docs`` runs it after ``make
docs``). It opens the landing page and one env family page from ``file://`` with Debian's chromium and
chromedriver through selenium, waits for each page's load event, saves a full-height screenshot of each,
and exits 1 naming every ``<img>`` whose ``naturalWidth`` is 0 (a picture that did not load).
"""

from __future__ import annotations

import sys
from pathlib import Path

PAGES = ("index.html", "envs/coinrun.html", "envs/mazes.html")


def main(site: Path, shots: Path) -> int:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = "/usr/bin/chromium"
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync",
                 "--no-first-run", "--window-size=1280,1024"):  # fmt: skip
        options.add_argument(flag)
    shots.mkdir(parents=True, exist_ok=True)
    failures = []
    driver = webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=options)
    try:
        driver.set_page_load_timeout(60)
        for name in PAGES:
            page = (site / name).resolve()
            if not page.is_file():
                failures.append(f"{name}: not built")
                continue
            driver.get(page.as_uri())  # returns after the load event: every <img> has settled
            images = driver.execute_script(
                "return Array.from(document.images).map(i => [i.getAttribute('src'), i.complete, i.naturalWidth]);"
            )
            height = driver.execute_script("return document.documentElement.scrollHeight;")
            driver.set_window_size(1280, min(max(int(height), 600), 12000))
            shot = shots / (name.replace("/", "_").removesuffix(".html") + ".png")
            driver.save_screenshot(str(shot))
            bad = [src for src, complete, width in images if not complete or width == 0]
            print(f"{name}: {len(images)} images, {len(bad)} not loaded; screenshot {shot}")
            failures += [f"{name}: {src} did not load" for src in bad]
            if not images:
                failures.append(f"{name}: no image at all")
    finally:
        driver.quit()
    for failure in failures:
        print(failure, file=sys.stderr)
    return 1 if failures else 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: browser_check.py SITE_DIR SCREENSHOT_DIR")
    sys.exit(main(Path(sys.argv[1]), Path(sys.argv[2])))
