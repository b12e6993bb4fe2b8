"""MaterialX's image inputs and the texture node's options, both ways (T).

    <image> uaddressmode, vaddressmode  <->  wrap:     periodic repeat, clamp clamp, mirror mirror
            filtertype                  <->  filter:   closest nearest, linear trilinear
            default                     <->  default:  the node's type padded to RGBA (alpha 1)
            file's colorspace           <->  space:    srgb_texture srgb, lin_rec709 linear

What has no counterpart is a problem the importer reports (E044) and leaves
out: the constant address mode (a border colour), u and v set apart (`wrap`
is both axes), the cubic filter, another colour space. `.mat`'s `lod` and
`bias` have no MaterialX input (export's E040), and its "linear" filter (no
mip chain) is written as MaterialX's linear.
"""

from __future__ import annotations

from collections.abc import Mapping

from matc.interop.materialx_import_text import value_text
from matc.ir.texture import TextureOptions

ADDRESS_MODES = {"periodic": "repeat", "clamp": "clamp", "mirror": "mirror"}
FILTER_TYPES = {"closest": "nearest", "linear": "trilinear"}
COLOUR_SPACES = {"srgb_texture": "srgb", "lin_rec709": "linear"}
# What a MaterialX value of each type pads to as the option's RGBA.
_PADDING = {"float": (), "vector2": ("0", "1"), "vector3": ("1",), "color3": ("1",)}


def import_options(
    raw: Mapping[str, str], type_: str, colour_space: str
) -> tuple[list[str], list[tuple[str, str]]]:
    """The `.mat` option arguments for an image of type `type_` whose option
    inputs in `raw` (by MaterialX name) are set to other than their defaults,
    and whose file is in `colour_space` ("" for none written); and the inputs
    left out, each with why."""
    options: list[str] = []
    problems: list[tuple[str, str]] = []
    wrap = _wrap(raw, problems)
    if wrap is not None:
        options.append(f'wrap: "{wrap}"')
    filter_ = raw.get("filtertype")
    if filter_ is not None and FILTER_TYPES.get(filter_) == "nearest":
        options.append('filter: "nearest"')
    elif filter_ is not None and filter_ not in FILTER_TYPES:
        problems.append(("filtertype", f"'{filter_}': .mat filters nearest or (tri)linear"))
    if "default" in raw:
        default = _default(raw["default"], type_)
        if default is None:
            problems.append(("default", f"'{raw['default']}' is not a {type_} .mat can write"))
        else:
            options.append(f"default: {default}")
    if colour_space in COLOUR_SPACES:
        options.append(f'space: "{COLOUR_SPACES[colour_space]}"')
    elif colour_space:
        known = ", ".join(COLOUR_SPACES)
        problems.append(("file", f"colour space '{colour_space}': .mat reads {known}"))
    return options, problems


def _wrap(raw: Mapping[str, str], problems: list[tuple[str, str]]) -> str | None:
    u, v = raw.get("uaddressmode", "periodic"), raw.get("vaddressmode", "periodic")
    if u != v:
        problems.append(("uaddressmode", f"'{u}' and vaddressmode '{v}': .mat wraps both alike"))
        return None
    if u not in ADDRESS_MODES:
        problems.append(("uaddressmode", f"'{u}': .mat has no border colour"))
        return None
    wrap = ADDRESS_MODES[u]
    return None if wrap == TextureOptions().wrap else wrap


def _default(value: str, type_: str) -> str | None:
    padding = _PADDING.get(type_, ())
    if type_ not in _PADDING and type_ not in ("vector4", "color4"):
        return None
    if type_ == "float":
        return value_text("float", value)
    return value_text("vector4", ", ".join([value, *padding]))


def export_inputs(options: TextureOptions, node_type: str) -> list[tuple[str, str, str]]:
    """The image's option inputs (name, type, value) for a texture's options
    (only those other than MaterialX's defaults)."""
    out: list[tuple[str, str, str]] = []
    wrap = {v: k for k, v in ADDRESS_MODES.items()}[options.wrap]
    if wrap != "periodic":
        out += [("uaddressmode", "string", wrap), ("vaddressmode", "string", wrap)]
    if options.filter == "nearest":
        out.append(("filtertype", "string", "closest"))
    if options.default is not None:
        text = ", ".join(f"{c:g}" for c in options.default)
        out.append(("default", node_type, text))
    return out


def export_colour_space(space: str | None) -> str:
    """The file input's colorspace attribute for a written space ("" for none:
    glTF's rule has no MaterialX counterpart, so nothing is written)."""
    if space is None:
        return ""
    return {v: k for k, v in COLOUR_SPACES.items()}[space]
