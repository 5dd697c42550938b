//! What a sweep leaves behind for people: the Markdown report (tables, the recommended
//! candidate per budget), SVG plots of time against error (overall and per scene, the front
//! highlighted, every point labelled), the front's pictures beside the truth, and the tuned
//! profile that `ssdo render`, `ssdo bench` and the pass API read.

use super::{Shots, SweepResult};
use crate::failure::Failure;
use crate::picture::{Picture, contact_sheet};
use plotters::prelude::*;
use ssdo_core::{Profile, ProfileEntry};
use ssdo_tune::evaluation::{Evaluation, pareto};
use ssdo_tune::pareto::Point;
use ssdo_tune::space::Candidate;
use ssdo_wgpu::GpuContext;
use std::fmt::Write as _;
use std::path::Path;

fn id(e: &Evaluation) -> String {
    Candidate {
        method: e.method.clone(),
        variant: e.variant.clone(),
        settings: e.settings.clone(),
    }
    .id()
}

/// A profile entry with every tunable setting of its method written out (not only the ones
/// the sweep varied), so the profile means the same after the shipped defaults change.
fn entry(method: &str, e: &Evaluation) -> ProfileEntry {
    let c = Candidate {
        method: e.method.clone(),
        variant: e.variant.clone(),
        settings: e.settings.clone(),
    };
    let run = c.run_settings();
    let settings = e
        .method
        .parse::<ssdo_core::Method>()
        .map(ssdo_core::tuning::ranges_for)
        .unwrap_or_default()
        .into_iter()
        .map(|r| {
            (
                r.name.to_string(),
                run.get(r.name).expect("a declared range"),
            )
        })
        .collect();
    ProfileEntry {
        method: method.to_string(),
        gpu_ms: e.gpu_ms_median,
        final_flip: e.final_flip,
        variant: e.variant.clone(),
        settings,
    }
}

/// The tuned profile: each method's own front, then the front over every method (`any`).
/// External shaders are left out (a profile names variants this toolkit can build).
pub fn profile(r: &SweepResult, front: &[&Evaluation], gpu: &GpuContext) -> Profile {
    let a = r.args;
    let mut entries = Vec::new();
    for m in ["a", "b", "c"] {
        let own: Vec<&Evaluation> = r.evals.iter().filter(|e| e.method == m).collect();
        entries.extend(pareto(&own).into_iter().map(|e| entry(m, e)));
    }
    entries.extend(
        front
            .iter()
            .filter(|e| e.method != "external")
            .map(|e| entry("any", e)),
    );
    Profile {
        version: ssdo_core::profile::PROFILE_VERSION,
        adapter: gpu.name().to_string(),
        scenes: r.scenes.clone(),
        size: [a.size.0, a.size.1],
        command: format!(
            "ssdo tune --scene {} --method {}{} --strategy {}{} --seed {} --size {}x{}",
            a.scene.join(","),
            a.method.join(","),
            if a.settings.is_empty() {
                String::new()
            } else {
                format!(" --settings {} --levels {}", a.settings.join(","), a.levels)
            },
            a.strategy,
            if a.strategy == "exhaustive" {
                String::new()
            } else {
                format!(" --budget {}", a.budget)
            },
            a.seed,
            a.size.0,
            a.size.1
        ),
        entries,
    }
}

/// Writes `report.md`, `plot.svg`, `plot-<scene>.svg` and `front-<n>.png` under `dir`.
#[allow(clippy::too_many_arguments)]
pub fn write(
    dir: &Path,
    r: &SweepResult,
    front: &[&Evaluation],
    by_error: Option<&Evaluation>,
    by_time: Option<&Evaluation>,
    hv: f64,
    reference: Point,
    gpu: &GpuContext,
    pictures: impl FnOnce(&[&Evaluation]) -> Result<Shots, Failure>,
) -> Result<(), Failure> {
    let fail = |e: std::io::Error| Failure {
        code: 1,
        message: format!("{}: {e}", dir.display()),
    };
    std::fs::create_dir_all(dir).map_err(fail)?;
    let all: Vec<&Evaluation> = r.evals.iter().collect();
    let mut md = String::new();
    let w = &mut md;
    summary(w, r, front, &all, (by_error, by_time), hv, reference, gpu);
    scene_plots(w, dir, r, &all)?;
    front_pictures(w, dir, front, pictures)?;
    failures(w, r, &all);
    let path = dir.join("report.md");
    crate::files::write_file(&path, md.as_bytes())?;
    println!("wrote {}", path.display());
    Ok(())
}

