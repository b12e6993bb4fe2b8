"""matc.reference.ibl: the Monte Carlo integral of pbr under an environment and
the split sum from a Prefiltered; the white furnace through the IBL path, SH
exact and against closed forms, the cube lookup across face seams."""

from __future__ import annotations

import functools
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from matc.environment import Prefiltered, cube, harmonics, sources
from matc.environment.prefilter import run
from matc.reference import furnace, ibl, pbr

WHITE = sources.constant_source((1.0, 1.0, 1.0))


@pytest.fixture(autouse=True)
def _cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("MATC_CACHE_DIR", str(tmp_path / "cache"))


def _views(n_dot_v: float) -> tuple[np.ndarray, np.ndarray]:
    n = np.array([[0.0, 1.0, 0.0]])
    v = np.array([[math.sqrt(max(1.0 - n_dot_v * n_dot_v, 0.0)), n_dot_v, 0.0]])
    return n, v


@pytest.mark.parametrize("metallic", [0.0, 1.0])
@pytest.mark.parametrize("roughness", [0.0, 0.25, 0.5, 0.75, 1.0])
def test_white_furnace_through_the_ibl_path(roughness: float, metallic: float) -> None:
    surface = furnace.surface(metallic=metallic, roughness=roughness)
    white = run(WHITE, 8, 8)
    for n_dot_v in (1.0, 0.5, 0.2):
        n, v = _views(n_dot_v)
        mc = ibl.monte_carlo(surface, n, v, WHITE.radiance, samples=1 << 14)
        split = ibl.split_sum(surface, n, v, white)
        assert np.abs(mc - 1.0).max() < 0.03, (n_dot_v, mc)
        assert np.abs(split - 1.0).max() < 0.03, (n_dot_v, split)
        # a uniform environment's split sum is pbr's ambient term exactly
        ambient = pbr.ambient_albedo(surface, np.array([[max(n_dot_v, pbr.MIN_N_DOT_V)]]))
        assert np.allclose(split, ambient, rtol=1e-6)


def test_without_compensation_the_rough_metal_loses_energy() -> None:
    surface = furnace.surface(metallic=1.0, roughness=1.0)
    n, v = _views(0.5)
    single = ibl.monte_carlo(surface, n, v, WHITE.radiance, samples=1 << 14, compensate=False)
    assert float(single[0, 0]) < 0.9


def test_monte_carlo_is_seeded_and_converges() -> None:
    surface = furnace.surface(base=0.8, metallic=0.0, roughness=0.4)
    n, v = _views(0.7)
    studio = sources.studio_source().radiance
    a = ibl.monte_carlo(surface, n, v, studio, samples=4096, seed=3)
    assert np.array_equal(a, ibl.monte_carlo(surface, n, v, studio, samples=4096, seed=3))
    truth = ibl.monte_carlo(surface, n, v, studio, samples=1 << 17, seed=1)
    assert np.abs(a - truth).max() < 0.05 * float(truth.max())


def test_sh_of_a_constant_environment_is_exact() -> None:
    faces = np.ones((6, 8, 8, 3)) * np.array([0.5, 1.0, 2.0])
    sh = harmonics.project(faces)
    normals = cube.texel_directions(5).reshape(-1, 3)
    assert np.allclose(harmonics.irradiance(sh, normals), [0.5, 1.0, 2.0], atol=1e-12)
    assert np.allclose(sh[1:], 0.0, atol=1e-12)


def test_sh_irradiance_against_closed_forms() -> None:
    """L(d) = a + b.d (bands 0 and 1): E(n) / pi = a + (2/3) b.n, exactly in SH2;
    L(d) = max(d.y, 0)^0 above the horizon only (a sky): E(n) / pi = (1 + n.y) / 2,
    which SH2 holds to within 0.03 (Ramamoorthi & Hanrahan's 1%-ish of the range)."""
    size = 48
    d = cube.texel_directions(size)
    b = np.array([0.3, -0.2, 0.5])
    sh = harmonics.project(np.repeat((1.0 + d @ b)[..., None], 3, axis=-1))
    normals = cube.texel_directions(7).reshape(-1, 3)
    expected = 1.0 + (2.0 / 3.0) * normals @ b
    assert np.abs(harmonics.irradiance(sh, normals)[:, 0] - expected).max() < 2e-3
    sky = np.repeat((d[..., 1] > 0.0).astype(float)[..., None], 3, axis=-1)
    sky_sh = harmonics.project(sky)
    assert (
        np.abs(harmonics.irradiance(sky_sh, normals)[:, 0] - (1.0 + normals[:, 1]) / 2.0).max()
        < 0.03
    )


def test_sh_irradiance_matches_monte_carlo_of_a_white_lambert() -> None:
    data = run(sources.studio_source(), 32, 16)
    surface = furnace.surface(base=1.0, metallic=0.0, roughness=1.0, specular=0.0)
    normals = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]])
    mc = ibl.monte_carlo(
        surface, normals, normals, sources.studio_source().radiance, samples=1 << 16
    )
    sh = harmonics.irradiance(data.sh, normals)
    assert np.abs(sh - mc).max() < 0.08 * float(mc.max())


