//! Small named control blocks, in the style of ROSCO's function library
//! (N. Abbas et al., "A reference open-source controller for fixed and
//! floating offshore wind turbines", Wind Energ. Sci. 7, 2022): saturation,
//! dead zone, a rate-limited first-order actuator, a discrete PI controller
//! with anti-windup and a first-order low-pass filter. Each is a plain
//! function or a `Copy` struct without allocation; units are the caller's.

/// `x` limited to `[lo, hi]` (`lo <= hi`).
#[inline]
pub fn saturate(x: f64, lo: f64, hi: f64) -> f64 {
    x.max(lo).min(hi)
}

/// Dead zone of half-width `width` (≥ 0): `0` inside `[-width, width]`, the
/// excess outside, `x - sat(x, -width, width)` (continuous). Ioannou & Sun,
/// *Robust Adaptive Control* (1996), Sec. 8.5.4: the adaptation is driven by
/// the part of the error that a bounded disturbance cannot explain.
#[inline]
pub fn dead_zone(x: f64, width: f64) -> f64 {
    x - saturate(x, -width, width)
}

/// Exact solution over `h` [s] of the rate-limited first-order actuator
/// `dx/dt = sat((target - x)/tau, -rate_max, rate_max)` with `target` held
/// (a hydraulic pitch servo): first at the rate limit while the gap exceeds
/// `rate_max tau`, then exponentially. `tau > 0` [s], `rate_max > 0`
/// [unit of x per s].
pub fn rate_limited_lag(x: f64, target: f64, tau: f64, rate_max: f64, h: f64) -> f64 {
    let gap = target - x;
    let linear_gap = rate_max * tau;
    let mut x = x;
    let mut remaining = h;
    if gap.abs() > linear_gap {
        // Time at the rate limit until the gap shrinks to rate_max tau.
        let t_limited = (gap.abs() - linear_gap) / rate_max;
        if t_limited >= h {
            return x + gap.signum() * rate_max * h;
        }
        x += gap.signum() * rate_max * t_limited;
        remaining -= t_limited;
    }
    target + (x - target) * (-remaining / tau).exp()
}

/// Whether the actuator of [`rate_limited_lag`] starts the step at its rate limit.
#[inline]
pub fn at_rate_limit(x: f64, target: f64, tau: f64, rate_max: f64) -> bool {
    (target - x).abs() > rate_max * tau
}

/// Discrete PI controller with the integral clamped to the output limits
/// (anti-windup by integrator clamping, as ROSCO's `PIController`):
/// `I ← sat(I + k_i e h, lo, hi)`, output `sat(k_p e + I, lo, hi)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PiController {
    /// The integral part [unit of the output].
    pub integral: f64,
}

impl PiController {
    /// Advances by `h` [s] with error `e` and gains `k_p`, `k_i` (possibly
    /// scheduled) and returns the saturated output.
    pub fn update(&mut self, e: f64, k_p: f64, k_i: f64, h: f64, lo: f64, hi: f64) -> f64 {
        self.integral = saturate(self.integral + k_i * e * h, lo, hi);
        saturate(k_p * e + self.integral, lo, hi)
    }
}

/// A C¹ minimum of `a` and the ceiling `b` [same unit], with its exact
/// derivative `d/da` [-]: `a` below `b - width`, `b` above `b + width`, and
/// between them the parabola `a - (a - b + width)²/(4 width)` that joins both
/// with matching slopes (`width > 0`). A reference capped by it has a
/// derivative that goes to zero over the blend instead of stepping there.
#[inline]
pub fn smooth_ceiling(a: f64, b: f64, width: f64) -> (f64, f64) {
    let x = a - b + width;
    if x <= 0.0 {
        (a, 1.0)
    } else if x >= 2.0 * width {
        (b, 0.0)
    } else {
        (a - x * x / (4.0 * width), 1.0 - x / (2.0 * width))
    }
}

/// Rate of the first-order lag `dy/dt = (x - y)/tau` toward `x`, given
/// `inv_tau = 1/tau` [1/s] (unit of y per s). The reciprocal is the
/// argument so that a right-hand side evaluated several times per step
/// multiplies rather than divides (see the controller's `Reciprocals`).
#[inline]
pub fn first_order_rate(y: f64, x: f64, inv_tau: f64) -> f64 {
    (x - y) * inv_tau
}

/// Weight that ramps from 0 to 1 as `distance` grows from 0 to the width
/// `1/inv_width` (> 0), held at 0 below and at 1 above: a continuous stand-in
/// for the switch `distance > 0` [-].
#[inline]
pub fn ramp(distance: f64, inv_width: f64) -> f64 {
    (distance * inv_width).clamp(0.0, 1.0)
}

