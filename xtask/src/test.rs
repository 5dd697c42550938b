//! `cargo xtask test`: the steps of the test command, each timed, and at the end the ten
//! slowest tests and the peak memory, so that growth is seen.
//!
//! The slowest tests: each GPU test on each adapter (the GPU harness writes its wall time
//! to `SSDO_TEST_TIMES`), and every other test binary as a whole (libtest reports no time per
//! test on stable Rust; each binary's `finished in` line is paired with cargo's `Running`
//! line before it). The peak memory: the largest resident set of any process the command ran
//! or waited on, itself included (`getrusage`, as `/usr/bin/time -v` reports it).

use crate::{cargo, codegen, root, validate};
use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::time::Instant;

/// The largest resident set so far, in KiB: this process's or any waited-for descendant's.
fn peak_rss_kib() -> Option<u64> {
    #[cfg(unix)]
    {
        let max = |who| {
            // SAFETY: getrusage writes a plain struct that zeroed memory is a valid value of.
            let mut u: libc::rusage = unsafe { std::mem::zeroed() };
            (unsafe { libc::getrusage(who, &mut u) } == 0).then_some(u.ru_maxrss as u64)
        };
        // Linux reports ru_maxrss in KiB.
        max(libc::RUSAGE_SELF).max(max(libc::RUSAGE_CHILDREN))
    }
    #[cfg(not(unix))]
    None
}

/// What the run measured: each step's wall time and the peak after it, each test's time.
#[derive(Default)]
struct Report {
    steps: Vec<(String, f64, Option<u64>)>,
    tests: Vec<(f64, String)>,
}

impl Report {
    fn step(
        &mut self,
        what: &str,
        f: impl FnOnce(&mut Self) -> Result<(), String>,
    ) -> Result<(), String> {
        eprintln!("xtask: {what}");
        let start = Instant::now();
        let r = f(self);
        self.steps.push((
            what.to_string(),
            start.elapsed().as_secs_f64(),
            peak_rss_kib(),
        ));
        r.map_err(|e| format!("{what}: {e}"))
    }

    fn print(&mut self, total: f64) {
        let gib = |k: u64| k as f64 / (1024.0 * 1024.0);
        eprintln!("\nxtask test: steps");
        let mut before = 0;
        for (what, s, peak) in &self.steps {
            let raised = match peak {
                Some(p) if *p > before => {
                    before = *p;
                    format!("  (peak RSS rose to {:.2} GiB)", gib(*p))
                }
                _ => String::new(),
            };
            eprintln!("  {s:8.1} s  {what}{raised}");
        }
        self.tests.sort_by(|a, b| b.0.total_cmp(&a.0));
        eprintln!(
            "xtask test: the ten slowest tests (GPU tests per adapter; other test binaries whole)"
        );
        for (s, name) in self.tests.iter().take(10) {
            eprintln!("  {s:8.1} s  {name}");
        }
        match peak_rss_kib() {
            Some(k) => eprintln!(
                "xtask test: {total:.0} s in all; peak RSS {:.2} GiB (the largest process: cargo, rustc, a test binary, a GPU test's child)",
                gib(k)
            ),
            None => eprintln!("xtask test: {total:.0} s in all; peak RSS not measured here"),
        }
    }
}

/// Runs `c` with its stdout and stderr passed through line by line, and returns the test
/// binaries it ran with their times (`finished in` paired with the `Running` before it).
fn cargo_test(mut c: Command) -> Result<Vec<(f64, String)>, String> {
    c.stdout(Stdio::piped()).stderr(Stdio::piped());
    let mut child = c.spawn().map_err(|e| e.to_string())?;
    let (tx, rx) = mpsc::channel::<(bool, String)>();
    let mut readers = Vec::new();
    for (is_err, stream) in [
        (
            false,
            child
                .stdout
                .take()
                .map(|s| Box::new(s) as Box<dyn std::io::Read + Send>),
        ),
        (
            true,
            child
                .stderr
                .take()
                .map(|s| Box::new(s) as Box<dyn std::io::Read + Send>),
        ),
    ] {
        let tx = tx.clone();
        let stream = stream.expect("piped");
        readers.push(std::thread::spawn(move || {
            for line in BufReader::new(stream).lines().map_while(Result::ok) {
                let _ = tx.send((is_err, line));
            }
        }));
    }
    drop(tx);
    let mut running = String::new();
    let mut binaries = Vec::new();
    for (is_err, line) in rx {
        if is_err {
            eprintln!("{line}");
        } else {
            println!("{line}");
        }
        let t = line.trim_start();
        if let Some(label) = binary_label(t) {
            running = label;
        } else if let Some(secs) = t
            .strip_prefix("test result:")
            .and_then(|r| r.rsplit_once("finished in "))
            .and_then(|(_, s)| s.trim_end_matches('s').parse::<f64>().ok())
        {
            // The GPU harness's tests are listed one by one, from SSDO_TEST_TIMES.
            if !running.starts_with("gpu/main.rs") {
                let count = t
                    .split(" passed")
                    .next()
                    .and_then(|p| p.rsplit(' ').next())
                    .unwrap_or("?");
                binaries.push((secs, format!("{running} (a test binary: {count} passed)")));
            }
        }
    }
    for r in readers {
        let _ = r.join();
    }
    let status = child.wait().map_err(|e| e.to_string())?;
    if status.success() {
        Ok(binaries)
    } else {
        Err(format!("failed ({status})"))
    }
}

