//! The seeded search that fits a method's numeric settings to an objective (in `ssdo fit`:
//! the mean final-colour FLIP over the training views).
//!
//! Strategy, after XeGTAO's fit of its constants: a seeded random scatter over the declared
//! ranges (plus the starting point) picks a start; then rounds of coordinate search visit the
//! settings in a seeded order, try `steps` evenly spaced values (log-spaced for multiplicative
//! settings) across a window around the current best, keep the best, and narrow the window
//! each round. With a deterministic objective the result depends only on the seed.

use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use serde::Serialize;
use ssdo_core::SsdoSettings;
use ssdo_core::tuning::SettingRange;

/// How hard to search.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FitConfig {
    /// Seed of the scatter and of the visiting order.
    pub seed: u64,
    /// Random points tried before the coordinate search.
    pub scatter: u32,
    /// Rounds of coordinate search.
    pub rounds: u32,
    /// Values tried per setting and round.
    pub steps: u32,
    /// Each round's window is this share of the previous one.
    pub shrink: f32,
}

impl Default for FitConfig {
    fn default() -> Self {
        FitConfig {
            seed: 1,
            // 12 points: enough to leave a bad start behind, cheap beside the rounds.
            scatter: 12,
            // 3 rounds of 5 steps narrowing by 0.4: the last step is 1/50 of a range wide.
            rounds: 3,
            steps: 5,
            shrink: 0.4,
        }
    }
}

/// One evaluated point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Trial {
    /// The settings tried.
    pub settings: SsdoSettings,
    /// The objective (lower is better; infinite where it failed).
    pub score: f64,
}

/// What a fit found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FitResult {
    /// The start's score.
    pub start_score: f64,
    /// The best settings found.
    pub best: SsdoSettings,
    /// Their score.
    pub best_score: f64,
    /// Every trial, in order.
    pub trials: Vec<Trial>,
}

/// A position in [0, 1] of `v` in `r` (log-scaled where the range is).
fn to_unit(r: &SettingRange, v: f32) -> f64 {
    let (lo, hi, v) = (
        r.lo as f64,
        r.hi as f64,
        (v as f64).clamp(r.lo as f64, r.hi as f64),
    );
    if r.log {
        (v.ln() - lo.ln()) / (hi.ln() - lo.ln())
    } else {
        (v - lo) / (hi - lo)
    }
}

/// The value at unit position `u` of `r`.
fn from_unit(r: &SettingRange, u: f64) -> f32 {
    let (lo, hi, u) = (r.lo as f64, r.hi as f64, u.clamp(0.0, 1.0));
    let v = if r.log {
        (lo.ln() + u * (hi.ln() - lo.ln())).exp()
    } else {
        lo + u * (hi - lo)
    };
    // Rounded to 4 significant digits, so fitted files and tables read cleanly.
    let digits = 4 - v.abs().max(1e-9).log10().ceil() as i32;
    let scale = 10f64.powi(digits);
    ((v * scale).round() / scale).clamp(lo, hi) as f32
}

/// Minimises `objective` over `ranges`, starting from `start`. `progress` hears each trial's
/// number and the best score so far.
pub fn fit(
    start: SsdoSettings,
    ranges: &[&SettingRange],
    config: &FitConfig,
    mut objective: impl FnMut(&SsdoSettings) -> f64,
    mut progress: impl FnMut(usize, f64),
) -> FitResult {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(config.seed);
    let mut trials: Vec<Trial> = Vec::new();
    let mut eval = |s: SsdoSettings, trials: &mut Vec<Trial>| {
        // A point already measured is not measured again.
        if let Some(t) = trials.iter().find(|t| t.settings == s) {
            return t.score;
        }
        let score = objective(&s);
        let score = if score.is_nan() { f64::INFINITY } else { score };
        trials.push(Trial { settings: s, score });
        score
    };
    let start_score = eval(start, &mut trials);
    let (mut best, mut best_score) = (start, start_score);
    progress(trials.len(), best_score);
    for _ in 0..config.scatter {
        let mut s = start;
        for r in ranges {
            s.set(r.name, from_unit(r, rng.random::<f64>()))
                .expect("declared ranges name settings");
        }
        let score = eval(s, &mut trials);
        if score < best_score {
            (best, best_score) = (s, score);
        }
        progress(trials.len(), best_score);
    }
    let mut window = 1.0f64;
    let mut order: Vec<usize> = (0..ranges.len()).collect();
    for _ in 0..config.rounds {
        order.shuffle(&mut rng);
        for &k in &order {
            let r = ranges[k];
            let centre = to_unit(r, best.get(r.name).expect("declared"));
            let lo = (centre - window / 2.0).max(0.0);
            let hi = (centre + window / 2.0).min(1.0);
            for i in 0..config.steps.max(2) {
                let u = lo + (hi - lo) * i as f64 / (config.steps.max(2) - 1) as f64;
                let mut s = best;
                s.set(r.name, from_unit(r, u)).expect("declared");
                let score = eval(s, &mut trials);
                if score < best_score {
                    (best, best_score) = (s, score);
                }
                progress(trials.len(), best_score);
            }
        }
        window *= config.shrink as f64;
    }
    FitResult {
        start_score,
        best,
        best_score,
        trials,
    }
}

