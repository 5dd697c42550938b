//! `cargo xtask measure --only peers`: our methods beside the methods users already ship.
//! Every preset of SSDO-A/B/C and of the external GTAO (`examples/external/gtao/gtao.toml`),
//! with the single-pass `plain-ao.wgsl`, is timed on cornell at 640x360 and 1280x720 (paired
//! ratios to the yardstick, one interleaved run each) and judged against the ray-traced truth
//! on every built-in view at 320x180; the JSON lands in `docs/measurements/peers/` and
//! `docs/peers.md` with `docs/peers.svg` (the front with GTAO's points) are rendered from it.

use crate::presets::{
    COMPARE_SIZE, Point, add_judged, fmt, key, on_front, read, read_costs, run_benches,
    run_compares, svg, views, write_measured,
};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;

/// The external methods measured, relative to the repository root.
pub const EXTERNALS: &[&str] = &[
    "examples/external/gtao/gtao.toml",
    "examples/external/plain-ao.wgsl",
];

/// The sizes the costs are measured at.
const BENCH_SIZES: &[&str] = &["640x360", "1280x720"];

fn dir() -> PathBuf {
    crate::root()
        .join("docs")
        .join("measurements")
        .join("peers")
}

fn external_args() -> Vec<String> {
    EXTERNALS
        .iter()
        .flat_map(|e| {
            [
                "--external".to_string(),
                crate::root().join(e).display().to_string(),
            ]
        })
        .collect()
}

/// Runs the measurements, then renders.
pub fn run() -> Result<(), String> {
    let d = dir();
    run_benches(&d, BENCH_SIZES, &external_args())?;
    write_measured(&d)?;
    run_compares(&d, &external_args())?;
    render()
}

/// Renders `docs/peers.md` and `docs/peers.svg` from the JSON in the peers folder.
pub fn render() -> Result<(), String> {
    let d = dir();
    let date = read(&d.join("measured.json"))?["date"]
        .as_str()
        .unwrap_or("?")
        .to_string();
    let mut points: BTreeMap<String, Point> = BTreeMap::new();
    let adapter = read_costs(&d, BENCH_SIZES, &mut points)?;
    let views = views()?;
    // Per view: (scene view, held out) -> key -> FLIP / none.
    let mut per_view: Vec<(String, bool, BTreeMap<String, f64>)> = Vec::new();
    for (scene, view, held) in &views {
        let j = read(&d.join(format!("compare-{scene}-{view}.json")))?;
        let rows = j["methods"].as_array().cloned().unwrap_or_default();
        let none = rows
            .iter()
            .find(|r| r["method"] == "none")
            .ok_or_else(|| format!("compare-{scene}-{view}.json: no none row"))?;
        let split = if *held { "held-out" } else { "training" };
        let mut flips = BTreeMap::new();
        for r in &rows {
            let Some(k) = key(r) else { continue };
            let Some(p) = points.get_mut(&k) else {
                continue;
            };
            let below = add_judged(p.sums.entry(split).or_insert([0.0; 6]), r, none);
            if *held && !below {
                p.misses.push(format!("{scene} {view}"));
            }
            if let (Some(f), Some(n)) = (r["final_flip"].as_f64(), none["final_flip"].as_f64()) {
                flips.insert(k, f / n);
            }
        }
        per_view.push((format!("{scene} {view}"), *held, flips));
    }
    let md = page(&points, &per_view, &adapter, &date);
    let path = crate::root().join("docs").join("peers.md");
    std::fs::write(&path, md).map_err(|e| format!("{}: {e}", path.display()))?;
    let svg_path = crate::root().join("docs").join("peers.svg");
    std::fs::write(&svg_path, svg(&points)).map_err(|e| format!("{}: {e}", svg_path.display()))?;
    eprintln!("xtask: wrote {} and {}", path.display(), svg_path.display());
    Ok(())
}

