//! `cargo xtask measure --only presets`: the measured time-error front behind the quality
//! presets. Every preset (`--quality all`) and the [`FRONT`] variants beside them are timed on
//! cornell at 640x360 and 1280x720 (paired ratios to the yardstick, one interleaved run each)
//! and judged against the ray-traced truth on every built-in view at 320x180; the JSON lands
//! in `docs/measurements/presets/`, and `docs/presets.md` with `docs/presets.svg` (the front)
//! are rendered from it.

use serde_json::Value;
use ssdo_scenes::{CATALOG, Split};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Variants measured beside the presets, so that the front shows what each preset beat (each
/// runs with its method's default settings).
pub const FRONT: &[&str] = &[
    "ssdo-a-s4-rot4x4-b0-m4",
    "ssdo-a-s4-rot4x4-b0-m8",
    "ssdo-a-s8-rot4x4-b3-m8",
    "ssdo-b-l1-m2-sat-t256-e2-serial-nopad-x2-f32-colserial-buf-horizons",
    "ssdo-b-l1-m2-sat-t256-e2-serial-nopad-x2-f32-colserial-buf-horizons-bands2-chords",
    "ssdo-b-l2-m2-sat-t256-e2-serial-nopad-x2-f32-colserial-buf-horizons-bands2",
    "ssdo-b-l4-m2-sat-t256-e2-serial-nopad-x2-f32-colserial-buf-horizons-bands2",
    "ssdo-b-l4-m1-sat-t256-e2-serial-nopad-x2-f32-colserial-buf-horizons-bands3",
    "ssdo-c-k5-m2-edge",
    "ssdo-c-k3-m2-edge-horizons-coarse-point-chords-steps2",
    "ssdo-c-k5-m2-edge-horizons-coarse-point-chords",
    "ssdo-c-k5-m2-edge-horizons-coarse-point",
    "ssdo-c-k3-m1-edge-horizons-coarse-point",
    "ssdo-c-k3-m1-edge-horizons-coarse-point-chords",
    "ssdo-c-k5-m1-edge-horizons-coarse-point-chords-steps2",
    "ssdo-c-k3-m1-edge-horizons-coarse-point-chords-steps2",
    "ssdo-c-k5-m2-edge-horizons-coarse-point-chords-steps2",
    "ssdo-c-k5-m2-edge-horizons-coarse",
    "ssdo-c-k5-m1-edge-horizons-coarse-point",
    "ssdo-c-k3-m1-edge-horizons-coarse",
    "ssdo-c-k5-m1-edge-horizons-point",
];

/// The size every view is judged at.
pub const COMPARE_SIZE: &str = "320x180";
/// The larger sizes the held-out views are judged at, with the classes judged there (1280x720
/// costs the ray tracer 16 times 320x180's: Medium and High only).
pub const HELD_OUT_SIZES: &[(&str, &str)] = &[("640x360", "all"), ("1280x720", "medium,high")];
/// The sizes the costs are measured at.
pub const BENCH_SIZES: &[&str] = &["640x360", "1280x720"];

fn dir() -> PathBuf {
    crate::root()
        .join("docs")
        .join("measurements")
        .join("presets")
}

fn variant_args() -> Vec<String> {
    FRONT
        .iter()
        .flat_map(|v| ["--variant".to_string(), v.to_string()])
        .collect()
}

/// Every built-in view: (scene, view, held out).
pub(crate) fn views() -> Result<Vec<(String, String, bool)>, String> {
    let mut out = Vec::new();
    for e in CATALOG {
        for v in ssdo_scenes::views(e.name).map_err(|e| e.to_string())? {
            out.push((e.name.to_string(), v.name, e.split == Split::HeldOut));
        }
    }
    Ok(out)
}

/// Judges the presets on the held-out views at [`HELD_OUT_SIZES`], then renders.
pub fn run_sizes() -> Result<(), String> {
    let d = dir();
    std::fs::create_dir_all(&d).map_err(|e| format!("{}: {e}", d.display()))?;
    let views: Vec<_> = views()?.into_iter().filter(|v| v.2).collect();
    for (size, qualities) in HELD_OUT_SIZES {
        for (i, (scene, view, _)) in views.iter().enumerate() {
            let json = d
                .join(format!("compare-{size}-{scene}-{view}.json"))
                .display()
                .to_string();
            let args = [
                "compare",
                "--scene",
                scene,
                "--view",
                view,
                "--size",
                size,
                "--quality",
                qualities,
                "--out",
                "ssdo-out/measure",
                "--json",
                &json,
            ];
            let mut c = crate::ssdo(&args, &[]);
            c.stdout(std::process::Stdio::null());
            crate::run(
                c,
                &format!(
                    "[{}/{}] ssdo compare {scene} {view} at {size}",
                    i + 1,
                    views.len()
                ),
            )?;
        }
    }
    render()
}

/// Runs the measurements, then renders.
pub fn run() -> Result<(), String> {
    let d = dir();
    run_benches(&d, BENCH_SIZES, &variant_args())?;
    write_measured(&d)?;
    run_compares(&d, &variant_args())?;
    render()
}

/// `ssdo bench --quality all` on cornell at each of `sizes` with `extra` arguments, each
/// writing `bench-{size}.json` into `d`.
pub(crate) fn run_benches(d: &Path, sizes: &[&str], extra: &[String]) -> Result<(), String> {
    std::fs::create_dir_all(d).map_err(|e| format!("{}: {e}", d.display()))?;
    for size in sizes {
        let json = d.join(format!("bench-{size}.json")).display().to_string();
        let mut args: Vec<String> = [
            "bench",
            "--scene",
            "cornell",
            "--size",
            size,
            "--quality",
            "all",
            "--warmup",
            "1",
            "--repeats",
            "7",
            "--no-error",
        ]
        .map(String::from)
        .to_vec();
        args.extend_from_slice(extra);
        args.extend(["--json".into(), json]);
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        crate::run(crate::ssdo(&refs, &[]), &format!("ssdo bench at {size}"))?;
    }
    Ok(())
}

/// Dates the run: `measured.json` in `d`.
pub(crate) fn write_measured(d: &Path) -> Result<(), String> {
    let measured = serde_json::json!({ "date": crate::measure::utc_now() });
    let path = d.join("measured.json");
    std::fs::write(&path, measured.to_string() + "\n")
        .map_err(|e| format!("{}: {e}", path.display()))
}

/// `ssdo compare --quality all` with `extra` arguments on every built-in view at
/// [`COMPARE_SIZE`], each writing `compare-{scene}-{view}.json` into `d`.
pub(crate) fn run_compares(d: &Path, extra: &[String]) -> Result<(), String> {
    let views = views()?;
    for (i, (scene, view, _)) in views.iter().enumerate() {
        let json = d
            .join(format!("compare-{scene}-{view}.json"))
            .display()
            .to_string();
        let mut args: Vec<String> = [
            "compare",
            "--scene",
            scene,
            "--view",
            view,
            "--size",
            COMPARE_SIZE,
            "--quality",
            "all",
            "--out",
            "ssdo-out/measure",
        ]
        .map(String::from)
        .to_vec();
        args.extend_from_slice(extra);
        args.extend(["--json".into(), json]);
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        let mut c = crate::ssdo(&refs, &[]);
        c.stdout(std::process::Stdio::null());
        crate::run(
            c,
            &format!("[{}/{}] ssdo compare {scene} {view}", i + 1, views.len()),
        )?;
    }
    Ok(())
}

/// Each bench row of `bench-{size}.json` in `d` for `sizes`, as a point with its costs (an
/// external preset's variant without its `-<quality>` suffix); returns the adapter.
pub(crate) fn read_costs(
    d: &Path,
    sizes: &[&str],
    points: &mut BTreeMap<String, Point>,
) -> Result<String, String> {
    let mut adapter = String::new();
    for size in sizes {
        let j = read(&d.join(format!("bench-{size}.json")))?;
        adapter = j["adapter"].as_str().unwrap_or("?").to_string();
        for r in j["methods"].as_array().into_iter().flatten() {
            let Some(k) = key(r) else { continue };
            let p = points.entry(k).or_default();
            p.method = r["method"].as_str().unwrap_or("?").into();
            p.quality = r["quality"].as_str().map(String::from);
            let v = r["variant"].as_str().unwrap_or("?");
            p.variant = match &p.quality {
                Some(q) => v.strip_suffix(&format!("-{q}")).unwrap_or(v).to_string(),
                None => v.to_string(),
            };
            if let Some(x) = r["ratio_to_a_paired"].as_f64() {
                p.cost.insert(size.to_string(), x);
            }
        }
    }
    Ok(adapter)
}

pub(crate) fn read(path: &Path) -> Result<Value, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
}

