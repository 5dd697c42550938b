{{ params }}
alias Elem = {{ elem }};

const INPUTS: u32 = {{ inputs }}u; // textures scanned at once; output layer (plane) k is input k

@group(0) @binding(0) var<uniform> params: SatParams;
{% if texture %}// Output: a 2D array texture, one layer per input.
@group(0) @binding(1) var dst: texture_storage_2d_array<{{ format }}, write>;
{% else %}// Output: a buffer holding one row-major width x height plane per input.
@group(0) @binding(1) var<storage, read_write> table: array<Elem>;

fn index(k: u32, p: vec2<u32>) -> u32 {
    return (k * params.height + p.y) * params.width + p.x;
}
{% endif %}
