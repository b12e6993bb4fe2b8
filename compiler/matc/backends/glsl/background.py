"""The environment drawn as a background: the host-side GLSL pair that
`matc preview` (GLSL 4.00, moderngl) and `matc view` (GLSL ES 3.00, WebGL2)
draw behind a mesh in a scene with image-based light. One text for both, so
the background always goes through the same output stage as the material."""

from __future__ import annotations

from matc.ir.shading import OutputStage

# each version's first lines (ES needs a default float precision)
HEADERS: dict[str, tuple[str, ...]] = {
    "glsl400": ("#version 400",),
    "glsl300es": ("#version 300 es", "precision highp float;"),
}


def background_vertex(target: str) -> str:
    """One triangle over the whole viewport, at the far plane."""
    return "\n".join(
        [
            *HEADERS[target],
            "out vec2 Clip;",
            "void main() {",
            "    // one triangle over the whole viewport",
            "    Clip = vec2(float((gl_VertexID & 1) << 2) - 1.0, float((gl_VertexID & 2) << 1)"
            " - 1.0);",
            "    gl_Position = vec4(Clip, 1.0, 1.0);",
            "}",
            "",
        ]
    )


def background_fragment(target: str, stage: OutputStage) -> str:
    """The cube's level 0 along the view ray, times Scale (intensity x
    2^exposure), through the output stage and clamped to [0, 1] as every LDR
    write is."""
    from matc.backends.glsl.lighting import output_stage_functions

    finish = "matc_output_stage(c)" if stage.active else "c"
    return "\n".join(
        [
            *HEADERS[target],
            "in vec2 Clip;",
            "uniform mat4 InverseProjection;",
            "uniform mat3 EnvironmentMatrix;",
            "uniform samplerCube EnvironmentSpecular;",
            "uniform float Scale;  // intensity x 2^exposure",
            "layout(location = 0) out vec4 FragColor;",
            *output_stage_functions(stage),
            "void main() {",
            "    vec4 eye = InverseProjection * vec4(Clip, 1.0, 1.0);",
            "    vec3 ray = EnvironmentMatrix * (eye.xyz / eye.w);",
            "    vec3 c = textureLod(EnvironmentSpecular, ray, 0.0).rgb * Scale;",
            f"    FragColor = vec4(clamp({finish}, 0.0, 1.0), 1.0);",
            "}",
            "",
        ]
    )
