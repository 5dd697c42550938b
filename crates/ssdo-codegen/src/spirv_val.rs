//! `spirv-val` from SPIRV-Tools: found on PATH or through `SSDO_SPIRV_VAL`.

use crate::error::CodegenError;
use serde::Serialize;
use std::path::PathBuf;
use std::process::Command;
use std::sync::atomic::{AtomicU64, Ordering};

/// Environment variable naming the `spirv-val` binary to use.
pub const ENV: &str = "SSDO_SPIRV_VAL";

/// A Vulkan target environment and the SPIR-V version wgpu writes for it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum SpirvTarget {
    /// Vulkan 1.0: SPIR-V 1.0.
    Vulkan1_0,
    /// Vulkan 1.1: SPIR-V 1.3, the lowest that has subgroup operations.
    Vulkan1_1,
    /// Vulkan 1.3: SPIR-V 1.6, what wgpu hands a Vulkan 1.3 device.
    Vulkan1_3,
}

impl SpirvTarget {
    /// The `--target-env` value.
    pub fn env(self) -> &'static str {
        match self {
            SpirvTarget::Vulkan1_0 => "vulkan1.0",
            SpirvTarget::Vulkan1_1 => "vulkan1.1",
            SpirvTarget::Vulkan1_3 => "vulkan1.3",
        }
    }

    /// SPIR-V (major, minor) written for this target (as wgpu-hal chooses it).
    pub fn spirv_version(self) -> (u8, u8) {
        match self {
            SpirvTarget::Vulkan1_0 => (1, 0),
            SpirvTarget::Vulkan1_1 => (1, 3),
            SpirvTarget::Vulkan1_3 => (1, 6),
        }
    }

    /// The oldest target a module can run on: Vulkan 1.1 with subgroups, else 1.0.
    pub fn baseline(subgroups: bool) -> Self {
        if subgroups {
            SpirvTarget::Vulkan1_1
        } else {
            SpirvTarget::Vulkan1_0
        }
    }
}

/// A located `spirv-val`.
#[derive(Debug, Clone)]
pub struct SpirvVal {
    path: PathBuf,
}

/// The instruction printed when `spirv-val` is missing.
pub const INSTALL_HINT: &str = "install SPIRV-Tools (Debian/Ubuntu: `apt-get install -y spirv-tools`), \
     or set SSDO_SPIRV_VAL to the spirv-val binary";

impl SpirvVal {
    /// Finds `spirv-val`: `$SSDO_SPIRV_VAL`, else the first on PATH.
    pub fn locate() -> Result<Self, CodegenError> {
        if let Some(p) = std::env::var_os(ENV) {
            let path = PathBuf::from(p);
            if path.is_file() {
                return Ok(SpirvVal { path });
            }
            return Err(CodegenError::SpirvValMissing {
                hint: format!("{ENV}={} is not a file; {INSTALL_HINT}", path.display()),
            });
        }
        let path = std::env::var_os("PATH")
            .and_then(|paths| {
                std::env::split_paths(&paths)
                    .map(|d| d.join("spirv-val"))
                    .find(|p| p.is_file())
            })
            .ok_or_else(|| CodegenError::SpirvValMissing {
                hint: INSTALL_HINT.into(),
            })?;
        Ok(SpirvVal { path })
    }

    /// The binary's path.
    pub fn path(&self) -> &std::path::Path {
        &self.path
    }

    /// Validates SPIR-V words for a target; `Err` holds spirv-val's message.
    pub fn validate(&self, words: &[u32], target: SpirvTarget) -> Result<(), String> {
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let file = std::env::temp_dir().join(format!(
            "ssdo-{}-{}.spv",
            std::process::id(),
            COUNTER.fetch_add(1, Ordering::Relaxed)
        ));
        std::fs::write(&file, bytemuck_words(words))
            .map_err(|e| format!("{}: {e}", file.display()))?;
        let out = Command::new(&self.path)
            .arg("--target-env")
            .arg(target.env())
            .arg(&file)
            .output();
        let _ = std::fs::remove_file(&file);
        let out = out.map_err(|e| format!("running {}: {e}", self.path.display()))?;
        if out.status.success() {
            Ok(())
        } else {
            let mut msg = String::from_utf8_lossy(&out.stderr).into_owned();
            msg.push_str(&String::from_utf8_lossy(&out.stdout));
            Err(msg.trim().to_string())
        }
    }
}

/// SPIR-V words as little-endian bytes (the file format).
pub fn bytemuck_words(words: &[u32]) -> Vec<u8> {
    words.iter().flat_map(|w| w.to_le_bytes()).collect()
}
