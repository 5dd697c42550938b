//! Search strategies behind one trait: each asks for candidates (and at which fidelity) given
//! what has been measured so far, until it has nothing more to ask.
//!
//! Every strategy is seeded: the same seed over the same space asks for the same candidates,
//! so a rerun finds everything in the cache and measures nothing.

use crate::pareto::{Point, crowding, ranks};
use crate::space::Candidate;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use std::collections::{HashMap, HashSet};

/// How carefully a candidate is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Fidelity {
    /// Half the size, few repeats, one view per scene: cheap, for screening.
    Low,
    /// The requested size, repeats and every view.
    Full,
}

/// One request: measure candidate `index` at `fidelity`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Ask {
    /// Index into the space's candidates.
    pub index: usize,
    /// How carefully.
    pub fidelity: Fidelity,
}

/// What has been measured: per candidate and fidelity, its objectives (`None`: it failed).
pub type Observations = HashMap<(usize, Fidelity), Option<Point>>;

/// A search strategy.
pub trait Strategy {
    /// The name reports and the T4 export give it.
    fn name(&self) -> String;
    /// The next candidates to measure; empty when the search is done. Asking again for a
    /// measured candidate is allowed (the runner skips it) but a strategy that only repeats
    /// itself is stopped.
    fn ask(&mut self, space: &[Candidate], seen: &Observations) -> Vec<Ask>;
}

/// The strategies by name, for the command line.
pub const NAMES: &[&str] = &["exhaustive", "random", "halving", "evolve", "surrogate"];

/// A strategy by name with a budget (full measurements) and a seed.
pub fn by_name(name: &str, budget: usize, seed: u64) -> Result<Box<dyn Strategy>, String> {
    Ok(match name {
        "exhaustive" => Box::new(Exhaustive { done: false }),
        "random" => Box::new(RandomSearch {
            budget,
            seed,
            done: false,
        }),
        "halving" => Box::new(Halving {
            budget,
            eta: 3,
            seed,
            rung: 0,
        }),
        "evolve" | "nsga2" => Box::new(Evolve::new(budget, seed)),
        "surrogate" => Box::new(Surrogate::new(budget, seed)),
        other => {
            return Err(format!(
                "unknown strategy `{other}`; strategies: {}",
                NAMES.join(", ")
            ));
        }
    })
}

/// Every candidate once, at full fidelity.
pub struct Exhaustive {
    done: bool,
}

impl Strategy for Exhaustive {
    fn name(&self) -> String {
        "exhaustive".into()
    }
    fn ask(&mut self, space: &[Candidate], _: &Observations) -> Vec<Ask> {
        if std::mem::replace(&mut self.done, true) {
            return vec![];
        }
        (0..space.len())
            .map(|index| Ask {
                index,
                fidelity: Fidelity::Full,
            })
            .collect()
    }
}

/// `budget` candidates drawn without replacement.
pub struct RandomSearch {
    budget: usize,
    seed: u64,
    done: bool,
}

impl Strategy for RandomSearch {
    fn name(&self) -> String {
        "random".into()
    }
    fn ask(&mut self, space: &[Candidate], _: &Observations) -> Vec<Ask> {
        if std::mem::replace(&mut self.done, true) {
            return vec![];
        }
        let mut idx: Vec<usize> = (0..space.len()).collect();
        idx.shuffle(&mut Pcg64::seed_from_u64(self.seed));
        idx.truncate(self.budget);
        idx.into_iter()
            .map(|index| Ask {
                index,
                fidelity: Fidelity::Full,
            })
            .collect()
    }
}

/// Successive halving in two rungs: `eta * budget` random candidates measured cheaply, the
/// best `budget` of them (by non-dominated rank, then crowding) measured properly.
pub struct Halving {
    budget: usize,
    eta: usize,
    seed: u64,
    rung: u8,
}

