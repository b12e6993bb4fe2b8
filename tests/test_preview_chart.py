"""`matc preview --sheet` on a pbr material with float params `roughness` and
`metallic`: the classic chart (matc.preview.session.chart_cells), one program
drawn once per sphere with the two params set per sphere: roughness 0..1 left
to right, metallic 0 (top row) and 1 (bottom). Its golden image is
tests/golden/images/PbrChart-chart.png (`pytest --update-golden`); `pytest -s`
prints the chart's frame time.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import EXAMPLES, GOLDEN
from PIL import Image
from test_preview import _close_enough, _materials, _read

from matc.cli import main
from matc.preview.render import Renderer, View
from matc.preview.session import CHART_COLUMNS, CHART_METALLIC, chart_cells, render_views

CHART = EXAMPLES / "pbr_chart.mat"
SIZE = 64


@pytest.fixture(scope="module")
def renderer(gl: Any) -> Renderer:
    return Renderer(gl)


def test_the_chart_s_cells_set_roughness_across_and_metallic_down() -> None:
    (material,) = _materials(CHART)
    cells = chart_cells(material)
    assert cells is not None and len(cells) == CHART_COLUMNS * len(CHART_METALLIC)
    assert cells[0] == {"roughness": (0.0,), "metallic": (0.0,)}
    assert cells[CHART_COLUMNS - 1] == {"roughness": (1.0,), "metallic": (0.0,)}
    assert cells[-1] == {"roughness": (1.0,), "metallic": (1.0,)}


def test_without_both_params_the_sheet_is_the_four_meshes() -> None:
    (gold, _plastic) = _materials(EXAMPLES / "pbr.mat")  # roughness only
    assert chart_cells(gold) is None
    (stone,) = _materials(EXAMPLES / "basic.mat")  # Blinn-Phong
    assert chart_cells(stone) is None


def test_the_chart_draws_each_sphere_with_its_params(
    renderer: Renderer, update_golden: bool
) -> None:
    (material,) = _materials(CHART)
    start = time.perf_counter()
    (image,), log = render_views(renderer, material, View(size=SIZE), sheet=True)
    seconds = time.perf_counter() - start
    spheres_drawn = f"{CHART_COLUMNS} x {len(CHART_METALLIC)} spheres of {SIZE} px"
    print(f"\nchart: {spheres_drawn}: {seconds * 1e3:.0f} ms")
    assert log is None and image.shape == (2 * SIZE, CHART_COLUMNS * SIZE, 4)
    spheres = image.reshape(2, SIZE, CHART_COLUMNS, SIZE, 4)[..., :3]
    # each sphere drawn (the centre is not the background), each unlike its neighbours
    middle = spheres[:, SIZE // 2, :, SIZE // 2]
    assert (np.abs(middle - np.asarray(View().background)).max(axis=-1) > 0.05).all()
    for row in range(2):
        for column in range(CHART_COLUMNS - 1):
            step = np.abs(spheres[row, :, column] - spheres[row, :, column + 1]).max()
            assert step > 0.02, (row, column)
    golden = GOLDEN / "images" / "PbrChart-chart.png"
    pixels = (np.clip(image[..., :3], 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)
    if update_golden and (not golden.exists() or not _close_enough(pixels, _read(golden))[0]):
        Image.fromarray(pixels).save(golden)
    assert golden.exists(), f"no golden image {golden.name}: pytest --update-golden"
    ok, how = _close_enough(pixels, _read(golden))
    assert ok, f"{golden.name}: {how}"


def test_cli_sheet_of_the_chart(tmp_path: Path) -> None:
    out = tmp_path / "chart.png"
    assert main(["preview", str(CHART), "--sheet", "--size", "32", "-o", str(out)]) == 0
    assert Image.open(out).size == (CHART_COLUMNS * 32, 2 * 32)
