"""matc.environment: the studio, the prefilter's mip chain, the cache (bit-identical
with or without it), the data file and its layout, the lod mapping."""

from __future__ import annotations

import hashlib
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from matc import environment
from matc.environment import blob, cache, cube, sources, studio
from matc.environment.prefilter import run
from matc.ir.scene import Environment

SIZE, SAMPLES = 16, 16  # small: the tests' own prefilters stay under a second


@pytest.fixture(autouse=True)
def _cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    folder = tmp_path / "cache"
    monkeypatch.setenv("MATC_CACHE_DIR", str(folder))
    return folder


def _studio(**kw: int) -> environment.Prefiltered:
    return environment.prefiltered(
        Environment("studio"), None, size=kw.get("size", SIZE), samples=kw.get("samples", SAMPLES)
    )


def test_levels_shapes_and_types() -> None:
    data = _studio()
    assert [level.shape for level in data.levels] == [(6, 16, 16, 3), (6, 8, 8, 3), (6, 4, 4, 3)]
    assert all(level.dtype == np.float32 for level in data.levels)
    assert data.sh.shape == (9, 3) and data.sh.dtype == np.float64
    assert data.level_count == environment.mip_levels(SIZE) == 3
    assert all(np.isfinite(level).all() and (level >= 0).all() for level in data.levels)


def test_mip_levels_and_lod() -> None:
    assert environment.mip_levels(64) == 5  # 64, 32, 16, 8, 4
    assert environment.mip_levels(128) == 6
    assert environment.mip_levels(2) == 1
    assert environment.specular_lod(0.0, 5) == 0.0
    assert environment.specular_lod(1.0, 5) == 4.0
    assert environment.specular_lod(0.5, 5) == 2.0
    assert environment.specular_lod(-3.0, 5) == 0.0 and environment.specular_lod(7.0, 5) == 4.0
    for m in range(5):
        assert environment.specular_lod(environment.level_roughness(m, 5), 5) == m


def test_studio_is_bounded_smooth_and_deterministic() -> None:
    rng = np.random.default_rng(1)
    d = rng.normal(size=(20000, 3))
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    values = studio.radiance(d)
    assert np.isfinite(values).all() and values.min() >= 0.1 and values.max() <= 24.7
    assert np.array_equal(values, studio.radiance(d))
    # warm floor, cool ceiling: red over blue below the horizon, blue over red above it
    down, up = studio.background(np.array([[0.0, -1.0, 0.0], [0.0, 1.0, 0.0]]))
    assert down[0] > down[2] and up[2] > up[0]
    # the key light is the brightest thing, and it has a soft edge
    key = np.array([studio.KEY_DIRECTION]) / np.linalg.norm(studio.KEY_DIRECTION)
    assert studio.radiance(key)[0, 0] > 20.0


def _smooth(d: np.ndarray) -> np.ndarray:
    return np.stack([1.0 + 0.5 * d[:, 0], 1.0 + d[:, 1] ** 2, 2.0 + d[:, 2] * d[:, 0]], axis=-1)


def test_roughness_zero_is_the_source() -> None:
    """Mip 0 is the source rendered into the cube: at each texel centre, the
    source's value there (up to the mean over the texel, O(texel^2))."""
    data = run(sources.analytic_source("smooth", _smooth), 32, SAMPLES)
    centres = cube.texel_directions(32).reshape(-1, 3)
    got = data.levels[0].reshape(-1, 3).astype(np.float64)
    assert np.abs(got - _smooth(centres)).max() < 2e-3


def test_studio_mip_zero_is_its_texel_means() -> None:
    data = _studio(size=32)
    fine = studio.radiance(cube.texel_directions(32 * 9).reshape(-1, 3))
    means = fine.reshape(6, 32, 9, 32, 9, 3).mean(axis=(2, 4))
    assert np.abs(data.levels[0] - means).max() < 0.05 * float(means.max())


def test_a_constant_environment_stays_constant() -> None:
    data = run(sources.constant_source((0.25, 1.0, 3.0)), SIZE, SAMPLES)
    for level in data.levels:
        assert np.allclose(level, np.array([0.25, 1.0, 3.0], np.float32), rtol=1e-6)
    expected = np.zeros((9, 3))
    expected[0] = np.array([0.25, 1.0, 3.0]) / environment.SH_BASIS[0].constant
    assert np.allclose(data.sh, expected, atol=1e-9)


def test_rougher_mips_are_blurrier() -> None:
    data = _studio(size=32, samples=64)
    spreads = [float(np.std(level)) for level in data.levels]
    assert spreads == sorted(spreads, reverse=True)


def test_cache_is_bit_identical(_cache: Path) -> None:
    computed = run(sources.studio_source(), SIZE, SAMPLES)
    first = _studio()  # computes and stores
    assert len(list(_cache.glob("environment/*.bin"))) == 1
    second = _studio()  # reads back
    for data in (first, second):
        assert all(np.array_equal(a, b) for a, b in zip(data.levels, computed.levels, strict=True))
        assert np.array_equal(data.sh, computed.sh)
        assert environment.environment_files("S", data) == environment.environment_files(
            "S", computed
        )


def test_cache_reads_back_without_computing(monkeypatch: pytest.MonkeyPatch) -> None:
    _studio()
    from matc.environment import prefilter

    def fail(*_: object) -> None:
        raise AssertionError("computed again")

    monkeypatch.setattr(prefilter, "run", fail)
    _studio()


def test_cache_key_holds_the_parameters(_cache: Path) -> None:
    _studio()
    _studio(samples=SAMPLES * 2)
    _studio(size=SIZE * 2)
    assert len(list(_cache.glob("environment/*.bin"))) == 3