/// One measured point: a method's variant (with its preset class, if one).
#[derive(Default, Clone)]
pub(crate) struct Point {
    pub(crate) method: String,
    /// The variant's name (an external method's without its `-<quality>` suffix).
    pub(crate) variant: String,
    pub(crate) quality: Option<String>,
    pub(crate) cost: BTreeMap<String, f64>,
    /// (sum of FLIP, sum of none's FLIP, sum RMSE, none's, sum vis RMS, none's) per split.
    pub(crate) sums: BTreeMap<&'static str, [f64; 6]>,
    /// Held-out views where it is not below none in FLIP or RMSE.
    pub(crate) misses: Vec<String>,
}

impl Point {
    /// Its label beside a ringed point: A, B, C, or an external method's name.
    fn label(&self) -> String {
        match self.method.strip_prefix("SSDO-") {
            Some(m) => m.to_string(),
            None => self
                .variant
                .strip_prefix("external:")
                .unwrap_or(&self.variant)
                .to_string(),
        }
    }

    pub(crate) fn ratio(&self, split: &str, k: usize) -> Option<f64> {
        self.sums
            .get(split)
            .map(|s| s[2 * k] / s[2 * k + 1])
            .filter(|x| x.is_finite())
    }
}

pub(crate) fn key(r: &Value) -> Option<String> {
    let v = r["variant"].as_str()?;
    Some(match r["quality"].as_str() {
        Some(q) => format!("{v} [{q}]"),
        None => v.to_string(),
    })
}

