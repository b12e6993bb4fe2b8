"""docs/viewer.png: `matc view examples/masks.mat` in Debian's headless chromium.

.venv/bin/python scripts/viewer_screenshot.py [--mesh teapot] [--out docs/viewer.png]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))

from browser import launch, until  # noqa: E402

from matc.view.server import LiveMaterial, ViewServer  # noqa: E402


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--file", default=str(ROOT / "examples" / "masks.mat"))
    parser.add_argument("--mesh", default="teapot")
    parser.add_argument("--out", default=str(ROOT / "docs" / "viewer.png"))
    args = parser.parse_args()
    from playwright.sync_api import sync_playwright

    server = ViewServer(LiveMaterial(args.file), "127.0.0.1", 0).start()
    try:
        with sync_playwright() as playwright, tempfile.TemporaryDirectory() as profile:
            context = launch(playwright, profile)
            page = context.new_page()
            page.goto(f"{server.url}?mesh={args.mesh}")
            until(page, "window.matcViewer && window.matcViewer.ready", 60)  # CSP: no eval
            page.evaluate("window.matcViewer.idle()")
            page.screenshot(path=args.out)
            context.close()
    finally:
        server.stop()
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
