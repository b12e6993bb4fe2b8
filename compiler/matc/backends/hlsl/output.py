"""What `matc build --target hlsl` writes per material: NAME.hlsl and its manifest."""

from __future__ import annotations

import json
import os

from matc import ir
from matc.backends.hlsl.manifest import hlsl_manifest_data
from matc.backends.hlsl.writer import HlslOptions, generate
from matc.backends.manifest import Manifest
from matc.syntax.source import Source, SourceMap


def material_files(
    material: ir.TypedMaterial,
    manifest: Manifest,
    source: Source | SourceMap,
    folder: str,
    version: str,
) -> dict[str, str]:
    shader = generate(material, source, version, HlslOptions(scene=manifest.interface.scene))
    name = material.ir.name
    data = hlsl_manifest_data(manifest, shader, folder)
    return {
        os.path.join(folder, f"{name}.hlsl"): shader.text,
        os.path.join(folder, f"{name}.json"): json.dumps(data, indent=2) + "\n",
    }
