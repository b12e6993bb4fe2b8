"""`matc preview`: render a material on a mesh to PNG, or to an animated GIF.

The renderer (moderngl) and Pillow are imported only when the command runs."""

from __future__ import annotations

import argparse
import io
import math
import sys
from dataclasses import replace
from typing import TYPE_CHECKING, Any

from matc.cli.common import (
    Report,
    compile_all,
    failed,
    include_flag,
    missing_material,
    nothing_to_build,
    print_reports,
    reports_of,
    unwritable,
)
from matc.cli.outputs import write_all
from matc.diagnostics import Diagnostic
from matc.driver import Compilation, CompileOptions
from matc.scene import PREVIEW, Camera
from matc.syntax.source import Source, Span

if TYPE_CHECKING:  # (cold start: a build or check never loads it)
    from matc.ir.scene import Mesh

# A material's errors against the mesh it is drawn on: uvs (E065), normals (E066).
MESH_CODES = frozenset({"E065", "E066"})


def add_parser(commands: Any) -> None:
    """`matc preview`: render the material on a mesh."""
    preview = commands.add_parser("preview", help="render the material on a mesh to PNG or GIF")
    preview.add_argument(
        "file",
        metavar="FILE.mat|NAME.json",
        help="a .mat file, or a manifest that matc build wrote",
    )
    preview.add_argument("--material", metavar="NAME", help="which material (default: first)")
    include_flag(preview)
    preview.add_argument("-o", "--output", required=True, metavar="OUT.png|OUT.gif")
    preview.add_argument(
        "--mesh",
        type=_mesh_name,
        metavar="NAME|FILE",
        help="sphere, cube, cylinder, teapot, plane, or a mesh file: .obj, .glb, .gltf, .ply"
        ' (default: the --scene\'s mesh file where it writes mesh = "FILE", else sphere)',
    )
    preview.add_argument("--size", type=_positive, default=512, help="pixels per side (512)")
    preview.add_argument("--samples", type=_square, default=1, help="per pixel: 1, 4, 16, 64...")
    _add_scene_options(preview)
    preview.add_argument(
        "--sheet", action="store_true", help="sphere, cube, cylinder and teapot side by side"
    )
    preview.add_argument(
        "--turntable",
        type=int,
        default=0,
        metavar="N",
        help="N frames about the Y axis, as an animated GIF",
    )
    preview.set_defaults(run=cmd_preview)


def _add_scene_options(preview: Any) -> None:
    """The written scene, or the camera, the light and the background; their
    defaults are matc.scene's."""
    preview.add_argument(
        "--scene",
        type=_scene_name,
        metavar="NAME",
        help="draw in this written scene (one the file defines or imports, or a standard one"
        " such as Default): its lights, ambient, camera and output; --light-* and"
        " --*-intensity are then unused",
    )
    camera, light = PREVIEW.camera, PREVIEW.light
    preview.add_argument("--yaw", type=float, default=camera.yaw, metavar="DEG")
    preview.add_argument("--pitch", type=float, default=camera.pitch, metavar="DEG")
    preview.add_argument("--distance", type=float, default=camera.distance, metavar="D")
    preview.add_argument("--fov", type=float, default=camera.fov, metavar="DEG")
    preview.add_argument(
        "--light-dir",
        type=_triple,
        default=light.direction,
        metavar="X,Y,Z",
        help="towards the light, in eye space",
    )
    preview.add_argument("--light-color", type=_triple, default=light.color, metavar="R,G,B")
    preview.add_argument("--diffuse-intensity", type=float, default=light.diffuse, metavar="F")
    preview.add_argument(
        "--ambient-intensity", type=float, default=PREVIEW.ambient.intensity, metavar="F"
    )
    preview.add_argument("--background", type=_triple, default=PREVIEW.background, metavar="R,G,B")
    _add_environment_options(preview)


def _add_environment_options(preview: Any) -> None:
    """A scene's environment and exposure: the values a host sets at run time."""
    preview.add_argument(
        "--exposure",
        type=float,
        metavar="EV",
        help="the scene's exposure in stops, where the scene makes it dynamic"
        " (exposure = dynamic(...)); default: the value written",
    )
    preview.add_argument(
        "--environment-rotation",
        type=float,
        metavar="DEG",
        help="turn the scene's environment about +Y (EnvironmentMatrix, set by the host);"
        " default: the scene's rotation",
    )
    preview.add_argument(
        "--no-environment-background",
        dest="environment_background",
        action="store_false",
        help="draw --background behind the mesh, not the scene's environment",
    )


