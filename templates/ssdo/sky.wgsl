// Sky is depth <= 0 or not finite (NaN fails both comparisons; +inf fails the second).
fn is_sky(depth: f32) -> bool {
    return !(depth > 0.0 && depth <= 0x1.fffffep+127f);
}
