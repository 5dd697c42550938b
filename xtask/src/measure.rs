//! `cargo xtask measure`: runs a fixed list of `ssdo` commands, each writing its JSON report
//! to `docs/measurements/NAME.json` with a `measured` record added (date, adapter with its
//! kind, backend and driver, the command line, wall time, exit code), then renders
//! `docs/measurements.md` from every JSON file in that folder. `--render-only` renders
//! without running anything.
//!
//! The binary is the workspace's `ssdo`, built and run as `cargo xtask demo` runs it (`cargo
//! run -p ssdo-cli`, the dev profile: its dependencies are optimised, and the GPU times are the
//! driver's).

use comfy_table::{CellAlignment, Table, presets};
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Instant, SystemTime, UNIX_EPOCH};

/// One command of the list: `ssdo ARGS --json docs/measurements/NAME.json`.
pub struct Run {
    /// The JSON file's stem.
    pub name: &'static str,
    /// What it measures, one line (the rendered section says it under its heading).
    pub what: &'static str,
    /// Arguments of `ssdo`, before `--json FILE`.
    pub args: &'static [&'static str],
}

/// The fixed list. Sizes and repeats are chosen so that the whole list takes about ten
/// minutes on lavapipe (2 CPU cores); on a GPU it takes seconds.
pub const RUNS: &[Run] = &[
    Run {
        name: "bench-cornell-1280x720",
        what: "none and every preset of SSDO-A, B and C (each method's default among them) with the yardstick on the default scene's G-buffer, interleaved; each one's error against its f64 reference",
        args: &[
            "bench",
            "--scene",
            "cornell",
            "--size",
            "1280x720",
            "--quality",
            "all",
            "--warmup",
            "2",
            "--repeats",
            "11",
        ],
    },
    Run {
        name: "bench-sat",
        what: "the SAT sweep over the serial-scan shapes: each once at a 320x180 probe, then the fastest of each storage kind in every precision and input count, 7 runs each",
        args: &[
            "bench",
            "sat",
            "--filter=-serial-",
            "--probe",
            "320x180",
            "--sizes",
            "640x360,1280x720",
            "--keep",
            "2",
        ],
    },
    Run {
        name: "compare-cornell-320x180",
        what: "every method against the ray-traced truth of the default scene's main view",
        args: &[
            "compare",
            "--scene",
            "cornell",
            "--size",
            "320x180",
            "--out",
            "ssdo-out/measure",
        ],
    },
];

fn dir() -> PathBuf {
    crate::root().join("docs").join("measurements")
}

fn doc() -> PathBuf {
    crate::root().join("docs").join("measurements.md")
}

/// `cargo xtask measure [--render-only]`.
pub fn run(render_only: bool, only: Option<&str>) -> Result<(), String> {
    if !render_only {
        let dir = dir();
        std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let adapters = adapters()?;
        for r in RUNS
            .iter()
            .filter(|r| only.is_none_or(|o| r.name.contains(o)))
        {
            measure_one(r, &dir, &adapters)?;
        }
        if only.is_none_or(|o| "presets".contains(o)) {
            crate::presets::run()?;
        }
        // The larger sizes only on their own or with everything (`--only sizes`).
        if only.is_none_or(|o| o == "sizes") {
            crate::presets::run_sizes()?;
        }
        if only.is_none_or(|o| "peers".contains(o)) {
            crate::peers::run()?;
        }
    }
    if render_only {
        crate::presets::render()?;
        crate::peers::render()?;
    }
    let text = render(&dir())?;
    let path = doc();
    std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    eprintln!("xtask: wrote {}", path.display());
    Ok(())
}

/// One adapter as `ssdo adapters` names it.
#[derive(Debug, Clone)]
struct Adapter {
    name: String,
    kind: String,
    backend: String,
    driver: String,
}