impl Strategy for Halving {
    fn name(&self) -> String {
        format!("halving(eta={})", self.eta)
    }
    fn ask(&mut self, space: &[Candidate], seen: &Observations) -> Vec<Ask> {
        let mut idx: Vec<usize> = (0..space.len()).collect();
        idx.shuffle(&mut Pcg64::seed_from_u64(self.seed));
        idx.truncate(self.eta * self.budget);
        self.rung += 1;
        match self.rung {
            1 => idx
                .into_iter()
                .map(|index| Ask {
                    index,
                    fidelity: Fidelity::Low,
                })
                .collect(),
            2 => best_by_rank(&measured(idx, seen, Fidelity::Low), self.budget)
                .into_iter()
                .map(|index| Ask {
                    index,
                    fidelity: Fidelity::Full,
                })
                .collect(),
            _ => vec![],
        }
    }
}

/// The candidates of `ids` measured at `fidelity` without failing, with their points, in
/// index order: ranks and crowding break ties by position, and a set's order is not the same
/// from one run to the next.
fn measured(
    ids: impl IntoIterator<Item = usize>,
    seen: &Observations,
    fidelity: Fidelity,
) -> Vec<(usize, Point)> {
    let mut out: Vec<(usize, Point)> = ids
        .into_iter()
        .filter_map(|i| seen.get(&(i, fidelity)).copied().flatten().map(|p| (i, p)))
        .collect();
    out.sort_unstable_by_key(|(i, _)| *i);
    out
}

/// The best `n` of `points` by non-dominated rank, then crowding (widest first), then index.
fn best_by_rank(points: &[(usize, Point)], n: usize) -> Vec<usize> {
    let pts: Vec<Point> = points.iter().map(|(_, p)| *p).collect();
    let r = ranks(&pts);
    let c = crowding(&pts, &r);
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| {
        r[a].cmp(&r[b])
            .then(c[b].total_cmp(&c[a]))
            .then(points[a].0.cmp(&points[b].0))
    });
    order.into_iter().take(n).map(|k| points[k].0).collect()
}

/// An NSGA-II-style evolutionary search on the discrete space: a random first population,
/// then generations of children bred from parents picked by binary tournament on
/// (non-dominated rank, crowding distance); a child takes each coordinate (method, variant
/// token, setting value) from either parent, one coordinate mutated, and becomes the nearest
/// unmeasured candidate (Hamming distance on the coordinates). A share of each generation
/// are random immigrants, so the search does not close in on one method too early.
pub struct Evolve {
    budget: usize,
    rng: Pcg64,
    asked: HashSet<usize>,
    population: usize,
}

impl Evolve {
    /// A search of `budget` full measurements seeded with `seed`.
    pub fn new(budget: usize, seed: u64) -> Self {
        Evolve {
            budget,
            rng: Pcg64::seed_from_u64(seed),
            asked: HashSet::new(),
            population: (budget / 6).clamp(4, 24),
        }
    }

    fn take(&mut self, i: usize, out: &mut Vec<Ask>) {
        if self.asked.len() < self.budget && self.asked.insert(i) {
            out.push(Ask {
                index: i,
                fidelity: Fidelity::Full,
            });
        }
    }

    fn random_unasked(&mut self, n: usize) -> Option<usize> {
        let left: Vec<usize> = (0..n).filter(|i| !self.asked.contains(i)).collect();
        (!left.is_empty()).then(|| left[self.rng.random_range(0..left.len())])
    }
}

impl Strategy for Evolve {
    fn name(&self) -> String {
        format!("evolve(nsga2, population={})", self.population)
    }

