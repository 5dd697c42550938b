//! The GPU half of the numerical-stability suite: a SAT built over an uploaded input at any
//! size the device allows, queried box by box through single-texel readbacks of its corners.

use crate::context::GpuContext;
use crate::error::GpuError;
use crate::sat::{SatPass, Table};
use ssdo_core::reference::sat::{Corners, Rect, corner_coords};
use ssdo_core::{SatVariant, Storage};
use std::collections::HashMap;

/// Builds `variant`'s table over `input` (one `width x height` view) and returns the corners
/// of every box, in order. The variant must keep its table in a texture (the only storage
/// that reaches the device's largest texture size).
pub fn probe_boxes(
    ctx: &GpuContext,
    variant: SatVariant,
    input: &wgpu::TextureView,
    width: u32,
    height: u32,
    rects: &[Rect],
) -> Result<Vec<Corners>, GpuError> {
    if variant.storage != Storage::Texture {
        return Err(GpuError::Size {
            what: "table storage",
            value: "buf".into(),
            limit: "tex (the stress suite reads single texels of texture tables)".into(),
        });
    }
    let pass = SatPass::new(ctx, variant, &[input], width, height)?;
    let mut enc = ctx.device.create_command_encoder(&Default::default());
    pass.encode(&mut enc, None);
    ctx.scoped("building a stress table", || {
        ctx.queue.submit([enc.finish()])
    })?;
    ctx.wait()?;
    let Table::Texture { table, .. } = pass.table() else {
        unreachable!("texture storage")
    };
    // Each distinct corner is read once.
    let mut index: HashMap<(u32, u32), usize> = HashMap::new();
    let mut coords = Vec::new();
    for r in rects {
        for c in corner_coords(*r).into_iter().flatten() {
            index.entry(c).or_insert_with(|| {
                coords.push(c);
                coords.len() - 1
            });
        }
    }
    let texels = crate::readback::read_texels_16b(ctx, table, 0, &coords, "stress table corners")?;
    pass.destroy();
    ctx.wait()?;
    Ok(rects
        .iter()
        .map(|r| {
            let bits = corner_coords(*r).map(|c| match c {
                Some(c) => texels[index[&c]],
                None => [0; 4],
            });
            Corners::from_bits(bits, variant.precision)
        })
        .collect())
}
