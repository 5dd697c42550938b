{{ params }}
alias Elem = {{ elem }};

const INPUTS: u32 = {{ inputs }}u; // textures scanned at once; plane k of `table` is input k

@group(0) @binding(0) var<uniform> params: SatParams;
@group(0) @binding(1) var<storage, read_write> table: array<Elem>;