def test_prefiltered_mip_zero_at_roughness_zero_is_the_mirror() -> None:
    data = run(sources.studio_source(), 32, 16)
    d = np.random.default_rng(2).normal(size=(500, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    fine = cube.bilinear(data.levels[0].astype(np.float64), d)
    assert np.array_equal(ibl.sample_cube(data, d, 0.0), fine)


@functools.cache
def _small_studio() -> Prefiltered:
    return run(sources.studio_source(), 16, 8)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 5), st.floats(0.13, 0.87), st.floats(0.0, 2.0))
def test_cube_lookup_is_continuous_across_seams(face: int, along: float, lod: float) -> None:
    """Points a hair either side of a face edge read nearly the same value (away
    from the corners by half of the coarsest read level's texel: at a corner the
    diagonal texel is taken from one of the three faces, within the texel's own
    variation)."""
    data = _small_studio()
    sc = np.array([1.0 - 1e-7, 1.0 + 1e-7, along * 2 - 1, along * 2 - 1])
    tc = np.array([along * 2 - 1, along * 2 - 1, -1.0 + 1e-7, -1.0 - 1e-7])
    d = cube.face_directions(np.full(4, face), sc, tc)
    values = ibl.sample_cube(data, d, lod)
    assert np.abs(values[0] - values[1]).max() < 1e-4 * (1 + float(values.max()))
    assert np.abs(values[2] - values[3]).max() < 1e-4 * (1 + float(values.max()))


def test_a_single_huge_texel_stays_finite_and_bounded() -> None:
    """One texel of radiance 1e6 in a black environment: every mip finite, the
    energy kept (the mips' solid-angle integral stays at the texel's), no NaN."""
    size = 16

    def spike(d: np.ndarray) -> np.ndarray:
        face, s, t = cube.direction_faces(d)
        hit = (face == 4) & (np.floor(s * size) == 7) & (np.floor(t * size) == 7)
        return np.where(hit[:, None], 1e6, 0.0) * np.ones(3)

    data = run(sources.analytic_source("spike", spike), size, 64)
    energy0 = float((data.levels[0][..., 0] * cube.texel_solid_angles(size)).sum())
    for level in data.levels:
        assert np.isfinite(level).all() and (level >= 0).all()
        n = level.shape[1]
        energy = float((level[..., 0].astype(np.float64) * cube.texel_solid_angles(n)).sum())
        assert 0.3 * energy0 < energy < 1.5 * energy0
    assert np.isfinite(data.sh).all()


def test_black_environment_is_black() -> None:
    black = sources.constant_source((0.0, 0.0, 0.0))
    data = run(black, 8, 8)
    surface = furnace.surface(metallic=0.5, roughness=0.5)
    n, v = _views(0.0)  # grazing
    assert (ibl.split_sum(surface, n, v, data) == 0.0).all()
    assert (ibl.monte_carlo(surface, n, v, black.radiance, samples=256) == 0.0).all()


@pytest.mark.parametrize("n_dot_v", [0.0, -0.5])
def test_grazing_and_back_facing_views_are_finite(n_dot_v: float) -> None:
    data = run(sources.studio_source(), 8, 8)
    for roughness in (0.0, 1.0):
        surface = furnace.surface(metallic=1.0, roughness=roughness)
        n, v = _views(0.0)
        v = np.array([[math.sqrt(1 - n_dot_v**2), n_dot_v, 0.0]])
        for value in (
            ibl.split_sum(surface, n, v, data),
            ibl.monte_carlo(surface, n, v, sources.studio_source().radiance, samples=512),
        ):
            assert np.isfinite(value).all() and (value >= 0).all()


@functools.cache
def _grey() -> Prefiltered:
    return run(sources.constant_source((0.25, 0.5, 2.0)), 4, 4)


@settings(max_examples=40, deadline=None)
@given(st.floats(0.0, 1.0), st.floats(0.0, 1.0), st.floats(0.0, 1.0), st.floats(0.0, 1.0))
def test_a_uniform_environment_is_pbrs_ambient(
    roughness: float, metallic: float, n_dot_v: float, base: float
) -> None:
    """Any surface, any view: the split sum under a uniform environment of
    radiance c is c times pbr's ambient albedo (the term it replaces)."""
    surface = furnace.surface(base=base, metallic=metallic, roughness=roughness)
    n, v = _views(n_dot_v)
    got = ibl.split_sum(surface, n, v, _grey())
    ambient = pbr.ambient_albedo(surface, np.array([[max(n_dot_v, pbr.MIN_N_DOT_V)]]))
    assert np.allclose(got, np.array([0.25, 0.5, 2.0]) * ambient, rtol=1e-6, atol=1e-12)


def test_zero_normal_and_huge_intensity_are_finite() -> None:
    data = _small_studio()
    surface = furnace.surface(metallic=0.0, roughness=0.5)
    n, v = np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]])
    assert np.isfinite(ibl.split_sum(surface, n, v, data)).all()
    n, v = _views(0.5)
    assert np.isfinite(ibl.split_sum(surface, n, v, data, intensity=1e30)).all()
    assert (ibl.split_sum(surface, n, v, data, intensity=0.0) == 0.0).all()
