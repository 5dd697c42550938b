//! Two-objective fronts (time and error, both minimised): non-dominated sorting, crowding
//! distance and the hypervolume a front dominates.

/// One evaluated point: `time` and `error`, both lower-is-better.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// Run time (ms, or a ratio to the baseline).
    pub time: f64,
    /// Error against the truth.
    pub error: f64,
}

impl Point {
    /// Whether `self` is at least as good in both and better in one.
    pub fn dominates(&self, o: &Point) -> bool {
        self.time <= o.time && self.error <= o.error && (self.time < o.time || self.error < o.error)
    }
}

/// Indices of the non-dominated points, sorted by time (ties: the first index wins, so equal
/// points appear once).
pub fn front(points: &[Point]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..points.len())
        .filter(|&i| points[i].time.is_finite() && points[i].error.is_finite())
        .collect();
    order.sort_by(|&a, &b| {
        points[a]
            .time
            .total_cmp(&points[b].time)
            .then(points[a].error.total_cmp(&points[b].error))
            .then(a.cmp(&b))
    });
    let mut out = Vec::new();
    let mut best = f64::INFINITY;
    for i in order {
        if points[i].error < best {
            best = points[i].error;
            out.push(i);
        }
    }
    out
}

/// Non-dominated ranks: 0 for the front, 1 for the front of the rest, and so on (non-finite
/// points get the last rank).
pub fn ranks(points: &[Point]) -> Vec<usize> {
    let mut rank = vec![usize::MAX; points.len()];
    let mut left: Vec<usize> = (0..points.len()).collect();
    let mut r = 0;
    while !left.is_empty() {
        let sub: Vec<Point> = left.iter().map(|&i| points[i]).collect();
        let f = front(&sub);
        if f.is_empty() {
            break;
        }
        for &k in &f {
            rank[left[k]] = r;
        }
        let taken: std::collections::HashSet<usize> = f.iter().map(|&k| left[k]).collect();
        left.retain(|i| !taken.contains(i));
        r += 1;
    }
    for x in rank.iter_mut().filter(|x| **x == usize::MAX) {
        *x = r;
    }
    rank
}

/// NSGA-II's crowding distance of each point within its rank (ends: infinity).
pub fn crowding(points: &[Point], ranks: &[usize]) -> Vec<f64> {
    let mut d = vec![0.0; points.len()];
    let max_rank = ranks.iter().copied().max().unwrap_or(0);
    for r in 0..=max_rank {
        let members: Vec<usize> = (0..points.len()).filter(|&i| ranks[i] == r).collect();
        for axis in 0..2 {
            let key = |i: usize| {
                if axis == 0 {
                    points[i].time
                } else {
                    points[i].error
                }
            };
            let mut m = members.clone();
            m.sort_by(|&a, &b| key(a).total_cmp(&key(b)));
            let (Some(&first), Some(&last)) = (m.first(), m.last()) else {
                continue;
            };
            let span = key(last) - key(first);
            d[first] = f64::INFINITY;
            d[last] = f64::INFINITY;
            if span > 0.0 && span.is_finite() {
                for w in m.windows(3) {
                    d[w[1]] += (key(w[2]) - key(w[0])) / span;
                }
            }
        }
    }
    d
}

/// The area dominated by `points` and bounded by `reference` (points beyond it add nothing).
pub fn hypervolume(points: &[Point], reference: Point) -> f64 {
    let inside: Vec<Point> = points
        .iter()
        .copied()
        .filter(|p| p.time < reference.time && p.error < reference.error)
        .collect();
    let f = front(&inside);
    let mut area = 0.0;
    let mut prev_error = reference.error;
    for &i in &f {
        let p = inside[i];
        // Sorted by time, errors falling: each member adds the strip below the previous one.
        area += (reference.time - p.time) * (prev_error - p.error);
        prev_error = p.error;
    }
    area
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(time: f64, error: f64) -> Point {
        Point { time, error }
    }

    #[test]
    fn front_keeps_exactly_the_non_dominated() {
        let pts = [
            p(1.0, 5.0),
            p(2.0, 3.0),
            p(3.0, 4.0),
            p(4.0, 1.0),
            p(2.0, 3.0),
            p(f64::NAN, 0.0),
        ];
        assert_eq!(front(&pts), vec![0, 1, 3]);
        let r = ranks(&pts);
        assert_eq!(r[0], 0);
        assert_eq!(r[2], 2, "dominated by the duplicate too");
        assert_eq!(
            r[4], 1,
            "a duplicate is dominated by nothing but ranks after its twin"
        );
        // Brute force: a front member is dominated by no point.
        for &i in &front(&pts) {
            assert!(!pts.iter().any(|q| q.dominates(&pts[i])));
        }
    }

    #[test]
    fn hypervolume_matches_a_hand_sum_and_grows_with_better_points() {
        let pts = [p(1.0, 3.0), p(2.0, 1.0)];
        // (4-1)*(4-3) + (4-2)*(3-1) = 3 + 4
        assert_eq!(hypervolume(&pts, p(4.0, 4.0)), 7.0);
        let better = [p(1.0, 3.0), p(2.0, 1.0), p(1.5, 1.5)];
        assert!(hypervolume(&better, p(4.0, 4.0)) > 7.0);
        assert_eq!(hypervolume(&[p(5.0, 0.0)], p(4.0, 4.0)), 0.0);
    }

    #[test]
    fn crowding_marks_the_ends_infinite() {
        let pts = [p(1.0, 3.0), p(2.0, 2.0), p(3.0, 1.0)];
        let r = ranks(&pts);
        let c = crowding(&pts, &r);
        assert!(c[0].is_infinite() && c[2].is_infinite() && c[1].is_finite() && c[1] > 0.0);
    }
}
