//! `ssdo stress`'s report for people.

use super::StressReport;

/// Prints the report for people.
pub fn print_report(r: &StressReport) {
    println!("adapter: {}", r.adapter);
    println!(
        "\nwhere each SAT precision mode breaks (depth box average, |error| > {:.0e}):",
        r.depth_tolerance
    );
    let mut t = comfy_table::Table::new();
    t.load_style(comfy_table::presets::UTF8_FULL_CONDENSED);
    t.set_header(
        ["mode", "first fails"]
            .iter()
            .map(|s| s.to_string())
            .chain(r.resolutions.iter().cloned())
            .collect::<Vec<_>>(),
    );
    for (name, m) in &r.modes {
        t.add_row(
            [
                name.clone(),
                m.first_failing_resolution
                    .clone()
                    .unwrap_or_else(|| "never".into()),
            ]
            .into_iter()
            .chain(
                r.resolutions
                    .iter()
                    .map(|res| format!("{:.2e}", m.max_abs_error[res])),
            )
            .collect::<Vec<_>>(),
        );
    }
    right_align(&mut t, 1);
    println!("{t}");
    // Per input: the worst box over every size and scan, per mode (every row is in the JSON).
    println!(
        "\nworst box average per input, over every size and scan (abs error; rel in brackets):"
    );
    let mut t = comfy_table::Table::new();
    t.load_style(comfy_table::presets::UTF8_FULL_CONDENSED);
    t.set_header(
        std::iter::once("input".to_string())
            .chain(r.modes.keys().cloned())
            .chain(std::iter::once("err/bound".to_string()))
            .collect::<Vec<_>>(),
    );
    let mut inputs: Vec<&str> = r.inputs.iter().map(|x| x.input.as_str()).collect();
    inputs.dedup();
    let mut seen = std::collections::BTreeSet::new();
    for input in inputs.into_iter().filter(|i| seen.insert(*i)) {
        let mut row = vec![input.to_string()];
        let mut over: f64 = 0.0;
        for name in r.modes.keys() {
            let rows = r
                .inputs
                .iter()
                .filter(|x| x.input == input && &x.mode == name);
            let worst = rows
                .clone()
                .max_by(|a, b| a.max_abs_error.total_cmp(&b.max_abs_error));
            over = rows
                .filter_map(|x| x.max_error_over_bound)
                .fold(over, f64::max);
            row.push(match worst {
                Some(w) => format!(
                    "{:.1e} ({:.0e}){}",
                    w.max_abs_error,
                    w.max_rel_error,
                    match w.exact {
                        Some(true) => " exact",
                        Some(false) => " INEXACT",
                        None => "",
                    }
                ),
                None => "-".into(),
            });
        }
        row.push(format!("{over:.1e}"));
        t.add_row(row);
    }
    right_align(&mut t, 1);
    println!("{t}");
    if !r.methods.is_empty() {
        super::methods::print_rows(&r.methods);
    }
    let (lo, hi) = r
        .b_u32_steps
        .iter()
        .map(|b| b.x_step_over_radius.max(b.z_step_over_radius))
        .fold((f64::MAX, 0.0f64), |(lo, hi), s| (lo.min(s), hi.max(s)));
    if !r.b_u32_steps.is_empty() {
        println!(
            "\nSSDO-B's u32 tables: one step of a position is {lo:.1e} to {hi:.1e} radii over the \
             {} built-in views (their box means err by at most half a step)",
            r.b_u32_steps.len()
        );
    }
    println!(
        "\nnon-finite outputs over the grid: {}",
        r.non_finite_outputs
    );
}

/// Right-aligns every column from `from` on (the numbers).
fn right_align(t: &mut comfy_table::Table, from: usize) {
    for c in t.column_iter_mut().skip(from) {
        c.set_cell_alignment(comfy_table::CellAlignment::Right);
    }
}
