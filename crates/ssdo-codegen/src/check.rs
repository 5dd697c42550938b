//! One variant through the whole pipeline: render, naga, SPIR-V for each target, spirv-val.

use crate::error::CodegenError;
use crate::render::{Module, render};
use crate::spirv::{validate, write};
use crate::spirv_val::{SpirvTarget, SpirvVal};
use serde::Serialize;
use sha2::{Digest, Sha256};
use ssdo_core::Variant;

/// The outcome of one module.
#[derive(Debug, Clone, Serialize)]
pub struct ModuleReport {
    /// Pass name.
    pub pass: &'static str,
    /// SHA-256 of the WGSL text, first 16 hex digits.
    pub wgsl_hash: String,
    /// [`code_hash`] of the WGSL: equal for modules that differ only in their comments (the
    /// first line names the variant), so equal code is checked once.
    pub code_hash: String,
    /// `Ok` when naga parsed and validated it.
    pub naga: Result<(), String>,
    /// spirv-val on SPIR-V 1.6 for Vulkan 1.3 (`None` when spirv-val was not run).
    pub vulkan1_3: Option<Result<(), String>>,
    /// spirv-val on the oldest target the module can run on (Vulkan 1.0, or 1.1 with subgroups).
    pub baseline: Option<(SpirvTarget, Result<(), String>)>,
}

impl ModuleReport {
    /// Whether every check that ran passed.
    pub fn passed(&self) -> bool {
        self.naga.is_ok()
            && self.vulkan1_3.as_ref().is_none_or(|r| r.is_ok())
            && self.baseline.as_ref().is_none_or(|(_, r)| r.is_ok())
    }
}

/// The outcome of one variant.
#[derive(Debug, Clone, Serialize)]
pub struct VariantReport {
    /// Variant name.
    pub name: String,
    /// One entry per pass, or the render/refusal error.
    pub modules: Result<Vec<ModuleReport>, String>,
}

impl VariantReport {
    /// Whether naga accepted every module.
    pub fn naga_passed(&self) -> bool {
        self.modules
            .as_ref()
            .is_ok_and(|m| m.iter().all(|m| m.naga.is_ok()))
    }

    /// Whether spirv-val accepted every module on every target it ran on.
    pub fn spirv_val_passed(&self) -> bool {
        self.modules.as_ref().is_ok_and(|m| {
            m.iter().all(|m| {
                matches!(m.vulkan1_3, Some(Ok(()))) && matches!(m.baseline, Some((_, Ok(()))))
            })
        })
    }
}

