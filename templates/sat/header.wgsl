{{ params }}
alias Elem = {{ elem }};

{{ consts.INPUTS }} // textures scanned at once; output layer (plane) k is input k

{{ bindings }}{% if not texture %}
fn index(k: u32, p: vec2<u32>) -> u32 {
    return (k * params.height + p.y) * params.width + p.x;
}
{% endif %}