/// The test binary a line of cargo's starts: `Running tests/cli.rs (target/debug/deps/cli-HASH)`
/// is `tests/cli.rs (cli)`, `Running unittests src/lib.rs (.../ssdo_core-HASH)` is
/// `unittests src/lib.rs (ssdo_core)`, `Doc-tests ssdo_core` is `doc tests of ssdo_core`.
fn binary_label(line: &str) -> Option<String> {
    if let Some(krate) = line.strip_prefix("Doc-tests ") {
        return Some(format!("doc tests of {krate}"));
    }
    let rest = line.strip_prefix("Running ")?;
    let (what, path) = rest.split_once(" (").unwrap_or((rest, ""));
    let file = path.trim_end_matches(')').rsplit('/').next().unwrap_or("");
    Some(match file.rsplit_once('-') {
        Some((bin, _hash)) => format!("{what} ({bin})"),
        None => what.to_string(),
    })
}

/// Reads the GPU harness's times: `seconds<TAB>name` per line.
fn gpu_times(path: &std::path::Path) -> Vec<(f64, String)> {
    std::fs::read_to_string(path)
        .unwrap_or_default()
        .lines()
        .filter_map(|l| {
            let (s, n) = l.split_once('\t')?;
            Some((s.parse().ok()?, format!("gpu: {n}")))
        })
        .collect()
}

fn status(mut c: Command) -> Result<(), String> {
    let s = c.status().map_err(|e| e.to_string())?;
    if s.success() {
        Ok(())
    } else {
        Err(format!("failed ({s})"))
    }
}

/// The test command's steps (after provisioning), then the report.
pub fn run(args: &[String]) -> Result<(), String> {
    let start = Instant::now();
    let times = root().join("target").join("gpu-test-times.tsv");
    let _ = std::fs::remove_file(&times);
    let mut report = Report::default();
    let result = steps(&mut report, args, &times);
    report.tests.extend(gpu_times(&times));
    report.print(start.elapsed().as_secs_f64());
    result
}

