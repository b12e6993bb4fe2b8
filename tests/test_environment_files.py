"""Environment files: equirectangular .hdr and .exr read by their libraries, the
mapping from directions to texels, and E073-E075 as EnvironmentError (never a
traceback)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from matc import environment
from matc.environment import EnvironmentError, files
from matc.ir.scene import Environment


@pytest.fixture(autouse=True)
def _cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("MATC_CACHE_DIR", str(tmp_path / "cache"))


def write_hdr(path: Path, image: np.ndarray) -> Path:
    import imagecodecs

    path.write_bytes(imagecodecs.rgbe_encode(np.ascontiguousarray(image, np.float32)))
    return path


def write_exr(path: Path, image: np.ndarray, dtype: type = np.float32) -> Path:
    import OpenEXR

    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    channels = {"RGB": np.ascontiguousarray(image, dtype)}
    with OpenEXR.File(header, channels) as exr:
        exr.write(str(path))
    return path


def gradient(height: int) -> np.ndarray:
    rows = np.linspace(0.0, 1.0, height)[:, None, None]
    columns = np.linspace(0.0, 1.0, 2 * height)[None, :, None]
    return np.concatenate(
        [
            np.broadcast_to(rows, (height, 2 * height, 1)),
            np.broadcast_to(columns, (height, 2 * height, 1)),
            np.full((height, 2 * height, 1), 0.5),
        ],
        axis=-1,
    ) * np.array([4.0, 2.0, 1.0])


def _error(path: Path, folder: Path) -> EnvironmentError:
    with pytest.raises(EnvironmentError) as caught:
        environment.prefiltered(Environment(path.name), str(folder), size=8, samples=8)
    return caught.value


@pytest.mark.parametrize("suffix", [".hdr", ".exr"])
def test_reads_both_formats(tmp_path: Path, suffix: str) -> None:
    image = gradient(16)
    path = (write_hdr if suffix == ".hdr" else write_exr)(tmp_path / f"sky{suffix}", image)
    decoded = files.read(path, path.read_bytes())
    assert decoded.shape == (16, 32, 3) and decoded.dtype == np.float32  # as decoded
    tolerance = 1.0 / 128 if suffix == ".hdr" else 1e-6  # RGBE keeps 8 bits of mantissa
    assert np.allclose(decoded, image, rtol=tolerance, atol=tolerance * 4)
    data = environment.prefiltered(Environment(path.name), str(tmp_path), size=8, samples=8)
    assert data.source == path.name and len(data.source_sha256) == 64
    assert all(np.isfinite(level).all() for level in data.levels)


def test_half_float_exr(tmp_path: Path) -> None:
    path = write_exr(tmp_path / "half.exr", gradient(8), np.float16)
    assert np.allclose(files.read(path, path.read_bytes()), gradient(8), rtol=1e-3)


def test_the_mapping() -> None:
    """Top row up, bottom row down, the centre column ahead (-Z), u towards +X."""
    u, v = files.directions_to_uv(
        np.array([[0, 0, -1.0], [1.0, 0, 0], [0, 1.0, 0], [0, -1.0, 0], [-1.0, 0, 0]])
    )
    assert np.allclose(u[:2], [0.5, 0.75]) and np.allclose(v, [0.5, 0.5, 0.0, 1.0, 0.5])
    assert np.isclose(u[4], 0.25)
    image = np.zeros((4, 8, 3))
    image[:, 3:5] = 1.0  # the two centre columns
    assert files.lookup(image, np.array([[0.0, 0.0, -1.0]]))[0, 0] == 1.0
    assert files.lookup(image, np.array([[0.0, 0.0, 1.0]]))[0, 0] == 0.0


def test_lookup_wraps_around() -> None:
    image = np.zeros((2, 4, 3))
    image[:, 0] = 1.0
    image[:, 3] = 3.0
    behind = np.array([[math.sin(1e-9), 0.0, math.cos(1e-9)]])  # u just past 0
    assert np.isclose(files.lookup(image, behind)[0, 0], 2.0)


def test_a_two_by_one_image(tmp_path: Path) -> None:
    image = np.array([[[1.0, 1.0, 1.0], [3.0, 3.0, 3.0]]])
    path = write_exr(tmp_path / "tiny.exr", image)
    data = environment.prefiltered(Environment(path.name), str(tmp_path), size=8, samples=8)
    assert all(np.isfinite(level).all() for level in data.levels)
    assert float(data.levels[0].min()) >= 1.0 and float(data.levels[0].max()) <= 3.0


def test_missing_file_is_e073(tmp_path: Path) -> None:
    error = _error(tmp_path / "gone.hdr", tmp_path)
    assert error.code == "E073" and "gone.hdr" in error.message and "no such" in error.message


def test_a_folder_is_e073(tmp_path: Path) -> None:
    (tmp_path / "dir.hdr").mkdir()
    assert _error(tmp_path / "dir.hdr", tmp_path).code == "E073"


@pytest.mark.parametrize("name", ["cut.hdr", "cut.exr", "text.hdr", "empty.exr"])
def test_undecodable_files_are_e073(tmp_path: Path, name: str) -> None:
    path = tmp_path / name
    if name.startswith("cut"):
        whole = (write_hdr if name.endswith(".hdr") else write_exr)(
            tmp_path / f"whole{path.suffix}", gradient(16)
        )
        path.write_bytes(whole.read_bytes()[: len(whole.read_bytes()) // 3])
    elif name.startswith("text"):
        path.write_text("not an image")
    else:
        path.write_bytes(b"")
    error = _error(path, tmp_path)
    assert error.code == "E073" and name in error.message


def test_other_suffix_is_e073(tmp_path: Path) -> None:
    (tmp_path / "sky.png").write_bytes(b"\x89PNG")
    error = _error(tmp_path / "sky.png", tmp_path)
    assert error.code == "E073" and ".hdr or .exr" in error.message


@pytest.mark.parametrize("shape", [(16, 16), (10, 16), (4, 9)])
def test_not_two_to_one_is_e074(tmp_path: Path, shape: tuple[int, int]) -> None:
    path = write_exr(tmp_path / "square.exr", np.ones(shape + (3,)))
    error = _error(path, tmp_path)
    assert error.code == "E074" and f"{shape[1]}x{shape[0]}" in error.message


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -1.0])
def test_bad_texels_are_e075(tmp_path: Path, bad: float) -> None:
    image = np.ones((8, 16, 3))
    image[3, 5, 1] = bad
    path = write_exr(tmp_path / "bad.exr", image)
    error = _error(path, tmp_path)
    assert error.code == "E075" and "column 5, row 3" in error.message


def test_radiance_of_a_file(tmp_path: Path) -> None:
    image = gradient(16)
    write_exr(tmp_path / "sky.exr", image)
    ahead = environment.radiance(
        Environment("sky.exr"), str(tmp_path), np.array([[0.0, 0.0, -1.0]])
    )
    assert np.allclose(ahead, files.lookup(image, np.array([[0.0, 0.0, -1.0]])))


def test_an_error_is_not_a_traceback() -> None:
    error = EnvironmentError("E075", "x.exr: bad")
    assert str(error) == "E075: x.exr: bad" and not isinstance(error, OSError)


def test_texels_of_1e30(tmp_path: Path) -> None:
    image = np.ones((8, 16, 3))
    image[2:4, 3:9] = 1e30
    path = write_exr(tmp_path / "sun.exr", image)
    data = environment.prefiltered(Environment(path.name), str(tmp_path), size=8, samples=8)
    assert all(np.isfinite(level).all() for level in data.levels)
    assert float(data.levels[0].max()) > 1e29 and np.isfinite(data.sh).all()
    texels = np.frombuffer(environment.environment_files("S", data)["S.environment.bin"], "<f2")
    assert np.isfinite(texels).all() and texels.max() == np.float16(65504.0)


def test_a_black_file(tmp_path: Path) -> None:
    path = write_hdr(tmp_path / "black.hdr", np.zeros((4, 8, 3)))
    data = environment.prefiltered(Environment(path.name), str(tmp_path), size=8, samples=8)
    assert all((level == 0).all() for level in data.levels) and (data.sh == 0).all()


def test_halving_keeps_the_energy() -> None:
    """A large image is box-filtered before mip 0 samples it: the solid-angle
    integral stays, so a sun of a few texels is not missed between samples."""
    image = np.random.default_rng(0).random((64, 128, 3)).astype(np.float32)

    def energy(im: np.ndarray) -> np.ndarray:
        h = im.shape[0]
        rows = -np.diff(np.cos(np.arange(h + 1) * math.pi / h))
        return (
            (im.astype(np.float64) * rows[:, None, None]).sum(axis=(0, 1)) * 2 * math.pi / (2 * h)
        )

    small = files.reduced(image, 16)
    assert small.shape == (8, 16, 3)
    assert np.allclose(energy(small), energy(image), rtol=1e-6)


def test_a_small_sun_in_a_large_image_keeps_its_energy(tmp_path: Path) -> None:
    image = np.full((512, 1024, 3), 0.1, np.float32)
    image[200:202, 600:602] = 1e5  # 4 texels of 2048 x ... : a sun of 0.35 degrees
    path = write_exr(tmp_path / "sun.exr", image)
    data = environment.prefiltered(Environment(path.name), str(tmp_path), size=8, samples=8)
    from matc.environment import cube

    total = float((data.levels[0][..., 0] * cube.texel_solid_angles(8)).sum())
    h = image.shape[0]
    rows = -np.diff(np.cos(np.arange(h + 1) * math.pi / h))
    truth = float((image[..., 0].astype(np.float64) * rows[:, None]).sum() * 2 * math.pi / 1024)
    assert abs(total - truth) < 0.05 * truth


@pytest.mark.parametrize(
    ("name", "code"), [("cut.exr", "E073"), ("square.exr", "E074"), ("nan.exr", "E075")]
)
def test_build_reports_the_code_at_the_environment(
    tmp_path: Path, name: str, code: str, capsys: pytest.CaptureFixture[str]
) -> None:
    """Through `matc build --scene`: a diagnostic at the environment statement,
    exit 1, nothing written (S's build turns the EnvironmentError into it)."""
    from matc.cli import main

    image = np.ones((8, 8 if name == "square.exr" else 16, 3))
    if name == "nan.exr":
        image[1, 2, 0] = float("nan")
    whole = write_exr(tmp_path / name, image)
    if name == "cut.exr":
        whole.write_bytes(whole.read_bytes()[:40])
    source = tmp_path / "m.mat"
    source.write_text(
        f'scene S {{\n    environment: "{name}"\n}}\n'
        "material M {\n    shading pbr\n    output { base_color = #ff8040 }\n}\n"
    )
    out = tmp_path / "out"
    status = main(["build", str(source), "--scene", "S", "-o", str(out)])
    err = capsys.readouterr().err
    assert status == 1
    assert f"m.mat:2:5: error[{code}]: {name}" in err and "Traceback" not in err
    assert not out.exists() or not any(out.iterdir())


def test_a_two_by_one_image_is_left_and_right() -> None:
    image = np.array([[[1.0, 1.0, 1.0], [3.0, 3.0, 3.0]]])
    left, right = files.lookup(image, np.array([[-1.0, 0.0, 0.0], [1.0, 0.0, 0.0]]))
    assert left[0] == 1.0 and right[0] == 3.0