/// Which end of its declared range a fitted value sits at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum RangeEnd {
    /// The range's low end (`SettingRange::lo`).
    Low,
    /// The range's high end (`SettingRange::hi`).
    High,
}

/// The searched settings whose best value sits at an end of its declared range: the search
/// could not look past it, so the optimum may lie beyond (widen `tuning::RANGES` and rerun).
pub fn at_range_ends(
    best: &SsdoSettings,
    ranges: &[&SettingRange],
) -> Vec<(&'static str, f32, RangeEnd)> {
    ranges
        .iter()
        .filter_map(|r| {
            let v = best.get(r.name).expect("declared ranges name settings");
            // Within a thousandth of the range (in the search's own unit scale) of an end.
            let u = to_unit(r, v);
            if u <= 1e-3 {
                Some((r.name, v, RangeEnd::Low))
            } else if u >= 1.0 - 1e-3 {
                Some((r.name, v, RangeEnd::High))
            } else {
                None
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use ssdo_core::Method;
    use ssdo_core::tuning::ranges_for;

    /// A bowl with its minimum inside the ranges, away from the defaults.
    fn bowl(s: &SsdoSettings) -> f64 {
        let a = (s.occlusion_strength as f64).ln() - 1.5f64.ln();
        let b = s.paper_shading as f64 - 0.3;
        let c = (s.edge_threshold as f64).ln() - 0.25f64.ln();
        a * a + b * b + c * c + 0.01 * (s.indirect_strength as f64 - 0.8).powi(2)
    }

    #[test]
    fn the_search_finds_the_bowls_minimum() {
        let ranges = ranges_for(Method::C);
        let r = fit(
            SsdoSettings::default(),
            &ranges,
            &FitConfig::default(),
            bowl,
            |_, _| {},
        );
        assert!(r.best_score < r.start_score);
        assert!(r.best_score < 0.01, "{}", r.best_score);
        assert!(
            (r.best.occlusion_strength - 1.5).abs() < 0.15,
            "{:?}",
            r.best
        );
        assert!((r.best.paper_shading - 0.3).abs() < 0.1, "{:?}", r.best);
        // Every trial stays inside the declared ranges.
        for t in &r.trials {
            for range in &ranges {
                let v = t.settings.get(range.name).unwrap();
                assert!((range.lo..=range.hi).contains(&v), "{} = {v}", range.name);
            }
        }
    }

    #[test]
    fn the_same_seed_gives_the_same_fit_and_another_seed_another_path() {
        let ranges = ranges_for(Method::B);
        let run = |seed| {
            fit(
                SsdoSettings::default(),
                &ranges,
                &FitConfig {
                    seed,
                    ..Default::default()
                },
                bowl,
                |_, _| {},
            )
        };
        let (a, b, c) = (run(7), run(7), run(8));
        assert_eq!(a, b);
        assert_ne!(a.trials, c.trials);
    }

    #[test]
    fn a_failing_objective_is_never_the_best() {
        let ranges = ranges_for(Method::A);
        let r = fit(
            SsdoSettings::default(),
            &ranges,
            &FitConfig::default(),
            |s| {
                if s.depth_bias > 0.1 {
                    f64::NAN
                } else {
                    bowl(s)
                }
            },
            |_, _| {},
        );
        assert!(r.best.depth_bias <= 0.1 && r.best_score.is_finite());
        assert!(r.trials.iter().any(|t| t.score.is_infinite()));
    }

    #[test]
    fn a_minimum_beyond_a_range_is_reported_at_its_end() {
        let ranges = ranges_for(Method::C);
        let lo = ranges
            .iter()
            .find(|r| r.name == "edge_threshold")
            .unwrap()
            .lo;
        // The bowl's edge_threshold minimum moved below the range: the search stops at `lo`.
        let beyond = |s: &SsdoSettings| {
            bowl(s) - (s.edge_threshold as f64).ln().powi(2)
                + ((s.edge_threshold as f64).ln() - (lo as f64 / 10.0).ln()).powi(2)
        };
        let r = fit(
            SsdoSettings::default(),
            &ranges,
            &FitConfig::default(),
            beyond,
            |_, _| {},
        );
        let ends = at_range_ends(&r.best, &ranges);
        assert!(
            ends.contains(&("edge_threshold", lo, RangeEnd::Low)),
            "{ends:?} {:?}",
            r.best
        );
        // The bowl's own minimum lies inside every range: nothing is reported there.
        let inside = fit(
            SsdoSettings::default(),
            &ranges,
            &FitConfig::default(),
            bowl,
            |_, _| {},
        );
        let ends = at_range_ends(&inside.best, &ranges);
        assert!(
            !ends.iter().any(|e| e.0 == "edge_threshold"
                || e.0 == "occlusion_strength"
                || e.0 == "paper_shading"),
            "{ends:?}"
        );
    }

    #[test]
    fn unit_positions_round_trip_in_linear_and_log_ranges() {
        for r in ssdo_core::tuning::RANGES {
            for u in [0.0, 0.25, 0.5, 1.0] {
                let v = from_unit(r, u);
                assert!((to_unit(r, v) - u).abs() < 1e-3, "{} {u} -> {v}", r.name);
            }
        }
    }
}
