"""The report in a real browser: headless Chromium (Debian's), driven by Playwright.

    .venv/bin/python -m tests.report_browser paper/build/report.html \
        --config results/run/config.yaml --out results/report-check

At each width (1400 px and 420 px) it loads the page from disk and checks: no horizontal
overflow of the page, every image decoded (``naturalWidth > 0``), no console error or
uncaught exception, every claim's anchor present; at 1400 x 900, that every claim's
verdict and headline are on the first screen; in print layout (A4), that no figure is
taller or wider than a page, so none is cut.  It saves a full-page screenshot per width,
the first screen at 1400 x 900 and a PDF print under ``--out``, and writes the results,
with the page's size and its load time, to ``--out``/check.json.

Playwright downloads no browser here: it drives the system Chromium
(``CHROMIUM``, ``apt-get install -y chromium``; ``tests/browser_setup.sh``).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
from pathlib import Path

CHROMIUM = Path(os.environ.get("LSQ_CHROMIUM", "/usr/bin/chromium"))
# Debian's Chromium headless as root; without the background-networking flags its
# connections are refused many at a time on this kind of machine.
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
WIDTHS = (1400, 420)
FIRST_SCREEN = (1400, 900)
# A4 with the report's 12 mm margins, in CSS pixels (96 per inch).
PRINT_WIDTH_PX = (210 - 24) / 25.4 * 96
PRINT_HEIGHT_PX = (297 - 24) / 25.4 * 96
REQUIRE = "LSQ_REQUIRE_BROWSER"


def unavailable() -> str | None:
    """Return why the browser check cannot run here (no Chromium, no Playwright), or None."""
    if not CHROMIUM.is_file() and not shutil.which(str(CHROMIUM)):
        return f"{CHROMIUM} not found (apt-get install -y chromium; tests/browser_setup.sh)"
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        return "the playwright package is not installed (pip install playwright)"
    return None


def require() -> None:
    """In a test: skip where the browser cannot run, or fail if LSQ_REQUIRE_BROWSER is set
    (CI sets it, so the check cannot silently vanish there)."""
    import pytest

    reason = unavailable()
    if reason is None:
        return
    if os.environ.get(REQUIRE):
        pytest.fail(f"{REQUIRE} is set but the browser check cannot run: {reason}")
    pytest.skip(f"browser check skipped: {reason} (set {REQUIRE}=1 to require it)")


PAGE_FACTS = """(anchors) => {
  const root = document.documentElement;
  const images = [...document.images].map((img) => ({
    alt: img.alt, complete: img.complete, naturalWidth: img.naturalWidth }));
  const missing = anchors.filter((id) => !document.getElementById(id));
  // The outermost elements that stick out on the right, to say what overflows.
  const clipped = (el) => {
    for (let a = el.parentElement; a && a !== root; a = a.parentElement) {
      if (getComputedStyle(a).overflowX !== "visible") return true;
    }
    return false;
  };
  const wide = [...document.body.querySelectorAll("*")].filter((el) => {
    if (clipped(el)) return false;
    const box = el.getBoundingClientRect();
    const parent = el.parentElement.getBoundingClientRect();
    return box.right > root.clientWidth + 0.5 && parent.right <= root.clientWidth + 0.5;
  }).slice(0, 5).map((el) => el.tagName.toLowerCase() + (el.id ? "#" + el.id : "") +
    (el.className && typeof el.className === "string" ? "." + el.className : "") +
    " " + el.textContent.trim().slice(0, 40));
  const nav = performance.getEntriesByType("navigation")[0];
  return {
    scrollWidth: root.scrollWidth, clientWidth: root.clientWidth,
    images: images, missingAnchors: missing, wide: wide,
    loadMs: nav ? nav.loadEventEnd - nav.startTime : null,
    domContentLoadedMs: nav ? nav.domContentLoadedEventEnd - nav.startTime : null,
  };
}"""

FIRST_SCREEN_FACTS = """() => [...document.querySelectorAll("#summary tbody tr")].map((tr) => {
  const box = tr.getBoundingClientRect();
  return { text: tr.innerText.slice(0, 60), bottom: box.bottom };
})"""

PRINT_FACTS = """() => [...document.querySelectorAll("figure")].map((f) => {
  const box = f.getBoundingClientRect();
  return { id: f.id || f.querySelector("img")?.alt?.slice(0, 60), width: box.width,
           height: box.height };
})"""


def check(html: Path, anchors: list[str], out: Path) -> dict:
    """Return the checks' results for the report at ``html`` (see the module docstring);
    the screenshots and PDF go to ``out``."""
    from playwright.sync_api import sync_playwright

    out.mkdir(parents=True, exist_ok=True)
    url = html.resolve().as_uri()
    result = {"page_bytes": html.stat().st_size, "widths": {}}
    with sync_playwright() as p:
        browser = p.chromium.launch(
            executable_path=str(CHROMIUM), headless=True, args=CHROMIUM_ARGS
        )
        try:
            for width in WIDTHS:
                page = browser.new_page(viewport={"width": width, "height": FIRST_SCREEN[1]})
                errors: list[str] = []
                page.on(
                    "console",
                    lambda m, errors=errors: errors.append(m.text) if m.type == "error" else None,
                )
                page.on("pageerror", lambda e, errors=errors: errors.append(str(e)))
                page.on("requestfailed", lambda r, errors=errors: errors.append(f"failed {r.url}"))
                page.goto(url, wait_until="load")
                page.evaluate("Promise.allSettled([...document.images].map((i) => i.decode()))")
                facts = page.evaluate(PAGE_FACTS, anchors)
                entry = {
                    "overflow_px": max(0, facts["scrollWidth"] - facts["clientWidth"]),
                    "overflowing": facts["wide"],
                    "images": len(facts["images"]),
                    "images_without_alt": sum(not i["alt"].strip() for i in facts["images"]),
                    "undecoded_images": [
                        i["alt"][:80]
                        for i in facts["images"]
                        if not i["complete"] or i["naturalWidth"] == 0
                    ],
                    "console_errors": errors,
                    "missing_anchors": facts["missingAnchors"],
                    "load_ms": facts["loadMs"],
                    "dom_content_loaded_ms": facts["domContentLoadedMs"],
                    "screenshot": str(out / f"report-{width}.png"),
                }
                if width == FIRST_SCREEN[0]:
                    rows = page.evaluate(FIRST_SCREEN_FACTS)
                    entry["summary_rows"] = len(rows)
                    entry["summary_below_first_screen"] = [
                        r["text"] for r in rows if r["bottom"] > FIRST_SCREEN[1]
                    ]
                    page.screenshot(path=str(out / "first-screen-1400x900.png"))
                page.screenshot(path=entry["screenshot"], full_page=True)
                result["widths"][str(width)] = entry
                page.close()
            page = browser.new_page(viewport={"width": round(PRINT_WIDTH_PX), "height": 1000})
            page.goto(url, wait_until="load")
            page.emulate_media(media="print")
            boxes = page.evaluate(PRINT_FACTS)
            result["print"] = {
                "figures": len(boxes),
                "cut_figures": [
                    b["id"]
                    for b in boxes
                    if b["height"] > PRINT_HEIGHT_PX or b["width"] > PRINT_WIDTH_PX + 1
                ],
                "pdf": str(out / "report.pdf"),
            }
            page.pdf(path=result["print"]["pdf"], format="A4", print_background=True)
            page.close()
        finally:
            browser.close()
    (out / "check.json").write_text(json.dumps(result, indent=2) + "\n")
    return result


def problems(result: dict) -> list[str]:
    """Return every failed check of ``result``, as sentences (empty: all passed)."""
    found = []
    for width, entry in result["widths"].items():
        if entry["overflow_px"] > 0:
            found.append(
                f"{width} px: the page overflows horizontally by {entry['overflow_px']} px "
                f"({'; '.join(entry['overflowing']) or 'no element found'})"
            )
        if entry["images"] == 0:
            found.append(f"{width} px: the page has no image")
        if entry["images_without_alt"]:
            found.append(f"{width} px: {entry['images_without_alt']} image(s) without alt text")
        for alt in entry["undecoded_images"]:
            found.append(f"{width} px: image not decoded: {alt}")
        for error in entry["console_errors"]:
            found.append(f"{width} px: console error: {error}")
        for anchor in entry["missing_anchors"]:
            found.append(f"{width} px: anchor #{anchor} missing")
        for row in entry.get("summary_below_first_screen", []):
            found.append(f"{width} px: summary row below the first screen: {row}")
        if entry.get("summary_rows") == 0:
            found.append(f"{width} px: the summary has no claim")
    for figure in result.get("print", {}).get("cut_figures", []):
        found.append(f"print: figure larger than an A4 page: {figure}")
    return found


def claim_anchors(config: dict) -> list[str]:
    """Return the anchor of every claim in ``config`` (lsq.report.html's ``claim-<id>``)."""
    return [f"claim-{claim_id}" for claim_id in config.get("claims", {})]


def main(argv: list[str] | None = None) -> None:
    """Command line: check a report, print the results, exit 1 if a check fails."""
    import yaml

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("html", type=Path)
    parser.add_argument("--config", type=Path, default=Path("results/run/config.yaml"))
    parser.add_argument("--out", type=Path, default=Path("results/report-check"))
    args = parser.parse_args(argv)
    reason = unavailable()
    if reason:
        raise SystemExit(f"browser check cannot run: {reason}")
    result = check(args.html, claim_anchors(yaml.safe_load(args.config.read_text())), args.out)
    print(json.dumps(result, indent=2))
    found = problems(result)
    for line in found:
        print("FAIL", line)
    raise SystemExit(1 if found else 0)


if __name__ == "__main__":
    main()