fn steps(report: &mut Report, args: &[String], times: &std::path::Path) -> Result<(), String> {
    report.step("cargo xtask codegen --check (shaders/ is fresh)", |_| {
        codegen::run(true)
    })?;
    report.step(
        "cargo xtask validate (the whole space: naga and spirv-val)",
        |_| validate::run(None),
    )?;
    report.step(
        "cargo test --workspace (SSDO_REQUIRE_ADAPTER=1: GPU tests fail without an adapter)",
        |r| {
            let mut c = cargo();
            c.args(["test", "--workspace"])
                .args(args)
                .env("SSDO_REQUIRE_ADAPTER", "1")
                .env("SSDO_TEST_TIMES", times);
            r.tests.extend(cargo_test(c)?);
            Ok(())
        },
    )?;
    // Speed: every preset's paired ratio to the yardstick against the recorded baseline.
    report.step(
        "cargo xtask bench --check (every preset against the baseline)",
        |_| crate::bench_check::run(false, &[]),
    )?;
    // The pass library on its own: no `generate` feature, so no tera in the build (its
    // `cargo tree` is checked, library and test build); the defaults run from the modules
    // compiled in from shaders/, and a variant outside them is refused by name. Only
    // ssdo-codegen, ssdo-wgpu and the test compile here: the `workspace-hack` dev-dependency
    // holds every other crate at the workspace's features, so their builds are shared.
    report.step(
        "cargo test -p ssdo-wgpu --test prebuilt (the library without tera)",
        |r| {
            let mut c = cargo();
            c.args(["test", "-p", "ssdo-wgpu", "--test", "prebuilt"])
                .env("SSDO_REQUIRE_ADAPTER", "1");
            r.tests.extend(cargo_test(c)?);
            Ok(())
        },
    )?;
    // Every intra-doc link resolves (the public items' docs are part of the interface).
    report.step(
        "cargo doc --no-deps --workspace (RUSTDOCFLAGS=-D warnings)",
        |_| {
            let mut c = cargo();
            c.args(["doc", "--no-deps", "--workspace"])
                .env("RUSTDOCFLAGS", "-D warnings");
            status(c)
        },
    )?;
    // Lints: the workspace is clippy-clean, tests and tools included.
    report.step(
        "cargo clippy --workspace --all-targets (-D warnings)",
        |_| {
            let mut probe = cargo();
            probe.args(["clippy", "--version"]);
            if !probe.output().is_ok_and(|o| o.status.success()) {
                return Err(
                    "clippy is not installed for this toolchain: run `rustup component add clippy`"
                        .into(),
                );
            }
            let mut c = cargo();
            c.args([
                "clippy",
                "--workspace",
                "--all-targets",
                "--",
                "-D",
                "warnings",
            ]);
            status(c)
        },
    )
}

#[cfg(test)]
mod tests {
    #[test]
    fn cargo_lines_name_their_binary() {
        let l = |s| super::binary_label(s);
        assert_eq!(
            l("Running unittests src/lib.rs (target/debug/deps/ssdo_core-20cecae9daa70d31)"),
            Some("unittests src/lib.rs (ssdo_core)".into())
        );
        assert_eq!(
            l("Running gpu/main.rs (target/debug/deps/gpu-9b7277801115bd9a)"),
            Some("gpu/main.rs (gpu)".into())
        );
        assert_eq!(
            l("Doc-tests ssdo_core"),
            Some("doc tests of ssdo_core".into())
        );
        assert_eq!(l("test result: ok. 3 passed"), None);
    }

    /// Each third-party crate's features (`name version` to the sets `cargo tree` prints).
    fn features(args: &[&str]) -> std::collections::BTreeMap<String, Vec<String>> {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let out = std::process::Command::new(cargo)
            .arg("tree")
            .args(args)
            .args(["-f", "{p} {f}", "--prefix", "none"])
            .current_dir(crate::root())
            .output()
            .expect("cargo tree runs");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let mut map = std::collections::BTreeMap::<String, Vec<String>>::new();
        for line in String::from_utf8_lossy(&out.stdout).lines() {
            let mut words = line.split(' ');
            let (Some(name), Some(version)) = (words.next(), words.next()) else {
                continue;
            };
            let rest: Vec<&str> = words.filter(|w| *w != "(*)").collect();
            // The workspace's own crates (`name vX (/path) features`) may differ.
            if rest.first().is_some_and(|w| w.starts_with('(')) || name == "workspace-hack" {
                continue;
            }
            let set = map.entry(format!("{name} {version}")).or_default();
            let f = rest.join(" ");
            if !set.contains(&f) {
                set.push(f);
                set.sort();
            }
        }
        map
    }

    /// The commands `cargo xtask test` runs besides `cargo test --workspace` (xtask itself, the
    /// CLI for `bench --check`, ssdo-wgpu's own test) build every third-party crate with the
    /// features the workspace's test build gives it, so none is compiled twice: a crate that
    /// differs belongs in `crates/workspace-hack/Cargo.toml` at the workspace's features.
    #[test]
    fn every_command_builds_each_dependency_once() {
        let ws = features(&["--workspace", "-e", "normal,build,dev"]);
        let mut differ = Vec::new();
        for (pkg, edges) in [
            ("xtask", "normal,build"),
            ("ssdo-cli", "normal,build"),
            ("ssdo-wgpu", "normal,build,dev"),
        ] {
            for (krate, f) in features(&["-p", pkg, "-e", edges]) {
                if ws.get(&krate) != Some(&f) {
                    differ.push(format!(
                        "{pkg}: {krate} {f:?}, workspace {:?}",
                        ws.get(&krate)
                    ));
                }
            }
        }
        assert!(differ.is_empty(), "built twice:\n{}", differ.join("\n"));
    }
}