def _triple(text: str) -> tuple[float, float, float]:
    try:
        x, y, z = (float(part) for part in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected three numbers like 1,0.5,0: {text!r}") from None
    return x, y, z


def _scene_name(text: str) -> str:
    """One scene: a preview draws one (build's `--scene all` makes several)."""
    if text == "all":
        raise argparse.ArgumentTypeError("a preview draws one scene: name it")
    return text


def _square(text: str) -> int:
    value = int(text) if text.isdigit() else -1
    if value < 1 or math.isqrt(value) ** 2 != value:
        raise argparse.ArgumentTypeError(f"a square number of samples (1, 4, 16, 64...): {text!r}")
    return value


def _mesh_name(text: str) -> str:
    """A built-in mesh, or a name that reads as a mesh file (a suffix or a folder)."""
    from matc.preview.mesh_files import is_mesh_file
    from matc.preview.meshes import MESHES

    if text in MESHES or is_mesh_file(text):
        return text
    known = ", ".join(MESHES)
    raise argparse.ArgumentTypeError(f"a mesh ({known}) or a mesh file, not {text!r}")


def scene_mesh_file(compilation: Compilation) -> str | None:
    """The mesh file the compiled scene writes (`mesh = "model.glb"`), as a
    path to read (relative to the scene's own folder), or None: a built-in
    mesh. The compile already read it (matc.variants.with_mesh_files: E060-E064
    stop it before here), and the first build is the one drawn."""
    import os

    plan = compilation.builds[0].manifest.interface.scene if compilation.builds else None
    if plan is None or plan.scene.mesh.path is None:
        return None
    return os.path.join(plan.scene.source_dir or "", plan.scene.mesh.path)


def _mesh_file(name: str | None) -> tuple[Mesh | None, list[Report]]:
    """A mesh file's attributes as a scene's mesh (None for a built-in mesh),
    or its own problem (E060-E064, at 1:1 of the file)."""
    from matc.ir.scene import Mesh  # (cold start)
    from matc.preview.mesh_files import MeshProblem, read_mesh
    from matc.preview.meshes import MESHES

    if name is None or name in MESHES:
        return None, []
    mesh = read_mesh(name)
    if isinstance(mesh, MeshProblem):
        return None, [Report(Source(name, ""), (mesh.diagnostic(),))]
    return Mesh(mesh.attributes, name), []


def _on_file(report: Report, name: str) -> Report:
    """The compilation's report, its mesh errors (E065, E066: the scene was
    specialised to the file's attributes) noting that the file is the mesh."""
    note = f"drawn with --mesh {name}: the file's attributes replace the scene's mesh"
    return replace(
        report,
        diagnostics=tuple(
            replace(d, notes=(*d.notes, note)) if d.code in MESH_CODES else d
            for d in report.diagnostics
        ),
    )


def _mesh_reports(
    name: str | None, on_file: Mesh | None, compilation: Compilation | None, built: Any, path: str
) -> list[Report]:
    """What the material reads that a mesh file lacks, where no scene was
    specialised to it (preview.mesh_files.seed_mesh_diagnostics); from a
    manifest, E065 for the uvs its shaders read. (With --scene the
    compilation itself was specialised to the file's attributes:
    CompileOptions.mesh.)"""
    from matc.preview.mesh_files import seed_mesh_diagnostics

    if on_file is None or name is None:
        return []
    if compilation is None:
        return _manifest_reports(name, on_file.attributes, built, path)
    analysis = compilation.analysis
    if analysis.variants:
        return []
    found = seed_mesh_diagnostics(analysis.typed, on_file)
    return [Report(analysis.sources, tuple(found))] if found else []


def _manifest_reports(name: str, attributes: frozenset[str], built: Any, path: str) -> list[Report]:
    """E065 at 1:1 of a manifest whose shaders read the uvs a mesh file lacks."""
    reads = {a["name"] for a in built.manifest.get("attributes", ())}
    if "VertexTexCoord" not in reads or "texcoord" in attributes:
        return []
    message = f"the shaders read VertexTexCoord, and the mesh {name} has no texture coordinates"
    return [Report(Source(path, ""), (Diagnostic("E065", Span(0, 0), message),))]


def _dynamic_values(material: Any, args: argparse.Namespace) -> tuple[Any, str | None]:
    """The material with --exposure and --environment-rotation applied (the
    exposure's uniform, the environment's rotation in EnvironmentMatrix), or
    why they cannot be: the built shaders have no such value."""
    from matc.preview.session import with_environment_rotation, with_exposure

    if args.exposure is not None:
        exposed = with_exposure(material, args.exposure)
        if exposed is None:
            return material, (
                "--exposure sets a dynamic exposure, and the shaders have none:"
                " draw with --scene S where S writes exposure = dynamic(...)"
            )
        material = exposed
    if args.environment_rotation is not None:
        turned = with_environment_rotation(material, args.environment_rotation)
        if turned is None:
            return material, (
                "--environment-rotation turns a scene's environment, and the shaders have none:"
                " draw a pbr material with --scene S where S has an environment"
            )
        material = turned
    return material, None


def _positive(text: str) -> int:
    value = int(text) if text.isdigit() else 0
    if not 1 <= value <= 8192:
        raise argparse.ArgumentTypeError(f"a whole number from 1 to 8192: {text!r}")
    return value


def _image_bytes(path: str, frames: list[Any]) -> bytes:
    """PNG for one frame, an animated GIF for several (or for a .gif name)."""
    from PIL import Image

    from matc.preview.render import to_8bit

    images = [Image.fromarray(to_8bit(frame)[..., :3], "RGB") for frame in frames]
    data = io.BytesIO()
    if len(images) > 1 or path.lower().endswith(".gif"):
        images[0].save(
            data,
            format="GIF",
            save_all=True,
            append_images=images[1:],
            duration=40,
            loop=0,
            optimize=False,
        )
    else:
        images[0].save(data, format="PNG")
    return data.getvalue()


def cmd_preview(args: argparse.Namespace) -> int:
    from matc.preview.render import Light, Renderer, View
    from matc.preview.session import (
        built_from_manifest,
        built_materials,
        explain_driver_log,
        render_views,
    )
    from matc.preview.textures import TextureError

    if args.turntable and not args.output.lower().endswith(".gif"):
        print(
            "matc preview: --turntable writes an animated GIF: name the output *.gif",
            file=sys.stderr,
        )
        return 2
    on_file, mesh_reports = _mesh_file(args.mesh)
    print_reports(mesh_reports, "text")
    if failed(mesh_reports):
        return 1
    compilation: Compilation | None = None  # None: a built manifest, no compiler run
    if args.file.endswith(".json"):
        if args.scene is not None:  # its scene, if any, was chosen when it was built
            print("matc preview: --scene applies to a .mat file, not a manifest", file=sys.stderr)
            return 2
        material = built_from_manifest(args.file)
    else:
        scenes = () if args.scene is None else (args.scene,)
        options = CompileOptions(
            material=args.material, include=tuple(args.include), scenes=scenes, mesh=on_file
        )
        results = compile_all([args.file], options)
        reports = reports_of(results)
        if on_file is not None and args.mesh is not None:
            reports = [_on_file(report, args.mesh) for report in reports]
        reports += missing_material(results, args.material)
        reports += nothing_to_build(results)
        print_reports(reports, "text")
        if failed(reports):
            return 1
        compiled = results[0]
        assert isinstance(compiled, Compilation)
        material, compilation = built_materials(compiled)[0], compiled
    mesh_reports = _mesh_reports(args.mesh, on_file, compilation, material, args.file)
    print_reports(mesh_reports, "text")
    if failed(mesh_reports):
        return 1
    material, problem = _dynamic_values(material, args)
    if problem is not None:
        print(f"matc preview: {problem}", file=sys.stderr)
        return 2
    # --mesh wins; else the scene's own file (`mesh = "FILE"`); else the sphere.
    on_scene = scene_mesh_file(compilation) if compilation is not None else None
    drawn = args.mesh or on_scene or "sphere"
    view = View(
        mesh=drawn,
        size=args.size,
        samples=args.samples,
        background=args.background,
        camera=Camera(args.yaw, args.pitch, args.distance, args.fov),
        light=Light(
            args.light_dir, args.light_color, args.diffuse_intensity, args.ambient_intensity
        ),
        environment_background=args.environment_background,
    )
    try:
        frames, log = render_views(
            Renderer(), material, view, sheet=args.sheet, turntable=args.turntable
        )
    except TextureError as error:
        print(f"{args.file}: error[E030]: {error}", file=sys.stderr)
        return 1
    unwritten = write_all({args.output: _image_bytes(args.output, frames)})
    if unwritten is not None:  # written as build writes: 0666 less the umask, atomically
        print_reports([unwritable(unwritten)], "text")
        return 1
    if log is not None:
        print(
            f"{args.file}: error: the driver rejected the shader; drew the fallback material",
            file=sys.stderr,
        )
        for line in explain_driver_log(log, material.fragment, material.vertex):
            print(f"  {line}", file=sys.stderr)
        return 1
    return 0
