//! The stress suite's picture: depth box-average error against resolution, one line per
//! precision mode, with the tolerance drawn across (SVG, plotters).

use super::StressReport;
use crate::failure::Failure;
use plotters::prelude::*;
use std::path::Path;

/// The lowest the error axis goes (a log axis has no zero: exact results sit on its floor).
const FLOOR: f64 = 1e-12;

/// Texels of a `WIDTHxHEIGHT` name.
fn texels(res: &str) -> f64 {
    let (w, h) = res.split_once('x').expect("WIDTHxHEIGHT");
    w.parse::<f64>().unwrap_or(1.0) * h.parse::<f64>().unwrap_or(1.0)
}

/// Writes the plot.
pub fn write(path: &Path, report: &StressReport) -> Result<(), Failure> {
    let fail = |e: String| Failure {
        code: 1,
        message: format!("cannot draw {}: {e}", path.display()),
    };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| fail(e.to_string()))?;
    }
    let xs: Vec<f64> = report.resolutions.iter().map(|r| texels(r)).collect();
    let (x_lo, x_hi) = (
        xs.iter().copied().fold(f64::MAX, f64::min) / 1.5,
        xs.iter().copied().fold(1.0, f64::max) * 1.5,
    );
    let y_hi = report
        .modes
        .values()
        .flat_map(|m| m.max_abs_error.values().copied())
        .filter(|v| v.is_finite())
        .fold(report.depth_tolerance, f64::max)
        * 10.0;
    let y_lo = report
        .modes
        .values()
        .flat_map(|m| m.max_abs_error.values().copied())
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold(report.depth_tolerance, f64::min)
        .max(FLOOR)
        / 10.0;
    let root = SVGBackend::new(path, (900, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!(
                "SAT depth box-average error vs resolution ({})",
                report.adapter
            ),
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d((x_lo..x_hi).log_scale(), (y_lo..y_hi).log_scale())
        .map_err(|e| fail(e.to_string()))?;
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .bold_line_style(BLACK.mix(0.15))
        .x_desc("texels (width x height)")
        .y_desc("max |box average - f64| (depth in [0, 1])")
        .x_label_formatter(&|v| format!("{v:.0e}"))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .draw()
        .map_err(|e| fail(e.to_string()))?;
    let colours = [RED, BLUE, RGBColor(0, 150, 0), MAGENTA];
    for (i, (name, m)) in report.modes.iter().enumerate() {
        let colour = colours[i % colours.len()];
        let pts: Vec<(f64, f64)> = report
            .resolutions
            .iter()
            .map(|r| {
                let e = m.max_abs_error[r];
                (texels(r), if e.is_finite() { e.max(y_lo) } else { y_hi })
            })
            .collect();
        chart
            .draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))
            .map_err(|e| fail(e.to_string()))?
            .label(name.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
        chart
            .draw_series(pts.into_iter().map(|p| Circle::new(p, 3, colour.filled())))
            .map_err(|e| fail(e.to_string()))?;
    }
    let tol = report.depth_tolerance;
    chart
        .draw_series(LineSeries::new(
            vec![(x_lo, tol), (x_hi, tol)],
            BLACK.stroke_width(1),
        ))
        .map_err(|e| fail(e.to_string()))?
        .label(format!("tolerance {tol:.0e}"))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.mix(0.5)));
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.9))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(|e| fail(e.to_string()))?;
    root.present().map_err(|e| fail(e.to_string()))?;
    Ok(())
}