/// The report's head: what ran, the front, the hypervolume and the picks per budget.
#[allow(clippy::too_many_arguments)]
fn summary(
    w: &mut String,
    r: &SweepResult,
    front: &[&Evaluation],
    all: &[&Evaluation],
    (by_error, by_time): (Option<&Evaluation>, Option<&Evaluation>),
    hv: f64,
    reference: Point,
    gpu: &GpuContext,
) {
    let a = r.args;
    let _ = writeln!(
        w,
        "# Tuning report\n\n`{}` on {}, {}x{}, scenes {}; strategy {}; {} candidates measured at full \
         fidelity, {} refused by the device. Time is each candidate's median ratio to the baseline \
         `{}` in the same runs times that baseline's median ({:.3} ms), so the machine's drift \
         cancels; error is the mean final-colour FLIP against the ray-traced truth over every view. \
         A candidate that disagrees with its own f64 reference is invalid, whatever its speed.\n",
        profile(r, front, gpu).command,
        r.adapter,
        a.size.0,
        a.size.1,
        r.scenes.join(", "),
        r.strategy,
        r.evals.len(),
        r.refused.len(),
        super::BASELINE,
        r.baseline_ms
    );
    let _ = writeln!(w, "![time against error](plot.svg)\n");
    let _ = writeln!(
        w,
        "## The front\n\n| # | method | variant and settings | ms | x baseline | FLIP |\n|---|---|---|---|---|---|"
    );
    for (k, e) in front.iter().enumerate() {
        let _ = writeln!(
            w,
            "| {k} | {} | `{}` | {:.3} | {:.3} | {:.5} |",
            e.method,
            id(e),
            e.gpu_ms_median,
            e.paired_ratio,
            e.final_flip
        );
    }
    let _ = writeln!(
        w,
        "\nHypervolume {hv:.6} against (ratio {:.4}, FLIP {:.5}).\n",
        reference.time, reference.error
    );
    let _ = writeln!(w, "## Recommended per budget\n");
    let _ = writeln!(w, "| budget | pick | ms | FLIP |\n|---|---|---|---|");
    let mut budgets: Vec<f64> = front.iter().map(|e| e.gpu_ms_median).collect();
    budgets.dedup();
    for b in budgets {
        if let Some(e) = ssdo_tune::evaluation::most_accurate_within(all, b) {
            let _ = writeln!(
                w,
                "| {b:.3} ms | `{}` | {:.3} | {:.5} |",
                id(e),
                e.gpu_ms_median,
                e.final_flip
            );
        }
    }
    if let (Some(b), Some(e)) = (a.error_budget, by_error) {
        let _ = writeln!(
            w,
            "\nFastest with FLIP at most {b}: `{}` ({:.3} ms).",
            id(e),
            e.gpu_ms_median
        );
    }
    if let (Some(b), Some(e)) = (a.time_budget, by_time) {
        let _ = writeln!(
            w,
            "\nMost accurate within {b} ms: `{}` (FLIP {:.5}).",
            id(e),
            e.final_flip
        );
    }
}

/// A plot per scene and one over every scene.
fn scene_plots(
    w: &mut String,
    dir: &Path,
    r: &SweepResult,
    all: &[&Evaluation],
) -> Result<(), Failure> {
    let mut scenes: Vec<String> = r
        .evals
        .iter()
        .flat_map(|e| e.per_scene.keys().cloned())
        .collect();
    scenes.sort();
    scenes.dedup();
    let _ = writeln!(w, "\n## Per scene\n");
    for s in &scenes {
        let file = format!("plot-{s}.svg");
        plot(
            &dir.join(&file),
            &format!("{s} ({})", r.adapter),
            all,
            Some(s),
        )?;
        let _ = writeln!(w, "![{s}]({file})\n");
    }
    plot(
        &dir.join("plot.svg"),
        &format!("all scenes ({})", r.adapter),
        all,
        None,
    )?;
    Ok(())
}

/// At most eight front members' final colour beside the truth, on the first view of each
/// scene.
fn front_pictures(
    w: &mut String,
    dir: &Path,
    front: &[&Evaluation],
    pictures: impl FnOnce(&[&Evaluation]) -> Result<Shots, Failure>,
) -> Result<(), Failure> {
    // At most eight front members in the pictures, spread along the front.
    let shown: Vec<&Evaluation> = if front.len() <= 8 {
        front.to_vec()
    } else {
        (0..8).map(|k| front[k * (front.len() - 1) / 7]).collect()
    };
    let shots = pictures(&shown)?;
    let _ = writeln!(
        w,
        "## The front beside the truth\n\nLabels are the front's row numbers above.\n"
    );
    for (k, (title, row)) in shots.iter().enumerate() {
        // Label each picture with its row in the front table.
        let label = |j: usize, l: &String| match j.checked_sub(1).and_then(|j| shown.get(j)) {
            Some(e) => {
                let at = front
                    .iter()
                    .position(|f| std::ptr::eq(*f, *e))
                    .unwrap_or(j - 1);
                format!("#{at} {}", e.method)
            }
            None => l.clone(),
        };
        let pics: Vec<(String, Picture)> = row
            .iter()
            .enumerate()
            .map(|(j, (l, pw, ph, texels))| (label(j, l), pw, ph, texels))
            .map(|(label, pw, ph, texels)| {
                (label.clone(), Picture::from_linear(*pw, *ph, texels, 1.0))
            })
            .collect();
        let file = format!("front-{k}.png");
        let rows: Vec<Vec<(String, Picture)>> = pics.chunks(3).map(|c| c.to_vec()).collect();
        contact_sheet(&rows).save(&dir.join(&file))?;
        let _ = writeln!(w, "{title}: ![{title}]({file})\n");
    }
    Ok(())
}

