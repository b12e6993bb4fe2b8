"""The VS Code extension in a real VS Code: code-server 4.100.3 (VS Code 1.100.3,
from the npm registry; scripts/install_code_server.sh installs it once into
~/.cache/matc/) with the .vsix that `npm run package` builds installed into it,
a workspace holding copies of the examples and the language server at this
environment's matc, driven through Debian's chromium by playwright.

What a person would see: the language mode and the theme's token colours, a
diagnostic and its quick fix after typing an error, completion, hover, each
contributed command doing something visible (GLSL beside the source, the graph's
nodes revealing their lines, the 3D preview drawing, Build Material writing the
shaders and leaving the Problems panel to the language server), and no error in
the extension host's log or any page. One workbench serves the whole module:
the tests run in order, each on its own example where it edits one.

A missing piece (node 20, npm, ripgrep, libkrb5-dev, a C++ tool chain,
chromium, playwright) is a failure naming what to install (scripts/setup.sh
installs them all), never a skip."""

from __future__ import annotations

import io
import json
import os
import re
import shutil
import subprocess
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import pytest
from browser import page_errors  # the `chromium` fixture comes from conftest's plugin
from test_vscode import EXTENSION, VSIX, _matc_executable, _npm

if TYPE_CHECKING:
    import numpy as np
    from playwright.sync_api import BrowserContext, ConsoleMessage, Frame, Page

ROOT = Path(__file__).resolve().parent.parent
INSTALL = ROOT / "scripts" / "install_code_server.sh"
EXAMPLES = ROOT / "examples"
THEME = "Default Dark Modern"
# What Default Dark Modern paints (comment, keyword, number, string; the rest
# come from the server's semantic tokens: type, parameter, function).
COLOURS = {
    "// Experiment": "rgb(106, 153, 85)",
    "material": "rgb(86, 156, 214)",
    "0.3": "rgb(181, 206, 168)",
    '"textures/wood.png"': "rgb(206, 145, 120)",
    "RedWood": "rgb(78, 201, 176)",
    "tint": "rgb(156, 220, 254)",
    "lerp": "rgb(220, 220, 170)",
}
# A library and a file importing it (custom nodes: issue 12).
WOOD = """/// Wood grain: x times a scale.
node grain(x: float, scale: float = 2) -> float {
    return x * scale
}
"""
PLANKS = """import "lib/wood.mat"

/// Planks: grain, twice.
node planks(x: float) -> float {
    return grain(x) * 2
}

material Planks {

    output { color = vec3(planks(0.25)) }
}
"""
# A material and two written scenes for the preview's scene picker: Sun lights
# it from above, Dark has no light at all (only what no light needs: black).
SCENED = """material Clay {
    output {
        color = vec3(0.8, 0.5, 0.3)
        specular = vec3(0.2)
    }
}

scene Sun {
    light sun: directional { direction = vec3(0, 1, 0.2), intensity = 2 }
}

scene Dark {
    camera = orthographic
}
"""
# A pbr material and std's Studio (the built-in environment, ACES + sRGB).
STUDIO = """import "std/scenes.mat"

material Copper {
    shading pbr
    output {
        base_color = vec3(0.95, 0.64, 0.54)
        metallic = 1
        roughness = 0.35
    }
}
"""
SETTINGS = {
    "workbench.colorTheme": THEME,
    "workbench.startupEditor": "none",
    "workbench.tips.enabled": False,
    "security.workspace.trust.enabled": False,
    "telemetry.telemetryLevel": "off",
    "extensions.autoCheckUpdates": False,
    "extensions.autoUpdate": False,
    "update.mode": "none",
    "git.enabled": False,
    "files.autoSave": "off",
    "editor.minimap.enabled": False,
    # The DOM renderer, so the terminal's text can be read from the page.
    "terminal.integrated.gpuAcceleration": "off",
}


def _until(what: str, check: Callable[[], object], page: Page, timeout: float = 20) -> object:
    """Polls `check` until it returns something truthy; on time-out, a screenshot
    beside the failure says what the workbench showed."""
    deadline = time.monotonic() + timeout
    while True:
        value = check()
        if value:
            return value
        if time.monotonic() > deadline:
            shot = Path(os.environ.get("TMPDIR", "/tmp")) / f"vscode-real-{os.getpid()}.png"
            page.screenshot(path=str(shot))
            pytest.fail(f"timed out waiting for {what} (screenshot: {shot})", pytrace=False)
        time.sleep(0.1)


