//! Splitting one sweep over machines: `--shard K/N`, or the index a batch scheduler gives
//! each task (Kubernetes Indexed Jobs: `JOB_COMPLETION_INDEX`; Slurm job arrays:
//! `SLURM_ARRAY_TASK_ID` with `SLURM_ARRAY_TASK_COUNT`). A candidate's shard depends only on
//! its id, so every task agrees on the split without talking to the others.

use sha2::{Digest, Sha256};

/// Shard `index` of `count` (0-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Shard {
    /// This task's share, `0..count`.
    pub index: u32,
    /// Number of shares.
    pub count: u32,
}

impl Shard {
    /// Whether the candidate with `id` belongs to this shard.
    pub fn holds(&self, id: &str) -> bool {
        let h = Sha256::digest(id.as_bytes());
        let x = u64::from_le_bytes(h[..8].try_into().expect("8 bytes"));
        (x % self.count as u64) as u32 == self.index
    }

    /// Parses `K/N` (0-based K below N).
    pub fn parse(s: &str) -> Result<Shard, String> {
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| format!("--shard `{s}`: must be K/N, e.g. 0/4 (K counts from 0)"))?;
        let num = |t: &str| {
            t.trim()
                .parse::<u32>()
                .map_err(|_| format!("--shard `{s}`: `{t}` is not a whole number"))
        };
        Shard::new(num(k)?, num(n)?).map_err(|e| format!("--shard `{s}`: {e}"))
    }

    /// Checks `index < count` and `count >= 1`.
    pub fn new(index: u32, count: u32) -> Result<Shard, String> {
        if count == 0 {
            return Err("the shard count must be at least 1".into());
        }
        if index >= count {
            return Err(format!(
                "shard index {index} is not below the count {count} (indices count from 0)"
            ));
        }
        Ok(Shard { index, count })
    }

    /// The shard from `--shard` if given, else from a scheduler's environment (read through
    /// `env`), else none. Returns where it came from too.
    pub fn resolve(
        arg: Option<&str>,
        env: impl Fn(&str) -> Option<String>,
    ) -> Result<Option<(Shard, &'static str)>, String> {
        if let Some(a) = arg {
            return Shard::parse(a).map(|s| Some((s, "--shard")));
        }
        let num = |name: &str| -> Result<Option<u32>, String> {
            env(name)
                .map(|v| {
                    v.trim()
                        .parse::<u32>()
                        .map_err(|_| format!("{name}=`{v}` is not a whole number"))
                })
                .transpose()
        };
        if let Some(id) = num("SLURM_ARRAY_TASK_ID")? {
            let count = num("SLURM_ARRAY_TASK_COUNT")?.ok_or(
                "SLURM_ARRAY_TASK_ID is set but SLURM_ARRAY_TASK_COUNT is not".to_string(),
            )?;
            // Arrays may start at any index (`--array=1-8`): count from the first.
            let min = num("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let index = id.checked_sub(min).ok_or(format!(
                "SLURM_ARRAY_TASK_ID {id} is below SLURM_ARRAY_TASK_MIN {min}"
            ))?;
            return Shard::new(index, count)
                .map(|s| Some((s, "SLURM_ARRAY_TASK_ID")))
                .map_err(|e| format!("Slurm array: {e}"));
        }
        if let Some(index) = num("JOB_COMPLETION_INDEX")? {
            let count = num("SSDO_SHARDS")?.ok_or(
                "JOB_COMPLETION_INDEX is set but SSDO_SHARDS is not: set it to the Job's \
                 `completions` (docs/tune-indexed-job.yaml does)"
                    .to_string(),
            )?;
            return Shard::new(index, count)
                .map(|s| Some((s, "JOB_COMPLETION_INDEX")))
                .map_err(|e| format!("Indexed Job: {e}"));
        }
        Ok(None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    #[test]
    fn shards_partition_the_ids() {
        let ids: Vec<String> = (0..300)
            .map(|i| format!("ssdo-a-s{i} radius_scale=1"))
            .collect();
        let shards: Vec<Shard> = (0..3).map(|k| Shard::new(k, 3).unwrap()).collect();
        for id in &ids {
            assert_eq!(shards.iter().filter(|s| s.holds(id)).count(), 1, "{id}");
        }
        for s in &shards {
            let n = ids.iter().filter(|id| s.holds(id)).count();
            assert!((60..140).contains(&n), "shard {} holds {n} of 300", s.index);
        }
    }

    #[test]
    fn parse_and_environment() {
        assert_eq!(Shard::parse("1/3").unwrap(), Shard { index: 1, count: 3 });
        assert!(Shard::parse("3/3").unwrap_err().contains("not below"));
        assert!(Shard::parse("1").unwrap_err().contains("K/N"));
        assert!(Shard::parse("a/3").unwrap_err().contains("`a`"));
        let env =
            |m: HashMap<&'static str, &'static str>| move |k: &str| m.get(k).map(|v| v.to_string());
        let slurm = env(HashMap::from([
            ("SLURM_ARRAY_TASK_ID", "5"),
            ("SLURM_ARRAY_TASK_COUNT", "4"),
            ("SLURM_ARRAY_TASK_MIN", "3"),
        ]));
        assert_eq!(
            Shard::resolve(None, slurm).unwrap(),
            Some((Shard { index: 2, count: 4 }, "SLURM_ARRAY_TASK_ID"))
        );
        let k8s = env(HashMap::from([
            ("JOB_COMPLETION_INDEX", "0"),
            ("SSDO_SHARDS", "2"),
        ]));
        assert_eq!(Shard::resolve(None, k8s).unwrap().unwrap().0.count, 2);
        let half = env(HashMap::from([("JOB_COMPLETION_INDEX", "0")]));
        assert!(
            Shard::resolve(None, half)
                .unwrap_err()
                .contains("SSDO_SHARDS")
        );
        assert_eq!(Shard::resolve(None, env(HashMap::new())).unwrap(), None);
        let both = env(HashMap::from([
            ("JOB_COMPLETION_INDEX", "1"),
            ("SSDO_SHARDS", "2"),
        ]));
        assert_eq!(
            Shard::resolve(Some("0/5"), both).unwrap().unwrap().0.count,
            5
        );
    }
}
