"""After ``make docs``: opens pages of the site in headless Chromium (Debian's chromium and
chromedriver, driven by selenium, as the report's browser test does), checks that each page
loads its pictures and raises no script error, and saves screenshots into
``target/docs/screenshots/``: the API page of :class:`xjoint.Pctc` and the first tutorial.

Usage: ``python docs/screenshots.py target/docs/html target/docs/screenshots``
"""

from __future__ import annotations

import glob
import os
import shutil
import sys
import time

PAGES = {  # screenshot name: (page, element to scroll to, or None)
    "api-pctc.png": ("_generated/api/*-xjoint.control.html", "xjoint.control.Pctc"),
    "tutorial-paper-to-robot.png": ("tutorials/paper_to_robot.html", None),
    "tutorial-paper-to-robot-stability.png": ("tutorials/paper_to_robot.html", "paper_to_robot-stability"),
}


def main(html: str, out: str) -> int:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    driver_path = shutil.which("chromedriver")
    if chromium is None or driver_path is None:
        raise SystemExit("docs/screenshots.py: headless Chromium is needed (make installs Debian's chromium and "
                         "chromium-driver)")
    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1280,1400",
                 "--allow-file-access-from-files"):
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    os.makedirs(out, exist_ok=True)
    driver = webdriver.Chrome(service=Service(driver_path), options=options)
    problems = []
    try:
        for name, (page, anchor) in PAGES.items():
            paths = glob.glob(os.path.join(html, page))
            if len(paths) != 1:
                problems.append(f"{page}: expected one page, found {paths}")
                continue
            path = os.path.abspath(paths[0])
            driver.get("file://" + path)
            broken = driver.execute_script(
                "return Array.from(document.images).filter(i => !i.complete || i.naturalWidth === 0).map(i => i.src);")
            errors = [e["message"] for e in driver.get_log("browser") if e["level"] == "SEVERE"]
            if broken or errors:
                problems.append(f"{page}: pictures not loaded {broken}, script errors {errors}")
            if anchor is not None:
                found = driver.execute_script(
                    "const e = document.getElementById(arguments[0]) || Array.from(document.images).find("
                    "i => i.src.includes(arguments[0])); if (e) { e.scrollIntoView({behavior: 'instant', block: 'start'}); "
                    "return true; } return false;", anchor)
                time.sleep(0.5)
                if not found:
                    problems.append(f"{page}: {anchor} not found")
            driver.save_screenshot(os.path.join(out, name))
            print(f"screenshot {os.path.join(out, name)} ({page})")
    finally:
        driver.quit()
    if problems:
        raise SystemExit("docs/screenshots.py: " + "; ".join(problems))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], sys.argv[2]))
