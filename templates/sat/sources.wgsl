{% if rows %}// Inputs: the textures themselves.
@group(0) @binding(2) var src0: texture_2d<f32>;
{% if inputs == 2 %}@group(0) @binding(3) var src1: texture_2d<f32>;
{% endif %}{% elif texture %}// Input: the row pass's output.
@group(0) @binding(2) var mid: texture_2d_array<{{ sampled }}>;
{% endif %}
