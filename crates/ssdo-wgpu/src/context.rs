//! Adapter choice and device creation with the adapter's own limits and the features the
//! variants can use (timestamps, subgroups).

use crate::error::GpuError;
use ssdo_core::DeviceLimits;

/// How to get a Vulkan driver where none is installed.
pub const DRIVER_HINT: &str = "install a Vulkan driver (Debian/Ubuntu: `apt-get install -y mesa-vulkan-drivers` \
     for Mesa lavapipe, a CPU driver), or run `cargo xtask demo`, which installs it where it can";

/// A device and queue, with what the variants need to know about them.
pub struct GpuContext {
    /// The adapter.
    pub adapter: wgpu::Adapter,
    /// The device, created with the adapter's own limits.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// Adapter information.
    pub info: wgpu::AdapterInfo,
    /// The limits the constraints check against.
    pub limits: DeviceLimits,
    /// How generated shaders reach the driver.
    pub shaders: ShaderPath,
}

/// How the passes hand their generated shaders to the device.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShaderPath {
    /// The exact SPIR-V `cargo xtask validate` checks with spirv-val (naga's writer with the
    /// generator's fixed options, for the module's baseline target), passed through to a
    /// Vulkan driver: what runs is what was validated.
    ValidatedSpirv,
    /// The WGSL, compiled by wgpu with its own options (its bounds checks included): not
    /// byte for byte what spirv-val checked. Without Vulkan passthrough, or with
    /// `SSDO_SHADER_PATH=wgsl`.
    Wgsl,
}

/// Environment variable that forces [`ShaderPath::Wgsl`] when set to `wgsl`.
pub const SHADER_PATH_ENV: &str = "SSDO_SHADER_PATH";

impl ShaderPath {
    /// The path a device takes: validated SPIR-V on Vulkan with passthrough, unless
    /// [`SHADER_PATH_ENV`] asks for WGSL.
    pub fn of(info: &wgpu::AdapterInfo, features: wgpu::Features) -> ShaderPath {
        let forced = std::env::var(SHADER_PATH_ENV).is_ok_and(|v| v.eq_ignore_ascii_case("wgsl"));
        if !forced
            && info.backend == wgpu::Backend::Vulkan
            && features.contains(wgpu::Features::PASSTHROUGH_SHADERS)
        {
            ShaderPath::ValidatedSpirv
        } else {
            ShaderPath::Wgsl
        }
    }

    /// One line for `ssdo adapters`.
    pub fn describe(self) -> &'static str {
        match self {
            ShaderPath::ValidatedSpirv => {
                "the SPIR-V spirv-val validated, passed through (what runs is what was validated)"
            }
            ShaderPath::Wgsl => {
                "WGSL compiled by wgpu with its own options (validation checked naga's SPIR-V with the generator's options, not this)"
            }
        }
    }
}

/// Names of every adapter this machine offers.
pub fn adapter_names() -> Vec<String> {
    let instance = instance();
    pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()))
        .iter()
        .map(|a| a.get_info().name)
        .collect()
}

fn instance() -> wgpu::Instance {
    wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env())
}

/// Converts wgpu's limits and features into the plain struct the constraints use.
pub fn device_limits(
    info: &wgpu::AdapterInfo,
    limits: &wgpu::Limits,
    features: wgpu::Features,
) -> DeviceLimits {
    DeviceLimits {
        source: info.name.clone(),
        max_invocations_per_workgroup: limits.max_compute_invocations_per_workgroup,
        max_workgroup_size_x: limits.max_compute_workgroup_size_x,
        max_workgroup_storage_bytes: limits.max_compute_workgroup_storage_size,
        max_workgroups_per_dimension: limits.max_compute_workgroups_per_dimension,
        max_texture_dimension_2d: limits.max_texture_dimension_2d,
        max_storage_buffer_binding_size: limits.max_storage_buffer_binding_size,
        max_buffer_size: limits.max_buffer_size,
        max_storage_buffers_per_shader_stage: limits.max_storage_buffers_per_shader_stage,
        subgroups: features.contains(wgpu::Features::SUBGROUP),
        timestamps: features.contains(wgpu::Features::TIMESTAMP_QUERY),
    }
}

