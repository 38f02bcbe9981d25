// Geometry arrives already projected (render::geometry does the maths on the
// CPU, where it is tested), so the shader only passes positions and colours.
// The wasm does not parse this file: render/shader.rs builds the same module
// as naga IR (a native test pins that the two agree).

struct VertexOut {
    @builtin(position) position: vec4<f32>,
    @location(0) color: vec4<f32>,
};

@vertex
fn vs_main(@location(0) position_ndc: vec3<f32>, @location(1) color: vec4<f32>) -> VertexOut {
    return VertexOut(vec4<f32>(position_ndc, 1.0), color);
}

@fragment
fn fs_main(in: VertexOut) -> @location(0) vec4<f32> {
    return in.color;
}
