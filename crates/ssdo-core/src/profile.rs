//! Tuned profiles: what `ssdo tune` found worth running, per method and time budget (the
//! variant and its settings), as TOML that `ssdo render`, `ssdo bench` and the pass API read.

use crate::method::Method;
use crate::settings::SsdoSettings;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The profile format's version.
pub const PROFILE_VERSION: u32 = 1;

/// One choice: for `method` (or `any`), the variant and settings on its front at `gpu_ms`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ProfileEntry {
    /// `a`, `b`, `c`, `none` or `any` (the front over every method).
    pub method: String,
    /// Measured time (ms, drift-cancelled): the budget this entry needs.
    pub gpu_ms: f64,
    /// Mean final-colour FLIP against the truth over the tuned views.
    pub final_flip: f64,
    /// The variant's name (`none` for no occlusion).
    pub variant: String,
    /// Settings that differ from the method's shipped defaults.
    #[serde(default)]
    pub settings: BTreeMap<String, f32>,
}

/// A tuned profile.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Profile {
    /// [`PROFILE_VERSION`].
    pub version: u32,
    /// Adapter the times were measured on.
    pub adapter: String,
    /// Scenes tuned on.
    pub scenes: Vec<String>,
    /// Image size tuned at.
    pub size: [u32; 2],
    /// The command that made it.
    pub command: String,
    /// Every method's front, then the front over all (`method = "any"`).
    #[serde(rename = "entry")]
    pub entries: Vec<ProfileEntry>,
}

/// A profile that cannot be read or used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProfileError {
    /// Reading or parsing failed.
    #[error("{path}: {reason}")]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// Another format version.
    #[error("{path}: profile version {found}; this build reads version {PROFILE_VERSION}")]
    Version {
        /// The file.
        path: PathBuf,
        /// Its version.
        found: u32,
    },
    /// A setting the profile names is unknown or not finite.
    #[error("{path}: entry {variant}: {reason}")]
    Setting {
        /// The file.
        path: PathBuf,
        /// The entry's variant.
        variant: String,
        /// Why.
        reason: String,
    },
}

impl Profile {
    /// Reads and checks a profile file.
    pub fn load(path: &Path) -> Result<Profile, ProfileError> {
        let read = |reason: String| ProfileError::Read {
            path: path.to_path_buf(),
            reason,
        };
        let text = std::fs::read_to_string(path).map_err(|e| read(e.to_string()))?;
        let p: Profile = toml::from_str(&text).map_err(|e| read(e.to_string()))?;
        if p.version != PROFILE_VERSION {
            return Err(ProfileError::Version {
                path: path.to_path_buf(),
                found: p.version,
            });
        }
        for e in &p.entries {
            e.settings().map_err(|reason| ProfileError::Setting {
                path: path.to_path_buf(),
                variant: e.variant.clone(),
                reason,
            })?;
        }
        Ok(p)
    }

    /// The profile as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a profile serialises")
    }

    /// The most accurate entry of `method` within `budget_ms` (any time when `None`); `None`
    /// when the profile has no entry of that method within the budget.
    pub fn pick(&self, method: &str, budget_ms: Option<f64>) -> Option<&ProfileEntry> {
        self.entries
            .iter()
            .filter(|e| e.method == method)
            .filter(|e| budget_ms.is_none_or(|b| e.gpu_ms <= b))
            .min_by(|a, b| {
                a.final_flip
                    .total_cmp(&b.final_flip)
                    .then(a.gpu_ms.total_cmp(&b.gpu_ms))
            })
    }
}

impl ProfileEntry {
    /// The settings this entry runs with: its method's shipped settings with the entry's
    /// applied (for `none`, A's, which it ignores).
    pub fn settings(&self) -> Result<SsdoSettings, String> {
        let method = match self.variant.get(..7) {
            Some("ssdo-a-") => Method::A,
            Some("ssdo-b-") => Method::B,
            Some("ssdo-c-") => Method::C,
            _ => self.method.parse().unwrap_or(Method::None),
        };
        let mut s = SsdoSettings::for_method(method);
        for (k, v) in &self.settings {
            s.set(k, *v).map_err(|e| e.to_string())?;
        }
        Ok(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn profile() -> Profile {
        let e = |method: &str, ms: f64, flip: f64, variant: &str| ProfileEntry {
            method: method.into(),
            gpu_ms: ms,
            final_flip: flip,
            variant: variant.into(),
            settings: BTreeMap::from([("radius_scale".into(), 0.5)]),
        };
        Profile {
            version: PROFILE_VERSION,
            adapter: "llvmpipe".into(),
            scenes: vec!["cornell".into()],
            size: [320, 180],
            command: "ssdo tune".into(),
            entries: vec![
                e("c", 0.5, 0.05, "ssdo-c-x"),
                e("c", 1.0, 0.04, "ssdo-c-y"),
                e("any", 0.0, 0.06, "none"),
                e("any", 1.0, 0.04, "ssdo-c-y"),
            ],
        }
    }

    #[test]
    fn round_trips_and_picks_by_budget() {
        let p = profile();
        let dir = std::env::temp_dir().join(format!("ssdo-profile-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("p.toml");
        std::fs::write(&path, p.to_toml()).unwrap();
        let q = Profile::load(&path).unwrap();
        assert_eq!(p, q);
        assert_eq!(q.pick("c", None).unwrap().variant, "ssdo-c-y");
        assert_eq!(q.pick("c", Some(0.7)).unwrap().variant, "ssdo-c-x");
        assert!(q.pick("c", Some(0.1)).is_none());
        assert!(q.pick("a", None).is_none());
        let s = q.pick("c", None).unwrap().settings().unwrap();
        assert_eq!(s.radius_scale, 0.5);
        assert_eq!(
            s.edge_threshold,
            SsdoSettings::for_method(Method::C).edge_threshold
        );
        // A bad setting and another version are refused by name.
        let bad = p.to_toml().replace("radius_scale", "radious");
        std::fs::write(&path, bad).unwrap();
        assert!(
            Profile::load(&path)
                .unwrap_err()
                .to_string()
                .contains("radious")
        );
        std::fs::write(&path, p.to_toml().replace("version = 1", "version = 7")).unwrap();
        assert!(matches!(
            Profile::load(&path),
            Err(ProfileError::Version { found: 7, .. })
        ));
        std::fs::write(&path, "entry = 3").unwrap();
        assert!(
            Profile::load(&path)
                .unwrap_err()
                .to_string()
                .contains("p.toml")
        );
    }
}
