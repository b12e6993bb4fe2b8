"""What `matc build --target wgsl` writes per material: NAME.wgsl and its manifest."""

from __future__ import annotations

import json
import os

from matc import ir
from matc.backends.manifest import Manifest
from matc.backends.wgsl.manifest import wgsl_manifest_data
from matc.backends.wgsl.writer import WgslOptions, generate
from matc.syntax.source import Source, SourceMap


def material_files(
    material: ir.TypedMaterial,
    manifest: Manifest,
    source: Source | SourceMap,
    folder: str,
    version: str,
) -> dict[str, str]:
    module = generate(material, source, version, WgslOptions(scene=manifest.interface.scene))
    name = material.ir.name
    data = wgsl_manifest_data(manifest, module, folder)
    return {
        os.path.join(folder, f"{name}.wgsl"): module.text,
        os.path.join(folder, f"{name}.json"): json.dumps(data, indent=2) + "\n",
    }
