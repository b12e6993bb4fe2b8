"""WGSL's reserved words: what a generated name must not be (WGSL's keywords
and reserved words, its predeclared types and built-in functions, which a
local of the same name would shadow, and the names the generated module
declares itself), given to the shared Namer as
`Namer(reserved=WGSL_RESERVED, reserved_prefixes=WGSL_PREFIXES)`."""

from __future__ import annotations

WGSL_KEYWORDS = frozenset(
    """
alias break case const const_assert continue continuing default diagnostic discard else
enable false fn for if let loop override requires return struct switch true var while
""".split()
)

# WGSL's reserved words (the W3C WGSL spec, "Reserved Words").
WGSL_RESERVED_WORDS = frozenset(
    """
NULL Self abstract active alignas alignof as asm asm_fragment async attribute auto await
become binding_array cast catch class co_await co_return co_yield coherent column_major
common compile compile_fragment concept const_cast consteval constexpr constinit crate
debugger decltype delete demote demote_to_helper do dynamic_cast enum explicit export
extends extern external fallthrough filter final finally friend from fxgroup get goto
groupshared highp impl implements import inline instanceof interface layout lowp macro
macro_rules match mediump meta mod module move mut mutable namespace new nil noexcept
noinline nointerpolation noperspective null nullptr of operator package packoffset
partition pass patch pixelfragment precise precision premerge priv protected pub public
readonly ref regardless register reinterpret_cast require resource restrict self set
shared sizeof smooth snorm static static_assert static_cast std subroutine super target
template this thread_local throw trait try type typedef typeid typename typeof union
unless unorm unsafe unsized use using varying virtual volatile wgsl where with writeonly
yield
""".split()
)

# Predeclared types and enumerants: a local of such a name would shadow them.
WGSL_TYPES = frozenset(
    """
bool f16 f32 i32 u32 vec2 vec3 vec4 vec2f vec3f vec4f vec2h vec3h vec4h vec2i vec3i vec4i
vec2u vec3u vec4u mat2x2 mat2x3 mat2x4 mat3x2 mat3x3 mat3x4 mat4x2 mat4x3 mat4x4 mat2x2f
mat2x3f mat2x4f mat3x2f mat3x3f mat3x4f mat4x2f mat4x3f mat4x4f mat2x2h mat2x3h mat2x4h
mat3x2h mat3x3h mat3x4h mat4x2h mat4x3h mat4x4h array atomic ptr sampler
sampler_comparison texture_1d texture_2d texture_2d_array texture_3d texture_cube
texture_cube_array texture_multisampled_2d texture_depth_multisampled_2d texture_external
texture_storage_1d texture_storage_2d texture_storage_2d_array texture_storage_3d
texture_depth_2d texture_depth_2d_array texture_depth_cube texture_depth_cube_array
function private workgroup uniform storage read write read_write
""".split()
)

WGSL_BUILTINS = frozenset(
    """
all any select arrayLength abs acos acosh asin asinh atan atanh atan2 ceil clamp cos cosh
countLeadingZeros countOneBits countTrailingZeros cross degrees determinant distance dot
dot4U8Packed dot4I8Packed exp exp2 extractBits faceForward firstLeadingBit
firstTrailingBit floor fma fract frexp insertBits inverseSqrt ldexp length log log2 max
min mix modf normalize pow quantizeToF16 radians reflect refract reverseBits round
saturate sign sin sinh smoothstep sqrt step tan tanh transpose trunc dpdx dpdxCoarse
dpdxFine dpdy dpdyCoarse dpdyFine fwidth fwidthCoarse fwidthFine textureDimensions
textureGather textureGatherCompare textureLoad textureNumLayers textureNumLevels
textureNumSamples textureSample textureSampleBias textureSampleCompare
textureSampleCompareLevel textureSampleGrad textureSampleLevel textureSampleBaseClampToEdge
textureStore atomicLoad atomicStore atomicAdd atomicSub atomicMax atomicMin atomicAnd
atomicOr atomicXor atomicExchange atomicCompareExchangeWeak pack4x8snorm pack4x8unorm
pack4xI8 pack4xU8 pack4xI8Clamp pack4xU8Clamp pack2x16snorm pack2x16unorm pack2x16float
unpack4x8snorm unpack4x8unorm unpack4xI8 unpack4xU8 unpack2x16snorm unpack2x16unorm
unpack2x16float storageBarrier textureBarrier workgroupBarrier workgroupUniformLoad
subgroupBarrier bitcast
""".split()
)

# Names the generated module declares itself (module scope and the entry points' locals).
INTERFACE_NAMES = frozenset(
    """
Uniforms uniforms VertexInput Varyings attributes varyings vs_main fs_main position
TexCoord Normal ViewDir ViewDirTan LightDirStatic LightDirStaticTan LightColor
LightDiffuseIntensity LightAmbientIntensity ModelViewMatrix NormalMatrix MVP
VertexPosition VertexTexCoord VertexNormal VertexTangent blinn_phong surface_normal
surface_alpha light_dir view_dir lit normal to_eye tangent bitangent to_tangent
""".split()
)

WGSL_RESERVED = WGSL_KEYWORDS | WGSL_RESERVED_WORDS | WGSL_TYPES | WGSL_BUILTINS | INTERFACE_NAMES
# matc_ names the helpers this backend writes; `_` alone is not a WGSL identifier and
# `__` may not start one, so a name starting with `_` gets the `m_` in front.
WGSL_PREFIXES = ("matc_", "_")