    fn ask(&mut self, space: &[Candidate], seen: &Observations) -> Vec<Ask> {
        let n = space.len();
        let mut out = Vec::new();
        if self.asked.len() >= self.budget.min(n) {
            return out;
        }
        if self.asked.is_empty() {
            let mut idx: Vec<usize> = (0..n).collect();
            idx.shuffle(&mut self.rng);
            for i in idx.into_iter().take(self.population) {
                self.take(i, &mut out);
            }
            return out;
        }
        let coords: Vec<Vec<String>> = space.iter().map(|c| c.coords()).collect();
        let parents = measured(self.asked.iter().copied(), seen, Fidelity::Full);
        if parents.len() < 2 {
            for _ in 0..self.population {
                if let Some(i) = self.random_unasked(n) {
                    self.take(i, &mut out);
                }
            }
            return out;
        }
        let pts: Vec<Point> = parents.iter().map(|(_, p)| *p).collect();
        let r = ranks(&pts);
        let c = crowding(&pts, &r);
        // `parents` is in index order, so the tournaments are the same from run to run.
        let order: Vec<usize> = (0..parents.len()).collect();
        let better = |a: usize, b: usize| {
            if (r[a], std::cmp::Reverse(ordered(c[a]))) <= (r[b], std::cmp::Reverse(ordered(c[b])))
            {
                a
            } else {
                b
            }
        };
        // Values each coordinate position takes among each method's candidates.
        let mut values: HashMap<(&str, usize), Vec<&str>> = HashMap::new();
        for (cand, k) in space.iter().zip(&coords) {
            for (pos, v) in k.iter().enumerate() {
                let e = values.entry((cand.method.as_str(), pos)).or_default();
                if !e.contains(&v.as_str()) {
                    e.push(v);
                }
            }
        }
        let immigrants = (self.population / 4).max(1);
        let mut tries = 0;
        while out.len() < self.population && tries < 20 * self.population {
            tries += 1;
            if self.asked.len() >= self.budget.min(n) {
                break;
            }
            if out.len() < immigrants {
                if let Some(i) = self.random_unasked(n) {
                    self.take(i, &mut out);
                }
                continue;
            }
            let pick = |rng: &mut Pcg64| {
                let a = order[rng.random_range(0..order.len())];
                let b = order[rng.random_range(0..order.len())];
                better(a, b)
            };
            let pa = parents[pick(&mut self.rng)].0;
            let pb = parents[pick(&mut self.rng)].0;
            let method = space[pa].method.as_str();
            let (ka, kb) = (&coords[pa], &coords[pb]);
            let mut child: Vec<String> = ka.clone();
            if space[pb].method == method && ka.len() == kb.len() {
                for (pos, v) in child.iter_mut().enumerate() {
                    if self.rng.random_bool(0.5) {
                        *v = kb[pos].clone();
                    }
                }
            }
            if child.len() > 1 {
                let pos = self.rng.random_range(1..child.len());
                if let Some(vals) = values.get(&(method, pos)) {
                    child[pos] = vals[self.rng.random_range(0..vals.len())].to_string();
                }
            }
            // The nearest unasked candidate of the same method (ties: the lowest index).
            let best = (0..n)
                .filter(|i| !self.asked.contains(i) && space[*i].method == method)
                .min_by_key(|&i| {
                    let k = &coords[i];
                    let d = k.iter().zip(&child).filter(|(x, y)| x != y).count()
                        + k.len().abs_diff(child.len());
                    (d, i)
                });
            match best {
                Some(i) => self.take(i, &mut out),
                None => {
                    if let Some(i) = self.random_unasked(n) {
                        self.take(i, &mut out);
                    }
                }
            }
        }
        out
    }
}

/// A model-based search (Bayesian optimisation on the discrete space): after a random start,
/// a Gaussian process on the candidates' coordinates predicts each unmeasured candidate's log
/// time and error with an uncertainty, and each round measures the candidates whose
/// optimistic prediction (the mean less one standard deviation) would add the most
/// hypervolume to the front so far. The kernel counts the coordinates (variant-name tokens
/// and setting values) two candidates share, singly and in pairs, so it learns interactions
/// such as "a strong occlusion helps at mip 0 and hurts at mip 2".
pub struct Surrogate {
    budget: usize,
    rng: Pcg64,
    asked: HashSet<usize>,
    batch: usize,
}

impl Surrogate {
    /// A search of `budget` full measurements seeded with `seed`.
    pub fn new(budget: usize, seed: u64) -> Self {
        Surrogate {
            budget,
            rng: Pcg64::seed_from_u64(seed),
            asked: HashSet::new(),
            batch: (budget / 8).clamp(2, 16),
        }
    }
}

