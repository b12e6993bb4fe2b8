"""Image-based light: the split sum's error against the Monte Carlo integral,
and what it costs (#14's "error against run time" for the approximation that
matters here).

For prefilter sample counts x cube face sizes: the prefilter's time (computed,
not cached) and the error of the shaders' split sum (matc.reference.ibl.split_sum
from that Prefiltered) against the float64 Monte Carlo integral of the BRDF
under the same environment (matc.reference.ibl.monte_carlo, no split sum),
in 8-bit steps after the output stage (the Studio scene's: ACES, then sRGB),
mean and max over a grid of roughness x metallic x view angles (n.v down to
0.03, grazing) x normals. Then the Monte Carlo reference's own convergence:
its error against a run of REFERENCE_SAMPLES with another seed, per sample
count. The last line sums up the defaults:

    ibl: split-sum error mean X, max Y 8-bit steps at face 64, 64 samples (prefilter T s); ...

    PYTHONPATH=compiler .venv/bin/python bench/ibl.py [--quick]
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from matc import environment
from matc.environment import sources
from matc.environment.prefilter import run, tangent_frames
from matc.ir.types import FloatArray
from matc.reference import furnace, ibl, pbr
from matc.reference.colour import output_stage

ROUGHNESS = (0.0, 0.1, 0.25, 0.5, 0.75, 1.0)
METALLIC = (0.0, 1.0)
VIEWS = (1.0, 0.7, 0.4, 0.15, 0.03)  # n.v
NORMALS = 8  # spread over the sphere (a Fibonacci lattice)
BASE = (0.9, 0.6, 0.3)
SIZES = (32, 64, 128)
SAMPLES = (16, 64, 256, 1024)
REFERENCE_SAMPLES = 1 << 15  # per lobe and fragment
CONVERGENCE = (256, 1024, 4096, 16384)


def fibonacci(count: int) -> FloatArray:
    i = np.arange(count) + 0.5
    y = 1.0 - 2.0 * i / count
    r = np.sqrt(1.0 - y * y)
    phi = math.pi * (3.0 - math.sqrt(5.0)) * i
    return np.stack([r * np.cos(phi), y, r * np.sin(phi)], axis=-1)


def grid() -> tuple[pbr.Surface, FloatArray, FloatArray]:
    """Every (roughness, metallic, n.v, normal) as one fragment: its Surface, n, v."""
    rows, normals, views = [], [], []
    for n in fibonacci(NORMALS):
        t, _ = tangent_frames(n[None, :])
        for n_dot_v in VIEWS:
            v = n * n_dot_v + t[0] * math.sqrt(1.0 - n_dot_v * n_dot_v)
            for roughness in ROUGHNESS:
                for metallic in METALLIC:
                    rows.append((roughness, metallic))
                    normals.append(n)
                    views.append(v)
    return surfaces(rows), np.array(normals), np.array(views)


def surfaces(rows: list[tuple[float, float]]) -> pbr.Surface:
    count = len(rows)

    def col(values: list[float] | float) -> FloatArray:
        return np.broadcast_to(
            np.asarray(values, dtype=np.float64).reshape(-1, 1), (count, 1)
        ).copy()

    return pbr.Surface(
        np.tile(np.asarray(BASE), (count, 1)),
        col([m for _, m in rows]),
        col([r for r, _ in rows]),
        col(1.0),
        col(1.5),
        col(1.0),
        np.zeros((count, 3)),
    )


def encoded(rgb: FloatArray) -> FloatArray:
    result: FloatArray = output_stage(rgb, "aces", "srgb") * 255.0
    return result


def steps(a: FloatArray, b: FloatArray) -> FloatArray:
    """|a - b| per fragment (its worst channel) in 8-bit steps after the stage."""
    result: FloatArray = np.abs(encoded(a) - encoded(b)).max(axis=-1)
    return result


def monte_carlo(
    surface: pbr.Surface, n: FloatArray, v: FloatArray, samples: int, seed: int
) -> FloatArray:
    studio = sources.studio_source().radiance
    chunk = 16  # fragments at a time: bounds the memory at 2^15 samples
    parts = [
        ibl.monte_carlo(
            _slice(surface, i, i + chunk), n[i : i + chunk], v[i : i + chunk], studio, samples, seed
        )
        for i in range(0, n.shape[0], chunk)
    ]
    return np.concatenate(parts)


def _slice(surface: pbr.Surface, start: int, end: int) -> pbr.Surface:
    fields = [getattr(surface, name)[start:end] for name in pbr.Surface.__dataclass_fields__]
    return pbr.Surface(*fields)


def _where(surface: pbr.Surface, n: FloatArray, v: FloatArray, error: FloatArray) -> str:
    worst = int(np.argmax(error))
    at = (surface.roughness[worst, 0], surface.metallic[worst, 0], np.sum(n[worst] * v[worst]))
    return str(tuple(round(float(x), 2) for x in at))


def by_view(error: FloatArray, n: FloatArray, v: FloatArray) -> None:
    n_dot_v = np.round(np.sum(n * v, axis=-1), 2)
    cells = ", ".join(
        f"{x:g}: {error[n_dot_v == x].mean():.1f}/{error[n_dot_v == x].max():.1f}" for x in VIEWS
    )
    print(f"      (the defaults' mean/max by n.v: {cells})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--quick", action="store_true", help="sizes 32, 64; samples up to 256")
    args = parser.parse_args()
    sizes = SIZES[:2] if args.quick else SIZES
    counts = SAMPLES[:3] if args.quick else SAMPLES
    reference_samples = REFERENCE_SAMPLES >> 2 if args.quick else REFERENCE_SAMPLES
    surface, n, v = grid()
    print(
        f"the studio; {n.shape[0]} fragments: roughness {ROUGHNESS} x metallic {METALLIC}"
        f" x n.v {VIEWS} x {NORMALS} normals, base {BASE}; output ACES + sRGB"
    )
    started = time.perf_counter()
    truth = monte_carlo(surface, n, v, reference_samples, seed=1)
    print(
        f"Monte Carlo reference: {reference_samples} samples per lobe,"
        f" {time.perf_counter() - started:.1f} s"
    )
    print("split sum against it, in 8-bit steps: the lookup along R, and along the dominant")
    print("direction normalize(mix(R, n, alpha)) (ibl.dominant_direction: the shaders')")
    print(
        f"{'face':>5} {'samples':>8} {'prefilter s':>12} {'R mean':>7} {'R max':>7}"
        f" {'dom mean':>8} {'dom max':>8}  worst (R) at (roughness, metallic, n.v)"
    )
    summary = ""
    source = sources.studio_source()
    for size in sizes:
        for count in counts:
            started = time.perf_counter()
            data = run(source, size, count)
            seconds = time.perf_counter() - started
            error = steps(ibl.split_sum(surface, n, v, data, dominant=False), truth)
            dominant = steps(ibl.split_sum(surface, n, v, data), truth)
            print(
                f"{size:5d} {count:8d} {seconds:12.2f} {error.mean():7.2f} {error.max():7.2f}"
                f" {dominant.mean():8.2f} {dominant.max():8.2f}  {_where(surface, n, v, error)}"
            )
            if (size, count) == (environment.DEFAULT_SIZE, environment.DEFAULT_SAMPLES):
                summary = (
                    f"split-sum error mean {dominant.mean():.2f}, max {dominant.max():.2f} 8-bit"
                    f" steps at face {size}, {count} samples (prefilter {seconds:.2f} s)"
                )
                by_view(dominant, n, v)
    print(f"Monte Carlo convergence against {reference_samples} samples of another seed:")
    print(f"{'samples':>8} {'seconds':>8} {'mean':>7} {'max':>7}")
    last = 0.0
    for count in CONVERGENCE:
        started = time.perf_counter()
        estimate = monte_carlo(surface, n, v, count, seed=2)
        error = steps(estimate, truth)
        last = float(error.max())
        seconds = time.perf_counter() - started
        print(f"{count:8d} {seconds:8.2f} {error.mean():7.3f} {error.max():7.3f}")
    # the white furnace through the IBL path (uniform white, base 1)
    white = sources.constant_source((1.0, 1.0, 1.0))
    furnace_error = 0.0
    white_data = run(white, 8, 8)
    for roughness in ROUGHNESS:
        for metallic in METALLIC:
            s = furnace.surface(metallic=metallic, roughness=roughness)
            for n_dot_v in VIEWS:
                nn = np.array([[0.0, 0.0, 1.0]])
                vv = np.array([[math.sqrt(1 - n_dot_v**2), 0.0, n_dot_v]])
                furnace_error = max(
                    furnace_error, float(np.abs(ibl.split_sum(s, nn, vv, white_data) - 1).max())
                )
    print(
        f"ibl: {summary}; Monte Carlo {last:.3f} steps at {CONVERGENCE[-1]} samples;"
        f" IBL furnace error {furnace_error:.4f}"
    )


if __name__ == "__main__":
    main()