/// Adds compare row `r`'s final FLIP, RMSE and visibility RMS, each beside `none`'s, to `sums`
/// (`[flip, none's, rmse, none's, vis, none's]`); whether `r` is below none in FLIP and RMSE.
pub(crate) fn add_judged(sums: &mut [f64; 6], r: &Value, none: &Value) -> bool {
    for (i, f) in ["final_flip", "final_rmse", "visibility_rms"]
        .iter()
        .enumerate()
    {
        sums[2 * i] += r[f].as_f64().unwrap_or(f64::NAN);
        sums[2 * i + 1] += none[f].as_f64().unwrap_or(f64::NAN);
    }
    let below = |f: &str| r[f].as_f64() < none[f].as_f64();
    below("final_flip") && below("final_rmse")
}

/// Renders `docs/presets.md` and `docs/presets.svg` from the JSON in the presets folder.
pub fn render() -> Result<(), String> {
    let d = dir();
    let mut points: BTreeMap<String, Point> = BTreeMap::new();
    let dates = vec![
        read(&d.join("measured.json"))?["date"]
            .as_str()
            .unwrap_or("?")
            .to_string(),
    ];
    let adapter = read_costs(&d, BENCH_SIZES, &mut points)?;
    let views = views()?;
    for (scene, view, held) in &views {
        let j = read(&d.join(format!("compare-{scene}-{view}.json")))?;
        let rows = j["methods"].as_array().cloned().unwrap_or_default();
        let none = rows
            .iter()
            .find(|r| r["method"] == "none")
            .ok_or_else(|| format!("compare-{scene}-{view}.json: no none row"))?;
        let split = if *held { "held-out" } else { "training" };
        for r in &rows {
            let Some(k) = key(r) else { continue };
            let Some(p) = points.get_mut(&k) else {
                continue;
            };
            let below = add_judged(p.sums.entry(split).or_insert([0.0; 6]), r, none);
            if *held && !below {
                p.misses.push(format!("{scene} {view}"));
            }
        }
    }
    let mut md = page(&points, &adapter, &dates, views.len());
    md.push_str(&sizes_section(&d, &views)?);
    let path = crate::root().join("docs").join("presets.md");
    std::fs::write(&path, md).map_err(|e| format!("{}: {e}", path.display()))?;
    let svg_path = crate::root().join("docs").join("presets.svg");
    std::fs::write(&svg_path, svg(&points)).map_err(|e| format!("{}: {e}", svg_path.display()))?;
    eprintln!("xtask: wrote {} and {}", path.display(), svg_path.display());
    Ok(())
}

/// A row of a sizes table: (method, quality, variant).
type RowKey = (String, String, String);