/// `log(ratio + LOG_FLOOR)`: keeps the no-occlusion candidate's zero time finite.
const LOG_FLOOR: f64 = 1e-3;
/// Share of the budget spent on the random start: enough points to fit a first model.
const START_SHARE: f64 = 0.2;
/// Standard deviations of optimism: 1 favours uncertain candidates as much as good ones.
const KAPPA: f64 = 1.0;
/// The kernel's noise term: measurements are cached, so nearly noise-free; this keeps the
/// Gram matrix well conditioned.
const NOISE: f64 = 0.01;
/// Every this-many picks of a round is random (0: none).
const RANDOM_EVERY: usize = 4;

/// The kernel: 1 + s + s(s-1)/2 for the s coordinates two candidates of one method share
/// (main effects and pairwise interactions), scaled so a candidate's kernel with itself is 1.
fn kernel(a: &[String], b: &[String], same_method: bool) -> f64 {
    let m = a.len().max(b.len()) as f64;
    let s = if same_method {
        a.iter().zip(b).filter(|(x, y)| x == y).count() as f64
    } else {
        0.0
    };
    (1.0 + s + s * (s - 1.0) / 2.0) / (1.0 + m + m * (m - 1.0) / 2.0)
}

/// The inverse of a symmetric positive definite matrix (Gauss-Jordan with pivoting).
fn inverse(mut a: Vec<Vec<f64>>) -> Vec<Vec<f64>> {
    let n = a.len();
    let mut inv: Vec<Vec<f64>> = (0..n)
        .map(|i| (0..n).map(|j| if i == j { 1.0 } else { 0.0 }).collect())
        .collect();
    for col in 0..n {
        let piv = (col..n)
            .max_by(|&p, &q| a[p][col].abs().total_cmp(&a[q][col].abs()))
            .expect("rows left");
        a.swap(col, piv);
        inv.swap(col, piv);
        let d = a[col][col];
        if d.abs() < 1e-12 {
            continue;
        }
        for k in 0..n {
            a[col][k] /= d;
            inv[col][k] /= d;
        }
        for r in 0..n {
            if r != col && a[r][col] != 0.0 {
                let f = a[r][col];
                for k in 0..n {
                    a[r][k] -= f * a[col][k];
                    inv[r][k] -= f * inv[col][k];
                }
            }
        }
    }
    inv
}

impl Strategy for Surrogate {
    fn name(&self) -> String {
        format!("surrogate(gp, batch={})", self.batch)
    }

