//! GPU timestamps around passes.

use crate::context::GpuContext;
use crate::error::GpuError;

/// A set of timestamp pairs, one pair per timed pass.
pub struct Timer {
    queries: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    pairs: u32,
    period_ns: f64,
}

impl Timer {
    /// A timer for `pairs` passes; `None` when the device has no timestamp queries.
    pub fn new(ctx: &GpuContext, pairs: u32) -> Option<Self> {
        if !ctx.limits.timestamps {
            return None;
        }
        let queries = ctx.device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("ssdo timestamps"),
            ty: wgpu::QueryType::Timestamp,
            count: pairs * 2,
        });
        let resolve = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("ssdo timestamps resolve"),
            size: pairs as u64 * 16,
            usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        Some(Timer {
            queries,
            resolve,
            pairs,
            period_ns: ctx.queue.get_timestamp_period() as f64,
        })
    }

    /// The timestamp writes for pass `pair`.
    pub fn writes(&self, pair: u32) -> wgpu::ComputePassTimestampWrites<'_> {
        assert!(pair < self.pairs, "timer has {} pairs", self.pairs);
        wgpu::ComputePassTimestampWrites {
            query_set: &self.queries,
            beginning_of_pass_write_index: Some(pair * 2),
            end_of_pass_write_index: Some(pair * 2 + 1),
        }
    }

    /// Resolves the queries at the end of `encoder`.
    pub fn resolve(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.resolve_query_set(&self.queries, 0..self.pairs * 2, &self.resolve, 0);
    }

    /// Reads the raw timestamps, in ns, after the resolving submission (the copy goes in a
    /// submission of its own: Vulkan can read zeros otherwise).
    pub fn read_ns(&self, ctx: &GpuContext) -> Result<Vec<f64>, GpuError> {
        let raw: Vec<u64> =
            crate::readback::read(ctx, &self.resolve, self.pairs as usize * 2, "timestamps")?;
        Ok(raw.iter().map(|&t| t as f64 * self.period_ns).collect())
    }

    /// Milliseconds between the start of pass `first` and the end of pass `last`.
    pub fn span_ms(ns: &[f64], first: u32, last: u32) -> f64 {
        (ns[last as usize * 2 + 1] - ns[first as usize * 2]) / 1e6
    }
}
