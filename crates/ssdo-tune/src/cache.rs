//! The measurement cache: JSON lines, one measurement a line, each carrying the format
//! version and a key of everything the measurement depends on (adapter, driver, backend,
//! the shader code's hash, the scene's content hash, view, size, settings, repeats).
//!
//! Lines are appended and flushed one at a time, so an interrupted run loses at most the
//! measurement in flight; on load a line that does not parse (a truncated last line, a
//! corrupt one) is reported and skipped, a line of another format version is skipped, and
//! an entry whose shader code changed never matches (its key holds the old code's hash).

use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, HashMap};
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// The cache format's version; bump it when a field's meaning changes. 2 (2026-12-24): the
/// truth's final colour stands on the G-buffer's stored direct colour, so every FLIP and
/// RMSE measured before is against another truth.
pub const FORMAT_VERSION: u32 = 2;

/// Everything a measurement depends on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Key {
    /// Adapter name.
    pub adapter: String,
    /// Driver name and version.
    pub driver: String,
    /// Backend (vulkan, metal, dx12, gl).
    pub backend: String,
    /// Hash of the candidate's generated code (every module, comments aside); `none` for
    /// the baseline.
    pub code: String,
    /// The variant's name (for reports; the code hash is what matches).
    pub variant: String,
    /// Settings by name.
    pub settings: BTreeMap<String, f32>,
    /// Scene name.
    pub scene: String,
    /// Hash of the scene's content.
    pub scene_hash: String,
    /// Camera view.
    pub view: String,
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
    /// Timed runs (0: not timed, error only).
    pub repeats: u32,
}

impl Key {
    /// The key as one canonical string (fields in declaration order, settings sorted).
    pub fn canonical(&self) -> String {
        serde_json::to_string(self).expect("a key serialises")
    }
}

/// Why a measurement failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FailureKind {
    /// Code generation or pipeline creation failed.
    Build,
    /// naga or the driver rejected the module.
    Validation,
    /// Encoding, submission or readback failed.
    Run,
    /// It took longer than the limit.
    Timeout,
    /// The output disagrees with the variant's own f64 reference.
    Reference,
}

impl FailureKind {
    /// The name as written.
    pub fn token(self) -> &'static str {
        match self {
            FailureKind::Build => "build",
            FailureKind::Validation => "validation",
            FailureKind::Run => "run",
            FailureKind::Timeout => "timeout",
            FailureKind::Reference => "reference",
        }
    }
}

/// The check against the variant's f64 reference.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ReferenceGate {
    /// RMS difference over every channel.
    pub rms: f64,
    /// Whether it lies within the bounds of the variant's GPU test.
    pub ok: bool,
}

/// What a measurement found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum Outcome {
    /// Measured.
    Ok {
        /// Mean final-colour FLIP against the truth.
        flip: f64,
        /// Final-colour linear RMSE.
        rmse: f64,
        /// Median GPU time (ms) over the timed runs (`None`: not timed).
        gpu_ms: Option<f64>,
        /// The baseline variant's median in the same runs.
        baseline_ms: Option<f64>,
        /// Median over the runs of this candidate's time over the baseline's in the same run.
        paired_ratio: Option<f64>,
        /// Each timed run (ms).
        #[serde(default)]
        runs_ms: Vec<f64>,
        /// Seconds spent building the passes (0 when they were already built).
        build_s: f64,
        /// The f64 reference check (`None`: not run here, or no reference).
        reference: Option<ReferenceGate>,
    },
    /// Failed; the reason is kept so the candidate is not tried again.
    Failed {
        /// What failed.
        kind: FailureKind,
        /// The error.
        message: String,
    },
}

/// One line of the cache.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Record {
    /// [`FORMAT_VERSION`].
    pub v: u32,
    /// What was measured.
    pub key: Key,
    /// What it found.
    pub outcome: Outcome,
    /// Seconds since the Unix epoch.
    pub at: u64,
}

/// A line that could not be used.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BadLine {
    /// 1-based line number.
    pub line: usize,
    /// Why.
    pub reason: String,
}

/// What loading a cache found.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct LoadReport {
    /// Lines read.
    pub lines: usize,
    /// Records kept.
    pub records: usize,
    /// Lines that did not parse.
    pub bad: Vec<BadLine>,
    /// Records of another format version.
    pub other_version: usize,
    /// Records whose key appeared before (the first is kept).
    pub duplicates: usize,
}

impl LoadReport {
    /// One sentence per problem, for the user.
    pub fn warnings(&self, path: &Path) -> Vec<String> {
        let mut w: Vec<String> = self
            .bad
            .iter()
            .map(|b| format!("{}:{}: skipped: {}", path.display(), b.line, b.reason))
            .collect();
        if self.other_version > 0 {
            w.push(format!(
                "{}: skipped {} records of another format version (this is {FORMAT_VERSION})",
                path.display(),
                self.other_version
            ));
        }
        if self.duplicates > 0 {
            w.push(format!(
                "{}: {} repeated keys (the first of each is kept)",
                path.display(),
                self.duplicates
            ));
        }
        w
    }
}