/// The held-out views at the larger sizes: each preset's FLIP, RMSE and visibility ratios to
/// none's and the views where it is not below none (empty where nothing was measured yet).
fn sizes_section(d: &Path, views: &[(String, String, bool)]) -> Result<String, String> {
    let mut s = String::new();
    for (size, qualities) in HELD_OUT_SIZES {
        // (method, quality, variant) -> [sum flip, none's, sum rmse, none's, sum vis, none's], misses
        let mut rows: BTreeMap<RowKey, ([f64; 6], Vec<String>)> = BTreeMap::new();
        let mut found = 0;
        for (scene, view, _) in views.iter().filter(|v| v.2) {
            let path = d.join(format!("compare-{size}-{scene}-{view}.json"));
            if !path.is_file() {
                continue;
            }
            found += 1;
            let j = read(&path)?;
            let all = j["methods"].as_array().cloned().unwrap_or_default();
            let Some(none) = all.iter().find(|r| r["method"] == "none") else {
                continue;
            };
            for r in &all {
                let (Some(q), Some(v)) = (r["quality"].as_str(), r["variant"].as_str()) else {
                    continue;
                };
                let key = (
                    r["method"].as_str().unwrap_or("?").to_string(),
                    q.to_string(),
                    v.to_string(),
                );
                let e = rows.entry(key).or_default();
                if !add_judged(&mut e.0, r, none) {
                    e.1.push(format!("{scene} {view}"));
                }
            }
        }
        if found == 0 {
            continue;
        }
        let _ = writeln!(
            s,
            "\n## Held-out views at {size}\n\n`ssdo compare --scene S --view V --size {size} --quality {qualities}` on the {found} held-out views (`cargo xtask measure --only sizes`): the mean of each figure over the views, as a ratio to `none`'s.\n\n| method | quality | variant | FLIP / none | RMSE / none | vis RMS / none | views not below none |\n|---|---|---|---|---|---|---|"
        );
        for ((m, q, v), (x, misses)) in &rows {
            let _ = writeln!(
                s,
                "| {m} | {q} | `{v}` | {:.3} | {:.3} | {:.3} | {} |",
                x[0] / x[1],
                x[2] / x[3],
                x[4] / x[5],
                if misses.is_empty() {
                    "none".to_string()
                } else {
                    misses.join(", ")
                }
            );
        }
    }
    Ok(s)
}

pub(crate) fn fmt(x: Option<f64>, digits: usize) -> String {
    x.map_or("-".into(), |x| format!("{x:.digits$}"))
}

/// Whether `p` is on the front of `all` (no point both cheaper at 1280x720 and lower in
/// training FLIP).
pub(crate) fn on_front(p: &Point, all: &BTreeMap<String, Point>) -> bool {
    let (Some(c), Some(f)) = (p.cost.get("1280x720"), p.ratio("training", 0)) else {
        return false;
    };
    !all.values().any(|o| {
        matches!((o.cost.get("1280x720"), o.ratio("training", 0)),
            (Some(oc), Some(of)) if *oc <= *c && of <= f && (*oc < *c || of < f))
    })
}

