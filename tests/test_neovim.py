"""A second real client: Neovim's built-in LSP client (Debian's neovim 0.7),
headless, started against the `matc lsp --stdio` of the virtualenv.

One Lua script (below) drives it the way a user's actions do: it opens a file
with an error and waits for the diagnostic, types a prefix and asks for
completion (filtered as `omnifunc` filters), renames with
`vim.lsp.buf.rename` (the refusals reach `vim.notify`, a rename edits the
buffer), goes to the definition of a node in an imported file
(`vim.lsp.buf.definition`, which opens that file), and opens a file with a
scene that does not need a binding (its faded hint), and completes a field
inside a pbr material's `output {` (pbr's own fields only). It writes what it saw as
JSON; the tests assert on that. Neovim counts columns in bytes and converts
the server's UTF-16 units itself, so a line with non-ASCII text before the
error checks both ends agree.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from conftest import EXAMPLES

from matc.driver import analyse
from matc.ir.nodes import CALLABLE
from matc.syntax.source import Source

SERVER = Path(sys.executable).parent / "matc"

BROKEN = """// ünïcode 😀: Neovim counts bytes, the server UTF-16 units
material Broken {
    param tint: vec3 = vec3(1, 0.5, 0.25)
    /* ü 😀 */ red = tint * wod
    output { color = red }
}
"""

WOOD = """// the library
/// Wood grain: x times a scale.
node grain(x: float, scale: float = 2) -> float {
    return x * scale
}
"""
SCENED = """material Brick {
    shine = 16 + 16
    output {
        color = vec3(0.8)
        specular = vec3(0.5)
        shininess = shine
    }
}

scene Dim {
    ambient = 0.05
}
"""
PBR = """material Chrome {
    shading pbr(aces, srgb)
    unused = 0.5
    output {
        base_color = vec3(0.9)
        roughness = 0.2
    }
}
"""
IMPORTER = """import "lib/wood.mat"

material Planks {
    output { color = vec3(grain(0.25)) }
}
"""

SCRIPT = r"""
local cfg = vim.fn.json_decode(vim.fn.readfile(vim.env.MATC_NVIM_CONFIG))
local out = { notes = {} }
local util = vim.lsp.util

vim.notify = function(message, level)
  table.insert(out.notes, { message = message, level = level })
end

local function wait(what, cond)
  if not vim.wait(10000, cond, 10) then error("timed out waiting for " .. what) end
end

local function open(path, client_id)
  vim.cmd("edit " .. vim.fn.fnameescape(path))
  local buf = vim.api.nvim_get_current_buf()
  vim.bo[buf].filetype = "mat"
  assert(vim.lsp.buf_attach_client(buf, client_id), "could not attach " .. path)
  return buf
end

local function lines(buf) return vim.api.nvim_buf_get_lines(buf, 0, -1, false) end

-- Put the cursor on the first `needle` (0-based line, byte column) and return it.
local function cursor_on(buf, needle)
  for index, line in ipairs(lines(buf)) do
    local col = line:find(needle, 1, true)
    if col then
      vim.api.nvim_win_set_cursor(0, { index, col - 1 })
      return
    end
  end
  error("no " .. needle)
end

local function diagnostics(buf)
  local found = {}
  for _, d in ipairs(vim.diagnostic.get(buf)) do
    table.insert(found, { lnum = d.lnum, col = d.col, end_lnum = d.end_lnum,
      end_col = d.end_col, code = d.code, message = d.message, severity = d.severity })
  end
  return found
end