/// First 16 hex digits of the SHA-256 of a text.
pub fn short_hash(text: &str) -> String {
    Sha256::digest(text.as_bytes())[..8]
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// [`short_hash`] of a module's code: every `//` comment cut (WGSL has no string literals),
/// indentation, trailing space and blank lines dropped. Two variants whose pass generates the same code
/// share one hash however their names differ.
pub fn code_hash(wgsl: &str) -> String {
    let code: Vec<&str> = wgsl
        .lines()
        .map(|l| l.find("//").map_or(l, |i| &l[..i]).trim())
        .filter(|l| !l.is_empty())
        .collect();
    short_hash(&code.join("\n"))
}

/// SPIR-V of a module for a target, after naga validation.
pub fn spirv_for(m: &Module, target: SpirvTarget) -> Result<Vec<u32>, CodegenError> {
    write(m, &validate(m)?, target)
}

/// Checks one module: naga, then SPIR-V and spirv-val for Vulkan 1.3 and the baseline.
pub fn check_module(m: &Module, spirv_val: Option<&SpirvVal>) -> ModuleReport {
    let wgsl_hash = short_hash(&m.wgsl);
    let code_hash = code_hash(&m.wgsl);
    let validated = match validate(m) {
        Ok(v) => v,
        Err(e) => {
            return ModuleReport {
                pass: m.pass,
                wgsl_hash,
                code_hash,
                naga: Err(e.to_string()),
                vulkan1_3: None,
                baseline: None,
            };
        }
    };
    let run = |target: SpirvTarget| -> Result<(), String> {
        let words = write(m, &validated, target).map_err(|e| e.to_string())?;
        spirv_val
            .expect("checked by caller")
            .validate(&words, target)
    };
    let (vulkan1_3, baseline) = match spirv_val {
        None => (None, None),
        Some(_) => {
            let base = SpirvTarget::baseline(m.subgroups);
            (Some(run(SpirvTarget::Vulkan1_3)), Some((base, run(base))))
        }
    };
    ModuleReport {
        pass: m.pass,
        wgsl_hash,
        code_hash,
        naga: Ok(()),
        vulkan1_3,
        baseline,
    }
}

/// Renders and checks every pass of a variant.
pub fn check_variant(v: &Variant, spirv_val: Option<&SpirvVal>) -> VariantReport {
    VariantReport {
        name: v.name(),
        modules: render(v)
            .map(|mods| mods.iter().map(|m| check_module(m, spirv_val)).collect())
            .map_err(|e| e.to_string()),
    }
}

/// Checks many variants on a rayon pool of `threads` threads (on the calling thread without
/// the `generate` feature, which brings rayon), checking each distinct module
/// once: keyed by [`code_hash`], so a pass whose code is the same in many variants (the serial
/// column pass of every SAT shape) is checked once (a module two threads meet at once may be
/// checked twice; the reports agree). `progress(done, total)` is called as variants finish.
/// Reports come back in the order of `variants`.
pub fn check_all(
    variants: &[Variant],
    spirv_val: Option<&SpirvVal>,
    threads: usize,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Vec<VariantReport> {
    use std::collections::HashMap;
    use std::sync::Mutex;
    use std::sync::atomic::{AtomicUsize, Ordering};

    let cache: Mutex<HashMap<String, ModuleReport>> = Mutex::new(HashMap::new());
    let done = AtomicUsize::new(0);
    let check = |v: &Variant| {
        let modules = render(v).map_err(|e| e.to_string()).map(|mods| {
            mods.iter()
                .map(|m| {
                    let key = code_hash(&m.wgsl);
                    let cached = cache
                        .lock()
                        .unwrap_or_else(|e| e.into_inner())
                        .get(&key)
                        .cloned();
                    if let Some(r) = cached {
                        // The cached report, under this module's own pass name.
                        return ModuleReport {
                            pass: m.pass,
                            wgsl_hash: short_hash(&m.wgsl),
                            ..r
                        };
                    }
                    let r = check_module(m, spirv_val);
                    cache
                        .lock()
                        .unwrap_or_else(|e| e.into_inner())
                        .insert(key, r.clone());
                    r
                })
                .collect()
        });
        progress(done.fetch_add(1, Ordering::Relaxed) + 1, variants.len());
        VariantReport {
            name: v.name(),
            modules,
        }
    };
    #[cfg(feature = "generate")]
    {
        use rayon::prelude::*;
        if let Ok(pool) = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.max(1))
            .build()
        {
            return pool.install(|| variants.par_iter().map(check).collect());
        }
    }
    // No pool (no `generate` feature, or threads could not be spawned): this thread.
    let _ = threads;
    variants.iter().map(check).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use ssdo_core::{SatVariant, Variant};

    #[test]
    fn code_hash_sees_through_names_but_not_code() {
        // The serial column pass does not depend on the tile: the same code under two names.
        let a = SatVariant::default();
        let b = SatVariant { tile: 128, ..a };
        let (ma, mb) = (
            render(&Variant::Sat(a)).unwrap(),
            render(&Variant::Sat(b)).unwrap(),
        );
        assert_ne!(ma[1].wgsl, mb[1].wgsl, "the names differ");
        assert_eq!(code_hash(&ma[1].wgsl), code_hash(&mb[1].wgsl));
        // Their row passes differ in code (the tile constant), so their hashes differ.
        assert_ne!(code_hash(&ma[0].wgsl), code_hash(&mb[0].wgsl));
        assert_eq!(code_hash("x // a\n\n  y  \n"), code_hash("x\ny // b"));
    }

    #[test]
    fn check_all_checks_shared_code_once_and_reports_it_per_variant() {
        let a = SatVariant::default();
        let vs = [Variant::Sat(a), Variant::Sat(SatVariant { tile: 128, ..a })];
        let reports = check_all(&vs, None, 2, &|_, _| {});
        let cols: Vec<&ModuleReport> = reports
            .iter()
            .map(|r| &r.modules.as_ref().unwrap()[1])
            .collect();
        assert_eq!(cols[0].code_hash, cols[1].code_hash);
        assert_ne!(cols[0].wgsl_hash, cols[1].wgsl_hash);
        assert!(reports.iter().all(|r| r.naga_passed()));
    }
}
