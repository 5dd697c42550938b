//! Image metrics against the ground truth, the seeded fit of the methods' settings, and the
//! time-against-error tuner: its space, strategies, measurement cache, fronts, shards and
//! exports. Nothing here touches the GPU; `ssdo tune` measures.

pub mod cache;
pub mod evaluation;
pub mod fit;
pub mod metrics;
pub mod pareto;
pub mod shard;
pub mod space;
pub mod strategy;
pub mod t4;
