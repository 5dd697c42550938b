// ssdo_core::chords::CHORD_RAMP.
{{ consts.CHORD_RAMP }}

// One vertex of a horizon's polyline (ssdo_core::chords::Vertex): its position from the pixel,
// the surface's normal there (unit or zero), its share (0: nothing there) and its colour as it
// shows to the pixel.
struct Vertex {
    at: vec3<f32>,
    normal: vec3<f32>,
    share: f32,
    color: vec3<f32>,
}

// The highest rise (n . x / |x|) of vertex b's tangent plane inside the radius r
// (ssdo_core::chords::plane_rise).
fn plane_rise(b: Vertex, n: vec3<f32>, r: f32) -> f32 {
    let h = -dot(b.normal, b.at);
    let c = dot(n, b.normal);
    if (abs(h) >= r) {
        return 0.0;
    }
    if (c < 0.0 && h > 0.0 && h <= -c * r) {
        return 1.0;
    }
    let circle = sqrt(r * r - h * h);
    return clamp((circle * sqrt(max(1.0 - c * c, 0.0)) - h * c) / r, 0.0, 1.0);
}

// The rise of the chord from vertex a (inside the radius's sphere) to b (outside) where it
// leaves the sphere, capped by b's plane, times how far a lies in front of b's plane and both
// ends' shares; 0 where it does not cross (ssdo_core::chords::chord_rise).
fn chord_rise(a: Vertex, b: Vertex, n: vec3<f32>) -> f32 {
    let r = params.radius;
    let la = dot(a.at, a.at);
    let lb = dot(b.at, b.at);
    if (b.share <= 0.0 || la >= r * r || lb <= r * r) {
        return 0.0;
    }
    let d = b.at - a.at;
    let dl = dot(d, d);
    let ad = dot(a.at, d);
    let s = (-ad + sqrt(max(ad * ad - dl * (la - r * r), 0.0))) / dl;
    let rise = max(dot(n, a.at + s * d) / r, 0.0);
    let join = clamp(1.0 - dot(b.normal, d) / (sqrt(dl) * CHORD_RAMP), 0.0, 1.0);
    return min(rise, plane_rise(b, n, r)) * join * a.share * b.share;
}