    fn ask(&mut self, space: &[Candidate], seen: &Observations) -> Vec<Ask> {
        let n = space.len();
        let limit = self.budget.min(n);
        let mut out = Vec::new();
        if self.asked.len() >= limit {
            return out;
        }
        let mut left: Vec<usize> = (0..n).filter(|i| !self.asked.contains(i)).collect();
        let take = |i: usize, asked: &mut HashSet<usize>, out: &mut Vec<Ask>| {
            if asked.insert(i) {
                out.push(Ask {
                    index: i,
                    fidelity: Fidelity::Full,
                });
            }
        };
        let start = ((limit as f64 * START_SHARE) as usize)
            .clamp(4, 32)
            .min(limit);
        if self.asked.is_empty() {
            left.shuffle(&mut self.rng);
            for &i in left.iter().take(start) {
                take(i, &mut self.asked, &mut out);
            }
            return out;
        }
        let coords: Vec<Vec<String>> = space.iter().map(|c| c.coords()).collect();
        let ok = measured(self.asked.iter().copied(), seen, Fidelity::Full);
        let want = self.batch.min(limit - self.asked.len());
        if ok.len() < 3 {
            left.shuffle(&mut self.rng);
            for &i in left.iter().take(want) {
                take(i, &mut self.asked, &mut out);
            }
            return out;
        }
        let k =
            |i: usize, j: usize| kernel(&coords[i], &coords[j], space[i].method == space[j].method);
        let m = ok.len();
        let noise = NOISE;
        let gram: Vec<Vec<f64>> = (0..m)
            .map(|a| {
                (0..m)
                    .map(|b| k(ok[a].0, ok[b].0) + if a == b { noise } else { 0.0 })
                    .collect()
            })
            .collect();
        let kinv = inverse(gram);
        // Standardised targets: log time and error.
        let standard = |y: Vec<f64>| {
            let mean = y.iter().sum::<f64>() / m as f64;
            let sd = (y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / m as f64)
                .sqrt()
                .max(1e-12);
            let z: Vec<f64> = y.iter().map(|v| (v - mean) / sd).collect();
            let alpha: Vec<f64> = (0..m)
                .map(|a| (0..m).map(|b| kinv[a][b] * z[b]).sum())
                .collect();
            (mean, sd, alpha)
        };
        let (mt, sdt, at) = standard(ok.iter().map(|(_, p)| (p.time + LOG_FLOOR).ln()).collect());
        let (me, sde, ae) = standard(ok.iter().map(|(_, p)| p.error).collect());
        let kappa = KAPPA;
        let predicted: HashMap<usize, Point> = left
            .iter()
            .map(|&i| {
                let kx: Vec<f64> = ok.iter().map(|(j, _)| k(i, *j)).collect();
                let mean = |alpha: &[f64]| kx.iter().zip(alpha).map(|(a, b)| a * b).sum::<f64>();
                let var = (1.0
                    - (0..m)
                        .map(|a| kx[a] * (0..m).map(|b| kinv[a][b] * kx[b]).sum::<f64>())
                        .sum::<f64>())
                .max(0.0);
                let sd = var.sqrt();
                let p = Point {
                    time: ((mt + sdt * (mean(&at) - kappa * sd)).exp() - LOG_FLOOR).max(0.0),
                    error: me + sde * (mean(&ae) - kappa * sd),
                };
                (i, p)
            })
            .collect();
        let pts: Vec<Point> = ok.iter().map(|(_, p)| *p).collect();
        let reference = Point {
            time: pts.iter().map(|p| p.time).fold(0.0, f64::max) * 1.1 + LOG_FLOOR,
            error: pts.iter().map(|p| p.error).fold(0.0, f64::max) * 1.01 + 1e-9,
        };
        let mut with = pts.clone();
        let rand_every = RANDOM_EVERY;
        for pick in 0..want {
            left.retain(|i| !self.asked.contains(i));
            if left.is_empty() {
                break;
            }
            if rand_every > 0 && pick % rand_every == rand_every - 1 {
                let i = left[self.rng.random_range(0..left.len())];
                take(i, &mut self.asked, &mut out);
                continue;
            }
            // The best optimistic improvement, given what this round already picked.
            let now = crate::pareto::hypervolume(&with, reference);
            let mut best: Option<(f64, usize)> = None;
            for &i in &left {
                with.push(predicted[&i]);
                let gain = crate::pareto::hypervolume(&with, reference) - now;
                with.pop();
                if best.is_none_or(|(g, j)| gain > g || (gain == g && i < j)) {
                    best = Some((gain, i));
                }
            }
            let (gain, i) = best.expect("candidates left");
            let i = if gain > 0.0 {
                with.push(predicted[&i]);
                i
            } else {
                left[self.rng.random_range(0..left.len())]
            };
            take(i, &mut self.asked, &mut out);
        }
        out
    }
}