/// Lowers `limits` and `features` to a preset's, or names what the preset asks beyond them.
fn lower(
    limits: &mut wgpu::Limits,
    features: &mut wgpu::Features,
    p: &DeviceLimits,
    adapter: &str,
) -> Result<(), GpuError> {
    let mut over = Vec::new();
    let mut set_u32 = |name: &str, field: &mut u32, want: u32| {
        if want > *field {
            over.push(format!("{name} {want} > {}", *field));
        }
        *field = want.min(*field);
    };
    set_u32(
        "max_compute_invocations_per_workgroup",
        &mut limits.max_compute_invocations_per_workgroup,
        p.max_invocations_per_workgroup,
    );
    set_u32(
        "max_compute_workgroup_size_x",
        &mut limits.max_compute_workgroup_size_x,
        p.max_workgroup_size_x,
    );
    set_u32(
        "max_compute_workgroup_storage_size",
        &mut limits.max_compute_workgroup_storage_size,
        p.max_workgroup_storage_bytes,
    );
    set_u32(
        "max_compute_workgroups_per_dimension",
        &mut limits.max_compute_workgroups_per_dimension,
        p.max_workgroups_per_dimension,
    );
    set_u32(
        "max_texture_dimension_2d",
        &mut limits.max_texture_dimension_2d,
        p.max_texture_dimension_2d,
    );
    set_u32(
        "max_storage_buffers_per_shader_stage",
        &mut limits.max_storage_buffers_per_shader_stage,
        p.max_storage_buffers_per_shader_stage,
    );
    for (name, field, want) in [
        (
            "max_storage_buffer_binding_size",
            &mut limits.max_storage_buffer_binding_size,
            p.max_storage_buffer_binding_size,
        ),
        (
            "max_buffer_size",
            &mut limits.max_buffer_size,
            p.max_buffer_size,
        ),
    ] {
        if want > *field {
            over.push(format!("{name} {want} > {}", *field));
        }
        *field = want.min(*field);
    }
    if p.subgroups && !features.contains(wgpu::Features::SUBGROUP) {
        over.push("subgroups (the adapter has none)".into());
    }
    if !p.subgroups {
        features.remove(wgpu::Features::SUBGROUP);
    }
    if !p.timestamps {
        features.remove(wgpu::Features::TIMESTAMP_QUERY);
    }
    if over.is_empty() {
        Ok(())
    } else {
        Err(GpuError::RequestDevice {
            adapter: adapter.into(),
            message: format!(
                "{} asks for more than it has: {}",
                p.source,
                over.join(", ")
            ),
        })
    }
}

impl GpuContext {
    /// The kind of device, for the defaults (`ssdo_core::defaults`): a CPU driver, or a GPU
    /// (integrated, discrete, virtual, or of a type the driver does not say).
    pub fn kind(&self) -> ssdo_core::DeviceKind {
        match self.info.device_type {
            wgpu::DeviceType::Cpu => ssdo_core::DeviceKind::Cpu,
            _ => ssdo_core::DeviceKind::Gpu,
        }
    }

    /// Opens the first adapter, or the first whose name contains `name` (case-insensitive).
    pub fn new(name: Option<&str>) -> Result<Self, GpuError> {
        Self::open(name, None)
    }

    /// Like [`GpuContext::new`], with the device's limits and features lowered to a preset's
    /// (`DeviceLimits::preset`): what a variant that passes `check` against the preset meets
    /// on a device that offers no more. A preset that asks for more than the adapter has is
    /// refused, naming the limits it exceeds.
    pub fn with_limits(name: Option<&str>, preset: &DeviceLimits) -> Result<Self, GpuError> {
        Self::open(name, Some(preset))
    }

