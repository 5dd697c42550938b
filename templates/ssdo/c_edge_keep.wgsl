// The edge fix's ramp, as a share of edge_threshold, and its smallest width
// (ssdo_core::reference_c::EDGE_RAMP, MIN_EDGE_RAMP).
{{ consts.EDGE_RAMP }}
{{ consts.MIN_EDGE_RAMP }}

// How much the edge fix keeps at relative depth disagreement `rel`: all up to
// (1 - EDGE_RAMP) times edge_threshold, nothing from the threshold on, linearly between
// (ssdo_core::reference_c::edge_keep).
fn edge_keep(rel: f32) -> f32 {
    let t = params.edge_threshold;
    return clamp((t - rel) / max(t * EDGE_RAMP, MIN_EDGE_RAMP), 0.0, 1.0);
}
