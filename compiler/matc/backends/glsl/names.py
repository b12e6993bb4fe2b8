"""GLSL's reserved words: what a generated name must not be (the keywords, the
built-in functions and opaque types of GLSL 4.x and GLSL ES 3.00, and the names
the generated shaders declare themselves), given to the shared Namer as
`Namer(reserved=GLSL_RESERVED, reserved_prefixes=GLSL_PREFIXES)`."""

from __future__ import annotations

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

GLSL_RESERVED = GLSL_KEYWORDS | GLSL_BUILTINS | INTERFACE_NAMES | OPAQUE_TYPES
# gl_ is GLSL's; matc_ names the helpers this backend writes.
GLSL_PREFIXES = ("gl_", "matc_")