/// A total order key for crowding distances (infinity largest).
fn ordered(x: f64) -> u64 {
    if x.is_infinite() {
        u64::MAX
    } else {
        (x * 1e9) as u64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::pareto::{front, hypervolume};
    use std::collections::BTreeMap;

    /// A synthetic space: time grows with the token `s`, error falls with it and with a
    /// setting's distance from 1.
    fn space() -> Vec<Candidate> {
        let mut out = vec![];
        for m in ["a", "b"] {
            for s in [4, 6, 8, 12, 16, 24, 32, 64] {
                for k in ["x", "y"] {
                    for v in [0.25f32, 0.5, 1.0, 2.0, 4.0] {
                        for w in [0.25f32, 0.5, 1.0, 2.0, 4.0] {
                            out.push(Candidate {
                                method: m.into(),
                                variant: format!("ssdo-{m}-s{s}-{k}"),
                                settings: BTreeMap::from([
                                    ("radius_scale".to_string(), v),
                                    ("occlusion_strength".to_string(), w),
                                ]),
                            });
                        }
                    }
                }
            }
        }
        out
    }

    fn objective(c: &Candidate) -> Point {
        let s: f64 = c.variant.split('-').nth(2).unwrap()[1..].parse().unwrap();
        let v = c.settings["radius_scale"] as f64;
        let w = c.settings["occlusion_strength"] as f64 * if c.method == "a" { 2.0 } else { 1.0 };
        let m = if c.method == "a" { 1.0 } else { 1.6 };
        let k = if c.variant.ends_with('x') { 1.0 } else { 1.3 };
        Point {
            time: m * k * s,
            error: (1.0 / s + v.ln().abs() * 0.1 + w.ln().abs() * 0.05) / k,
        }
    }

    fn run(s: &mut dyn Strategy, space: &[Candidate]) -> (Observations, usize) {
        let mut seen = Observations::new();
        let mut asked = 0;
        loop {
            let asks = s.ask(space, &seen);
            if asks.is_empty() {
                break;
            }
            for a in asks {
                asked += 1;
                seen.entry((a.index, a.fidelity))
                    .or_insert(Some(objective(&space[a.index])));
            }
        }
        (seen, asked)
    }

    #[test]
    fn strategies_are_seeded_and_respect_their_budget() {
        let sp = space();
        for name in NAMES {
            let (a, _) = run(by_name(name, 20, 7).unwrap().as_mut(), &sp);
            let (b, _) = run(by_name(name, 20, 7).unwrap().as_mut(), &sp);
            let keys = |o: &Observations| {
                let mut k: Vec<_> = o.keys().copied().collect();
                k.sort_by_key(|(i, f)| (*i, *f == Fidelity::Full));
                k
            };
            assert_eq!(keys(&a), keys(&b), "{name} is not deterministic");
            let full = a.keys().filter(|(_, f)| *f == Fidelity::Full).count();
            if *name == "exhaustive" {
                assert_eq!(full, sp.len());
            } else {
                assert!(full <= 20, "{name}: {full} full measurements");
                assert!(full >= 10, "{name}: only {full}");
            }
        }
        assert!(by_name("annealing", 1, 1).err().unwrap().contains("evolve"));
    }

    #[test]
    fn learning_strategies_beat_random_on_a_structured_space() {
        let sp = space();
        let all: Vec<Point> = sp.iter().map(objective).collect();
        let reference = Point {
            time: all.iter().map(|p| p.time).fold(0.0, f64::max),
            error: all.iter().map(|p| p.error).fold(0.0, f64::max),
        };
        let best = hypervolume(&all, reference);
        let hv = |o: &Observations| {
            let pts: Vec<Point> = o.values().filter_map(|p| *p).collect();
            hypervolume(&pts, reference) / best
        };
        let mut e = 0.0;
        let mut r = 0.0;
        let mut m = 0.0;
        for seed in 0..8 {
            e += hv(&run(by_name("evolve", 100, seed).unwrap().as_mut(), &sp).0) / 8.0;
            r += hv(&run(by_name("random", 100, seed).unwrap().as_mut(), &sp).0) / 8.0;
            m += hv(&run(by_name("surrogate", 100, seed).unwrap().as_mut(), &sp).0) / 8.0;
        }
        eprintln!(
            "mean hypervolume ratio with 100 of {}: evolve {e:.4}, surrogate {m:.4}, random {r:.4}",
            sp.len()
        );
        assert!(e > r, "evolve {e} vs random {r} over 8 seeds");
        assert!(m > r, "surrogate {m} vs random {r} over 8 seeds");
        assert!(!front(&all).is_empty());
    }
}
