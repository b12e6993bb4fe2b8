"""The texture options on a real GL (Mesa llvmpipe in CI): each case reads a
value that only the option gives, so a build, preview or harness that ignored
it fails. The shaders are matc's, bound as the manifest's sampler entries say
(matc.preview.textures.upload, which the preview and the fragment harness
share), and each value is also held to the float64 reference. `matc preview`
draws a missing file with a default as the default."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest
from fragment_harness import run_fragments
from PIL import Image

from matc.cli import main
from matc.driver import CompileOptions, compile_source
from matc.reference import Fragments, Scene, shade
from matc.syntax.source import Source

# 8-bit texels are read back in float: one step is 1/255; llvmpipe's filter
# keeps float weights (tests/test_reference.py's TOLERANCE, half a step).
TOLERANCE = 2e-3
ROW = np.array([0, 85, 170, 255], dtype=np.uint8)  # R of a 4x1 texture


def _row_image() -> np.ndarray:
    image = np.zeros((1, 4, 4), dtype=np.uint8)
    image[0, :, 0] = ROW
    image[0, :, 3] = 255
    return image


def _halves_image() -> np.ndarray:
    """4x4: R 0 on the left half, 255 on the right (level 2 of its mip chain is 0.5)."""
    image = np.zeros((4, 4, 4), dtype=np.uint8)
    image[:, 2:, 0] = 255
    image[..., 3] = 255
    return image


def _fragments(uvs: list[tuple[float, float]]) -> Fragments:
    count = len(uvs)
    up = np.tile([0.0, 0.0, 1.0], (count, 1))
    return Fragments(np.array(uvs, dtype=np.float64), up, up, up)


def _draw(
    gl: Any, tmp_path: Path, call: str, uvs: list[tuple[float, float]], image: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray]:
    """The red channel of `call` (an unlit material's colour) at each uv: GPU, reference."""
    text = f"material M {{\n    shading unlit\n    t = {call}\n    output {{ color = t.rgb }}\n}}\n"
    path = tmp_path / "m.mat"
    path.write_text(text)
    if image is not None:
        Image.fromarray(image[::-1]).save(tmp_path / "t.png")  # row 0 = v = 0
    compilation = compile_source(Source(str(path), text), CompileOptions())
    assert compilation.ok, [d.message for d in compilation.diagnostics]
    build = compilation.builds[0]
    scene = Scene(textures={} if image is None else {"t.png": image})
    fragments = _fragments(uvs)
    gpu, _ = run_fragments(gl, build.shaders, fragments, scene)
    reference, _ = shade(build.material, fragments, scene)
    assert np.abs(gpu - reference).max() <= TOLERANCE, (gpu, reference)
    return gpu[:, 0], reference[:, 0]


def test_clamp_and_repeat_differ_at_uv_one_and_a_half(gl: Any, tmp_path: Path) -> None:
    uv = [(1.5, 0.5)]
    repeat, _ = _draw(gl, tmp_path, 'texture("t.png")', uv, _row_image())
    clamp, _ = _draw(gl, tmp_path, 'texture("t.png", wrap: "clamp")', uv, _row_image())
    assert repeat[0] == pytest.approx((85 + 170) / 2 / 255, abs=TOLERANCE)  # u 0.5: between 1 and 2
    assert clamp[0] == pytest.approx(1.0, abs=TOLERANCE)  # the last texel


def test_mirror_reads_the_image_backwards_every_other_repeat(gl: Any, tmp_path: Path) -> None:
    uv = [(1.125, 0.5), (1.375, 0.5)]  # u*4 = 4.5, 5.5: texels 3 and 2 mirrored (0 and 1 repeated)
    mirror, _ = _draw(
        gl, tmp_path, 'texture("t.png", wrap: "mirror", filter: "nearest")', uv, _row_image()
    )
    repeat, _ = _draw(gl, tmp_path, 'texture("t.png", filter: "nearest")', uv, _row_image())
    assert mirror == pytest.approx([1.0, 170 / 255], abs=TOLERANCE)
    assert repeat == pytest.approx([0.0, 85 / 255], abs=TOLERANCE)


def test_nearest_and_linear_differ_between_texels(gl: Any, tmp_path: Path) -> None:
    uv = [(0.25, 0.5), (0.3, 0.5)]  # the edge between texels 0 and 1, then inside texel 1
    linear, _ = _draw(gl, tmp_path, 'texture("t.png", filter: "linear")', uv, _row_image())
    nearest, _ = _draw(gl, tmp_path, 'texture("t.png", filter: "nearest")', uv, _row_image())
    assert linear[0] == pytest.approx(85 / 2 / 255, abs=TOLERANCE)
    assert nearest == pytest.approx([85 / 255, 85 / 255], abs=TOLERANCE)


def test_srgb_decodes_mid_grey(gl: Any, tmp_path: Path) -> None:
    grey = np.full((1, 1, 4), 128, dtype=np.uint8)
    stored, _ = _draw(gl, tmp_path, 'texture("t.png")', [(0.5, 0.5)], grey)
    srgb, _ = _draw(gl, tmp_path, 'texture("t.png", space: "srgb")', [(0.5, 0.5)], grey)
    assert stored[0] == pytest.approx(128 / 255, abs=TOLERANCE)
    assert srgb[0] == pytest.approx(0.2158, abs=TOLERANCE)  # 128/255 = 0.502 -> 0.2158
    default, _ = _draw(
        gl, tmp_path, 'texture("gone.png", space: "srgb", default: 0.5)', [(0.5, 0.5)], None
    )
    assert default[0] == pytest.approx(0.2140, abs=TOLERANCE)  # 0.5 stored -> 0.214 linear


def test_lod_selects_a_mip_level(gl: Any, tmp_path: Path) -> None:
    uv = [(0.125, 0.5)]  # inside the left half
    level = {
        lod: _draw(
            gl, tmp_path, f'texture("t.png", wrap: "clamp", lod: {lod})', uv, _halves_image()
        )[0][0]
        for lod in (-1e30, 0, 1.5, 2, 1e30)  # past the chain's ends: its first and last levels
    }
    expected = {-1e30: 0.0, 0: 0.0, 1.5: 0.25, 2: 0.5, 1e30: 0.5}
    assert level == pytest.approx(expected, abs=TOLERANCE)


def test_a_missing_file_reads_its_default(gl: Any, tmp_path: Path) -> None:
    text = 'texture("gone.png", default: vec4(0.25, 0.5, 0.75, 1))'
    red, _ = _draw(gl, tmp_path, text, [(0.3, 0.7), (-4.0, 9.0)], None)
    assert red == pytest.approx([0.25, 0.25], abs=TOLERANCE)


def test_preview_draws_a_missing_file_as_its_default(tmp_path: Path) -> None:
    path = tmp_path / "m.mat"
    path.write_text(
        "material M {\n    shading unlit\n"
        '    t = texture("gone.png", default: vec4(0.25, 0.5, 0.75, 1))\n'
        "    output { color = t.rgb }\n}\n"
    )
    out = tmp_path / "m.png"
    assert main(["preview", str(path), "--mesh", "plane", "--size", "64", "-o", str(out)]) == 0
    pixels = np.asarray(Image.open(out).convert("RGB"), dtype=np.float64) / 255.0
    centre = pixels[28:36, 28:36].reshape(-1, 3).mean(axis=0)
    assert centre == pytest.approx([0.25, 0.5, 0.75], abs=1.5 / 255)