@dataclass
class Workbench:
    """The page of code-server's workbench and what the tests read around it."""

    page: Page
    folder: Path  # the workspace: copies of the examples
    logs: Path  # code-server's log folder (one exthostN/ per extension host)
    errors: list[str] = field(default_factory=list)  # uncaught exceptions, console errors
    webview_errors: list[str] = field(default_factory=list)  # console errors of webviews

    def listen(self) -> None:
        """Console errors of the webview pages, CSP violations among them (the
        workbench's own console has VS Code's noise: a missing vsda, Canceled)."""

        def console(message: ConsoleMessage) -> None:
            url = str(message.location.get("url", ""))
            if message.type == "error" and "/webview/" in url:
                self.webview_errors.append(f"{url}: {message.text}")

        self.page.on("console", console)

    def command(self, title: str) -> None:
        """Runs a command from the palette, as a person would (F1, its title, Enter)."""
        page = self.page
        page.keyboard.press("F1")
        self._pick(title, f'.quick-input-list .monaco-list-row.focused[aria-label*="{title}"]')
        page.wait_for_selector(".quick-input-widget", state="hidden")

    def _pick(self, text: str, row: str) -> None:
        """Types `text` into the open quick input and accepts the row `row` once focused."""
        page = self.page
        box = ".quick-input-widget input:focus"
        _until("the quick input", lambda: page.query_selector(box), page)
        page.keyboard.type(text)
        _until(f"{text} in the quick input", lambda: page.query_selector(row), page)
        page.keyboard.press("Enter")

    def open(self, name: str) -> None:
        """Opens a workspace file through Quick Open (Ctrl+P) and waits for its editor."""
        page = self.page
        page.keyboard.press("Control+P")
        self._pick(name, f'.quick-input-list .monaco-list-row.focused[aria-label^="{name}"]')
        tab = f'.tab.active[data-resource-name="{name}"]'
        _until(f"the editor of {name}", lambda: page.query_selector(tab), page)
        self.focus_editor()

    def focus_editor(self) -> None:
        """Back to the editor, its cursor where it was (a click would move it)."""
        self.command("View: Focus Active Editor Group")

    def go_to(self, line: int, column: int) -> None:
        self.page.keyboard.press("Control+G")
        self.page.wait_for_selector(".quick-input-widget input")
        self.page.keyboard.type(f"{line}:{column}")
        self.page.keyboard.press("Enter")
        _until(
            f"the cursor at {line}:{column}", lambda: self.position() == (line, column), self.page
        )

    def position(self) -> tuple[int, int] | None:
        """The cursor's line and column, as the status bar shows them."""
        item = self.page.query_selector("#status\\.editor\\.selection")
        match = re.search(r"Ln (\d+), Col (\d+)", item.inner_text() if item else "")
        return (int(match[1]), int(match[2])) if match else None

    def problems(self) -> list[str]:
        """The Problems panel's entries, file rows left out: one line each for
        the message, the source, the code and [Ln, Col]."""
        if not self.page.query_selector(".markers-panel"):
            self.command("View: Focus Problems")
            self.focus_editor()
        rows = self.page.query_selector_all(".markers-panel .monaco-list-row .marker-message")
        return [r.evaluate("e => e.closest('.monaco-list-row').innerText") for r in rows]

    def frame_with(self, selector: str, timeout: float = 30) -> Frame:
        """The webview frame (VS Code nests each in two iframes) that shows `selector`."""

        def find() -> Frame | None:
            return next((f for f in self.page.frames if _holds(f, selector)), None)

        frame = _until(f"a webview with {selector}", find, self.page, timeout)
        assert frame is not None
        return frame  # type: ignore[return-value]

    def host_log(self) -> str:
        return "".join(
            p.read_text() for p in sorted(self.logs.glob("*/exthost*/remoteexthost.log"))
        )


def _holds(frame: Frame, selector: str) -> bool:
    try:
        return frame.query_selector(selector) is not None
    except Exception:  # a frame navigating or gone: not this one
        return False


