// G-buffer raster pass: linear view-space depth and view-space normal, albedo, and the
// direct-lit colour (sun without shadow, sky without occlusion), one triangle list.
struct RasterParams {
    view: mat4x4<f32>,
    proj: mat4x4<f32>,
    light_dir: vec4<f32>,
    light_color: vec4<f32>,
    sky_color: vec4<f32>,
}

@group(0) @binding(0) var<uniform> frame: RasterParams;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) albedo: vec3<f32>,
}

struct VertexOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) view_pos: vec3<f32>,
    @location(1) view_normal: vec3<f32>,
    @location(2) albedo: vec3<f32>,
}

struct Targets {
    @location(0) nd: vec4<f32>,
    @location(1) albedo: vec4<f32>,
    @location(2) color: vec4<f32>,
}

@vertex
fn vs_main(v: VertexIn) -> VertexOut {
    let view = frame.view * vec4(v.position, 1.0);
    var out: VertexOut;
    out.clip = frame.proj * view;
    out.view_pos = view.xyz;
    out.view_normal = (frame.view * vec4(v.normal, 0.0)).xyz;
    out.albedo = v.albedo;
    return out;
}

@fragment
fn fs_main(f: VertexOut) -> Targets {
    var n = normalize(f.view_normal);
    // Two-sided: a normal facing away from the eye is flipped (meshes with mixed winding).
    if (dot(n, -f.view_pos) < 0.0) {
        n = -n;
    }
    let n_dot_l = max(dot(n, frame.light_dir.xyz), 0.0);
    let color = f.albedo * (frame.light_color.xyz * n_dot_l / 3.1415927f + frame.sky_color.xyz);
    var out: Targets;
    out.nd = vec4(n, -f.view_pos.z);
    out.albedo = vec4(f.albedo, 1.0);
    out.color = vec4(color, 1.0);
    return out;
}
