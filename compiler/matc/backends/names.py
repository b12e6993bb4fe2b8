"""GLSL names from the user's names: safe against reserved words and collisions.

A name keeps its spelling when it can. A GLSL keyword, a built-in function or
type, a name the shader interface uses (TexCoord, LightColor, ...), one starting
with `gl_` or `matc_` gets an `m_` in front, `__` (reserved by GLSL) becomes
`_`, and a reserved word gets a trailing `_`; a name longer than
MAX_NAME_LENGTH keeps its beginning and ends with a hash of the whole name
(glslang rejects names past 1,024 characters, WebGL 1 past 256); a name taken
already gets `_2`, `_3`, ... Allocation order is the source order, so output is
stable under edits elsewhere in the file.
"""

from __future__ import annotations

import hashlib
import re

GLSL_KEYWORDS = frozenset(
    """
attribute const uniform varying buffer shared coherent volatile restrict readonly
writeonly atomic_uint layout centroid flat smooth noperspective patch sample break
continue do for while switch case default if else subroutine in out inout float double int
void bool true false invariant precise discard return mat2 mat3 mat4 dmat2 dmat3 dmat4
mat2x2 mat2x3 mat2x4 dmat2x2 dmat2x3 dmat2x4 mat3x2 mat3x3 mat3x4 dmat3x2 dmat3x3 dmat3x4
mat4x2 mat4x3 mat4x4 dmat4x2 dmat4x3 dmat4x4 vec2 vec3 vec4 ivec2 ivec3 ivec4 bvec2 bvec3
bvec4 dvec2 dvec3 dvec4 uint uvec2 uvec3 uvec4 lowp mediump highp precision sampler1D
sampler2D sampler3D samplerCube sampler1DShadow sampler2DShadow samplerCubeShadow
sampler1DArray sampler2DArray sampler1DArrayShadow sampler2DArrayShadow isampler1D
isampler2D isampler3D isamplerCube usampler1D usampler2D usampler3D usamplerCube
sampler2DRect struct common partition active asm class union enum typedef template this
resource goto inline noinline public static extern external interface long short half
fixed unsigned superp input output hvec2 hvec3 hvec4 fvec2 fvec3 fvec4 sampler3DRect
filter image1D image2D image3D imageCube sizeof cast namespace using main
""".split()
)

GLSL_BUILTINS = frozenset(
    """
radians degrees sin cos tan asin acos atan sinh cosh tanh asinh acosh atanh pow exp log
exp2 log2 sqrt inversesqrt abs sign floor trunc round roundEven ceil fract mod modf min
max clamp mix step smoothstep isnan isinf floatBitsToInt floatBitsToUint intBitsToFloat
uintBitsToFloat fma frexp ldexp length distance dot cross normalize faceforward reflect
refract matrixCompMult outerProduct transpose determinant inverse lessThan lessThanEqual
greaterThan greaterThanEqual equal notEqual any all not texture textureSize textureLod
textureOffset texelFetch textureProj textureGrad dFdx dFdy fwidth noise1 noise2 noise3
noise4 emit
""".split()
)

# Names the generated shaders declare themselves (globals and main's locals).
INTERFACE_NAMES = frozenset(
    """
TexCoord Normal ViewDir ViewDirTan LightDirStatic LightDirStaticTan LightColor
LightDiffuseIntensity LightAmbientIntensity FragColor ModelViewMatrix NormalMatrix
ProjectionMatrix MVP VertexPosition VertexTexCoord VertexNormal VertexTangent blinn_phong
surface_normal surface_alpha light_dir view_dir lit
""".split()
)

# Every opaque type of GLSL 4.x: sampler and image kinds, float/int/uint.
_KINDS = (
    "1D 2D 3D Cube 2DRect 1DArray 2DArray CubeArray Buffer 2DMS 2DMSArray "
    "1DShadow 2DShadow CubeShadow 2DRectShadow 1DArrayShadow 2DArrayShadow "
    "CubeArrayShadow"
).split()
OPAQUE_TYPES = frozenset(
    f"{prefix}{base}{kind}"
    for prefix in ("", "i", "u")
    for base in ("sampler", "image")
    for kind in _KINDS
)

RESERVED = GLSL_KEYWORDS | GLSL_BUILTINS | INTERFACE_NAMES | OPAQUE_TYPES
MAX_NAME_LENGTH = 128  # a generated name's longest; room left for a `_2` suffix
_HASH_LENGTH = 8


class Namer:
    def __init__(self) -> None:
        self.taken: set[str] = set()

    def allocate(self, wanted: str) -> str:
        base = _safe(wanted)
        name, counter = base, 1
        while name in self.taken:
            counter += 1
            name = f"{base}{counter}" if base.endswith("_") else f"{base}_{counter}"
        self.taken.add(name)
        return name


def _safe(wanted: str) -> str:
    name = re.sub(r"[^A-Za-z0-9_]", "_", wanted) or "value"
    name = re.sub(r"__+", "_", name)
    if name[0].isdigit():
        name = "n" + name
    if name.startswith(("gl_", "matc_")):
        name = "m_" + name
    if name in RESERVED:
        name += "_"
    if len(name) > MAX_NAME_LENGTH:
        # the hash of the user's spelling: names that share a beginning stay apart
        digest = hashlib.sha1(wanted.encode("utf-8")).hexdigest()[:_HASH_LENGTH]
        name = f"{name[: MAX_NAME_LENGTH - _HASH_LENGTH - 1].rstrip('_')}_{digest}"
    return name


def comment_text(text: str) -> str:
    """Text safe inside a GLSL `//` comment: printable ASCII only, and no
    backslash (a trailing one would continue the comment onto the next line)."""
    return "".join(ch if " " <= ch <= "~" and ch != "\\" else "?" for ch in text)
