//! Root bracketing by bisection.

/// A root of `f` between `positive` and `negative` by bisection, with
/// `f(positive) > 0 > f(negative)`; either end may be the smaller. Each of the
/// `iterations` halvings moves the end on the side of the midpoint's sign
/// (`f > 0`: the positive end, otherwise the negative end), so a root stays
/// bracketed; the result is the last midpoint. The bracket is not checked:
/// with no sign change the result is an end of the interval.
pub fn bisect(
    f: impl Fn(f64) -> f64,
    mut positive: f64,
    mut negative: f64,
    iterations: u32,
) -> f64 {
    for _ in 0..iterations {
        let mid = 0.5 * (positive + negative);
        if f(mid) > 0.0 {
            positive = mid;
        } else {
            negative = mid;
        }
    }
    0.5 * (positive + negative)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_a_root_from_either_side() {
        let f = |x: f64| 2.0 - x * x;
        let up = bisect(f, 0.0, 2.0, 100);
        assert!((up - std::f64::consts::SQRT_2).abs() < 1e-15);
        let g = |x: f64| x * x - 2.0;
        let down = bisect(g, 2.0, 0.0, 100);
        assert_eq!(up, down);
    }

    #[test]
    fn each_iteration_halves_the_bracket() {
        let x = bisect(|x| 0.3 - x, 0.0, 1.0, 10);
        assert!((x - 0.3).abs() <= 0.5f64.powi(11));
        assert_eq!(bisect(|x| 0.3 - x, 0.0, 1.0, 0), 0.5);
    }
}
