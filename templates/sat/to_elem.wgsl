// Converts a texel of input k to the table's number format ({{ precision }}).
fn to_elem(t: vec4<f32>, k: u32) -> Elem {
    let offset = select(params.offset0, params.offset1, k == 1u);
{% if precision == "u32fix" %}    let scale = select(params.scale0, params.scale1, k == 1u);
    return Elem(round(clamp((t - offset) * scale, vec4(0.0), vec4(1.0)) * params.fixed_scale));
{% elif precision == "f32off" %}    return t - offset;
{% else %}    return t;
{% endif %}}
