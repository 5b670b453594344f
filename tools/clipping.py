"""Which pages of the built docs site clip a table, a figure or a command at a given width.

    mkdocs build && python tools/clipping.py [--width 1280] [--site site]

Each page is opened in headless Chromium (Debian's ``chromium``) at the width, with a script that
lists every table, code block and image whose content is wider than the box that shows it (the
reader would have to scroll it sideways, or the image is scaled below its text's size). Prints one
line per such element and exits 1 when there is one.
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PROBE = """<script>
window.addEventListener("load", () => {
  const found = [];
  const name = (el) => el.tagName.toLowerCase() + (el.className ? "." + String(el.className).split(" ")[0] : "");
  const text = (el) => (el.innerText || el.getAttribute("src") || "").trim().split("\\n")[0].slice(0, 60);
  for (const el of document.querySelectorAll(".md-content .md-typeset__scrollwrap, .md-content pre > code")) {
    if (el.scrollWidth > el.clientWidth + 1) found.push([name(el), el.scrollWidth, el.clientWidth, text(el)]);
  }
  for (const img of document.querySelectorAll(".md-content img")) {
    const shown = img.getBoundingClientRect().width;
    if (img.naturalWidth > 0 && shown + 1 < img.naturalWidth * 0.55)
      found.push(["img", img.naturalWidth, Math.round(shown), img.getAttribute("src")]);
  }
  document.body.setAttribute("data-clipped", JSON.stringify(found));
});
</script>"""
"""Reports elements whose content overflows; an image shown at under 55% of its own width (its
text, drawn for 1:1, then shrinks below legibility)."""


def clipped(page: Path, width: int, browser: str) -> list[list[object]]:
    """The clipped elements of one built page, as [kind, content width, shown width, what]."""
    with tempfile.TemporaryDirectory() as tmp:
        probe = page.with_name(f".probe-{page.name}")
        probe.write_text(
            page.read_text(encoding="utf-8").replace("</body>", PROBE + "</body>"), encoding="utf-8"
        )
        try:
            dom = subprocess.run(
                [browser, "--headless", "--no-sandbox", "--disable-gpu", f"--user-data-dir={tmp}",
                 f"--window-size={width},900", "--virtual-time-budget=5000", "--dump-dom", probe.as_uri()],
                capture_output=True, text=True, timeout=120, check=True,
            ).stdout  # fmt: skip
        finally:
            probe.unlink()
    found = re.search(r'data-clipped="([^"]*)"', dom)
    if found is None:
        raise SystemExit(f"{page}: the probe did not run (no data-clipped in the page)")
    return json.loads(found[1].replace("&quot;", '"').replace("&amp;", "&"))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--width", type=int, default=1280, help="the window's width, px")
    parser.add_argument("--site", type=Path, default=ROOT / "site", help="the built site (mkdocs build)")
    args = parser.parse_args()
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if browser is None:
        raise SystemExit("no chromium on PATH: apt-get install chromium")
    if not (args.site / "index.html").exists():
        raise SystemExit(f"{args.site}: no built site here (mkdocs build)")
    pages = sorted(p for p in args.site.rglob("*.html") if "api" not in p.parts and p.name != "404.html")
    bad = 0
    for page in pages:
        for kind, content, shown, what in clipped(page, args.width, browser):
            bad += 1
            print(f"{page.relative_to(args.site)}: {kind} {content} px in {shown} px: {what}")
    print(f"{len(pages)} pages at {args.width} px: {'nothing clipped' if not bad else f'{bad} clipped'}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
