"""HLSL's reserved words: what a generated name must not be (HLSL's keywords
and reserved words, its types, its intrinsic functions, which a name of the
same spelling would shadow, the semantics' system-value prefix, and the names
the generated shader declares itself), given to the shared Namer as
`Namer(reserved=HLSL_RESERVED, reserved_prefixes=HLSL_PREFIXES)`. A cbuffer's
members are global names in HLSL: the params are allocated first, so no local
takes one."""

from __future__ import annotations

# Keywords and reserved words (the HLSL reference, "Keywords" and "Reserved Words").
HLSL_KEYWORDS = frozenset(
    """
AppendStructuredBuffer asm asm_fragment BlendState bool break Buffer ByteAddressBuffer case
cbuffer centroid class column_major compile compile_fragment CompileShader const continue
ComputeShader ConsumeStructuredBuffer default DepthStencilState DepthStencilView discard do
double DomainShader dword else export extern false float for fxgroup GeometryShader
groupshared half Hullshader HullShader if in inline inout InputPatch int interface line
lineadj linear LineStream matrix min16float min10float min16int min12int min16uint
namespace nointerpolation noperspective NULL out OutputPatch packoffset pass pixelfragment
PixelShader point PointStream precise RasterizerState RenderTargetView return register
row_major RWBuffer RWByteAddressBuffer RWStructuredBuffer RWTexture1D RWTexture1DArray
RWTexture2D RWTexture2DArray RWTexture3D sample sampler SamplerState SamplerComparisonState
shared snorm stateblock stateblock_state static string struct switch StructuredBuffer tbuffer
technique technique10 technique11 texture Texture1D Texture1DArray Texture2D Texture2DArray
Texture2DMS Texture2DMSArray Texture3D TextureCube TextureCubeArray true typedef triangle
triangleadj TriangleStream uint uniform unorm unsigned vector vertexfragment VertexShader
void volatile while auto catch char const_cast delete dynamic_cast enum explicit friend goto
long mutable new operator private protected public reinterpret_cast short signed sizeof
static_cast template this throw try typename union using virtual sampler1D sampler2D
sampler3D samplerCUBE sampler_state Texture
""".split()
)


def _sized(stems: str) -> frozenset[str]:
    out = set()
    for stem in stems.split():
        out.add(stem)
        for n in "1234":
            out.add(f"{stem}{n}")
            out.update(f"{stem}{n}x{m}" for m in "1234")
    return frozenset(out)


HLSL_TYPES = _sized("float half double int uint bool dword min16float min10float min16int min12int")

# Intrinsic functions (the HLSL reference, "Intrinsic Functions", SM5).
HLSL_INTRINSICS = frozenset(
    """
abort abs acos all AllMemoryBarrier AllMemoryBarrierWithGroupSync any asdouble asfloat asin
asint asuint atan atan2 ceil CheckAccessFullyMapped clamp clip cos cosh countbits cross
D3DCOLORtoUBYTE4 ddx ddx_coarse ddx_fine ddy ddy_coarse ddy_fine degrees determinant
DeviceMemoryBarrier DeviceMemoryBarrierWithGroupSync distance dot dst errorf
EvaluateAttributeCentroid EvaluateAttributeAtSample EvaluateAttributeSnapped exp exp2
f16tof32 f32tof16 faceforward firstbithigh firstbitlow floor fma fmod frac frexp fwidth
GetRenderTargetSampleCount GetRenderTargetSamplePosition GroupMemoryBarrier
GroupMemoryBarrierWithGroupSync InterlockedAdd InterlockedAnd InterlockedCompareExchange
InterlockedCompareStore InterlockedExchange InterlockedMax InterlockedMin InterlockedOr
InterlockedXor isfinite isinf isnan ldexp length lerp lit log log10 log2 mad max min modf
msad4 mul noise normalize pow printf Process2DQuadTessFactorsAvg
Process2DQuadTessFactorsMax Process2DQuadTessFactorsMin ProcessIsolineTessFactors
ProcessQuadTessFactorsAvg ProcessQuadTessFactorsMax ProcessQuadTessFactorsMin
ProcessTriTessFactorsAvg ProcessTriTessFactorsMax ProcessTriTessFactorsMin radians rcp
reflect refract reversebits round rsqrt saturate sign sin sincos sinh smoothstep sqrt step
tan tanh tex1D tex1Dbias tex1Dgrad tex1Dlod tex1Dproj tex2D tex2Dbias tex2Dgrad tex2Dlod
tex2Dproj tex3D tex3Dbias tex3Dgrad tex3Dlod tex3Dproj texCUBE texCUBEbias texCUBEgrad
texCUBElod texCUBEproj transpose trunc
""".split()
)

# Names the generated shader declares itself (global scope and the entry points' locals).
INTERFACE_NAMES = frozenset(
    """
Uniforms VertexInput Varyings attributes varyings vs_main fs_main position TexCoord Normal
ViewDir ViewDirTan LightDirStatic LightDirStaticTan LightColor LightDiffuseIntensity
LightAmbientIntensity ModelViewMatrix NormalMatrix MVP VertexPosition VertexTexCoord
VertexNormal VertexTangent blinn_phong surface_normal surface_alpha light_dir view_dir lit
normal to_eye tangent bitangent to_tangent main
""".split()
)

HLSL_RESERVED = HLSL_KEYWORDS | HLSL_TYPES | HLSL_INTRINSICS | INTERFACE_NAMES
# matc_ names the helpers this backend writes; SV_ starts the system-value semantics.
HLSL_PREFIXES = ("matc_", "SV_")