/// Every adapter `ssdo adapters` lists: a line `NAME (KIND, BACKEND, driver DRIVER INFO)`
/// before each one's limits (pretty JSON, whose lines start with `{`, `}` or a space).
fn adapters() -> Result<Vec<Adapter>, String> {
    eprintln!("xtask: ssdo adapters");
    let out = crate::ssdo(&["adapters"], &[])
        .output()
        .map_err(|e| format!("ssdo adapters: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "ssdo adapters failed ({}): {}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    Ok(parse_adapters(&String::from_utf8_lossy(&out.stdout)))
}

fn parse_adapters(text: &str) -> Vec<Adapter> {
    text.lines()
        .filter(|l| !l.is_empty() && !l.starts_with(['{', '}', ' ']))
        .filter_map(|l| {
            // The name may hold parentheses itself ("llvmpipe (LLVM 15.0.6, 256 bits)"): the
            // description is the last group that starts with a kind and a backend.
            let open = l.match_indices(" (").map(|(i, _)| i).find(|&i| {
                l[i + 2..]
                    .split(", ")
                    .nth(2)
                    .is_some_and(|d| d.starts_with("driver "))
            })?;
            let inner = l[open + 2..].strip_suffix(')')?;
            let mut parts = inner.splitn(3, ", ");
            Some(Adapter {
                name: l[..open].to_string(),
                kind: parts.next()?.to_string(),
                backend: parts.next()?.to_string(),
                driver: parts.next()?.trim_start_matches("driver ").to_string(),
            })
        })
        .collect()
}

fn measure_one(r: &Run, dir: &Path, adapters: &[Adapter]) -> Result<(), String> {
    let path = dir.join(format!("{}.json", r.name));
    let partial = dir.join(format!("{}.json.partial", r.name));
    let _ = std::fs::remove_file(&partial);
    let mut args: Vec<String> = r.args.iter().map(|s| s.to_string()).collect();
    args.extend(["--json".into(), partial.display().to_string()]);
    let command = format!(
        "ssdo {} --json docs/measurements/{}.json",
        r.args.join(" "),
        r.name
    );
    eprintln!("xtask: {command}");
    let date = utc_now();
    let start = Instant::now();
    let status = crate::ssdo(&[], &args)
        .status()
        .map_err(|e| format!("{command}: {e}"))?;
    let wall_s = start.elapsed().as_secs_f64();
    // `ssdo bench` and `ssdo bench sat` write their JSON before exiting 1 for a result
    // outside its tolerance: such a run is kept, and its exit code shown.
    let text = std::fs::read_to_string(&partial)
        .map_err(|e| format!("{command} ({status}) wrote no JSON: {e}"))?;
    let _ = std::fs::remove_file(&partial);
    let v: Value = serde_json::from_str(&text).map_err(|e| format!("{command}: {e}"))?;
    if !v.is_object() {
        return Err(format!("{command}: the JSON is not an object"));
    }
    let name = adapter_name(&v);
    let adapter = name
        .as_deref()
        .and_then(|n| adapters.iter().find(|a| a.name == n))
        .or(adapters.first());
    let measured = json!({
        "date": date,
        "command": command,
        "what": r.what,
        "wall_s": (wall_s * 10.0).round() / 10.0,
        "exit_code": status.code(),
        "adapter": adapter.map(|a| json!({
            "name": a.name,
            "kind": a.kind,
            "backend": a.backend,
            "driver": a.driver,
        })),
    });
    // Appended to the command's own text, so its fields keep their order.
    let body = text
        .trim_end()
        .strip_suffix('}')
        .expect("an object ends with }")
        .trim_end();
    let sep = if body.ends_with('{') { "" } else { "," };
    let measured = serde_json::to_string_pretty(&measured)
        .expect("serialises")
        .replace('\n', "\n  ");
    let text = format!("{body}{sep}\n  \"measured\": {measured}\n}}\n");
    serde_json::from_str::<Value>(&text).map_err(|e| format!("{command}: {e}"))?;
    std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    eprintln!("xtask: wrote {} ({wall_s:.0} s, {status})", path.display());
    Ok(())
}

/// The adapter a report names: `adapter` at the top, or in its first row.
fn adapter_name(v: &Value) -> Option<String> {
    v["adapter"]
        .as_str()
        .or_else(|| v["rows"][0]["adapter"].as_str())
        .map(String::from)
}

/// Now, in UTC, as `YYYY-MM-DD HH:MM UTC`.
pub(crate) fn utc_now() -> String {
    let secs = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_secs()) as i64;
    let (days, rest) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // Days since 1970-01-01 to a civil date (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02} {:02}:{:02} UTC",
        rest / 3600,
        rest % 3600 / 60
    )
}