def test_a_damaged_cache_file_is_computed_again(_cache: Path) -> None:
    first = _studio()
    (path,) = _cache.glob("environment/*.bin")
    path.write_bytes(path.read_bytes()[:-7])
    second = _studio()
    assert environment.environment_files("S", first) == environment.environment_files("S", second)
    path.write_bytes(b"")
    assert np.array_equal(_studio().sh, first.sh)


def test_an_unwritable_cache_costs_only_time(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("not a folder")
    monkeypatch.setenv("MATC_CACHE_DIR", str(blocker))
    assert np.array_equal(_studio().sh, run(sources.studio_source(), SIZE, SAMPLES).sh)


def test_cache_folder_defaults(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.delenv("MATC_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    assert cache.folder() == tmp_path / "matc" / "environment"
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert cache.folder() == Path.home() / ".cache" / "matc" / "environment"


def test_blob_bytes_and_layout() -> None:
    data = _studio()
    files = environment.environment_files("Studio", data)
    assert list(files) == ["Studio.environment.bin"]
    payload = files["Studio.environment.bin"]
    layout = environment.environment_layout(data, "Studio")
    assert layout["file"] == "Studio.environment.bin"
    assert layout["bytes"] == len(payload) == 8 * 6 * (16 * 16 + 8 * 8 + 4 * 4)
    assert layout["sha256"] == hashlib.sha256(payload).hexdigest()
    assert layout["mip_levels"] == 3 and layout["face_size"] == 16
    halves = np.frombuffer(payload, "<f2")
    for mip, level in zip(layout["mips"], data.levels, strict=True):  # type: ignore[call-overload]
        start = mip["offset"] // 2
        texels = halves[start : start + 6 * mip["size"] ** 2 * 4].reshape(
            6, mip["size"], mip["size"], 4
        )
        assert np.array_equal(texels[..., :3], level.astype("<f2"))
        assert (texels[..., 3] == 1.0).all()
    assert layout["prefilter"]["samples"] == SAMPLES  # type: ignore[index]
    assert len(layout["sh"]["coefficients"]) == 9  # type: ignore[index]


def test_blob_clamps_past_the_half_range() -> None:
    data = run(sources.constant_source((1e30, 0.0, 1.0)), 2, 4)
    texels = np.frombuffer(blob.encode(data), "<f2")
    assert np.isfinite(texels).all()
    assert texels.reshape(-1, 4)[:, 0].max() == np.float16(65504.0)


def test_sh_basis_table_is_orthonormal() -> None:
    from matc.environment.harmonics import basis

    size = 64
    y = basis(cube.texel_directions(size))
    w = cube.texel_solid_angles(size)[None, :, :, None]
    gram = np.einsum("fijk,fijl->kl", y * w, y)
    assert np.allclose(gram, np.eye(9), atol=2e-3)
    assert math.isclose(cube.texel_solid_angles(size).sum() * 6, 4 * math.pi, rel_tol=1e-12)


def test_rotation_matrix() -> None:
    r = environment.rotation_matrix(90.0)
    # turned 90 degrees about +Y: what was at +X (environment space) is seen at -Z
    assert np.allclose(r @ np.array([0.0, 0.0, -1.0]), [1.0, 0.0, 0.0])
    assert np.allclose(r @ r.T, np.eye(3))


def test_numpy_is_not_imported_with_the_tables() -> None:
    code = "import sys, matc.environment; print('numpy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


@pytest.mark.parametrize(
    ("direction", "face", "s", "t"),
    [  # OpenGL 4.6, table 8.19: s = (sc / |ma| + 1) / 2, t = (tc / |ma| + 1) / 2
        ((1.0, 0.5, -0.25), 0, 0.625, 0.25),  # +X: sc = -z, tc = -y
        ((-1.0, 0.5, -0.25), 1, 0.375, 0.25),  # -X: sc = +z, tc = -y
        ((0.5, 1.0, -0.25), 2, 0.75, 0.375),  # +Y: sc = +x, tc = +z
        ((0.5, -1.0, -0.25), 3, 0.75, 0.625),  # -Y: sc = +x, tc = -z
        ((0.5, -0.25, 1.0), 4, 0.75, 0.625),  # +Z: sc = +x, tc = -y
        ((0.5, -0.25, -1.0), 5, 0.25, 0.625),  # -Z: sc = -x, tc = -y
    ],
)
def test_cube_faces_are_gl_s(
    direction: tuple[float, float, float], face: int, s: float, t: float
) -> None:
    d = np.array([direction]) / np.linalg.norm(direction)
    f, ss, tt = cube.direction_faces(d)
    assert (int(f[0]), float(ss[0]), float(tt[0])) == pytest.approx((face, s, t))
    back = cube.face_directions(face, np.array([2 * s - 1]), np.array([2 * t - 1]))
    assert np.allclose(back, d)


def test_the_prefilter_converges_at_modest_sample_counts() -> None:
    """Each rough mip at 64 samples within 5.5% (mean) of 4096 samples': filtered
    importance sampling's blur is what the lobe needs, not more."""
    source = sources.studio_source()
    converged = run(source, 32, 4096)
    modest = run(source, 32, 64)
    for got, truth in zip(modest.levels[1:], converged.levels[1:], strict=True):
        assert float(np.abs(got - truth).mean() / truth.mean()) < 0.055


@pytest.mark.parametrize(("size", "samples"), [(48, 16), (0, 16), (16, 0)])
def test_sizes_are_powers_of_two(size: int, samples: int) -> None:
    with pytest.raises(ValueError, match="power of two"):
        run(sources.studio_source(), size, samples)
