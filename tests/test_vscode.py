"""The VS Code extension (editors/vscode/): npm ci, build, grammar and bundle
tests, the packaged .vsix, and the "Show Node Graph" and "Open 3D Preview"
webview pages in Debian's chromium. Needs node and npm (the npm registry only
for the first `npm ci`) and /usr/bin/chromium; fails, never skips, without them."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
import urllib.parse
import zipfile
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

import pytest
from browser import page_errors  # the `chromium` fixture comes from conftest's plugin
from test_viewer_browser import SIZE, _assert_close, _built, _capture, _reference

from matc.preview.render import Renderer, View

if TYPE_CHECKING:
    from playwright.sync_api import BrowserContext, Page

ROOT = Path(__file__).resolve().parent.parent
EXTENSION = ROOT / "editors" / "vscode"
VSIX = EXTENSION / "matc-0.1.0.vsix"
REQUIRED_IN_VSIX = [
    "extension/dist/extension.js",
    "extension/dist/viewer/viewer.js",
    "extension/dist/viewer/viewer.css",
    "extension/syntaxes/mat.tmLanguage.json",
    "extension/language-configuration.json",
    "extension/package.json",
]


def _matc_executable() -> str | None:
    beside = Path(sys.executable).parent / "matc"
    if beside.exists():
        return str(beside)
    return shutil.which("matc")


def _npm(*args: str, timeout: float = 300) -> subprocess.CompletedProcess[str]:
    npm = shutil.which("npm")
    if npm is None:
        pytest.fail(
            "npm is not on PATH: the VS Code extension tests need Node.js 20+ and npm "
            "(Debian: apt-get install nodejs npm)",
            pytrace=False,
        )
    env = dict(os.environ)
    matc = _matc_executable()
    if matc:
        env["MATC_LSP_PATH"] = matc
    env.setdefault("npm_config_update_notifier", "false")
    env.setdefault("npm_config_fund", "false")
    env.setdefault("npm_config_audit", "false")
    result = subprocess.run(
        [npm, *args],
        cwd=EXTENSION,
        env=env,
        capture_output=True,
        text=True,
        timeout=timeout,
    )
    assert result.returncode == 0, (
        f"npm {' '.join(args)} failed ({result.returncode}):\n"
        f"{result.stdout[-4000:]}\n{result.stderr[-4000:]}"
    )
    return result


@pytest.fixture(scope="module")
def installed() -> None:
    modules = EXTENSION / "node_modules"
    lock = EXTENSION / "package-lock.json"
    marker = modules / ".package-lock.json"  # written by npm on install
    if not marker.exists() or lock.stat().st_mtime > marker.stat().st_mtime:
        _npm("ci", "--no-audit", "--no-fund", timeout=600)


@pytest.fixture(scope="module")
def built(installed: None) -> None:
    _npm("run", "build")


def test_typecheck(installed: None) -> None:
    _npm("run", "typecheck")


def test_grammar_and_bundle_load(built: None) -> None:
    result = _npm("test")
    out = result.stdout
    assert "tokens.test.mat run successfuly" in out, out
    assert "nodes.test.mat run successfuly" in out, out
    assert "custom.test.mat run successfuly" in out, out  # node, return, import, ///
    assert "scene.test.mat run successfuly" in out, out  # scene, light, dynamic light
    assert "contributes matc.showGlsl, matc.showGraph, matc.openPreview, matc.build" in out, out
    assert "activate registers matc.showGlsl" in out, out
    assert "take VS Code's real cspSource and refuse" in out, out
    if _matc_executable():
        assert "matc.showGlsl returns the fragment shader" in out, out
        assert "matc.showGraph shows the server's diagram" in out, out
        assert "matc.openPreview posts the server's document on each edit" in out, out


def test_package_lists_bundle_grammar_and_configuration(built: None) -> None:
    VSIX.unlink(missing_ok=True)
    _npm("run", "package")
    assert VSIX.exists(), "npm run package wrote no matc-0.1.0.vsix"
    with zipfile.ZipFile(VSIX) as archive:
        names = set(archive.namelist())
        for required in REQUIRED_IN_VSIX:
            assert required in names, f"{required} missing from the .vsix: {sorted(names)}"
        assert not any(n.startswith("extension/node_modules/") for n in names)
        assert not any(n.startswith("extension/src/") for n in names)
        manifest = json.loads(archive.read("extension/package.json"))
        # The viewer is the one `matc view` serves, copied at build time.
        for name in ("viewer.js", "viewer.css"):
            packaged = archive.read(f"extension/dist/viewer/{name}")
            assert (
                packaged == (ROOT / "compiler" / "matc" / "view" / "assets" / name).read_bytes()
            ), name
    assert manifest["name"] == "matc" and manifest["publisher"] == "matc"
    assert manifest["engines"]["vscode"] == "^1.85.0"
    assert [lang["id"] for lang in manifest["contributes"]["languages"]] == ["mat"]
    commands = {c["command"] for c in manifest["contributes"]["commands"]}
    assert {"matc.showGlsl", "matc.showGraph", "matc.openPreview", "matc.build"} <= commands


def _copy_out(tmp_path: Path) -> Path:
    """The extension's tracked files in a folder outside the repository, with
    this checkout's node_modules linked in (npm ci again would cost minutes)."""
    listed = subprocess.run(
        ["git", "ls-files", "-z", "."], cwd=EXTENSION, capture_output=True, check=True
    ).stdout.decode()
    copy = tmp_path / "vscode"
    for name in filter(None, listed.split("\0")):
        (copy / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy2(EXTENSION / name, copy / name)
    (copy / "node_modules").symlink_to(EXTENSION / "node_modules")
    return copy


def _npm_in(folder: Path, env: dict[str, str], *args: str) -> subprocess.CompletedProcess[str]:
    npm = shutil.which("npm")
    assert npm, "npm is not on PATH"
    outer = {k: v for k, v in os.environ.items() if k != "MATC_VIEWER_ASSETS"}
    return subprocess.run(
        [npm, *args],
        cwd=folder,
        env={**outer, "npm_config_update_notifier": "false", **env},
        capture_output=True,
        text=True,
        timeout=300,
    )


def test_package_builds_outside_the_repository(installed: None, tmp_path: Path) -> None:
    """The viewer comes from the installed matc package when the folder is not
    in the repository; without one, the build says what to set."""
    copy = _copy_out(tmp_path)
    lost = _npm_in(copy, {"MATC_PYTHON": str(tmp_path / "no-python")}, "run", "package")
    assert lost.returncode != 0 and not (copy / "matc-0.1.0.vsix").exists()
    assert "copy-viewer: the viewer is not in the repository" in lost.stderr, lost.stderr
    assert "MATC_VIEWER_ASSETS" in lost.stderr and "MATC_PYTHON" in lost.stderr
    assert "Traceback" not in lost.stderr and "    at " not in lost.stderr  # one message

    built = _npm_in(copy, {"MATC_PYTHON": sys.executable}, "run", "package")
    assert built.returncode == 0, built.stdout[-3000:] + built.stderr[-3000:]
    import matc.view

    assets = Path(matc.view.__file__).parent / "assets"
    assert f"copy-viewer: viewer.js, viewer.css from {assets}" in built.stdout
    with zipfile.ZipFile(copy / "matc-0.1.0.vsix") as archive:
        for name in ("viewer.js", "viewer.css"):
            assert archive.read(f"extension/dist/viewer/{name}") == (assets / name).read_bytes()
        assert "extension/dist/extension.js" in archive.namelist()


# ---- "matc: Show Node Graph": the webview page in a real browser ----

NONCE = "dGVzdC1ub25jZS0xMjM0NTY3OA=="
# Records what the page posts; keeps its state in sessionStorage, so a reload
# stands for VS Code reloading a hidden webview. The click listener is VS Code's
# own (handleInnerClick in webview/browser/pre/index.html, 1.100): it takes any
# clicked <a> with a truthy .href for a link and posts its URI through a
# MessagePort; an SVG <a> without href has an SVGAnimatedString there, which
# cannot be cloned (DataCloneError).
VSCODE_STUB = """
window.posted = [];
window.linksClicked = [];
const host = new MessageChannel();
host.port2.onmessage = (event) => window.linksClicked.push(event.data);
window.addEventListener("click", (event) => {
  for (const node of event.composedPath()) {
    if (node.tagName && node.tagName.toLowerCase() === "a" && node.href) {
      host.port1.postMessage({ type: "did-click-link", uri: node.href.baseVal || node.href });
      event.preventDefault();
      return;
    }
  }
});
window.acquireVsCodeApi = () => ({
  postMessage: (message) => window.posted.push(message),
  getState: () => JSON.parse(sessionStorage.getItem("state") || "null") || undefined,
  setState: (state) => sessionStorage.setItem("state", JSON.stringify(state)),
});
"""


def _page_html(script: str, request: dict[str, Any]) -> str:
    """A webview page as the built extension writes it (editors/vscode/test/SCRIPT
    runs the bundled page module on `request`)."""
    node = shutil.which("node")
    assert node, "node is not on PATH"
    return subprocess.run(
        [node, str(EXTENSION / "test" / script)],
        input=json.dumps(request),
        capture_output=True,
        text=True,
        check=True,
        timeout=30,
    ).stdout


def _graph_message(path: Path) -> dict[str, Any]:
    """What the extension posts for `path`: the server's matc.showGraph answer
    (the same functions lsp/matc_lsp/server.py calls) plus title, source and image base."""
    from matc.syntax.source import Source
    from matc_lsp.features import analysis_of, graph_svg
    from matc_lsp.graph_view import graph_view

    text = path.read_text()
    svg = graph_svg(Source(str(path), text))
    assert svg is not None, "no SVG: is Graphviz installed? (Debian package graphviz)"
    view = graph_view(svg, analysis_of(str(path), text))
    return {
        "type": "graph",
        "title": path.name,
        "source": path.as_uri(),
        "imageBase": path.parent.as_uri() + "/",
        **view,
    }


def _line_of(path: Path, start: str) -> int:
    return next(
        i for i, s in enumerate(path.read_text().splitlines()) if s.strip().startswith(start)
    )


@pytest.fixture
def graph_page(
    built: None,
    chromium: BrowserContext,
    tmp_path: Path,
) -> Iterator[tuple[Page, list[str]]]:
    """The page graphHtml writes for examples/masks.mat, as a file:// page
    (cspSource file:, so the texture thumbnails load) under the stub API, and
    the page's errors (CSP violations are console errors): none by the end."""
    initial = _graph_message(ROOT / "examples" / "masks.mat")
    html = _page_html("graph-html.js", {"initial": initial, "nonce": NONCE, "cspSource": "file:"})
    page_file = tmp_path / "graph.html"
    page_file.write_text(html)
    page = chromium.new_page()
    page.set_viewport_size({"width": 640, "height": 480})
    errors = page_errors(page)
    page.add_init_script(VSCODE_STUB)
    page.goto(page_file.as_uri())
    page.wait_for_selector('[id="RedWood.red"]')
    yield page, errors
    page.close()
    assert errors == [], errors


def _until(page: Page, expression: str, timeout: float = 10) -> None:
    """Polls `expression` from here: page.wait_for_function evaluates it with
    eval in the page, which the page's CSP (rightly) refuses."""
    deadline = time.monotonic() + timeout
    while not page.evaluate(expression):
        assert time.monotonic() < deadline, f"timed out waiting for {expression}"
        time.sleep(0.02)


def _posted(page: Page, count: int) -> list[dict[str, Any]]:
    _until(page, f"window.posted.length >= {count}")
    return list(page.evaluate("window.posted"))


def test_graph_page_click_reveals_the_node_line(graph_page: tuple[Page, list[str]]) -> None:
    page, _ = graph_page
    masks = ROOT / "examples" / "masks.mat"
    csp = page.get_attribute('meta[http-equiv="Content-Security-Policy"]', "content") or ""
    assert f"script-src 'nonce-{NONCE}'" in csp and "default-src 'none'" in csp
    assert "unsafe" not in csp and "http" not in csp
    assert _posted(page, 1)[0] == {"type": "ready"}
    page.click('[id="RedWood.red"]')
    reveal = _posted(page, 2)[1]
    assert reveal["type"] == "reveal" and reveal["source"] == masks.as_uri()
    assert (reveal["id"], reveal["line"]) == ("RedWood.red", _line_of(masks, "red ="))
    page.click('[id="RedWood.output"]')
    assert _posted(page, 3)[2]["line"] == _line_of(masks, "color =")
    page.click('[id="RedWood"] > text >> nth=0')  # the material's frame: its label
    assert _posted(page, 4)[3]["line"] == _line_of(masks, "material RedWood")
    # Keyboard: nodes are focusable buttons; Enter reveals.
    page.focus('[id="RedWood.mask"]')
    page.keyboard.press("Enter")
    assert _posted(page, 5)[4]["line"] == _line_of(masks, "mask =")
    # Texture thumbnails resolve against the .mat file's folder.
    hrefs = page.eval_on_selector_all("image", "els => els.map(e => e.href.baseVal)")
    assert (masks.parent / "textures" / "wood.png").as_uri() in hrefs
    # No click in the diagram reached VS Code's link handler (the fixture's
    # check that the page logged no error covers the DataCloneError it threw).
    assert page.evaluate("window.linksClicked") == []


def test_graph_page_updates_and_keeps_the_last_diagram_on_error(
    graph_page: tuple[Page, list[str]],
) -> None:
    page, _ = graph_page
    basic = ROOT / "examples" / "basic.mat"
    post = "message => window.postMessage(message, '*')"
    page.evaluate(post, _graph_message(basic))
    page.wait_for_selector('[id="Stone.diffuse"]')
    assert page.query_selector('[id="RedWood.red"]') is None
    assert page.text_content("#title") == "basic.mat"
    page.click('[id="Stone.shine"]')
    reveal = _posted(page, 2)[1]
    assert reveal["source"] == basic.as_uri() and reveal["line"] == _line_of(basic, "shine =")

    message = "matc: basic.mat does not compile (1 error; see the Problems panel)."
    page.evaluate(post, {"type": "error", "title": "basic.mat", "message": message})
    page.wait_for_selector("#status:not([hidden])")
    status = page.text_content("#status") or ""
    assert message in status and "last diagram" in status
    assert page.query_selector('[id="Stone.diffuse"]') is not None
    assert "stale" in (page.get_attribute("#canvas", "class") or "")

    # A reloaded webview (hidden, then shown) comes back from its state.
    page.reload()
    page.wait_for_selector('[id="Stone.diffuse"]')
    assert message in (page.text_content("#status") or "")
    page.evaluate(post, _graph_message(basic))
    page.wait_for_selector("#status[hidden]", state="attached")
    assert "stale" not in (page.get_attribute("#canvas", "class") or "")


def _svg_width(page: Page) -> float:
    return float(
        page.evaluate("document.querySelector('#canvas svg').getBoundingClientRect().width")
    )


def test_graph_page_fits_zooms_and_drops_active_content(graph_page: tuple[Page, list[str]]) -> None:
    page, errors = graph_page
    fitted = _svg_width(page)
    assert 400 < fitted <= 640 - 16, fitted  # masks is ~887 px wide at 1:1
    page.click("#zoom-in")
    assert abs(_svg_width(page) - fitted * 1.25) < 1
    page.click("#actual")
    assert abs(_svg_width(page) - 665.2 * 4 / 3) < 2
    page.click("#fit")
    assert abs(_svg_width(page) - fitted) < 1
    page.mouse.move(300, 200)
    page.keyboard.down("Control")
    page.mouse.wheel(0, -200)
    page.keyboard.up("Control")
    _until(
        page, f"document.querySelector('#canvas svg').getBoundingClientRect().width > {fitted + 10}"
    )

    hostile = (
        '<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" '
        'width="200pt" height="100pt" viewBox="0 0 200 100" onload="window.pwned=1">'
        "<script>window.pwned=2</script>"
        '<g id="X.a" class="node matc-node" onclick="window.pwned=3">'
        '<a xlink:href="javascript:window.pwned=4" xlink:title="const a — x.mat:3">'
        '<rect width="100" height="50" fill="#444"/></a></g>'
        '<image href="https://example.com/remote.png" width="10" height="10"/></svg>'
    )
    nodes = [{"id": "X.a", "line": 2, "character": 4}]
    message = {"type": "graph", "title": "x.mat", "source": "file:///x.mat", "svg": hostile}
    page.evaluate("m => window.postMessage(m, '*')", {**message, "nodes": nodes})
    page.wait_for_selector('[id="X.a"]')
    # Parsing the SVG (before the page drops its handlers) trips the CSP: blocked.
    assert errors and all("Content Security Policy" in e and "blocked" in e for e in errors)
    errors.clear()
    page.click('[id="X.a"]')
    assert _posted(page, 2)[1] == {
        "type": "reveal",
        "source": "file:///x.mat",
        "id": "X.a",
        "line": 2,
        "character": 4,
    }
    assert page.evaluate("window.pwned") is None
    assert page.query_selector("#canvas script, #canvas [onload], #canvas [onclick]") is None
    assert page.query_selector('#canvas image[href^="https"]') is None


# ---- "matc: Open 3D Preview": the viewer page in a real browser ----
#
# The page is served as VS Code serves a webview: from one origin, with the
# viewer's files and the textures from another (asWebviewUri's), answered with
# `Access-Control-Allow-Origin: *` as VS Code's webview service worker does.
# Both origins are playwright routes: nothing touches the network.

WEBVIEW = "https://webview.matc.test"
# What VS Code 1.100 gives: asWebviewUri's origin and webview.cspSource (two
# sources, one a quoted keyword), as code-server 4.100.3 shows them.
RESOURCES = "https://file+.vscode-resource.vscode-cdn.net"
CSP_SOURCE = "'self' https://*.vscode-cdn.net"
VIEWER = EXTENSION / "dist" / "viewer"


def _webview_uri(path: Path) -> str:
    """What asWebviewUri makes of a file: its path on the resource origin."""
    return RESOURCES + urllib.parse.quote(str(path.resolve()))


def _preview_stub(meshes: dict[str, str]) -> str:
    """acquireVsCodeApi as the extension answers it: every message recorded, mesh
    requests answered (asynchronously, as postMessage is) with matc.viewMesh's base64."""
    return f"""
window.posted = [];
const meshes = {json.dumps(meshes)};
window.acquireVsCodeApi = () => ({{
  postMessage: (message) => {{
    window.posted.push(message);
    if (message.type === "mesh") {{
      const base64 = meshes[message.name];
      const answer = base64 ? {{ base64 }} : {{ error: "no mesh " + message.name }};
      setTimeout(() => window.postMessage({{ type: "mesh", name: message.name, ...answer }}, "*"));
    }}
  }},
  getState: () => undefined,
  setState: () => undefined,
}});
"""


def _preview_document(path: Path, text: str | None = None) -> dict[str, Any]:
    """What the extension posts for `path`: the server's matc.viewDocument answer
    (lsp/matc_lsp/view.py, as lsp/matc_lsp/server.py calls it), sampler urls as webview URIs."""
    from matc_lsp.view import document_for_view

    document = document_for_view(str(path), path.read_text() if text is None else text)
    for material in document["materials"]:
        assert all("program" not in n for n in material["nodes"])  # asked for when shown
        _webview_urls(material["program"])
    return document


def _webview_urls(program: dict[str, Any]) -> dict[str, Any]:
    """The program with its samplers' file: URLs as webview URIs, as the extension maps them."""
    for sampler in program["samplers"]:
        file = urllib.parse.unquote(urllib.parse.urlsplit(sampler["url"]).path)
        sampler["url"] = _webview_uri(Path(file))
    return program


def _serve_resources(page: Page, roots: list[Path]) -> None:
    """The resource origin serves files under `roots` only, as localResourceRoots."""
    import mimetypes

    def answer(route: Any) -> None:
        path = Path(urllib.parse.unquote(urllib.parse.urlsplit(route.request.url).path))
        if not any(path.is_relative_to(root) for root in roots) or not path.is_file():
            route.fulfill(status=404, body="not found")
            return
        kind = mimetypes.guess_type(path.name)[0] or "application/octet-stream"
        headers = {"Content-Type": kind, "Access-Control-Allow-Origin": "*"}
        route.fulfill(status=200, headers=headers, body=path.read_bytes())

    page.route(RESOURCES + "/**", answer)


@pytest.fixture
def preview_page(built: None, chromium: BrowserContext) -> Iterator[tuple[Page, list[str]]]:
    """The page previewHtml writes, on the webview origin, under the stub API;
    the page's errors (CSP violations among them): none by the end."""
    import base64

    from matc.preview.meshes import MESHES
    from matc.view.payload import mesh_buffer

    request = {
        "nonce": NONCE,
        "cspSource": CSP_SOURCE,
        "scriptUri": _webview_uri(VIEWER / "viewer.js"),
        "styleUri": _webview_uri(VIEWER / "viewer.css"),
    }
    html = _page_html("preview-html.js", request)
    meshes = {name: base64.b64encode(mesh_buffer(name)).decode("ascii") for name in MESHES}
    page = chromium.new_page()
    errors = page_errors(page)
    page.add_init_script(_preview_stub(meshes))
    page.route(WEBVIEW + "/**", lambda route: route.fulfill(body=html, content_type="text/html"))
    _serve_resources(page, [VIEWER.resolve(), (ROOT / "examples").resolve()])
    page.goto(f"{WEBVIEW}/index.html?size={SIZE}x{SIZE}&aa=0")
    _until(page, "window.posted.some(m => m.type === 'ready')")
    yield page, errors
    page.close()
    assert errors == [], errors


def _post_document(page: Page, document: dict[str, Any]) -> None:
    page.evaluate("d => window.postMessage({type: 'document', document: d}, '*')", document)


def test_preview_page_draws_what_the_moderngl_preview_draws(
    preview_page: tuple[Page, list[str]], gl: Any
) -> None:
    page, _ = preview_page
    csp = page.get_attribute('meta[http-equiv="Content-Security-Policy"]', "content") or ""
    assert "default-src 'none'" in csp and f"script-src 'nonce-{NONCE}'" in csp
    assert "unsafe" not in csp
    masks = ROOT / "examples" / "masks.mat"
    _post_document(page, _preview_document(masks))
    _until(page, "window.matcViewer.ready", timeout=60)
    page.evaluate("window.matcViewer.idle()")
    assert [m["name"] for m in page.evaluate("window.posted") if m["type"] == "mesh"] == ["sphere"]
    renderer = Renderer(gl)
    built = _built(masks)
    for mesh in ("sphere", "teapot"):
        page.click(f'button[data-mesh="{mesh}"]')
        page.evaluate("window.matcViewer.idle()")
        _assert_close(_capture(page), _reference(renderer, built, View(mesh=mesh)), mesh)
    state = page.evaluate("window.matcViewer.state()")
    assert state["material"] == "RedWood" and not state["overlay"] and not state["fallback"]


def test_preview_page_keeps_the_last_image_under_a_broken_document(
    preview_page: tuple[Page, list[str]],
) -> None:
    page, _ = preview_page
    masks = ROOT / "examples" / "masks.mat"
    text = masks.read_text()
    _post_document(page, _preview_document(masks))
    _until(page, "window.matcViewer.ready", timeout=60)
    page.evaluate("window.matcViewer.idle()")
    good = _capture(page)
    broken = _preview_document(masks, text.replace("color = patch", "color = nope"))
    assert broken["ok"] is False
    _post_document(page, broken)
    _until(page, "window.matcViewer.documents === 2 && window.matcViewer.state().overlay")
    overlay = page.inner_text(".matc-overlay")
    assert "E012" in overlay and "nope" in overlay and "last good shader" in overlay
    assert (good == _capture(page)).all(), "the last good shader still draws"

    programs = page.evaluate("window.matcViewer.programs")
    blue = text.replace("vec4(1, 0, 0, 1)", "vec4(0, 0, 1, 1)")
    _post_document(page, _preview_document(masks, blue))
    _until(page, f"window.matcViewer.programs > {programs} && !window.matcViewer.state().overlay")
    page.evaluate("window.matcViewer.idle()")
    assert abs(_capture(page).astype(int) - good.astype(int)).mean() > 0.5  # blue, not red


def test_preview_page_posts_save_and_reveal(preview_page: tuple[Page, list[str]]) -> None:
    page, _ = preview_page
    masks = ROOT / "examples" / "masks.mat"
    document = _preview_document(masks)
    _post_document(page, document)
    _until(page, "window.matcViewer.ready", timeout=60)
    page.click("#show-shader")
    page.click("#save-shader")
    _until(page, "window.posted.some(m => m.type === 'saveShader')")
    [save] = [m for m in page.evaluate("window.posted") if m["type"] == "saveShader"]
    glsl = document["materials"][0]["glsl"]
    program = document["materials"][0]["program"]
    assert (save["name"], save["text"]) in {
        ("RedWood.frag", glsl["fragment"]),
        ("RedWood.vert", glsl["vertex"]),
        ("RedWood.frag", program["fragment"]),
        ("RedWood.vert", program["vertex"]),
    }
    # A param's line link asks the editor for that (1-based) line.
    page.click('[data-param="tint"] .matc-line')
    _until(page, "window.posted.some(m => m.type === 'reveal')")
    [reveal] = [m for m in page.evaluate("window.posted") if m["type"] == "reveal"]
    assert reveal == {"type": "reveal", "line": _line_of(masks, "param tint") + 1}


def test_preview_page_asks_for_a_node_program_and_draws_it(
    preview_page: tuple[Page, list[str]],
) -> None:
    """Documents leave node programs out; choosing a preview node posts {type: "node"},
    and the program the extension answers with (matc.viewNode) is what the page draws."""
    from matc.driver import analyse
    from matc.syntax.source import Source
    from matc_lsp.view import node_for_view

    page, _ = preview_page
    masks = ROOT / "examples" / "masks.mat"
    _post_document(page, _preview_document(masks))
    _until(page, "window.matcViewer.ready", timeout=60)
    page.evaluate("window.matcViewer.idle()")
    lit = _capture(page)
    programs = page.evaluate("window.matcViewer.programs")
    page.select_option("#preview-node", "mask")
    _until(page, "window.posted.some(m => m.type === 'node')")
    [asked] = [m for m in page.evaluate("window.posted") if m["type"] == "node"]
    assert asked == {"type": "node", "material": "RedWood", "name": "mask"}
    program = node_for_view(analyse(Source(str(masks), masks.read_text())), asked)
    assert program is not None
    page.evaluate(
        "p => window.postMessage({type: 'node', material: 'RedWood', name: 'mask', program: p})",
        _webview_urls(program),
    )
    _until(page, f"window.matcViewer.programs > {programs}")
    page.evaluate("window.matcViewer.idle()")
    state = page.evaluate("window.matcViewer.state()")
    assert state["node"] == "mask" and not state["fallback"] and state["lastError"] is None
    assert (
        abs(_capture(page).astype(int) - lit.astype(int)).mean() > 5
    )  # the mask, not the lit wood