/// A Markdown table (comfy-table's Markdown style); columns from `right` on are right-aligned.
fn table(header: &[&str], rows: Vec<Vec<String>>, right: usize) -> String {
    let mut t = Table::new();
    t.load_style(presets::ASCII_MARKDOWN);
    t.set_header(header.to_vec());
    for r in rows {
        t.add_row(r);
    }
    for c in t.column_iter_mut().skip(right) {
        c.set_cell_alignment(CellAlignment::Right);
    }
    // A `|` inside a cell would split it.
    t.to_string() + "\n"
}

fn f(v: &Value, digits: usize) -> String {
    v.as_f64().map_or("-".into(), |x| format!("{x:.digits$}"))
}

fn e(v: &Value) -> String {
    v.as_f64().map_or("-".into(), |x| format!("{x:.1e}"))
}

fn s(v: &Value) -> String {
    match v {
        Value::String(s) => s.clone(),
        Value::Null => "-".into(),
        other => other.to_string(),
    }
}

/// Renders `docs/measurements.md` from every `*.json` in `dir`, in name order.
pub fn render(dir: &Path) -> Result<String, String> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| format!("{}: {e}", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "json"))
        .collect();
    files.sort();
    let mut out = String::new();
    let _ = write!(
        out,
        "# Measurements\n\n\
         Generated by `cargo xtask measure` from the JSON runs in\n\
         [`docs/measurements/`](measurements/) (`cargo xtask measure --render-only` re-renders\n\
         this page without running anything); do not edit by hand. Each section is one run of\n\
         one command, with its date and the adapter it ran on. On a CPU driver (Mesa lavapipe)\n\
         the costs are not a GPU's: barriers are dear and scattered loads cheap, so ratios\n\
         between methods differ from the paper's. A shared machine speeds up and slows down\n\
         between runs: `pair xA` (run-by-run ratios) moves least. A cached truth makes a\n\
         `compare` run's wall time short. Earlier single runs, kept for the record:\n\
         [`history/runs.md`](history/runs.md). Accuracy over every scene and view: [`accuracy.md`](accuracy.md);\n\
         numerical stability: [`stability.md`](stability.md).\n\n"
    );
    if files.is_empty() {
        out.push_str("No runs yet: run `cargo xtask measure`.\n");
    }
    for path in &files {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let v: Value =
            serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
        let stem = path.file_stem().unwrap_or_default().to_string_lossy();
        out.push_str(&section(&stem, &v));
    }
    Ok(out)
}

fn section(stem: &str, v: &Value) -> String {
    let m = &v["measured"];
    let mut out = format!("## {stem}\n\n");
    if let Some(what) = m["what"].as_str() {
        let _ = writeln!(out, "{what}.\n");
    }
    let a = &m["adapter"];
    let adapter = if a.is_object() {
        format!(
            "{} ({}, {}, driver {})",
            s(&a["name"]),
            s(&a["kind"]),
            s(&a["backend"]),
            s(&a["driver"])
        )
    } else {
        adapter_name(v).unwrap_or_else(|| "not recorded".into())
    };
    let _ = writeln!(out, "- date: {}", s(&m["date"]));
    let _ = writeln!(out, "- adapter: {adapter}");
    let _ = writeln!(
        out,
        "- command: {}",
        m["command"]
            .as_str()
            .map_or("not recorded".into(), |c| format!("`{c}`"))
    );
    if let Some(w) = m["wall_s"].as_f64() {
        let _ = writeln!(out, "- wall time: {w:.0} s");
    }
    if let Some(c) = m["exit_code"].as_i64().filter(|c| *c != 0) {
        let _ = writeln!(
            out,
            "- exit code: {c} (a result outside its tolerance: see the tables)"
        );
    }
    out.push('\n');
    let body = if v.get("warmup").is_some() && v["methods"].is_array() {
        bench(v)
    } else if v["rows"].is_array() && v.get("failed").is_some() {
        bench_sat(v)
    } else if v.get("truth_samples").is_some() {
        compare(v)
    } else {
        "(a report of a kind this page does not know how to tabulate; see the JSON)\n\n".into()
    };
    out.push_str(&body);
    out
}

