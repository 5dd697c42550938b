// Converts a texel to the table's number format ({{ precision }}).
fn to_elem(t: vec4<f32>) -> Elem {
{% if precision == "u32fix" %}    return Elem(round(clamp(t, vec4(0.0), vec4(1.0)) * params.fixed_scale));
{% elif precision == "f32off" %}    return t - params.offset;
{% else %}    return t;
{% endif %}}