/// Exact discretisation over `h` [s] of the first-order low-pass
/// `dy/dt = (x - y)/tau` with `x` held, `tau > 0` [s].
#[inline]
pub fn low_pass(y: f64, x: f64, tau: f64, h: f64) -> f64 {
    x + (y - x) * (-h / tau).exp()
}

/// Piecewise-linear interpolation of `ys` over the increasing `xs` at `x`,
/// holding the end values outside (ROSCO's `interp1d`).
pub fn interpolate(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let n = xs.len().min(ys.len());
    if n == 0 {
        return 0.0;
    }
    if x <= xs[0] || n == 1 {
        return ys[0];
    }
    if x >= xs[n - 1] {
        return ys[n - 1];
    }
    let k = xs[..n].partition_point(|&xi| xi <= x).clamp(1, n - 1);
    let (x0, x1, y0, y1) = (xs[k - 1], xs[k], ys[k - 1], ys[k]);
    if x1 > x0 {
        y0 + (y1 - y0) * (x - x0) / (x1 - x0)
    } else {
        y1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_smooth_ceiling_is_continuous_with_its_slope_and_exact_outside_the_blend() {
        let (b, w) = (4.0, 0.2);
        assert_eq!(smooth_ceiling(3.0, b, w), (3.0, 1.0));
        assert_eq!(smooth_ceiling(5.0, b, w), (4.0, 0.0));
        let n = 4000;
        let mut last = smooth_ceiling(b - 2.0 * w, b, w);
        for i in 1..=n {
            let a = b - 2.0 * w + 4.0 * w * f64::from(i) / f64::from(n);
            let (y, dy) = smooth_ceiling(a, b, w);
            let da = 4.0 * w / f64::from(n);
            // The derivative is the slope of the values (central difference).
            assert!(
                ((y - last.0) / da - 0.5 * (dy + last.1)).abs() < 1e-9,
                "a = {a}"
            );
            assert!(y <= a.min(b) + 1e-15 && (0.0..=1.0).contains(&dy));
            last = (y, dy);
        }
    }

    #[test]
    fn the_reciprocal_forms_equal_the_plain_ones_to_rounding() {
        for (y, x, tau) in [(7.0, 9.3, 4.0), (0.3, -1.2, 0.25), (1e5, 2e5, 0.05)] {
            let plain = (x - y) / tau;
            let fast = first_order_rate(y, x, 1.0 / tau);
            assert!(
                (fast - plain).abs() <= 4.0 * f64::EPSILON * plain.abs(),
                "{fast} vs {plain}"
            );
        }
        let width = 1620.0_f64;
        for d in [-5.0_f64, 0.0, 3.0, 810.0, 1620.0, 5000.0] {
            let plain = (d / width).clamp(0.0, 1.0);
            assert!((ramp(d, 1.0 / width) - plain).abs() <= 4.0 * f64::EPSILON);
        }
    }

    #[test]
    fn rate_limited_lag_matches_a_fine_euler_integration() {
        for &(x0, target, tau, rate, h) in &[
            (0.0, 0.5, 0.1, 0.17, 0.01),
            (0.0, 0.5, 0.1, 0.17, 5.0),
            (0.3, 0.29, 0.1, 0.17, 0.05),
            (0.5, 0.0, 0.2, 0.1, 1.0),
        ] {
            let n = 200_000;
            let dt = h / n as f64;
            let mut x: f64 = x0;
            for _ in 0..n {
                x += dt * saturate((target - x) / tau, -rate, rate);
            }
            let exact = rate_limited_lag(x0, target, tau, rate, h);
            assert!((exact - x).abs() < 1e-5, "{exact} vs {x}");
        }
    }

    #[test]
    fn pi_integral_stays_within_the_limits() {
        let mut pi = PiController { integral: 0.0 };
        for _ in 0..1000 {
            let y = pi.update(-1.0, 2.0, 3.0, 0.01, 0.0, 1.0);
            assert_eq!(y, 0.0);
        }
        assert_eq!(pi.integral, 0.0);
        // Recovers at once when the error changes sign (no wind-up).
        let y = pi.update(0.1, 2.0, 3.0, 0.01, 0.0, 1.0);
        assert!((y - (0.2 + 0.003)).abs() < 1e-12);
    }

    #[test]
    fn dead_zone_and_interpolation() {
        assert_eq!(dead_zone(0.01, 0.02), 0.0);
        assert!((dead_zone(0.05, 0.02) - 0.03).abs() < 1e-15);
        assert!((dead_zone(-0.05, 0.02) + 0.03).abs() < 1e-15);
        let xs = [0.0, 1.0, 3.0];
        let ys = [1.0, 3.0, -1.0];
        assert_eq!(interpolate(&xs, &ys, -1.0), 1.0);
        assert_eq!(interpolate(&xs, &ys, 0.5), 2.0);
        assert_eq!(interpolate(&xs, &ys, 2.0), 1.0);
        assert_eq!(interpolate(&xs, &ys, 9.0), -1.0);
    }
}
