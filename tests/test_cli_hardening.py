"""What a hostile file system, odd file names and Ctrl-C do to `matc build`
and `matc preview` (issue 10): a diagnostic and exit 1, never a traceback or
half a build; depfiles that real GNU make reads back; files written 0666 less
the umask; Ctrl-C exits with 130 whenever it comes."""

from __future__ import annotations

import os
import shutil
import signal
import stat
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from conftest import EXAMPLES

from matc.cli import main


@pytest.fixture
def workdir(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """basic.mat (material Stone, three textures) in a folder of its own."""
    shutil.copy(EXAMPLES / "basic.mat", tmp_path / "basic.mat")
    shutil.copytree(EXAMPLES / "textures", tmp_path / "textures")
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.fixture
def umask_022() -> Iterator[None]:
    old = os.umask(0o022)
    yield
    os.umask(old)


def _error_lines(err: str) -> list[str]:
    return [line for line in err.splitlines() if "error[" in line]


def _new_files(folder: Path, before: set[Path]) -> set[Path]:
    return set(folder.rglob("*")) - before


# ---- -o that cannot be written: E031, exit 1, nothing new left behind ----


@pytest.mark.parametrize("output", ["regular", "/proc/x", "/proc", "/sys/kernel"])
def test_an_output_folder_that_cannot_be_written_is_E031(
    output: str, workdir: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A regular file, a location that does not exist and cannot be made, and
    read-only ones (for root too): one line each."""
    (workdir / "regular").write_text("not a folder\n")
    before = set(workdir.rglob("*"))
    assert main(["build", "basic.mat", "-o", output]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"{output}/Stone.frag:1:1: error[E031]: ")
    assert "Traceback" not in err
    assert not _new_files(workdir, before)
    assert (workdir / "regular").read_text() == "not a folder\n"


def test_matc_graph_writes_through_the_one_writer(
    workdir: Path, capsys: pytest.CaptureFixture[str], umask_022: None
) -> None:
    """graph's output goes through outputs.write_all, as build's: 0644 under umask
    022, and a folder in the way is E031 and exit 1, not a traceback."""
    (workdir / "in_the_way").write_text("")
    assert main(["graph", "basic.mat", "-o", "in_the_way/Stone.dot"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("in_the_way/Stone.dot:1:1: error[E031]: ") and "Traceback" not in err
    assert main(["graph", "basic.mat", "-o", "out/Stone.dot"]) == 0
    assert stat.S_IMODE((workdir / "out/Stone.dot").stat().st_mode) == 0o644


def test_a_regular_file_as_output_folder_says_so(
    workdir: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    (workdir / "out").write_text("")
    assert main(["build", "basic.mat", "-o", "out"]) == 1
    assert capsys.readouterr().err == (
        "out/Stone.frag:1:1: error[E031]: cannot write out/Stone.frag: "
        "'out' exists and is not a folder\n"
    )


def test_a_material_name_too_long_for_a_file_name_is_E031_at_the_name(
    workdir: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    name = "A" * 300
    (workdir / "long.mat").write_text(f"material {name} {{ output {{ color = 1 }} }}\n")
    assert main(["build", "long.mat", "-o", "out"]) == 1
    err = capsys.readouterr().err
    first, *rest = err.splitlines()
    assert first == f"long.mat:1:10: error[E031]: cannot write out/{name}.frag: File name too long"
    assert rest[-1] == "  note: the material's name is the file's name"
    assert not (workdir / "out").exists()  # the folder it made is gone again


def test_a_write_that_fails_midway_leaves_nothing_behind(
    workdir: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """A folder where Stone.json should go: Stone.frag sorts before it and was
    written before the fix; now every file is staged first, then renamed."""
    (workdir / "out" / "Stone.json").mkdir(parents=True)
    assert main(["build", "basic.mat", "-o", "out"]) == 1
    err = capsys.readouterr().err
    assert _error_lines(err) == [
        "out/Stone.json:1:1: error[E031]: cannot write out/Stone.json: "
        "a folder of that name is in the way"
    ]
    assert [p.name for p in (workdir / "out").iterdir()] == ["Stone.json"]  # no file, no temporary


def test_a_failing_depfile_leaves_no_outputs_and_no_new_folder(
    workdir: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["build", "basic.mat", "-o", "fresh/deeper", "--depfile", "/proc/x.d"]) == 1
    assert _error_lines(capsys.readouterr().err)[0].startswith("/proc/x.d:1:1: error[E031]")
    assert not (workdir / "fresh").exists()


def test_a_failed_build_keeps_the_previous_files(workdir: Path) -> None:
    assert main(["build", "basic.mat", "-o", "out"]) == 0
    before = {p.name: p.read_bytes() for p in (workdir / "out").iterdir()}
    (workdir / "out" / "Stone.vert").unlink()
    (workdir / "out" / "Stone.vert").mkdir()
    (workdir / "basic.mat").write_text((workdir / "basic.mat").read_text() + "\n// changed\n")
    assert main(["build", "basic.mat", "-o", "out"]) == 1
    assert (workdir / "out" / "Stone.frag").read_bytes() == before["Stone.frag"]
    assert sorted(p.name for p in (workdir / "out").iterdir()) == sorted(before)


def test_fmt_that_cannot_write_is_E031(
    workdir: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    """A folder matc may not write in (tests run as root too, so the refusal is
    the operating system's answer to creating the temporary file)."""
    (workdir / "ugly.mat").write_text("material A {output{color=1}}\n")

    def refuse(*args: object, **kwargs: object) -> tuple[int, str]:
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr("tempfile.mkstemp", refuse)
    assert main(["fmt", "ugly.mat"]) == 1
    assert capsys.readouterr().err == (
        "ugly.mat:1:1: error[E031]: cannot write ugly.mat: Permission denied\n"
    )
    assert (workdir / "ugly.mat").read_text() == "material A {output{color=1}}\n"


def test_view_export_that_cannot_be_written_is_E031(
    workdir: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["view", "basic.mat", "--export", "/proc/x/page.html"]) == 1
    assert _error_lines(capsys.readouterr().err) == [
        "/proc/x/page.html:1:1: error[E031]: cannot write /proc/x/page.html: "
        "cannot create the folder '/proc/x': No such file or directory"
    ]


# ---- permissions ----


def _mode(path: Path) -> int:
    return stat.S_IMODE(path.stat().st_mode)


def test_build_and_preview_write_0644_under_umask_022(workdir: Path, umask_022: None) -> None:
    assert main(["build", "basic.mat", "-o", "out", "-MD"]) == 0
    assert {p.name: _mode(p) for p in (workdir / "out").iterdir()} == {
        name: 0o644 for name in ("Stone.frag", "Stone.vert", "Stone.json", "basic.d")
    }
    assert main(["preview", "basic.mat", "-o", "shot.png", "--size", "16"]) == 0
    assert _mode(workdir / "shot.png") == 0o644  # was 0600: mkstemp's, renamed
    assert main(["preview", "basic.mat", "-o", "/proc/x/shot.png", "--size", "16"]) == 1


# ---- depfiles that GNU make reads back ----

# File names make reads specially, each a texture: all of them escaped.
ODD_TEXTURES = (
    "b:x y.png",  # ':' separates targets, ' ' words
    "hash#dollar$.png",  # a comment, a variable
    "tab\there.png",
    "pipe|star*q?[br].png",  # order-only prerequisites, wildcards
    "~home.png",  # a home folder at the start of a word
    "back\\ slash\\#.png",  # backslashes before what is escaped
    "50%.png",
)


def _make(folder: Path, *args: str) -> subprocess.CompletedProcess[str]:
    make = shutil.which("make")
    if make is None:
        pytest.fail("GNU make is not installed (apt-get install make)")
    return subprocess.run([make, *args], cwd=folder, capture_output=True, text=True)


def test_make_reads_depfiles_with_odd_texture_names(workdir: Path) -> None:
    for name in ODD_TEXTURES:
        shutil.copy(workdir / "textures" / "wood.png", workdir / name)
    calls = " * ".join(f'texture("{name}")' for name in ODD_TEXTURES)
    (workdir / "odd.mat").write_text(f"material Odd {{\n    output {{ color = {calls} }}\n}}\n")
    matc = [sys.executable, "-m", "matc", "build", "odd.mat", "-o", "out", "-MD", "-MT", "stamp"]
    (workdir / "Makefile").write_text(
        f"stamp: odd.mat\n\t{' '.join(matc)}\n\ttouch stamp\n\n-include out/odd.d\n"
    )
    first = _make(workdir)
    assert first.returncode == 0, first.stderr
    assert _make(workdir, "-q").returncode == 0  # up to date: make found every file
    past = time.time() - 100
    for name in ODD_TEXTURES:
        os.utime(workdir / name, None)  # touched: newer than the stamp
        assert _make(workdir, "-q").returncode == 1, f"touching {name!r} rebuilds nothing"
        os.utime(workdir / name, (past, past))
    os.utime(workdir / ODD_TEXTURES[-1], None)
    assert _make(workdir).returncode == 0 and _make(workdir, "-q").returncode == 0
    (workdir / ODD_TEXTURES[0]).unlink()  # a deleted texture: rebuild, then E024
    gone = _make(workdir)
    assert gone.returncode != 0 and "error[E024]" in gone.stderr, gone.stderr


@pytest.mark.parametrize(
    ("name", "why"),
    [
        ("semi;colon.png", "';' (make starts a recipe there)"),
        ("a=b.png", "'=' (make reads a variable assignment)"),
        ("trailing\\", "ends with a backslash"),
        ("lib(member)", "as a member of an archive"),
    ],
)
def test_names_make_cannot_read_are_E032_at_the_texture(
    name: str, why: str, workdir: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    shutil.copy(workdir / "textures" / "wood.png", workdir / name)
    (workdir / "odd.mat").write_text(
        f'material Odd {{\n    output {{ color = texture("{name}") }}\n}}\n'
    )
    assert main(["build", "odd.mat", "-o", "out", "-MD"]) == 1
    first = _error_lines(capsys.readouterr().err)
    assert len(first) == 1 and first[0].startswith("odd.mat:2:22: error[E032]: ")
    assert why in first[0]
    assert not (workdir / "out").exists()
    assert main(["build", "odd.mat", "-o", "out"]) == 0  # without a depfile, it builds


def test_a_line_break_in_a_file_name_or_target_is_E032(
    workdir: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    shutil.copy(workdir / "basic.mat", workdir / "two\nlines.mat")
    assert main(["build", "two\nlines.mat", "-o", "out", "--depfile", "deps.d"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("two\nlines.mat:1:1: error[E032]: cannot write the depfile deps.d: ")
    assert "a line break" in err and "Traceback" not in err
    assert main(["build", "basic.mat", "-o", "out", "-MD", "-MT", "a\nb"]) == 1
    assert capsys.readouterr().err.startswith("out/basic.d:1:1: error[E032]: ")
    assert not (workdir / "out").exists()


# ---- Ctrl-C ----


def _big_material(folder: Path) -> Path:
    """A file that takes about three seconds to build after the imports (on
    this 2-core machine; 8,000 bindings were done within the 1 s delay)."""
    lines = ["material Big {", "    n0 = texcoord().x"]
    lines += [f"    n{i} = n{i - 1} * 1.0001 + {i % 7}" for i in range(1, 24000)]
    lines += ["    output { color = n23999 }", "}"]
    path = folder / "big.mat"
    path.write_text("\n".join(lines) + "\n")
    return path


def _interrupt(command: list[str], folder: Path, delay: float) -> tuple[int, str]:
    """Start `command`, wait until the `matc` entry module is imported (as the
    import profile on stderr shows), then `delay` more, and press Ctrl-C."""
    env = {**os.environ, "PYTHONPROFILEIMPORTTIME": "1"}
    child = subprocess.Popen(
        command,
        cwd=folder,
        env=env,
        stderr=subprocess.PIPE,
        text=True,
        # A background job (a CI runner's) starts ignoring SIGINT, and so would matc.
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    assert child.stderr is not None
    seen: list[str] = []
    for line in child.stderr:
        seen.append(line)
        if line.split("|")[-1].strip() == "matc.__main__":
            break
    time.sleep(delay)
    child.send_signal(signal.SIGINT)
    rest = child.stderr.read()
    return child.wait(timeout=30), "".join(seen) + rest


def _imported(profile: str) -> int:
    return sum(line.startswith("import time:") for line in profile.splitlines())


@pytest.fixture(scope="module")
def all_imports() -> int:
    """How many modules the command line imports in all."""
    env = {**os.environ, "PYTHONPROFILEIMPORTTIME": "1"}
    command = [sys.executable, "-c", "import matc.__main__, matc.cli"]
    return _imported(subprocess.run(command, env=env, capture_output=True, text=True).stderr)


@pytest.mark.parametrize("delay", [0.0, 0.05, 0.2, 0.6, 1.0])
def test_ctrl_c_exits_130_without_a_traceback(
    delay: float, workdir: Path, all_imports: int
) -> None:
    """During the imports (numpy, Lark, the backends: the first few tenths of
    a second) and during the build itself."""
    matc = shutil.which("matc", path=os.path.dirname(sys.executable))
    if matc is None:
        pytest.fail("the matc console script is not installed beside the interpreter")
    _big_material(workdir)
    status, err = _interrupt([matc, "build", "big.mat", "-o", "out"], workdir, delay)
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err[-2000:]
    assert status == 130, err[-2000:]
    if delay < 0.1:  # it really was the imports that were interrupted
        assert _imported(err) < all_imports, "the imports were over before the Ctrl-C"
    assert not (workdir / "out").exists() or not list((workdir / "out").iterdir())
