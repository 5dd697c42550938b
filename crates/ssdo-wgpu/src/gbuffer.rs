//! The G-buffer the methods read: textures with their mip chains, the mip pass, upload of a
//! CPU G-buffer (tests, engines with their own data) and readback for the f64 references.

use crate::context::GpuContext;
use crate::error::GpuError;
use crate::readback::{read_rgba8, read_rgba16f, read_rgba32f};
use crate::texture::check_dimensions;
use crate::util::{Pipeline, dispatch, level_view};
use ssdo_codegen::render_mip;
use ssdo_core::gbuffer::{GBufferData, GBufferLevel};
use ssdo_core::image_pass::{MAX_MIP, image_groups, mip_size};

/// Normal (xyz) + linear depth (w).
pub const ND_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba32Float;
/// Albedo.
pub const ALBEDO_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
/// Direct-lit colour (HDR).
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// The raster pass's depth attachment.
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// What a method pass binds: one view per mip level of `nd` and `color`, and `albedo`.
/// An engine with its own G-buffer in these formats builds this from its own views. Level 0
/// may hold any depth (NaN and infinities are sky); levels 1.. must be sanitised the way
/// [`GBuffer::encode_mips`] makes them (sky texels all zero), because SSDO-B builds its
/// tables from them directly: run the toolkit's mip pass rather than an engine's own.
pub struct GBufferViews {
    /// Full-resolution width.
    pub width: u32,
    /// Full-resolution height.
    pub height: u32,
    /// `nd` level k at index k (`rgba32float`).
    pub nd: Vec<wgpu::TextureView>,
    /// `color` level k at index k (`rgba16float`).
    pub color: Vec<wgpu::TextureView>,
    /// Albedo (`rgba8unorm`).
    pub albedo: wgpu::TextureView,
}

/// The G-buffer's textures and its mip pass.
pub struct GBuffer {
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
    /// Normal + depth, with mips.
    pub nd: wgpu::Texture,
    /// Albedo.
    pub albedo: wgpu::Texture,
    /// Direct-lit colour, with mips.
    pub color: wgpu::Texture,
    /// Depth attachment of the raster pass.
    pub depth: wgpu::Texture,
    views: GBufferViews,
    mip_pipeline: Pipeline,
    mip_binds: Vec<wgpu::BindGroup>,
}

/// Mip levels of a G-buffer: up to [`MAX_MIP`], fewer for tiny images.
pub fn mip_levels(width: u32, height: u32) -> u32 {
    let full = 32 - width.max(height).leading_zeros();
    full.min(MAX_MIP + 1)
}

fn texture(
    ctx: &GpuContext,
    label: &str,
    format: wgpu::TextureFormat,
    width: u32,
    height: u32,
    mips: u32,
    storage: bool,
) -> wgpu::Texture {
    let mut usage = wgpu::TextureUsages::RENDER_ATTACHMENT
        | wgpu::TextureUsages::TEXTURE_BINDING
        | wgpu::TextureUsages::COPY_SRC
        | wgpu::TextureUsages::COPY_DST;
    if storage {
        usage |= wgpu::TextureUsages::STORAGE_BINDING;
    }
    crate::util::texture_2d(ctx, label, format, [width, height, 1], mips, usage)
}

impl GBuffer {
    /// Creates the textures for a `width x height` frame.
    pub fn new(ctx: &GpuContext, width: u32, height: u32) -> Result<Self, GpuError> {
        check_dimensions(&ctx.limits, width, height)?;
        let levels = mip_levels(width, height);
        let module = render_mip()?;
        ctx.scoped("creating the G-buffer", || {
            let nd = texture(
                ctx,
                "ssdo gbuffer nd",
                ND_FORMAT,
                width,
                height,
                levels,
                true,
            );
            let color = texture(
                ctx,
                "ssdo gbuffer color",
                COLOR_FORMAT,
                width,
                height,
                levels,
                true,
            );
            let albedo = texture(
                ctx,
                "ssdo gbuffer albedo",
                ALBEDO_FORMAT,
                width,
                height,
                1,
                false,
            );
            let depth = texture(
                ctx,
                "ssdo gbuffer depth",
                DEPTH_FORMAT,
                width,
                height,
                1,
                false,
            );
            let views = GBufferViews {
                width,
                height,
                nd: (0..levels).map(|k| level_view(&nd, k)).collect(),
                color: (0..levels).map(|k| level_view(&color, k)).collect(),
                albedo: albedo.create_view(&Default::default()),
            };
            let mip_pipeline = Pipeline::new(ctx, "ssdo gbuffer mip", &module);
            let mip_binds = (1..levels)
                .map(|k| {
                    let k = k as usize;
                    use wgpu::BindingResource::TextureView as Tex;
                    mip_pipeline.bind(
                        ctx,
                        &[
                            ("src_nd", Tex(&views.nd[k - 1])),
                            ("src_color", Tex(&views.color[k - 1])),
                            ("dst_nd", Tex(&views.nd[k])),
                            ("dst_color", Tex(&views.color[k])),
                        ],
                    )
                })
                .collect();
            GBuffer {
                width,
                height,
                nd,
                albedo,
                color,
                depth,
                views,
                mip_pipeline,
                mip_binds,
            }
        })
    }