fn bench(v: &Value) -> String {
    let rows = v["methods"].as_array().cloned().unwrap_or_default();
    let timing = rows
        .iter()
        .filter_map(|r| r["timing"].as_str())
        .find(|t| *t != "none")
        .unwrap_or("-");
    let mut out = format!(
        "{} at {}x{}, {} warm-up and {} timed runs, interleaved (the order rotating each run); clock: {timing}. \
         `x A`: ratio of medians to the yardstick `{}` (SSDO-A's Ultra preset); `min xA`: of the fastest runs; `pair xA`: median of the run-by-run ratios. `quality`: the preset class each row ran.\n\n",
        s(&v["scene"]),
        s(&v["width"]),
        s(&v["height"]),
        s(&v["warmup"]),
        s(&v["repeats"]),
        ssdo_core::YARDSTICK
    );
    let body = rows
        .iter()
        .map(|r| {
            vec![
                s(&r["method"]),
                s(&r["quality"]),
                format!("`{}`", s(&r["variant"])),
                s(&r["dispatches"]),
                f(&r["gpu_ms_median"], 2),
                format!("{}..{}", f(&r["gpu_ms_min"], 2), f(&r["gpu_ms_max"], 2)),
                f(&r["ratio_to_a"], 3),
                f(&r["ratio_to_a_min"], 3),
                f(&r["ratio_to_a_paired"], 3),
                f(&r["paper_ratio_to_a"], 2),
                if r["error"].is_object() {
                    format!(
                        "{} / {:.2}%",
                        e(&r["error"]["rms"]),
                        100.0 * r["error"]["outlier_fraction"].as_f64().unwrap_or(0.0)
                    )
                } else {
                    "-".into()
                },
                s(&r["within_tolerance"]),
            ]
        })
        .collect();
    out += &table(
        &[
            "method",
            "quality",
            "variant",
            "dispatches",
            "median ms",
            "min..max ms",
            "x A",
            "min xA",
            "pair xA",
            "paper xA",
            "error rms / outliers",
            "within bounds",
        ],
        body,
        3,
    );
    out += "\nWhere each method's time goes (each dispatch timed in a submission of its own; medians):\n\n";
    let passes = rows
        .iter()
        .flat_map(|r| {
            r["passes"]
                .as_array()
                .cloned()
                .unwrap_or_default()
                .into_iter()
                .map(move |p| vec![s(&r["method"]), s(&p["name"]), f(&p["ms"]["median"], 2)])
        })
        .collect();
    out += &table(&["method", "pass", "median ms"], passes, 2);
    out.push('\n');
    out
}