/// The failed candidates and the device's refusals.
fn failures(w: &mut String, r: &SweepResult, all: &[&Evaluation]) {
    let failed: Vec<&&Evaluation> = all.iter().filter(|e| !e.valid()).collect();
    if !failed.is_empty() {
        let _ = writeln!(
            w,
            "## Failed\n\n| candidate | kind | message |\n|---|---|---|"
        );
        for e in failed {
            if let Some((k, m)) = &e.failure {
                let _ = writeln!(
                    w,
                    "| `{}` | {} | {} |",
                    id(e),
                    k.token(),
                    m.replace('|', "/")
                );
            }
        }
    }
    if !r.refused.is_empty() {
        let _ = writeln!(
            w,
            "\n## Refused by the device ({})\n\n| variant | reason |\n|---|---|",
            r.refused.len()
        );
        for x in r.refused.iter().take(50) {
            let _ = writeln!(w, "| `{}` | {} |", x.variant, x.reason.replace('|', "/"));
        }
        if r.refused.len() > 50 {
            let _ = writeln!(
                w,
                "\n... and {} more (the JSON lists all).",
                r.refused.len() - 50
            );
        }
    }
}

/// Time against error, every valid point labelled by its index, the front joined and ringed.
fn plot(path: &Path, title: &str, all: &[&Evaluation], scene: Option<&str>) -> Result<(), Failure> {
    let fail = |e: String| Failure {
        code: 1,
        message: format!("cannot draw {}: {e}", path.display()),
    };
    let err = |e: &Evaluation| match scene {
        Some(s) => e.per_scene.get(s).copied().unwrap_or(f64::NAN),
        None => e.final_flip,
    };
    let pts: Vec<(usize, f64, f64, &str)> = all
        .iter()
        .enumerate()
        .filter(|(_, e)| e.valid() && err(e).is_finite())
        .map(|(k, e)| (k, e.gpu_ms_median, err(e), e.method.as_str()))
        .collect();
    let as_points: Vec<Point> = pts
        .iter()
        .map(|p| Point {
            time: p.1,
            error: p.2,
        })
        .collect();
    let front: Vec<usize> = ssdo_tune::pareto::front(&as_points);
    let x_hi = pts.iter().map(|p| p.1).fold(0.0, f64::max).max(1e-3) * 1.1;
    let y_lo = pts.iter().map(|p| p.2).fold(f64::MAX, f64::min).min(1.0) * 0.95;
    let y_hi = pts.iter().map(|p| p.2).fold(0.0, f64::max).max(y_lo + 1e-4) * 1.05;
    let root = SVGBackend::new(path, (960, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(format!("time against error: {title}"), ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..x_hi, y_lo..y_hi)
        .map_err(|e| fail(e.to_string()))?;
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .bold_line_style(BLACK.mix(0.15))
        .x_desc("GPU ms (drift-cancelled median)")
        .y_desc("final-colour FLIP against the truth")
        .draw()
        .map_err(|e| fail(e.to_string()))?;
    let colour = |m: &str| match m {
        "a" => RED,
        "b" => BLUE,
        "c" => RGBColor(0, 150, 0),
        "external" => MAGENTA,
        _ => BLACK,
    };
    for m in ["none", "a", "b", "c", "external"] {
        let mine: Vec<&(usize, f64, f64, &str)> = pts.iter().filter(|p| p.3 == m).collect();
        if mine.is_empty() {
            continue;
        }
        let col = colour(m);
        chart
            .draw_series(
                mine.iter()
                    .map(|p| Circle::new((p.1, p.2), 3, col.mix(0.6).filled())),
            )
            .map_err(|e| fail(e.to_string()))?
            .label(if m == "none" {
                "none".to_string()
            } else {
                format!("SSDO-{}", m.to_uppercase())
            })
            .legend(move |(x, y)| Circle::new((x + 8, y), 4, col.filled()));
    }
    let line: Vec<(f64, f64)> = front.iter().map(|&i| (pts[i].1, pts[i].2)).collect();
    chart
        .draw_series(LineSeries::new(line.clone(), BLACK.stroke_width(2)))
        .map_err(|e| fail(e.to_string()))?
        .label("front")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK));
    chart
        .draw_series(
            line.iter()
                .map(|&p| Circle::new(p, 6, BLACK.stroke_width(2))),
        )
        .map_err(|e| fail(e.to_string()))?;
    // Every point labelled by its index in the JSON's `results`.
    chart
        .draw_series(pts.iter().map(|p| {
            Text::new(
                format!("{}", p.0),
                (p.1, p.2),
                ("sans-serif", 9).into_font().color(&BLACK.mix(0.7)),
            )
        }))
        .map_err(|e| fail(e.to_string()))?;
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(|e| fail(e.to_string()))?;
    root.present().map_err(|e| fail(e.to_string()))?;
    Ok(())
}