/// Rows in table order: our methods by method and cost, then the externals.
fn ordered(points: &BTreeMap<String, Point>) -> Vec<(&String, &Point)> {
    let mut rows: Vec<(&String, &Point)> = points.iter().collect();
    rows.sort_by(|a, b| {
        let k = |p: &Point| {
            (
                p.method == "external",
                p.method.clone(),
                p.variant.clone(),
                p.cost.get("1280x720").copied().unwrap_or(0.0),
            )
        };
        k(a.1)
            .partial_cmp(&k(b.1))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    rows
}

/// A row's short name in the per-view table's header.
fn short(p: &Point) -> String {
    let q = p.quality.as_deref().unwrap_or("");
    match p.method.strip_prefix("SSDO-") {
        Some(m) if p.quality.is_some() => format!("{m} {q}"),
        Some(m) => format!("{m} (yardstick)"),
        None => {
            let name = p.variant.strip_prefix("external:").unwrap_or(&p.variant);
            if q.is_empty() {
                name.to_string()
            } else {
                format!("{name} {q}")
            }
        }
    }
}

fn page(
    points: &BTreeMap<String, Point>,
    per_view: &[(String, bool, BTreeMap<String, f64>)],
    adapter: &str,
    date: &str,
) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Peers: SSDO-A/B/C beside GTAO\n\nGenerated by `cargo xtask measure --only peers` from \
         the JSON in [`measurements/peers/`](measurements/peers/); do not edit by hand \
         (`cargo xtask measure --render-only` re-renders it). Adapter: {adapter}; measured \
         {date}.\n\n\
         Our methods' presets (`--quality all`) beside two external methods run through \
         `--external`: GTAO ([`examples/external/gtao/`](../examples/external/gtao/): a depth \
         prefilter into a mip chain, the main pass, an edge-aware denoiser; XeGTAO's four \
         presets as settings, with one SSDO-style bounce) and the single-pass \
         [`plain-ao.wgsl`](../examples/external/plain-ao.wgsl). Cost: the paired ratio to the \
         yardstick `{}` in one interleaved run on cornell (median of the run-by-run ratios). \
         Error: the mean over each split's views of final-colour FLIP, RMSE and visibility \
         RMS, as a ratio to `none`'s mean, at {COMPARE_SIZE} on every built-in view. `front`: no \
         measured point is both cheaper at 1280x720 and lower in training FLIP. On a CPU \
         driver the costs are not a GPU's (barriers dear, scattered loads cheap).\n",
        ssdo_core::YARDSTICK
    );
    let _ = writeln!(
        s,
        "| method | quality | variant | cost 640x360 | cost 1280x720 | train FLIP | train RMSE | train vis RMS | held-out FLIP | held-out RMSE | held-out vis RMS | front | held-out views not below none |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    let rows = ordered(points);
    for (_, p) in &rows {
        let _ = writeln!(
            s,
            "| {} | {} | `{}` | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            p.method,
            p.quality.as_deref().unwrap_or("-"),
            p.variant,
            fmt(p.cost.get("640x360").copied(), 3),
            fmt(p.cost.get("1280x720").copied(), 3),
            fmt(p.ratio("training", 0), 3),
            fmt(p.ratio("training", 1), 3),
            fmt(p.ratio("training", 2), 3),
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
    let _ = writeln!(
        s,
        "\n## Every view\n\nFinal-colour FLIP as a ratio to `none`'s on each built-in view at {COMPARE_SIZE} (below 1: closer to the truth than no occlusion).\n"
    );
    let header: Vec<String> = rows.iter().map(|(_, p)| short(p)).collect();
    let _ = writeln!(
        s,
        "| view | split | {} |\n|---|---|{}",
        header.join(" | "),
        "---|".repeat(header.len())
    );
    for (name, held, flips) in per_view {
        let cells: Vec<String> = rows
            .iter()
            .map(|(k, _)| fmt(flips.get(*k).copied(), 3))
            .collect();
        let _ = writeln!(
            s,
            "| {name} | {} | {} |",
            if *held { "held-out" } else { "training" },
            cells.join(" | ")
        );
    }
    let _ = writeln!(
        s,
        "\n## The front\n\n![every measured point: cost at 1280x720 against training FLIP / none; presets ringed (GTAO's in magenta), the classes' caps as vertical lines](peers.svg)"
    );
    s
}