fn bench_sat(v: &Value) -> String {
    let rows = v["rows"].as_array().cloned().unwrap_or_default();
    let row = |r: &Value| {
        vec![
            format!("`{}`", s(&r["variant"])),
            format!("{}x{}", s(&r["width"]), s(&r["height"])),
            f(&r["gpu_ms"]["median"], 3),
            f(&r["copy_ms"]["median"], 3),
            f(&r["sat_over_copy"], 2),
            e(&r["error"]["max_abs"]),
            e(&r["error"]["max_over_tolerance"]),
            s(&r["timing"]),
        ]
    };
    let header = [
        "variant",
        "size",
        "sat ms",
        "copy ms",
        "÷ copy",
        "max error",
        "error / tolerance",
        "clock",
    ];
    let mut stage1: Vec<&Value> = rows.iter().filter(|r| r["stage"] == 1).collect();
    stage1.sort_by(|a, b| {
        let t = |r: &Value| r["gpu_ms"]["median"].as_f64().unwrap_or(f64::MAX);
        t(a).total_cmp(&t(b))
    });
    let mut out = format!(
        "Stage 1: {} shapes, each run once at the probe size; the ten fastest:\n\n",
        stage1.len()
    );
    out += &table(&header, stage1.iter().take(10).map(|r| row(r)).collect(), 2);
    let mut sizes: Vec<(u64, u64)> = rows
        .iter()
        .filter(|r| r["stage"] == 2)
        .map(|r| {
            (
                r["width"].as_u64().unwrap_or(0),
                r["height"].as_u64().unwrap_or(0),
            )
        })
        .collect();
    sizes.dedup();
    sizes.sort();
    sizes.dedup();
    for (w, h) in sizes {
        let mut at: Vec<&Value> = rows
            .iter()
            .filter(|r| r["stage"] == 2 && r["width"] == w && r["height"] == h)
            .collect();
        at.sort_by(|a, b| {
            let t = |r: &Value| r["gpu_ms"]["median"].as_f64().unwrap_or(f64::MAX);
            t(a).total_cmp(&t(b))
        });
        let _ = write!(
            out,
            "\nStage 2 at {w}x{h}, best first ({} runs each):\n\n",
            at.first().map_or("-".into(), |r| s(&r["gpu_ms"]["runs"]))
        );
        out += &table(&header, at.into_iter().map(row).collect(), 2);
    }
    let failed = v["failed"].as_array().cloned().unwrap_or_default();
    let _ = write!(
        out,
        "\nFailed (not run, or outside the tolerance): {}\n",
        failed.len()
    );
    if !failed.is_empty() {
        out.push('\n');
        out += &table(
            &["variant", "size", "stage", "error"],
            failed
                .iter()
                .map(|r| {
                    vec![
                        format!("`{}`", s(&r["variant"])),
                        format!("{}x{}", s(&r["width"]), s(&r["height"])),
                        s(&r["stage"]),
                        s(&r["error"]).replace('|', "\\|"),
                    ]
                })
                .collect(),
            4,
        );
    }
    out.push('\n');
    out
}

fn compare(v: &Value) -> String {
    let mut out = format!(
        "{}{} at {}x{}, radius {} ({}); truth: {} rays per pixel, visibility noise {} (target {}).\n\n",
        s(&v["scene"]),
        v["view"]
            .as_str()
            .map_or(String::new(), |x| format!(" ({x})")),
        s(&v["width"]),
        s(&v["height"]),
        f(&v["radius"], 4),
        s(&v["radius_source"]),
        s(&v["truth_samples"]),
        f(&v["truth_noise_rms"], 4),
        s(&v["truth_noise_target"]),
    );
    let rows = v["methods"]
        .as_array()
        .cloned()
        .unwrap_or_default()
        .iter()
        .map(|r| {
            vec![
                s(&r["method"]),
                format!("`{}`", s(&r["variant"])),
                f(&r["final_rmse"], 4),
                f(&r["final_flip"], 4),
                f(&r["final_flip_ratio_to_none"], 3),
                f(&r["final_ssim"], 4),
                f(&r["visibility_rms"], 4),
                f(&r["visibility_bias"], 4),
                f(&r["visibility_correlation"], 3),
                f(&r["indirect_rms"], 4),
            ]
        })
        .collect();
    out += &table(
        &[
            "method",
            "variant",
            "final RMSE",
            "FLIP",
            "FLIP / none",
            "SSIM",
            "visibility RMS",
            "visibility bias",
            "visibility correlation",
            "indirect RMS",
        ],
        rows,
        2,
    );
    out.push('\n');
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn adapters_parse_with_parentheses_in_the_name() {
        let text = "llvmpipe (LLVM 15.0.6, 256 bits) (Cpu, Vulkan, driver llvmpipe Mesa 22.3.6 (LLVM 15.0.6))\n{\n  \"a\": 1\n}\n";
        let a = parse_adapters(text);
        assert_eq!(a.len(), 1, "{a:?}");
        assert_eq!(a[0].name, "llvmpipe (LLVM 15.0.6, 256 bits)");
        assert_eq!(a[0].kind, "Cpu");
        assert_eq!(a[0].backend, "Vulkan");
        assert_eq!(a[0].driver, "llvmpipe Mesa 22.3.6 (LLVM 15.0.6)");
    }

    #[test]
    fn markdown_tables_have_a_header_separator() {
        let t = table(&["a", "b"], vec![vec!["1".into(), "2".into()]], 1);
        let lines: Vec<&str> = t.lines().collect();
        assert!(
            lines[0].starts_with('|') && lines[1].starts_with("|-"),
            "{t}"
        );
        assert_eq!(lines.len(), 3, "{t}");
    }
}
