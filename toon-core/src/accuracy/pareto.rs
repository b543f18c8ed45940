//! The Pareto front of (time, error) points.

/// For each `(time, error)` point, whether it is on the Pareto front: no other point is
/// at least as fast and at least as accurate, and strictly better in one of the two.
/// A point with a missing or non-finite coordinate is never on the front and does not
/// dominate others.
pub fn pareto_front(points: &[Option<(f64, f64)>]) -> Vec<bool> {
    let finite = |p: &Option<(f64, f64)>| p.filter(|(t, e)| t.is_finite() && e.is_finite());
    points
        .iter()
        .map(|p| {
            let Some((t, e)) = finite(p) else {
                return false;
            };
            !points
                .iter()
                .filter_map(finite)
                .any(|(t2, e2)| t2 <= t && e2 <= e && (t2 < t || e2 < e))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dominated_points_are_off_the_front() {
        let points = [
            Some((1.0, 5.0)), // fastest
            Some((2.0, 2.0)), // on the front
            Some((2.5, 3.0)), // dominated by (2, 2)
            Some((4.0, 1.0)), // most accurate
            None,             // not measured
            Some((2.0, 2.0)), // a tie: neither dominates the other
        ];
        assert_eq!(
            pareto_front(&points),
            [true, true, false, true, false, true]
        );
    }
}