@pytest.fixture(scope="module")
def code_server() -> Path:
    """code-server's entry script, installed (once; later runs reuse it) by the script."""
    result = subprocess.run(
        ["bash", str(INSTALL)], capture_output=True, text=True, timeout=1200, check=False
    )
    if result.returncode != 0:
        pytest.fail(
            f"scripts/install_code_server.sh failed ({result.returncode}):\n"
            + result.stderr[-4000:],
            pytrace=False,
        )
    return Path(result.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def vsix(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The package as `npm run package` writes it, copied out of the source tree."""
    if not (EXTENSION / "node_modules" / ".package-lock.json").exists():
        _npm("ci", "--no-audit", "--no-fund", timeout=600)
    _npm("run", "package")
    copy = tmp_path_factory.mktemp("vsix") / VSIX.name
    shutil.copy(VSIX, copy)
    return copy


def _node() -> str:
    node = shutil.which("node")
    if node is None:
        pytest.fail("node is not on PATH (Debian: apt-get install nodejs npm)", pytrace=False)
    return node


def _env(root: Path) -> dict[str, str]:
    """code-server writes its config under XDG_CONFIG_HOME: keep it in `root`."""
    return {**os.environ, "XDG_CONFIG_HOME": str(root / "xdg"), "XDG_DATA_HOME": str(root / "xdg")}


def _dirs(root: Path) -> list[str]:
    return ["--user-data-dir", str(root / "user"), "--extensions-dir", str(root / "extensions")]


def _install_extension(entry: Path, root: Path, vsix: Path) -> None:
    result = subprocess.run(
        [_node(), str(entry), *_dirs(root), "--install-extension", str(vsix)],
        env=_env(root),
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert "was successfully installed" in result.stdout, result.stdout + result.stderr


def _start(entry: Path, root: Path, folder: Path) -> tuple[subprocess.Popen[bytes], str]:
    """code-server on a free loopback port, without auth, telemetry or update checks."""
    log = root / "code-server.log"
    with log.open("w") as out:
        process = subprocess.Popen(
            [_node(), str(entry), "--auth", "none", "--bind-addr", "127.0.0.1:0"]
            + ["--disable-telemetry", "--disable-update-check", "--disable-workspace-trust"]
            + ["--disable-getting-started-override", *_dirs(root), str(folder)],
            env=_env(root),
            stdout=out,
            stderr=subprocess.STDOUT,
        )
    deadline = time.monotonic() + 60
    while not (found := re.search(r"HTTP server listening on (http://\S+)", log.read_text())):
        if process.poll() is not None or time.monotonic() > deadline:
            process.kill()
            pytest.fail(f"code-server did not start:\n{log.read_text()[-3000:]}", pytrace=False)
        time.sleep(0.1)
    return process, found[1].rstrip("/")


@pytest.fixture(scope="module")
def workbench(
    code_server: Path,
    vsix: Path,
    chromium: BrowserContext,
    tmp_path_factory: pytest.TempPathFactory,
) -> Iterator[Workbench]:
    matc = _matc_executable()
    if matc is None:
        pytest.fail("no matc beside this Python: pip install -e . first", pytrace=False)
    root = tmp_path_factory.mktemp("code-server")
    folder = root / "workspace"
    folder.mkdir()
    for example in EXAMPLES.glob("*.mat"):
        shutil.copy(example, folder)
    shutil.copytree(EXAMPLES / "textures", folder / "textures")
    (folder / "lib").mkdir()
    (folder / "lib" / "wood.mat").write_text(WOOD)
    (folder / "planks.mat").write_text(PLANKS)
    (folder / "scened.mat").write_text(SCENED)
    (folder / "studio.mat").write_text(STUDIO)
    settings = root / "user" / "User" / "settings.json"
    settings.parent.mkdir(parents=True)
    settings.write_text(json.dumps({**SETTINGS, "matc.server.path": matc}, indent=2))
    _install_extension(code_server, root, vsix)
    process, url = _start(code_server, root, folder)
    page = chromium.new_page()
    page.set_viewport_size({"width": 1400, "height": 900})
    bench = Workbench(page, folder, root / "user" / "logs", page_errors(page))
    bench.listen()
    try:
        page.goto(f"{url}/?folder={folder}")
        page.wait_for_selector(".monaco-workbench", timeout=60_000)
        yield bench
    finally:
        page.close()
        process.terminate()
        try:
            process.wait(timeout=10)
        except subprocess.TimeoutExpired:
            process.kill()


def test_language_mode_and_token_colours(workbench: Workbench) -> None:
    workbench.open("masks.mat")
    page = workbench.page
    mode = "#status\\.editor\\.mode"
    _until("the language mode", lambda: page.query_selector(mode), page)
    assert page.inner_text(mode) == "matc material"

    def colours() -> dict[str, str]:
        spans = page.query_selector_all(".editor-group-container.active .view-line span span")
        seen: dict[str, str] = {}
        for span in spans:
            text = span.inner_text().replace("\xa0", " ")
            for token in COLOURS:
                if text == token or (token.startswith("//") and text.startswith(token)):
                    seen[token] = span.evaluate("e => getComputedStyle(e).color")
        return seen

    # The server's semantic tokens come after the grammar's: wait for both.
    _until("the theme's colours", lambda: colours() == COLOURS, page)


def _line_of(name: str, text: str) -> int:
    """The 1-based line of an example that holds `text` (so the tests follow
    the examples as they change)."""
    lines = (EXAMPLES / name).read_text().splitlines()
    return next(i for i, line in enumerate(lines, 1) if text in line)


COLOR_LINE = _line_of("basic.mat", "color = diffuse")  # `color = diffuse` in basic.mat


def test_typing_an_error_shows_its_diagnostic_and_quick_fix(workbench: Workbench) -> None:
    page = workbench.page
    workbench.open("basic.mat")
    workbench.go_to(COLOR_LINE, 24)  # after "color = diffuse"
    page.keyboard.type("x")
    page.wait_for_selector(".editor-group-container.active .squiggly-error")
    wanted = (
        f"unknown name 'diffusex' (did you mean 'diffuse'?)\nmatc\nE012\n[Ln {COLOR_LINE}, Col 17]"
    )
    _until("the E012 in Problems", lambda: wanted in workbench.problems(), page)
    workbench.focus_editor()
    workbench.go_to(COLOR_LINE, 18)
    page.keyboard.press("Control+.")
    page.wait_for_selector(".action-widget .monaco-list-row[aria-label*=\"Change to 'diffuse'\"]")
    page.keyboard.press("Enter")
    _until("the fix applied", lambda: not workbench.problems(), page)
    lines = page.inner_text(".editor-group-container.active .view-lines")
    assert "color = diffuse\n" in lines.replace("\xa0", " ")
    workbench.command("File: Revert File")


def test_completion_offers_nodes(workbench: Workbench) -> None:
    page = workbench.page
    workbench.open("basic.mat")
    workbench.go_to(_line_of("basic.mat", "output {") - 1, 1)  # the blank line before `output`
    page.keyboard.type("    x = mul")
    page.keyboard.press("Control+Space")
    rows = ".suggest-widget .monaco-list-row"
    page.wait_for_selector(f'{rows}[aria-label*="multiply"]')
    labels = [r.get_attribute("aria-label") or "" for r in page.query_selector_all(rows)]
    assert labels[0].startswith("multiply"), labels
    page.keyboard.press("Escape")
    workbench.command("File: Revert File")


def test_custom_nodes_keywords_are_coloured_and_completed(workbench: Workbench) -> None:
    page = workbench.page
    workbench.open("planks.mat")
    keyword, control = COLOURS["material"], "rgb(197, 134, 192)"  # Dark Modern's
    wanted = {"import": keyword, "node": keyword, "return": control}

    def colours() -> dict[str, str]:
        spans = page.query_selector_all(".editor-group-container.active .view-line span span")
        return {
            text: span.evaluate("e => getComputedStyle(e).color")
            for span in spans
            if (text := span.inner_text()) in wanted
        }

    _until("node, return and import coloured", lambda: colours() == wanted, page)
    workbench.go_to(9, 1)  # the blank line before `output`
    page.keyboard.type("    y = gra")
    page.keyboard.press("Control+Space")
    rows = ".suggest-widget .monaco-list-row"
    page.wait_for_selector(f'{rows}[aria-label*="grain"]')  # from lib/wood.mat
    labels = [r.get_attribute("aria-label") or "" for r in page.query_selector_all(rows)]
    assert labels[0].startswith("grain"), labels
    page.keyboard.press("Escape")
    workbench.command("File: Revert File")


def test_hover_shows_the_node_doc(workbench: Workbench) -> None:
    page = workbench.page
    workbench.open("masks.mat")
    lerp = page.wait_for_selector(
        '.editor-group-container.active .view-line span span:text-is("lerp")'
    )
    assert lerp is not None
    lerp.hover()
    hover = page.wait_for_selector(".monaco-hover-content:has-text('lerp(')")
    assert hover is not None
    text = hover.inner_text()
    assert "lerp(x, y, t)" in text and "At the edges" in text, text


def test_show_generated_glsl(workbench: Workbench) -> None:
    page = workbench.page
    workbench.open("masks.mat")
    workbench.command("matc: Show Generated GLSL")
    tab = '.tab[data-resource-name="masks.frag"]'
    page.wait_for_selector(tab)
    group = ".editor-group-container:has(.tab.active[data-resource-name='masks.frag'])"
    shader = page.wait_for_selector(f"{group} .view-lines:has-text('#version')")
    assert shader is not None
    assert "#version 400" in shader.inner_text().replace("\xa0", " ")


def test_show_node_graph_and_reveal_a_node(workbench: Workbench) -> None:
    page = workbench.page
    workbench.open("masks.mat")
    workbench.command("matc: Show Node Graph")
    graph = workbench.frame_with('[id="RedWood.red"]')
    nodes = graph.eval_on_selector_all("g.node", "els => els.map(e => e.id)")
    assert {"RedWood.wood", "RedWood.mask", "RedWood.red", "RedWood.patch"} <= set(nodes)
    before = len(workbench.errors)
    graph.click('[id="RedWood.red"]')  # `red = multiply(...)`, line 12
    _until("the editor at line 12", lambda: (workbench.position() or (0,))[0] == 12, page)
    time.sleep(0.5)  # a failed post to the webview host is logged asynchronously
    assert not [e for e in workbench.errors[before:] if "cloned" in e], workbench.errors


def test_open_3d_preview_draws(workbench: Workbench) -> None:
    import numpy as np
    from PIL import Image

    page = workbench.page
    workbench.open("masks.mat")
    workbench.command("matc: Open 3D Preview")
    preview = workbench.frame_with("#matc-viewer canvas")
    drawn = "() => !!window.matcViewer && window.matcViewer.documents > 0"
    _until("the viewer's first document", lambda: preview.evaluate(drawn), page, timeout=60)
    preview.evaluate("() => window.matcViewer.idle()")
    state = preview.evaluate("() => window.matcViewer.state()")
    # `fallback`: WebGL (Chromium's ANGLE) rejected the shader; lastError says why.
    assert not state["fallback"], state["lastError"]
    assert state["material"] == "RedWood" and not state["overlay"], state["lastError"]
    assert preview.evaluate("() => window.matcViewer.ready"), state
    canvas = preview.query_selector("#matc-viewer canvas")
    assert canvas is not None
    pixels = np.asarray(Image.open(io.BytesIO(canvas.screenshot())).convert("RGB"), dtype=float)
    assert pixels.std() > 10, f"a blank canvas (std {pixels.std():.1f})"
    assert pixels[..., 0].max() > 150, "no red wood in the picture"


def _canvas(preview: Frame) -> np.ndarray:
    import numpy as np
    from PIL import Image

    canvas = preview.query_selector("#matc-viewer canvas")
    assert canvas is not None
    return np.asarray(Image.open(io.BytesIO(canvas.screenshot())).convert("RGB"), dtype=float)


def test_the_3d_previews_scene_picker_rebuilds_in_the_scene(workbench: Workbench) -> None:
    """The webview lists the file's written scenes as `matc view` does; picking
    one asks the language server for the materials built in it (a scene's
    light, then a scene with none), and back to the default."""
    page = workbench.page
    workbench.open("scened.mat")
    workbench.command("matc: Open 3D Preview")
    preview = workbench.frame_with("#matc-viewer #scene-select")

    def state() -> dict[str, object]:
        found: dict[str, object] = preview.evaluate("() => window.matcViewer.state()")
        return found

    drawn = "() => !!window.matcViewer && window.matcViewer.ready"
    _until("the preview of scened.mat", lambda: preview.evaluate(drawn), page, timeout=60)
    _until("Clay", lambda: state()["material"] == "Clay", page, timeout=30)
    options = preview.locator("#scene-select option").all_inner_texts()
    # after the default: the file's own scenes, then the standard library's
    # that the file's do not shadow (its Sun shadows std's Sun)
    std = re.findall(r"(?m)^scene (\w+)", (ROOT / "compiler/matc/std/scenes.mat").read_text())
    assert options[1:] == ["Sun", "Dark", *(name for name in std if name != "Sun")], options
    assert preview.locator("#scene-select").is_visible()
    preview.evaluate("() => window.matcViewer.idle()")
    default = _canvas(preview)

    def shown(name: str | None) -> bool:
        scene = state()["scene"]
        return isinstance(scene, dict) and scene["name"] == name and scene["wanted"] == name

    preview.select_option("#scene-select", "Sun")
    _until("the Sun scene", lambda: shown("Sun"), page, timeout=30)
    preview.evaluate("() => window.matcViewer.idle()")
    sun = _canvas(preview)
    assert not state()["overlay"], state()["lastError"]
    preview.select_option("#scene-select", "Dark")
    _until("the Dark scene", lambda: shown("Dark"), page, timeout=30)
    preview.evaluate("() => window.matcViewer.idle()")
    dark = _canvas(preview)
    # no light, no ambient: Blinn-Phong keeps nothing lit, the sphere is black
    # on the background; the sun's picture is lit, and not the default's
    assert sun.mean() > dark.mean() + 3, (sun.mean(), dark.mean())
    assert abs(sun - default).mean() > 1, "the Sun scene drew the default's light"
    preview.select_option("#scene-select", "")
    _until("the default scene", lambda: shown(None), page, timeout=30)
    preview.evaluate("() => window.matcViewer.idle()")
    assert abs(_canvas(preview) - default).mean() < 0.5


def test_the_3d_preview_draws_a_scenes_environment(workbench: Workbench) -> None:
    """Picking std's Studio in VS Code's preview: the page asks the language
    server for the environment's data (matc.viewEnvironment), binds it and
    draws the studio behind the copper sphere; no error on the way."""
    page = workbench.page
    workbench.open("studio.mat")
    workbench.command("matc: Open 3D Preview")
    preview = workbench.frame_with("#matc-viewer #scene-select")

    def state() -> dict[str, object]:
        found: dict[str, object] = preview.evaluate("() => window.matcViewer.state()")
        return found

    drawn = "() => !!window.matcViewer && window.matcViewer.ready"
    _until("the preview of studio.mat", lambda: preview.evaluate(drawn), page, timeout=60)
    _until("Copper", lambda: state()["material"] == "Copper", page, timeout=30)
    preview.evaluate("() => window.matcViewer.idle()")
    default = _canvas(preview)
    preview.select_option("#scene-select", "Studio")

    def lit() -> bool:
        scene = state()["scene"]
        return isinstance(scene, dict) and scene["name"] == "Studio" and bool(scene["environment"])

    _until("the Studio's environment bound", lit, page, timeout=60)
    preview.evaluate("() => window.matcViewer.idle()")
    assert state()["lastError"] is None and not state()["overlay"], state()["lastError"]
    studio = _canvas(preview)
    # the studio's grey-white backdrop behind the sphere, not the plain background
    corner = studio[: studio.shape[0] // 8, : studio.shape[1] // 8]
    assert corner.mean() > default[: corner.shape[0], : corner.shape[1]].mean() + 20
    assert abs(studio - default).mean() > 5


def test_build_material_writes_shaders_and_leaves_problems_to_the_server(
    workbench: Workbench,
) -> None:
    page = workbench.page
    built = workbench.folder / "build"
    workbench.open("basic.mat")
    workbench.command("matc: Build Material")
    _until("the build's files", lambda: list(built.glob("*.frag")), page, timeout=60)
    assert {p.suffix for p in built.iterdir()} >= {".frag", ".vert", ".json"}

    # A failed build: its error once in Problems (the server's), gone with the fix.
    workbench.focus_editor()
    workbench.go_to(COLOR_LINE, 24)  # after "color = diffuse"
    page.keyboard.type("x")
    _until("the server's error", lambda: [p for p in workbench.problems() if "E012" in p], page)
    workbench.focus_editor()
    workbench.command("matc: Build Material")
    terminal = ".terminal-wrapper.active .xterm-rows"
    _until("the build's error", lambda: "E012" in _text(page, terminal), page, timeout=60)
    time.sleep(1)  # a problem matcher would have added its copy by now
    errors = [p for p in workbench.problems() if "E012" in p]
    assert len(errors) == 1, workbench.problems()
    workbench.focus_editor()
    workbench.go_to(COLOR_LINE, 25)
    page.keyboard.press("Backspace")
    _until("no problem left", lambda: not workbench.problems(), page)
    page.keyboard.press("Control+S")


def _text(page: Page, selector: str) -> str:
    element = page.query_selector(selector)
    return element.inner_text() if element else ""


def test_no_error_in_the_extension_host_log_or_pages(workbench: Workbench) -> None:
    """Last: what the tests above left in the logs (an error the extension
    throws in VS Code lands in the extension host's log; the pages' in `errors`)."""
    log = workbench.host_log()
    assert "matc.matc" in log, "the matc extension never activated"
    errors = [line for line in log.splitlines() if "[error]" in line]
    assert not errors, "\n".join(errors)
    assert not [e for e in workbench.errors if e.startswith("uncaught")], workbench.errors
    assert not workbench.webview_errors, workbench.webview_errors
