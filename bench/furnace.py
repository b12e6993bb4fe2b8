"""The white furnace of `shading pbr`: what a white surface reflects of a
uniform white environment, which is 1 where the BRDF loses no energy.

For roughness x metallic, at several view angles, three numbers:
- "single": the Monte Carlo integral of the BRDF without the multiple-scattering
  compensation (matc.reference.furnace, float64, no split sum): the energy
  the single-scattering GGX lobe loses;
- "MC": the same integral with the compensation, the model as specified;
- "shader": what the shaders compute for the ambient (the split sum with the
  DFG table matc bakes into them: matc.reference.pbr.ambient_albedo);
- "IBL": the image-based path under a uniform white environment (a scene's
  `environment:`): the split sum from its prefiltered cube map and SH
  (matc.reference.ibl.split_sum), which should equal "shader".
Each row shows the worst view angle's value (the one farthest from 1). The
last line is the largest |MC - 1|, |shader - 1| and |IBL - 1| over the table:

    furnace: max energy error X

    PYTHONPATH=compiler .venv/bin/python bench/furnace.py [--samples N]
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from matc.environment import Prefiltered, sources
from matc.environment.prefilter import run
from matc.reference import furnace, ibl, pbr

ROUGHNESS = (0.0, 0.1, 0.25, 0.4, 0.5, 0.6, 0.75, 0.9, 1.0)
METALLIC = (0.0, 1.0)
# n.v of the views: head-on to 84 degrees; the DFG table's bilinear error grows
# below n.v = 0.05 (to 5% at n.v = 0.002 on a smooth surface), not shown here.
VIEWS = (1.0, 0.75, 0.5, 0.3, 0.2, 0.1)


def worst(values: list[float]) -> float:
    return max(values, key=lambda v: abs(v - 1.0))


def row(
    roughness: float, metallic: float, samples: int, white: Prefiltered
) -> tuple[float, float, float, float]:
    surface = furnace.surface(metallic=metallic, roughness=roughness)
    single, mc, shader, image = [], [], [], []
    for n_dot_v in VIEWS:
        single.append(float(furnace.directional_albedo(surface, n_dot_v, samples, False)[0]))
        mc.append(float(furnace.directional_albedo(surface, n_dot_v, samples)[0]))
        shader.append(float(pbr.ambient_albedo(surface, np.array([[n_dot_v]]))[0, 0]))
        n = np.array([[0.0, 0.0, 1.0]])
        v = np.array([[math.sqrt(1.0 - n_dot_v * n_dot_v), 0.0, n_dot_v]])
        image.append(float(ibl.split_sum(surface, n, v, white)[0, 0]))
    return worst(single), worst(mc), worst(shader), worst(image)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--samples", type=int, default=1 << 17, help="per estimator")
    args = parser.parse_args()
    print(f"white furnace, base colour 1, n.v in {VIEWS} (worst shown), {args.samples} samples")
    print(f"{'roughness':>9} {'metallic':>8} {'single':>8} {'MC':>8} {'shader':>8} {'IBL':>8}")
    error = 0.0
    white = run(sources.constant_source((1.0, 1.0, 1.0)), 8, 8)  # tiny: it is uniform
    for metallic in METALLIC:
        for roughness in ROUGHNESS:
            single, mc, shader, image = row(roughness, metallic, args.samples, white)
            error = max(error, abs(mc - 1.0), abs(shader - 1.0), abs(image - 1.0))
            print(
                f"{roughness:9.2f} {metallic:8.0f} {single:8.4f} {mc:8.4f} {shader:8.4f}"
                f" {image:8.4f}"
            )
    print(f"furnace: max energy error {error:.4f}")


if __name__ == "__main__":
    main()
