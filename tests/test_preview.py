"""The headless preview: what `matc preview` draws, on Mesa llvmpipe in CI.

Golden images (tests/golden/images/, 128 x 128, regenerated with
`pytest --update-golden`) for every example material on every mesh, compared
with a tolerance a real GPU meets too; plus what the origin thesis describes:
red patches where the mask is red, leaves cut out where the alpha map is dark,
bumps that move with the light; and the fallback when a driver rejects a shader.
"""

from __future__ import annotations

import shutil
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import EXAMPLES, GOLDEN, example_files
from PIL import Image

from matc.cli import main
from matc.driver import compile_source, load
from matc.preview.meshes import MESHES
from matc.preview.render import Camera, Light, Renderer, View
from matc.preview.session import built_materials

IMAGES = GOLDEN / "images"
BACKGROUND = (0.12, 0.12, 0.14)


@pytest.fixture(scope="module")
def renderer(gl: Any) -> Renderer:
    return Renderer(gl)


def _materials(path: Path) -> list[Any]:
    source, problem = load(str(path))
    assert problem is None
    compilation = compile_source(source)
    assert compilation.ok
    return built_materials(compilation)


def _read(path: Path) -> np.ndarray:
    return np.asarray(Image.open(path).convert("RGB"))


def _close_enough(image: np.ndarray, golden: np.ndarray) -> tuple[bool, str]:
    """Mean error under 1.5 steps and 99% of pixels within 12 steps of 255:
    rasterisation at silhouettes and GPU transcendental precision differ a
    little between drivers; a changed material differs far more."""
    error = np.abs(image.astype(np.int16) - golden.astype(np.int16)).max(axis=-1)
    mean, p99 = float(error.mean()), float(np.percentile(error, 99))
    return mean <= 1.5 and p99 <= 12, f"mean {mean:.2f}, 99th percentile {p99:.0f} steps"


@pytest.mark.parametrize("path", example_files(), ids=lambda p: p.stem)
def test_golden_images(path: Path, renderer: Renderer, update_golden: bool) -> None:
    for material in _materials(path):
        for mesh in MESHES:
            rendered = renderer.render(material, View(mesh=mesh, size=128))
            assert rendered.driver_log is None
            image = (rendered.image[..., :3] * 255 + 0.5).astype(np.uint8)
            golden = IMAGES / f"{material.manifest['material']}-{mesh}.png"
            stale = not golden.exists() or not _close_enough(image, _read(golden))[0]
            if update_golden and stale:  # rewrite only what changed, for a small diff
                IMAGES.mkdir(parents=True, exist_ok=True)
                Image.fromarray(image).save(golden)
            assert golden.exists(), f"no golden image {golden.name}: pytest --update-golden"
            ok, how = _close_enough(image, _read(golden))
            assert ok, f"{golden.name}: {how}"


def _plane(
    renderer: Renderer, path: str, light: Light | None = None, size: int = 128
) -> np.ndarray:
    camera = Camera(yaw=0, pitch=0, distance=2.2)
    view = View(mesh="plane", size=size, camera=camera, light=light or Light())
    return renderer.render(_materials(EXAMPLES / path)[0], view).image


def _uv_to_pixel(u: float, v: float, size: int) -> tuple[int, int]:
    """Where a point of the 1.4 x 1.4 plane lands with the camera 2.2 away, fov 40."""
    half = 2.2 * np.tan(np.radians(20.0))
    x = (0.5 + (u - 0.5) * 1.4 / (2 * half)) * size
    y = (0.5 - (v - 0.5) * 1.4 / (2 * half)) * size
    return int(y), int(x)


def _texture(name: str) -> np.ndarray:
    return np.asarray(Image.open(EXAMPLES / "textures" / name).convert("RGBA"), dtype=float) / 255


def test_red_patches_where_the_mask_is_red(renderer: Renderer) -> None:
    image, mask = _plane(renderer, "masks.mat"), _texture("mask.png")
    red, plain = [], []
    for u in np.linspace(0.1, 0.9, 12):
        for v in np.linspace(0.1, 0.9, 12):
            texel = mask[int((1 - v) * (mask.shape[0] - 1)), int(u * (mask.shape[1] - 1))]
            r, g, _b = image[_uv_to_pixel(u, v, image.shape[0])][:3]
            (red if texel[0] > 0.9 else plain if texel[0] < 0.1 else []).append(g / max(r, 1e-3))
    assert red and plain
    assert np.median(red) < 0.2 < np.median(plain)  # patches have no green; wood does