fn page(
    points: &BTreeMap<String, Point>,
    adapter: &str,
    dates: &[String],
    n_views: usize,
) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Quality presets\n\nGenerated by `cargo xtask measure --only presets` from the JSON in \
         [`measurements/presets/`](measurements/presets/); do not edit by hand \
         (`cargo xtask measure --render-only` re-renders it). Adapter: {adapter}; measured {}.\n\n\
         Each method's presets (`ssdo_core::quality::PRESETS`; `--quality low|medium|high|ultra`) \
         with the variants measured beside them. Cost: the paired ratio to the yardstick \
         `{}` in one interleaved run on cornell (median of the run-by-run ratios). Error: \
         the mean over the views of each split of final-colour FLIP, RMSE and visibility RMS, \
         as a ratio to `none`'s mean, at {COMPARE_SIZE} on all {n_views} built-in views. \
         `front`: no measured point is both cheaper at 1280x720 and lower in training FLIP. \
         On a CPU driver the costs are not a GPU's (barriers dear, scattered loads cheap).\n",
        dates.join(", "),
        ssdo_core::YARDSTICK
    );
    let _ = writeln!(
        s,
        "| method | quality | variant | cost 640x360 | cost 1280x720 | train FLIP | held-out FLIP | held-out RMSE | held-out vis RMS | front | held-out views not below none |\n|---|---|---|---|---|---|---|---|---|---|---|"
    );
    let mut rows: Vec<(&String, &Point)> = points.iter().collect();
    rows.sort_by(|a, b| {
        (
            a.1.method.as_str(),
            a.1.cost.get("1280x720").copied().unwrap_or(0.0),
        )
            .partial_cmp(&(
                b.1.method.as_str(),
                b.1.cost.get("1280x720").copied().unwrap_or(0.0),
            ))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    for (k, p) in rows {
        let variant = k.split(' ').next().unwrap_or(k);
        let _ = writeln!(
            s,
            "| {} | {} | `{variant}` | {} | {} | {} | {} | {} | {} | {} | {} |",
            p.method,
            p.quality
                .as_deref()
                .map_or("-".into(), |q| format!("**{q}**")),
            fmt(p.cost.get("640x360").copied(), 3),
            fmt(p.cost.get("1280x720").copied(), 3),
            fmt(p.ratio("training", 0), 3),
            fmt(p.ratio("held-out", 0), 3),
            fmt(p.ratio("held-out", 1), 3),
            fmt(p.ratio("held-out", 2), 3),
            if on_front(p, points) { "yes" } else { "" },
            if p.misses.is_empty() {
                "none".to_string()
            } else {
                p.misses.join(", ")
            },
        );
    }
    let _ = writeln!(s, "\n## The presets' settings\n");
    for row in ssdo_core::quality::PRESETS {
        let settings = if row.settings.is_empty() {
            "the fitted settings (`ssdo_core::tuning::FITTED`)".to_string()
        } else {
            let kv: Vec<String> = row
                .settings
                .iter()
                .map(|(k, v)| format!("`{k} = {v}`"))
                .collect();
            format!("the fitted settings with {}", kv.join(", "))
        };
        let _ = writeln!(
            s,
            "- {} {}: `{}`, {settings}. {}",
            row.method.label(),
            row.quality,
            row.variant,
            row.why
        );
    }
    let _ = writeln!(
        s,
        "\n## The front\n\n![every measured point: cost at 1280x720 against training FLIP / none; presets ringed, the classes' caps as vertical lines](presets.svg)"
    );
    s
}

/// The front as an SVG: cost at 1280x720 (log scale) against training FLIP / none.
pub(crate) fn svg(points: &BTreeMap<String, Point>) -> String {
    let (w, h, l, r, t, b) = (720.0, 420.0, 60.0, 20.0, 20.0, 50.0);
    let (x0, x1) = (0.02f64.ln(), 3.0f64.ln());
    let (y0, y1) = (0.3, 1.1);
    let x = |c: f64| l + (c.ln() - x0) / (x1 - x0) * (w - l - r);
    let y = |f: f64| t + (y1 - f) / (y1 - y0) * (h - t - b);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"11\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    );
    for q in ssdo_core::Quality::ALL {
        let cx = x(q.cost_cap());
        let _ = writeln!(
            s,
            "<line x1=\"{cx:.1}\" y1=\"{t}\" x2=\"{cx:.1}\" y2=\"{}\" stroke=\"#bbb\" stroke-dasharray=\"4 3\"/><text x=\"{:.1}\" y=\"{}\" fill=\"#777\">{q} {}</text>",
            h - b,
            cx + 3.0,
            t + 10.0,
            q.cost_cap()
        );
    }
    let _ = writeln!(
        s,
        "<line x1=\"{l}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"black\"/><line x1=\"{l}\" y1=\"{t}\" x2=\"{l}\" y2=\"{}\" stroke=\"black\"/>",
        h - b,
        w - r,
        h - b,
        h - b
    );
    for c in [0.05, 0.1, 0.2, 0.5, 1.0, 2.0] {
        let _ = writeln!(
            s,
            "<text x=\"{:.1}\" y=\"{}\" text-anchor=\"middle\">{c}</text>",
            x(c),
            h - b + 15.0
        );
    }
    for f in [0.4, 0.6, 0.8, 1.0] {
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{:.1}\" text-anchor=\"end\">{f}</text>",
            l - 5.0,
            y(f) + 4.0
        );
    }
    let _ = writeln!(
        s,
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">cost: paired ratio to {} at 1280x720 (log)</text>",
        (l + w - r) / 2.0,
        h - 12.0,
        ssdo_core::YARDSTICK
    );
    let _ = writeln!(
        s,
        "<text transform=\"translate(14 {}) rotate(-90)\" text-anchor=\"middle\">training FLIP / none</text>",
        (t + h - b) / 2.0
    );
    let colour = |m: &str| match m {
        "SSDO-A" => "#1f77b4",
        "SSDO-B" => "#d62728",
        "SSDO-C" => "#2ca02c",
        "external" => "#b0309a",
        _ => "#555",
    };
    for p in points.values() {
        let (Some(c), Some(f)) = (p.cost.get("1280x720"), p.ratio("training", 0)) else {
            continue;
        };
        let (cx, cy) = (x(c.max(0.02)), y(f.clamp(y0, y1)));
        let _ = writeln!(
            s,
            "<circle cx=\"{cx:.1}\" cy=\"{cy:.1}\" r=\"4\" fill=\"{}\"/>",
            colour(&p.method)
        );
        if let Some(q) = &p.quality {
            let _ = writeln!(
                s,
                "<circle cx=\"{cx:.1}\" cy=\"{cy:.1}\" r=\"8\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.5\"/><text x=\"{:.1}\" y=\"{:.1}\" fill=\"{}\">{} {q}</text>",
                colour(&p.method),
                cx + 9.0,
                cy - 6.0,
                colour(&p.method),
                p.label()
            );
        }
    }
    let mut legend = vec!["SSDO-A", "SSDO-B", "SSDO-C"];
    if points.values().any(|p| p.method == "external") {
        legend.push("external");
    }
    for (i, m) in legend.iter().enumerate() {
        let _ = writeln!(
            s,
            "<circle cx=\"{}\" cy=\"{}\" r=\"4\" fill=\"{}\"/><text x=\"{}\" y=\"{}\">{m}</text>",
            w - 110.0,
            t + 30.0 + 15.0 * i as f64,
            colour(m),
            w - 100.0,
            t + 34.0 + 15.0 * i as f64
        );
    }
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use ssdo_core::{DeviceKind, Method, Quality, Variant};

    /// Every row of a measured report that names a preset class names that class's current
    /// preset: a figure in docs/ cannot describe a default or preset that no longer ships.
    fn check_report(path: &Path) -> Vec<String> {
        let j = read(path).expect("the report");
        let kind = match j["measured"]["adapter"]["kind"].as_str() {
            Some("Cpu") | None => DeviceKind::Cpu,
            Some(_) => DeviceKind::Gpu,
        };
        let mut stale = Vec::new();
        for r in j["methods"].as_array().into_iter().flatten() {
            let Some(v) = r["variant"].as_str() else {
                continue;
            };
            let method = Variant::parse(v)
                .ok()
                .and_then(|v| v.ssdo_method())
                .unwrap_or(Method::None);
            match r["quality"].as_str() {
                Some(q) => {
                    let q: Quality = q.parse().expect("a quality word");
                    let now = ssdo_core::preset(method, q, kind).map(|p| p.variant.name());
                    if now.as_deref() != Some(v) {
                        stale.push(format!(
                            "{}: {v} as {q}, the preset is {now:?}",
                            path.display()
                        ));
                    }
                }
                None if r["yardstick"] == true || FRONT.contains(&v) => {}
                None => stale.push(format!(
                    "{}: {v} is neither a preset nor the yardstick",
                    path.display()
                )),
            }
        }
        stale
    }

    #[test]
    fn the_measured_reports_name_only_current_presets_and_defaults() {
        let mut stale = Vec::new();
        let m = crate::root().join("docs").join("measurements");
        stale.extend(check_report(&m.join("bench-cornell-1280x720.json")));
        for size in BENCH_SIZES {
            stale.extend(check_report(&dir().join(format!("bench-{size}.json"))));
        }
        stale.extend(check_report(&crate::bench_check::baseline_path()));
        assert!(
            stale.is_empty(),
            "regenerate (cargo xtask measure):\n{}",
            stale.join("\n")
        );
    }

    #[test]
    fn every_front_variant_parses_and_is_no_preset() {
        for v in FRONT {
            let parsed = Variant::parse(v).expect("parses");
            let m = parsed.ssdo_method().expect("a method");
            assert_eq!(
                ssdo_core::quality::quality_of(m, &parsed, DeviceKind::Cpu),
                None,
                "{v}"
            );
        }
    }
}