-- Replace line `row` (0-based) with `text`, cursor at its end, and complete there.
local function complete_after(buf, row, text)
  vim.api.nvim_buf_set_lines(buf, row, row + 1, false, { text })
  vim.api.nvim_win_set_cursor(0, { row + 1, #text })
  local prefix = text:match("[%w_]*$")
  local answers = vim.lsp.buf_request_sync(buf, "textDocument/completion",
    util.make_position_params(), 10000)
  assert(answers, "no completion answer")
  local words = {}
  for _, answer in pairs(answers) do
    assert(not answer.err, vim.inspect(answer.err))
    local items = util.text_document_completion_list_to_complete_items(answer.result, prefix)
    for _, item in ipairs(items) do
      table.insert(words, item.word)
    end
  end
  return words
end

local function errors_notified()
  local count = 0
  for _, note in ipairs(out.notes) do
    if note.level == vim.log.levels.ERROR then count = count + 1 end
  end
  return count
end

-- Rename at the first `needle` to `name`, given or (`typed`) typed at the prompt;
-- waits for an error shown or the buffer edited.
local function rename(buf, needle, name, typed)
  cursor_on(buf, needle)
  local before, shown = table.concat(lines(buf), "\n"), errors_notified()
  vim.ui.input = function(opts, on_confirm)
    out.prompt = opts.default
    on_confirm(name)
  end
  vim.lsp.buf.rename(not typed and name or nil)
  wait("rename to " .. name, function()
    return errors_notified() > shown or table.concat(lines(buf), "\n") ~= before
  end)
  return lines(buf)
end

local function main()
  vim.lsp.set_log_level("warn")
  local client_id = vim.lsp.start_client({
    name = "matc", cmd = cfg.cmd, root_dir = cfg.root,
    on_exit = function(code, signal) out.exit = { code = code, signal = signal } end,
  })
  assert(client_id, "the client did not start")

  local broken = open(cfg.broken, client_id)
  wait("diagnostics", function() return #vim.diagnostic.get(broken) > 0 end)
  out.diagnostics = diagnostics(broken)
  vim.api.nvim_buf_set_lines(broken, 4, 4, false, { "" })  -- a line to type on
  out.nodes = complete_after(broken, 4, "    y = cla")
  out.names = complete_after(broken, 4, "    y = t")
  out.prompted = rename(broken, "red =", "shade", true)

  local masks = open(cfg.masks, client_id)
  out.masks_before = lines(masks)
  out.into_bound = rename(masks, "wood =", "mask")
  out.on_a_node = rename(masks, "texture(", "oak")
  out.renamed = rename(masks, "wood =", "grain")

  -- go to definition (the user's gd) on a call of a node defined in an imported file
  local importer = open(cfg.importer, client_id)
  cursor_on(importer, "grain(0")
  vim.lsp.buf.definition()
  wait("the jump into the imported file", function()
    return vim.api.nvim_buf_get_name(0) ~= vim.api.nvim_buf_get_name(importer)
  end)
  out.jumped = { file = vim.api.nvim_buf_get_name(0), cursor = vim.api.nvim_win_get_cursor(0) }

  -- a binding a scene of the file does not need: a faded hint
  local scened = open(cfg.scened, client_id)
  wait("the scene hint", function() return #vim.diagnostic.get(scened) > 0 end)
  out.scene_hints = diagnostics(scened)

  -- a field of pbr's main node, typed inside `output {` (W001 on `unused` says it is analysed)
  local pbr = open(cfg.pbr, client_id)
  wait("the pbr file's warning", function() return #vim.diagnostic.get(pbr) > 0 end)
  out.pbr_fields = complete_after(pbr, 5, "        s")

  vim.lsp.stop_client(client_id)
  wait("the server to exit", function() return out.exit ~= nil end)
  out.log = vim.lsp.get_log_path()
end

local ok, err = pcall(main)
if not ok then out.error = tostring(err) end
vim.fn.writefile({ vim.fn.json_encode(out) }, cfg.results)
vim.cmd("qall!")
"""


def _nvim() -> str:
    found = shutil.which("nvim")
    if found is None:
        pytest.fail("nvim is missing: run scripts/setup.sh (Debian package neovim)")
    if not SERVER.exists():
        pytest.fail(f"{SERVER} is missing: run scripts/setup.sh (the virtualenv's matc)")
    return found


@pytest.fixture(scope="module")
def seen(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """What Neovim saw, from one headless session (about a second)."""
    nvim = _nvim()
    root = tmp_path_factory.mktemp("neovim")
    (root / "broken.mat").write_text(BROKEN)
    shutil.copy(EXAMPLES / "masks.mat", root / "masks.mat")
    (root / "lib").mkdir()
    (root / "lib" / "wood.mat").write_text(WOOD)
    (root / "importer.mat").write_text(IMPORTER)
    (root / "scened.mat").write_text(SCENED)
    (root / "pbr.mat").write_text(PBR)
    config = {
        "cmd": [str(SERVER), "lsp", "--stdio"],
        "root": str(root),
        "broken": str(root / "broken.mat"),
        "masks": str(root / "masks.mat"),
        "importer": str(root / "importer.mat"),
        "scened": str(root / "scened.mat"),
        "pbr": str(root / "pbr.mat"),
        "results": str(root / "results.json"),
    }
    (root / "config.json").write_text(json.dumps(config))
    (root / "client.lua").write_text(SCRIPT)
    env = {
        **os.environ,
        "MATC_NVIM_CONFIG": str(root / "config.json"),
        "XDG_CACHE_HOME": str(root / "cache"),  # lsp.log goes there
        "XDG_STATE_HOME": str(root / "state"),
        "XDG_DATA_HOME": str(root / "data"),
    }
    command = [nvim, "--headless", "--clean", "-u", "NONE", "-n", "-i", "NONE"]
    try:
        subprocess.run(
            [*command, "-c", f"luafile {root / 'client.lua'}"],
            env=env,
            cwd=root,
            timeout=60,
            capture_output=True,
            stdin=subprocess.DEVNULL,
            check=False,
        )
    except subprocess.TimeoutExpired:
        pytest.fail(f"Neovim did not finish in 60 s; its LSP log: {_log(root)}")
    results = root / "results.json"
    assert results.exists(), f"Neovim wrote no results; its LSP log: {_log(root)}"
    out: dict[str, Any] = json.loads(results.read_text())
    assert "error" not in out, f"{out['error']}; notes {out['notes']}; log: {_log(root)}"
    out["log_text"] = _log(root)
    return out


def _log(root: Path) -> str:
    logs = list((root / "cache").rglob("lsp.log"))
    return logs[0].read_text() if logs else "(none)"


def _byte_column(text: str, line: int, offset: int) -> int:
    start = sum(len(s) for s in text.splitlines(keepends=True)[:line])
    return len(text[start:offset].encode("utf-8"))


def test_the_diagnostic_is_where_the_compiler_puts_it(seen: dict[str, Any]) -> None:
    source = Source("broken.mat", BROKEN)
    expected = []
    for found in analyse(source).diagnostics:
        line, end_line = source.line_col(found.span.start)[0], source.line_col(found.span.end)[0]
        expected.append(
            {
                "lnum": line - 1,
                "col": _byte_column(BROKEN, line - 1, found.span.start),
                "end_lnum": end_line - 1,
                "end_col": _byte_column(BROKEN, end_line - 1, found.span.end),
                "code": found.code,
                "message": found.message,
                "severity": 1,  # vim.diagnostic.severity.ERROR
            }
        )
    assert [d["code"] for d in expected] == ["E012"]
    assert seen["diagnostics"] == expected
    assert BROKEN.splitlines()[3].encode()[expected[0]["col"] :].startswith(b"wod")


def test_completion_after_a_prefix(seen: dict[str, Any]) -> None:
    assert [w.split("(")[0] for w in seen["nodes"]] == ["clamp"]
    # the material's names and the library's nodes that begin with the prefix
    nodes = sorted(n for n in CALLABLE if n.startswith("t"))
    assert sorted(w.split("(")[0] for w in seen["names"]) == sorted([*nodes, "tint"])
    # Neovim 0.7 declares no snippet support: plain text, placeholders written out
    assert not any("$" in w for w in seen["nodes"] + seen["names"])


def test_a_refused_rename_shows_why_and_changes_nothing(seen: dict[str, Any]) -> None:
    errors = [n["message"] for n in seen["notes"] if n["level"] == 4]  # vim.log.levels.ERROR
    assert errors == [
        "matc: -32803: cannot rename to `mask`: material RedWood already binds it (line 11)",
        "matc: -32803: cannot rename `texture`: it is a node of the library",
    ]
    assert seen["into_bound"] == seen["masks_before"]
    assert seen["on_a_node"] == seen["masks_before"]


def test_a_rename_edits_the_buffer(seen: dict[str, Any]) -> None:
    before = "\n".join(seen["masks_before"])
    expected = (
        before.replace("    wood = texture(", "    grain = texture(")
        .replace("multiply(tint, wood.r)", "multiply(tint, grain.r)")
        .replace("lerp(x: wood,", "lerp(x: grain,")
    )
    assert "\n".join(seen["renamed"]) == expected != before
    assert "// or: tint * wood.r" in expected  # comments keep the old word


def test_the_rename_prompt_offers_the_name(seen: dict[str, Any]) -> None:
    assert seen["prompt"] == "red"  # not a byte slice at UTF-16 columns
    assert seen["prompted"][3] == "    /* ü 😀 */ shade = tint * wod"
    assert seen["prompted"][5] == "    output { color = shade }"


def test_go_to_definition_opens_the_imported_file(seen: dict[str, Any]) -> None:
    assert Path(seen["jumped"]["file"]).name == "wood.mat"
    assert Path(seen["jumped"]["file"]).parent.name == "lib"
    assert seen["jumped"]["cursor"] == [3, 5]  # line 3 (1-based), on `grain` (byte column 5)


def test_the_server_exits_cleanly_and_logs_no_traceback(seen: dict[str, Any]) -> None:
    assert seen["exit"] == {"code": 0, "signal": 0}
    assert "Traceback" not in seen["log_text"], seen["log_text"]


def test_a_binding_a_scene_does_not_need_is_a_hint(seen: dict[str, Any]) -> None:
    hints = [d for d in seen["scene_hints"] if d["lnum"] == 1]
    assert len(hints) == 1
    (shine,) = hints
    assert shine["severity"] == 4  # vim.diagnostic.severity.HINT
    assert shine["code"] == "scene" and (shine["col"], shine["end_col"]) == (4, 9)
    assert shine["message"].startswith("not needed in scene Dim: it feeds only shininess")


def test_completion_in_pbrs_output_offers_pbrs_own_fields(seen: dict[str, Any]) -> None:
    """`s` typed inside a pbr material's `output {`: pbr's `specular` (a float
    there), not blinn_phong's `shininess`."""
    words = seen["pbr_fields"]  # as inserted: a field as `name = `, a node with its ports
    assert "specular = " in words and not any(w.startswith("shininess") for w in words)
    assert all(w.startswith("s") for w in words)