    /// The views method passes bind.
    pub fn views(&self) -> &GBufferViews {
        &self.views
    }

    /// Mip levels present (level 0 included).
    pub fn levels(&self) -> u32 {
        self.views.nd.len() as u32
    }

    /// Compute dispatches of the mip pass per frame.
    pub fn mip_dispatches(&self) -> u32 {
        self.mip_binds.len() as u32
    }

    /// Encodes the mip pass (levels 1.. from level 0), timed as pairs `first..` when given.
    pub fn encode_mips(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        timer: Option<(&crate::Timer, u32)>,
    ) {
        for (i, bind) in self.mip_binds.iter().enumerate() {
            let (w, h) = mip_size(self.width, self.height, i as u32 + 1);
            dispatch(
                encoder,
                "ssdo gbuffer mip",
                self.mip_pipeline.raw(),
                bind,
                image_groups(w, h),
                timer.map(|(t, first)| (t, first + i as u32)),
            );
        }
    }

    /// Uploads level 0 and the albedo of a CPU G-buffer, then builds the mips on the GPU.
    pub fn upload(&self, ctx: &GpuContext, data: &GBufferData) -> Result<(), GpuError> {
        let Some(l0) = data.levels.first() else {
            return Err(GpuError::Size {
                what: "uploaded G-buffer levels",
                value: "0".into(),
                limit: "at least level 0".into(),
            });
        };
        if (l0.width, l0.height) != (self.width, self.height) {
            return Err(GpuError::Size {
                what: "uploaded G-buffer",
                value: format!("{}x{}", l0.width, l0.height),
                limit: format!("the G-buffer's own {}x{}", self.width, self.height),
            });
        }
        let texels = self.width as usize * self.height as usize;
        for (what, len) in [
            ("nd texels", l0.nd.len()),
            ("colour texels", l0.color.len()),
            ("albedo texels", data.albedo.len()),
        ] {
            if len != texels {
                return Err(GpuError::Size {
                    what: "uploaded G-buffer",
                    value: format!("{len} {what}"),
                    limit: format!("exactly {texels} ({}x{})", self.width, self.height),
                });
            }
        }
        let write = |texture: &wgpu::Texture, bytes: &[u8], texel: u32| {
            ctx.queue.write_texture(
                wgpu::TexelCopyTextureInfo {
                    texture,
                    mip_level: 0,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                },
                bytes,
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.width * texel),
                    rows_per_image: Some(self.height),
                },
                wgpu::Extent3d {
                    width: self.width,
                    height: self.height,
                    depth_or_array_layers: 1,
                },
            );
        };
        let halves: Vec<u16> = l0
            .color
            .iter()
            .flat_map(|t| t.map(|v| half::f16::from_f32(v).to_bits()))
            .collect();
        let albedo: Vec<u8> = data
            .albedo
            .iter()
            .flat_map(|t| t.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8))
            .collect();
        ctx.scoped("uploading a G-buffer", || {
            write(&self.nd, bytemuck::cast_slice(&l0.nd), 16);
            write(&self.color, bytemuck::cast_slice(&halves), 8);
            write(&self.albedo, &albedo, 4);
            let mut encoder = ctx.device.create_command_encoder(&Default::default());
            self.encode_mips(&mut encoder, None);
            ctx.queue.submit([encoder.finish()]);
        })?;
        ctx.wait()
    }

    /// Reads every level back (what the f64 references run on).
    pub fn read(&self, ctx: &GpuContext) -> Result<GBufferData, GpuError> {
        let mut levels = Vec::new();
        for k in 0..self.levels() {
            let (width, height) = mip_size(self.width, self.height, k);
            levels.push(GBufferLevel {
                width,
                height,
                nd: read_rgba32f(ctx, &self.nd, k, "G-buffer normal+depth")?,
                color: read_rgba16f(ctx, &self.color, k, "G-buffer colour")?,
            });
        }
        Ok(GBufferData {
            albedo: read_rgba8(ctx, &self.albedo, "G-buffer albedo")?,
            levels,
        })
    }
}
