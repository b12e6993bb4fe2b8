"""The viewer page: assets/viewer.html with its style, script and boot JSON filled in.

The server links the script and style; an exported page inlines them, with the
document, the meshes and the textures, so that one file works offline.
"""

from __future__ import annotations

import base64
import json
import mimetypes
from functools import cache
from importlib import resources
from typing import Any

ASSETS = ("viewer.js", "viewer.css")


@cache
def asset(name: str) -> str:
    return (resources.files("matc.view") / "assets" / name).read_text(encoding="utf-8")


def script_json(data: Any) -> str:
    """JSON that is safe inside <script>: no `</` can close the element early."""
    text = json.dumps(data, separators=(",", ":"), sort_keys=True)
    return text.replace("</", "<\\/").replace("<!--", "<\\!--")


def page(style: str, script: str, boot: dict[str, Any]) -> str:
    template = asset("viewer.html")
    # Each placeholder is replaced once, in order, so no text put in can be taken for one.
    head, rest = template.split("{{STYLE}}", 1)
    middle, rest = rest.split("{{BOOT}}", 1)
    body, tail = rest.split("{{SCRIPT}}", 1)
    return head + style + middle + script_json(boot) + body + script + tail


def linked_page(boot: dict[str, Any]) -> str:
    return page(
        '<link rel="stylesheet" href="viewer.css">', '<script src="viewer.js"></script>', boot
    )


def inline_page(boot: dict[str, Any]) -> str:
    style = asset("viewer.css").replace("</", "<\\/")
    script = asset("viewer.js").replace("</script", "<\\/script")
    return page(f"<style>\n{style}</style>", f"<script>\n{script}</script>", boot)


def data_uri(path: str) -> str:
    kind = mimetypes.guess_type(path)[0] or "application/octet-stream"
    with open(path, "rb") as handle:
        return f"data:{kind};base64,{base64.b64encode(handle.read()).decode('ascii')}"