    /// Opens the adapter at `index` in [`adapter_names`]' order, with the device's limits
    /// lowered to `preset`'s where one is given (as [`GpuContext::with_limits`]): the test
    /// harness's way to run one test on every adapter, two of the same name included.
    pub fn nth(index: usize, preset: Option<&DeviceLimits>) -> Result<Self, GpuError> {
        let instance = instance();
        let adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()));
        if adapters.is_empty() {
            return Err(GpuError::NoAdapter {
                hint: DRIVER_HINT.into(),
            });
        }
        let available: Vec<String> = adapters.iter().map(|a| a.get_info().name).collect();
        let adapter = adapters
            .into_iter()
            .nth(index)
            .ok_or_else(|| GpuError::UnknownAdapter {
                name: format!("adapter #{index}"),
                available: available.join(", "),
            })?;
        Self::open_adapter(adapter, preset)
    }

    fn open(name: Option<&str>, preset: Option<&DeviceLimits>) -> Result<Self, GpuError> {
        let instance = instance();
        let adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()));
        if adapters.is_empty() {
            return Err(GpuError::NoAdapter {
                hint: DRIVER_HINT.into(),
            });
        }
        let adapter = match name {
            None => adapters.into_iter().next().expect("non-empty"),
            Some(want) => {
                let lower = want.to_lowercase();
                let available: Vec<String> = adapters.iter().map(|a| a.get_info().name).collect();
                adapters
                    .into_iter()
                    .find(|a| a.get_info().name.to_lowercase().contains(&lower))
                    .ok_or_else(|| GpuError::UnknownAdapter {
                        name: want.into(),
                        available: available.join(", "),
                    })?
            }
        };
        Self::open_adapter(adapter, preset)
    }

    fn open_adapter(
        adapter: wgpu::Adapter,
        preset: Option<&DeviceLimits>,
    ) -> Result<Self, GpuError> {
        let info = adapter.get_info();
        let mut wanted = wgpu::Features::TIMESTAMP_QUERY | wgpu::Features::SUBGROUP;
        // The validated SPIR-V runs as it is only on Vulkan.
        if info.backend == wgpu::Backend::Vulkan {
            wanted |= wgpu::Features::PASSTHROUGH_SHADERS;
        }
        let mut features = adapter.features() & wanted;
        let mut required = adapter.limits();
        if let Some(p) = preset {
            lower(&mut required, &mut features, p, &info.name)?;
        }
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("ssdo"),
            required_features: features,
            required_limits: required,
            ..Default::default()
        }))
        .map_err(|e| GpuError::RequestDevice {
            adapter: info.name.clone(),
            message: e.to_string(),
        })?;
        let mut limits = device_limits(&info, &device.limits(), device.features());
        if let Some(p) = preset {
            limits.source = format!("{} on {}", p.source, info.name);
        }
        let shaders = ShaderPath::of(&info, device.features());
        Ok(GpuContext {
            adapter,
            device,
            queue,
            info,
            limits,
            shaders,
        })
    }

    /// Wraps an engine's own adapter, device and queue, so the passes run on its device.
    /// The constraints check against the device's limits and features as the engine
    /// created it (request the adapter's own limits for the widest choice of variants).
    pub fn from_device(adapter: wgpu::Adapter, device: wgpu::Device, queue: wgpu::Queue) -> Self {
        let info = adapter.get_info();
        let limits = device_limits(&info, &device.limits(), device.features());
        let shaders = ShaderPath::of(&info, device.features());
        GpuContext {
            adapter,
            device,
            queue,
            info,
            limits,
            shaders,
        }
    }

    /// The error for `variant`, refused on this adapter for `refusal`.
    pub fn refused(
        &self,
        variant: impl std::fmt::Display,
        refusal: ssdo_core::Refusal,
    ) -> GpuError {
        GpuError::Refused {
            variant: variant.to_string(),
            adapter: self.name().into(),
            refusal,
        }
    }

    /// The adapter's name.
    pub fn name(&self) -> &str {
        &self.info.name
    }

    /// Runs `f` inside a validation + out-of-memory error scope and turns a caught error
    /// into [`GpuError::Wgpu`].
    pub fn scoped<T>(&self, doing: &str, f: impl FnOnce() -> T) -> Result<T, GpuError> {
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let validation = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let out = f();
        let v = pollster::block_on(validation.pop());
        let o = pollster::block_on(oom.pop());
        match v.or(o) {
            Some(e) => Err(GpuError::Wgpu {
                doing: doing.into(),
                message: e.to_string(),
            }),
            None => Ok(out),
        }
    }

    /// Blocks until all submitted work is done.
    pub fn wait(&self) -> Result<(), GpuError> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(|_| ())
            .map_err(|e| GpuError::Wgpu {
                doing: "waiting for the GPU".into(),
                message: e.to_string(),
            })
    }
}