/// An error opening or writing the cache.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {source}")]
pub struct CacheError {
    /// The file.
    pub path: PathBuf,
    /// The I/O error.
    pub source: std::io::Error,
}

/// Parses cache text: the records in file order (first of each key) and what was wrong.
pub fn parse(text: &str) -> (Vec<Record>, LoadReport) {
    let mut report = LoadReport::default();
    let mut seen = std::collections::HashSet::new();
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        report.lines += 1;
        if line.trim().is_empty() {
            continue;
        }
        // The version first, so a newer format is reported as such, not as corrupt.
        let value: serde_json::Value = match serde_json::from_str(line) {
            Ok(v) => v,
            Err(e) => {
                report.bad.push(BadLine {
                    line: i + 1,
                    reason: format!("not JSON ({e})"),
                });
                continue;
            }
        };
        if value.get("v").and_then(|v| v.as_u64()) != Some(FORMAT_VERSION as u64) {
            report.other_version += 1;
            continue;
        }
        match serde_json::from_value::<Record>(value) {
            Ok(r) => {
                if seen.insert(r.key.canonical()) {
                    out.push(r);
                } else {
                    report.duplicates += 1;
                }
            }
            Err(e) => report.bad.push(BadLine {
                line: i + 1,
                reason: format!("not a measurement ({e})"),
            }),
        }
    }
    report.records = out.len();
    (out, report)
}

/// An open cache: its records by canonical key, appending new ones to the file.
pub struct Cache {
    path: PathBuf,
    by_key: HashMap<String, Record>,
    file: File,
    /// What loading found.
    pub report: LoadReport,
    appended: usize,
}

impl Cache {
    /// Opens (creating) the cache at `path`.
    pub fn open(path: &Path) -> Result<Cache, CacheError> {
        let err = |source| CacheError {
            path: path.to_path_buf(),
            source,
        };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(err)?;
        }
        let mut file = OpenOptions::new()
            .create(true)
            .read(true)
            .append(true)
            .open(path)
            .map_err(err)?;
        let mut bytes = Vec::new();
        BufReader::new(&file).read_to_end(&mut bytes).map_err(err)?;
        let text = String::from_utf8_lossy(&bytes);
        let (records, report) = parse(&text);
        // A truncated last line: end it, so the next record starts a line of its own.
        if bytes.last().is_some_and(|b| *b != b'\n') {
            file.seek(SeekFrom::End(0)).map_err(err)?;
            file.write_all(b"\n").map_err(err)?;
        }
        let by_key = records
            .into_iter()
            .map(|r| (r.key.canonical(), r))
            .collect();
        Ok(Cache {
            path: path.to_path_buf(),
            by_key,
            file,
            report,
            appended: 0,
        })
    }

    /// The cache file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The record of `key`, if measured.
    pub fn get(&self, key: &Key) -> Option<&Record> {
        self.by_key.get(&key.canonical())
    }

    /// Every record.
    pub fn records(&self) -> impl Iterator<Item = &Record> {
        self.by_key.values()
    }

    /// Records appended by this process.
    pub fn appended(&self) -> usize {
        self.appended
    }

    /// Appends a measurement (one line, flushed) and keeps it.
    pub fn put(&mut self, key: Key, outcome: Outcome) -> Result<&Record, CacheError> {
        let record = Record {
            v: FORMAT_VERSION,
            key,
            outcome,
            at: std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs()),
        };
        let mut line = serde_json::to_string(&record).expect("a record serialises");
        line.push('\n');
        let err = |source| CacheError {
            path: self.path.clone(),
            source,
        };
        // One write call per line, so a crash leaves whole lines and at most one torn one.
        self.file.write_all(line.as_bytes()).map_err(err)?;
        self.file.flush().map_err(err)?;
        self.appended += 1;
        let k = record.key.canonical();
        self.by_key.insert(k.clone(), record);
        Ok(&self.by_key[&k])
    }
}

/// Reads the records of a cache file (for `merge` and reports), with what was wrong.
pub fn read(path: &Path) -> Result<(Vec<Record>, LoadReport), CacheError> {
    let file = File::open(path).map_err(|source| CacheError {
        path: path.to_path_buf(),
        source,
    })?;
    let mut text = String::new();
    for line in BufReader::new(file).split(b'\n') {
        let line = line.map_err(|source| CacheError {
            path: path.to_path_buf(),
            source,
        })?;
        text.push_str(&String::from_utf8_lossy(&line));
        text.push('\n');
    }
    Ok(parse(&text))
}

/// What a merge did.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct MergeReport {
    /// Records written.
    pub records: usize,
    /// Keys found in more than one input (the first is kept).
    pub duplicates: usize,
    /// Records per adapter (adapters never mix: the adapter is part of every key).
    pub per_adapter: BTreeMap<String, usize>,
}

