//! Finds what the project needs outside Cargo (a Vulkan driver, spirv-val) and installs it
//! with apt where the machine allows it (root and apt-get present), saying what it runs.

use std::path::Path;
use std::process::Command;

/// Debian package and what it provides.
struct Need {
    package: &'static str,
    what: &'static str,
}

const VULKAN: Need = Need {
    package: "mesa-vulkan-drivers",
    what: "a Vulkan driver (Mesa lavapipe)",
};
const SPIRV_TOOLS: Need = Need {
    package: "spirv-tools",
    what: "spirv-val (SPIRV-Tools)",
};

/// Directories where Vulkan loaders look for driver manifests.
const ICD_DIRS: &[&str] = &[
    "/usr/share/vulkan/icd.d",
    "/etc/vulkan/icd.d",
    "/usr/local/share/vulkan/icd.d",
];

fn has_vulkan_driver() -> bool {
    if std::env::var_os("VK_ICD_FILENAMES").is_some()
        || std::env::var_os("VK_DRIVER_FILES").is_some()
    {
        return true;
    }
    let loader = [
        "/usr/lib/x86_64-linux-gnu/libvulkan.so.1",
        "/usr/lib/aarch64-linux-gnu/libvulkan.so.1",
        "/usr/lib/libvulkan.so.1",
        "/usr/lib64/libvulkan.so.1",
    ]
    .iter()
    .any(|p| Path::new(p).exists());
    let icd = ICD_DIRS.iter().any(|d| {
        std::fs::read_dir(d).is_ok_and(|mut e| {
            e.any(|f| f.is_ok_and(|f| f.path().extension().is_some_and(|x| x == "json")))
        })
    });
    loader && icd
}

fn has_spirv_val() -> bool {
    ssdo_codegen::SpirvVal::locate().is_ok()
}

fn is_root() -> bool {
    Command::new("id")
        .arg("-u")
        .output()
        .is_ok_and(|o| String::from_utf8_lossy(&o.stdout).trim() == "0")
}

fn apt_install(packages: &[&str]) -> Result<(), String> {
    let manual = format!(
        "install them with: sudo apt-get update && sudo apt-get install -y {}",
        packages.join(" ")
    );
    if !is_root() || Command::new("apt-get").arg("--version").output().is_err() {
        return Err(format!(
            "missing packages {}; {manual}",
            packages.join(", ")
        ));
    }
    eprintln!(
        "xtask: running `apt-get update` and `apt-get install -y {}`",
        packages.join(" ")
    );
    let update = Command::new("apt-get").args(["update", "-qq"]).status();
    if !update.is_ok_and(|s| s.success()) {
        return Err(format!("apt-get update failed; {manual}"));
    }
    let install = Command::new("apt-get")
        .args(["install", "-y", "-qq", "--no-install-recommends"])
        .args(packages)
        .env("DEBIAN_FRONTEND", "noninteractive")
        .status();
    if !install.is_ok_and(|s| s.success()) {
        return Err(format!("apt-get install failed; {manual}"));
    }
    Ok(())
}

/// Makes sure the requested tools exist, installing what is missing where possible.
pub fn ensure(vulkan: bool, spirv_val: bool) -> Result<(), String> {
    let mut missing = Vec::new();
    if vulkan && !has_vulkan_driver() {
        eprintln!("xtask: no Vulkan driver found; need {}", VULKAN.what);
        missing.push(VULKAN.package);
    }
    if spirv_val && !has_spirv_val() {
        eprintln!("xtask: spirv-val not found; need {}", SPIRV_TOOLS.what);
        missing.push(SPIRV_TOOLS.package);
    }
    if missing.is_empty() {
        return Ok(());
    }
    apt_install(&missing)?;
    if vulkan && !has_vulkan_driver() {
        return Err(format!(
            "{} installed but no Vulkan driver manifest found in {}",
            VULKAN.package,
            ICD_DIRS.join(", ")
        ));
    }
    if spirv_val && !has_spirv_val() {
        return Err(format!(
            "{} installed but spirv-val is still not on PATH",
            SPIRV_TOOLS.package
        ));
    }
    Ok(())
}

/// spirv-val for the `--external` methods a user runs after the demo: installed where the
/// machine allows it; elsewhere a warning, since the external loader then validates with naga
/// alone (and says so once).
pub fn try_spirv_val() {
    if let Err(e) = ensure(false, true) {
        eprintln!(
            "xtask: warning: {e}; `--external` shaders will be validated by naga only, not spirv-val"
        );
    }
}