def test_leaves_are_cut_out_by_the_alpha_map(renderer: Renderer) -> None:
    image, alpha = _plane(renderer, "alpha_clip.mat", size=256), _texture("leaf_alpha.png")
    checked = {True: 0, False: 0}
    for u in np.linspace(0.05, 0.95, 16):
        for v in np.linspace(0.05, 0.95, 16):
            row, col = int((1 - v) * (alpha.shape[0] - 1)), int(u * (alpha.shape[1] - 1))
            around = alpha[max(row - 6, 0) : row + 7, max(col - 6, 0) : col + 7, 0]
            if not (around.max() < 0.2 or around.min() > 0.8):
                continue  # near a leaf's edge: filtering decides
            pixel = image[_uv_to_pixel(u, v, image.shape[0])][:3]
            background = bool(np.allclose(pixel, BACKGROUND, atol=1 / 255))
            assert background == (around.max() < 0.2), (u, v)
            checked[background] += 1
    assert min(checked.values()) > 20  # both leaves and holes were looked at


def test_bumps_move_with_the_light(renderer: Renderer) -> None:
    left = _plane(renderer, "basic.mat", Light(direction=(-1.0, 0.0, 0.6)))
    right = _plane(renderer, "basic.mat", Light(direction=(1.0, 0.0, 0.6)))
    flat = _plane(renderer, "tiling.mat", Light(direction=(-1.0, 0.0, 0.6)))
    flat2 = _plane(renderer, "tiling.mat", Light(direction=(1.0, 0.0, 0.6)))
    bump_change = np.abs(left - right)[32:96, 32:96].mean()
    flat_change = np.abs(flat - flat2)[32:96, 32:96].mean()
    assert bump_change > 0.02 and bump_change > 3 * flat_change


def test_cli_png_sheet_and_turntable(tmp_path: Path) -> None:
    assert (
        main(
            [
                "preview",
                str(EXAMPLES / "masks.mat"),
                "-o",
                str(tmp_path / "a.png"),
                "--size",
                "64",
                "--samples",
                "4",
                "--mesh",
                "teapot",
            ]
        )
        == 0
    )
    assert Image.open(tmp_path / "a.png").size == (64, 64)
    assert (
        main(
            [
                "preview",
                str(EXAMPLES / "masks.mat"),
                "-o",
                str(tmp_path / "s.png"),
                "--size",
                "32",
                "--sheet",
            ]
        )
        == 0
    )
    assert Image.open(tmp_path / "s.png").size == (128, 32)
    assert (
        main(
            [
                "preview",
                str(EXAMPLES / "basic.mat"),
                "-o",
                str(tmp_path / "t.gif"),
                "--size",
                "32",
                "--turntable",
                "6",
            ]
        )
        == 0
    )
    assert Image.open(tmp_path / "t.gif").n_frames == 6


def test_cli_rejects_bad_options(tmp_path: Path) -> None:
    for argv in (["--samples", "3"], ["--size", "0"], ["--light-dir", "1,2"], ["--mesh", "donut"]):
        with pytest.raises(SystemExit) as exit_info:
            main(["preview", str(EXAMPLES / "masks.mat"), "-o", str(tmp_path / "x.png"), *argv])
        assert exit_info.value.code == 2
    assert (
        main(
            [
                "preview",
                str(EXAMPLES / "masks.mat"),
                "-o",
                str(tmp_path / "x.png"),
                "--turntable",
                "3",
            ]
        )
        == 2
    )


def test_a_rejected_shader_draws_the_fallback_and_says_where(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    folder = tmp_path / "examples"
    shutil.copytree(EXAMPLES, folder, ignore=shutil.ignore_patterns("build"))
    assert main(["build", str(folder / "masks.mat"), "-o", str(folder / "out")]) == 0
    fragment = folder / "out" / "RedWood.frag"
    text = fragment.read_text().replace("vec3 red = ", "vec3 red = oops + ")
    fragment.write_text(text)
    out = tmp_path / "fallback.png"
    assert (
        main(["preview", str(folder / "out" / "RedWood.json"), "-o", str(out), "--size", "64"]) == 1
    )
    err = capsys.readouterr().err
    assert "drew the fallback material" in err
    assert "(from masks.mat:12)" in err and "oops" in err
    pixels = np.asarray(Image.open(out).convert("RGB"), dtype=int)
    magenta = (pixels[..., 0] > 100) & (pixels[..., 1] < 30) & (pixels[..., 2] > 100)
    assert magenta.sum() > 200  # the checker, not a blank image