/// Joins `inputs` into one cache at `out` (written whole, then renamed into place). Each
/// input's problems are returned for the user; a missing input is an error.
pub fn merge(inputs: &[PathBuf], out: &Path) -> Result<(MergeReport, Vec<String>), CacheError> {
    let mut warnings = Vec::new();
    let mut seen = std::collections::HashSet::new();
    let mut text = String::new();
    let mut report = MergeReport::default();
    for p in inputs {
        let (records, r) = read(p)?;
        warnings.extend(r.warnings(p));
        for rec in records {
            if !seen.insert(rec.key.canonical()) {
                report.duplicates += 1;
                continue;
            }
            *report
                .per_adapter
                .entry(rec.key.adapter.clone())
                .or_default() += 1;
            report.records += 1;
            text.push_str(&serde_json::to_string(&rec).expect("a record serialises"));
            text.push('\n');
        }
    }
    let err = |source| CacheError {
        path: out.to_path_buf(),
        source,
    };
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(err)?;
    }
    let mut tmp = out.as_os_str().to_owned();
    tmp.push(".partial");
    std::fs::write(&tmp, text).map_err(err)?;
    std::fs::rename(&tmp, out).map_err(err)?;
    Ok((report, warnings))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(i: u32, adapter: &str) -> Key {
        Key {
            adapter: adapter.into(),
            driver: "d".into(),
            backend: "vulkan".into(),
            code: format!("c{i}"),
            variant: format!("v{i}"),
            settings: BTreeMap::from([("radius_scale".into(), 0.5 + i as f32)]),
            scene: "cornell".into(),
            scene_hash: "h".into(),
            view: "main".into(),
            width: 32,
            height: 18,
            repeats: 3,
        }
    }

    fn ok(flip: f64) -> Outcome {
        Outcome::Ok {
            flip,
            rmse: flip / 2.0,
            gpu_ms: Some(1.0),
            baseline_ms: Some(2.0),
            paired_ratio: Some(0.5),
            runs_ms: vec![1.0, 1.1],
            build_s: 0.1,
            reference: Some(ReferenceGate {
                rms: 1e-4,
                ok: true,
            }),
        }
    }

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("ssdo-cache-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d.join("cache.jsonl")
    }

    #[test]
    fn records_survive_reopening_and_bad_lines_are_reported_and_skipped() {
        let path = tmp("reopen");
        {
            let mut c = Cache::open(&path).unwrap();
            for i in 0..4 {
                c.put(key(i, "gpu"), ok(0.1 * i as f64)).unwrap();
            }
            c.put(
                key(9, "gpu"),
                Outcome::Failed {
                    kind: FailureKind::Build,
                    message: "no".into(),
                },
            )
            .unwrap();
        }
        // Corrupt line 2 and cut the last line in half.
        let text = std::fs::read_to_string(&path).unwrap();
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        lines[1] = "{\"v\":1,\"key\":garbage".into();
        let last = lines.pop().unwrap();
        let mut broken = lines.join("\n");
        broken.push('\n');
        broken.push_str(&last[..last.len() / 2]);
        std::fs::write(&path, broken).unwrap();
        let mut c = Cache::open(&path).unwrap();
        assert_eq!(c.report.records, 3);
        let bad: Vec<usize> = c.report.bad.iter().map(|b| b.line).collect();
        assert_eq!(bad, vec![2, 5]);
        assert!(c.get(&key(0, "gpu")).is_some());
        assert!(c.get(&key(1, "gpu")).is_none(), "the corrupt line is gone");
        assert!(c.get(&key(0, "other")).is_none(), "adapters never mix");
        // New records go on lines of their own after the torn one.
        c.put(key(1, "gpu"), ok(0.3)).unwrap();
        drop(c);
        let c = Cache::open(&path).unwrap();
        assert_eq!(c.report.records, 4);
        assert_eq!(c.report.bad.len(), 2);
        assert!(c.report.warnings(&path)[0].contains(":2: skipped"));
    }

    #[test]
    fn other_versions_are_skipped_and_merges_dedupe() {
        let a = tmp("merge-a");
        let b = a.with_file_name("b.jsonl");
        {
            let mut c = Cache::open(&a).unwrap();
            c.put(key(0, "gpu"), ok(0.1)).unwrap();
            c.put(key(1, "gpu"), ok(0.2)).unwrap();
            let mut d = Cache::open(&b).unwrap();
            d.put(key(1, "gpu"), ok(0.25)).unwrap();
            d.put(key(1, "cpu"), ok(0.3)).unwrap();
        }
        let mut text = std::fs::read_to_string(&b).unwrap();
        text.push_str("{\"v\":99,\"key\":{}}\n");
        std::fs::write(&b, text).unwrap();
        let out = a.with_file_name("m.jsonl");
        let (r, warnings) = merge(&[a.clone(), b.clone()], &out).unwrap();
        assert_eq!(r.records, 3);
        assert_eq!(r.duplicates, 1);
        assert_eq!(r.per_adapter["gpu"], 2);
        assert_eq!(r.per_adapter["cpu"], 1);
        assert!(
            warnings
                .iter()
                .any(|w| w.contains("another format version"))
        );
        let c = Cache::open(&out).unwrap();
        match &c.get(&key(1, "gpu")).unwrap().outcome {
            Outcome::Ok { flip, .. } => assert_eq!(*flip, 0.2, "the first input wins"),
            o => panic!("{o:?}"),
        }
        assert!(merge(&[a.with_file_name("missing.jsonl")], &out).is_err());
    }
}
