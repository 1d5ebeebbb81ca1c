//! A hub-height wind record: nodal speeds and slopes, played back by cubic
//! Hermite interpolation.
//!
//! Between two nodes `t_i < t_{i+1}` (spacing `h`, `u = (t - t_i)/h`) the
//! speed is the cubic Hermite polynomial
//!
//! ```text
//! v(t) = h00(u) v_i + h h10(u) m_i + h01(u) v_{i+1} + h h11(u) m_{i+1}
//! h00 = 2u^3 - 3u^2 + 1,  h10 = u^3 - 2u^2 + u,
//! h01 = -2u^3 + 3u^2,     h11 = u^3 - u^2,
//! ```
//!
//! with `v_i` the nodal speeds [m/s] and `m_i` the nodal slopes [m/s^2].
//! Because neighbouring intervals share `v_i` and `m_i`, the played-back
//! speed is C1 at every node, and the reported `dv/dt` is the exact
//! derivative of that polynomial, so `v` and `dv_dt` are consistent for any
//! communication step a co-simulation master chooses.
//!
//! Two kinds of record exist:
//! * **periodic** (synthesised): uniform nodes `t0 + k dt`, `k = 0..n`, with
//!   period `n dt`; node `n` is node `0` again, so playback wraps smoothly;
//! * **held** (wind files): arbitrary strictly increasing times; before the
//!   first sample the first speed is held, after the last the last speed,
//!   with `dv/dt = 0` there. Nodal slopes come from the Fritsch–Carlson
//!   monotone rule (PCHIP), so playback never overshoots the samples.

/// How a record is laid out in time and continued beyond its nodes.
#[derive(Debug, Clone, PartialEq)]
enum Layout {
    /// Uniform nodes `t0 + k dt` \[s\], repeated with period `n dt` \[s\].
    PeriodicUniform { t0: f64, dt: f64 },
    /// Strictly increasing node times \[s\]; the end values are held outside.
    Held { times: Vec<f64> },
}

/// What a record does outside the span of its nodes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Continuation {
    /// The record repeats with its period (synthesised turbulence).
    Periodic,
    /// The first / last speed is held, with zero derivative (wind files).
    Held,
}

/// Hub-height wind speed record: node times, speeds [m/s] and slopes
/// [m/s^2], evaluated by C1 cubic Hermite interpolation.
#[derive(Debug, Clone, PartialEq)]
pub struct WindRecord {
    layout: Layout,
    /// Nodal wind speeds [m/s].
    speeds: Vec<f64>,
    /// Nodal time derivatives of the wind speed [m/s^2].
    slopes: Vec<f64>,
}

fn check_all_finite(values: &[f64], what: &str) -> Result<(), String> {
    match values.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(format!("{what}[{i}] = {} is not finite", values[i])),
        None => Ok(()),
    }
}

impl WindRecord {
    /// A periodic record on the uniform grid `t0 + k dt` \[s\], `k = 0..n-1`,
    /// with period `n dt`; `speeds` [m/s] and `slopes` [m/s^2] are the nodal
    /// values. Needs at least 2 nodes, a finite `t0`, a finite `dt > 0` and
    /// finite values.
    pub fn periodic_uniform(
        t0: f64,
        dt: f64,
        speeds: Vec<f64>,
        slopes: Vec<f64>,
    ) -> Result<Self, String> {
        if !t0.is_finite() {
            return Err(format!("start time t0 = {t0} s is not finite"));
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(format!("time step dt = {dt} s is not a finite number > 0"));
        }
        if speeds.len() < 2 {
            return Err(format!(
                "a periodic record needs at least 2 nodes, got {}",
                speeds.len()
            ));
        }
        if slopes.len() != speeds.len() {
            return Err(format!(
                "{} slopes given for {} speeds",
                slopes.len(),
                speeds.len()
            ));
        }
        check_all_finite(&speeds, "speed")?;
        check_all_finite(&slopes, "slope")?;
        Ok(Self {
            layout: Layout::PeriodicUniform { t0, dt },
            speeds,
            slopes,
        })
    }

    /// A held record from samples at strictly increasing `times` \[s\] with
    /// `speeds` [m/s]. Nodal slopes are computed with the Fritsch–Carlson
    /// monotone (PCHIP) rule, see [`pchip_slopes`]. Needs at least 2 finite
    /// samples.
    pub fn held_samples(times: Vec<f64>, speeds: Vec<f64>) -> Result<Self, String> {
        if times.len() != speeds.len() {
            return Err(format!(
                "{} times given for {} speeds",
                times.len(),
                speeds.len()
            ));
        }
        if times.len() < 2 {
            return Err(format!(
                "a wind record needs at least 2 samples, got {}",
                times.len()
            ));
        }
        check_all_finite(&times, "time")?;
        check_all_finite(&speeds, "speed")?;
        if let Some(i) = times.windows(2).position(|w| w[1] <= w[0]) {
            return Err(format!(
                "times must be strictly increasing: time[{}] = {} s is not after time[{}] = {} s",
                i + 1,
                times[i + 1],
                i,
                times[i]
            ));
        }
        let mut slopes = fmu_export::memory::try_vec("the wind record's slopes", 0.0, times.len())?;
        pchip_fill(&times, &speeds, &mut slopes);
        Ok(Self {
            layout: Layout::Held { times },
            speeds,
            slopes,
        })
    }

    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.speeds.len()
    }

    /// Always `false`: a record has at least 2 nodes (present for clippy's
    /// `len_without_is_empty`).
    pub fn is_empty(&self) -> bool {
        self.speeds.is_empty()
    }

    /// What the record does outside its nodes.
    pub fn continuation(&self) -> Continuation {
        match self.layout {
            Layout::PeriodicUniform { .. } => Continuation::Periodic,
            Layout::Held { .. } => Continuation::Held,
        }
    }

    /// Time of the first node \[s\].
    pub fn start_time(&self) -> f64 {
        match &self.layout {
            Layout::PeriodicUniform { t0, .. } => *t0,
            Layout::Held { times } => times[0],
        }
    }

    /// Duration \[s\]: the period `n dt` of a periodic record, or
    /// `t_last - t_first` of a held one.
    pub fn duration(&self) -> f64 {
        match &self.layout {
            Layout::PeriodicUniform { dt, .. } => self.speeds.len() as f64 * dt,
            Layout::Held { times } => times[times.len() - 1] - times[0],
        }
    }

    /// Time of node `i` \[s\], or `None` if `i >= len()`.
    pub fn node_time(&self, i: usize) -> Option<f64> {
        if i >= self.len() {
            return None;
        }
        Some(match &self.layout {
            Layout::PeriodicUniform { t0, dt } => t0 + i as f64 * dt,
            Layout::Held { times } => times[i],
        })
    }

    /// Nodal wind speeds [m/s].
    pub fn node_speeds(&self) -> &[f64] {
        &self.speeds
    }

    /// Nodal wind-speed derivatives [m/s^2].
    pub fn node_slopes(&self) -> &[f64] {
        &self.slopes
    }

    /// Mean and (population) standard deviation of the nodal speeds [m/s].
    /// For a periodic record on a uniform grid these are the record's mean
    /// wind speed and turbulence sigma.
    pub fn mean_and_std(&self) -> (f64, f64) {
        mean_and_std(&self.speeds)
    }

    /// Wind speed `v` [m/s] and its time derivative `dv_dt` [m/s^2] at time
    /// `t` \[s\], by cubic Hermite interpolation of the nodes (see the module
    /// documentation). Periodic records wrap; held records hold their end
    /// values with `dv_dt = 0`. Allocation-free; O(1) on the periodic uniform
    /// grid, O(log n) (binary search) on held records. A NaN time gives NaN.
    pub fn eval(&self, t: f64) -> (f64, f64) {
        if t.is_nan() {
            return (f64::NAN, f64::NAN);
        }
        let n = self.speeds.len();
        match &self.layout {
            Layout::PeriodicUniform { t0, dt } => {
                if !t.is_finite() {
                    return (f64::NAN, f64::NAN);
                }
                let period = n as f64 * dt;
                let tau = (t - t0).rem_euclid(period);
                // `tau` is in [0, period]; rounding can land exactly on the
                // period, which the clamp maps into the last interval (u = 1).
                let i = ((tau / dt).floor() as usize).min(n - 1);
                let u = ((tau - i as f64 * dt) / dt).clamp(0.0, 1.0);
                let j = if i + 1 == n { 0 } else { i + 1 };
                hermite(
                    u,
                    *dt,
                    self.speeds[i],
                    self.slopes[i],
                    self.speeds[j],
                    self.slopes[j],
                )
            }
            Layout::Held { times } => {
                if t <= times[0] {
                    return (self.speeds[0], 0.0);
                }
                if t >= times[n - 1] {
                    return (self.speeds[n - 1], 0.0);
                }
                // times[i] <= t < times[i + 1], with 0 <= i <= n - 2.
                let i = times.partition_point(|&x| x <= t) - 1;
                let h = times[i + 1] - times[i];
                let u = ((t - times[i]) / h).clamp(0.0, 1.0);
                hermite(
                    u,
                    h,
                    self.speeds[i],
                    self.slopes[i],
                    self.speeds[i + 1],
                    self.slopes[i + 1],
                )
            }
        }
    }
}

/// Cubic Hermite interpolant on one interval of length `h` \[s\] at the
/// normalised position `u` in [0, 1]: returns (value, derivative w.r.t. t).
fn hermite(u: f64, h: f64, y0: f64, m0: f64, y1: f64, m1: f64) -> (f64, f64) {
    let u2 = u * u;
    let u3 = u2 * u;
    let h00 = 2.0 * u3 - 3.0 * u2 + 1.0;
    let h10 = u3 - 2.0 * u2 + u;
    let h01 = -2.0 * u3 + 3.0 * u2;
    let h11 = u3 - u2;
    let value = h00 * y0 + h * (h10 * m0 + h11 * m1) + h01 * y1;
    // d/du of the basis, divided by h for d/dt.
    let d00 = 6.0 * u2 - 6.0 * u;
    let d10 = 3.0 * u2 - 4.0 * u + 1.0;
    let d01 = -d00;
    let d11 = 3.0 * u2 - 2.0 * u;
    let derivative = (d00 * y0 + d01 * y1) / h + d10 * m0 + d11 * m1;
    (value, derivative)
}

/// Mean and population standard deviation of `values` (0, 0 when empty).
pub fn mean_and_std(values: &[f64]) -> (f64, f64) {
    if values.is_empty() {
        return (0.0, 0.0);
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let variance = values.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n;
    (mean, variance.sqrt())
}

/// Monotone nodal slopes [m/s^2] for samples `(times, speeds)` by the
/// Fritsch–Carlson rule in the Fritsch–Butland form used by PCHIP
/// (F. N. Fritsch, J. Butland, SIAM J. Sci. Stat. Comput. 5 (1984) 300):
/// at an interior node the slope is zero where the neighbouring secants
/// `d_{k-1}`, `d_k` differ in sign (or either is zero), otherwise their
/// weighted harmonic mean with weights `w1 = 2 h_k + h_{k-1}`,
/// `w2 = h_k + 2 h_{k-1}`. This keeps `|m_k| <= 3 min(|d_{k-1}|, |d_k|)`, so
/// each Hermite piece stays within its two samples.
///
/// The end slopes are set to zero (not PCHIP's one-sided formula): a held
/// record then joins its constant continuation with a C1 transition, and
/// zero is always inside the monotone region.
///
/// Requires `times` strictly increasing and `times.len() == speeds.len()`;
/// returns an empty vector otherwise.
pub fn pchip_slopes(times: &[f64], speeds: &[f64]) -> Vec<f64> {
    let n = times.len();
    if n != speeds.len() || times.windows(2).any(|w| w[1] <= w[0]) {
        return Vec::new();
    }
    let mut slopes = vec![0.0; n];
    pchip_fill(times, speeds, &mut slopes);
    slopes
}

/// The PCHIP slopes of [`pchip_slopes`] written into `slopes` (zeroed, of the
/// samples' length; checked by the caller).
fn pchip_fill(times: &[f64], speeds: &[f64], slopes: &mut [f64]) {
    let n = times.len();
    for k in 1..n.saturating_sub(1) {
        let h_prev = times[k] - times[k - 1];
        let h_next = times[k + 1] - times[k];
        let d_prev = (speeds[k] - speeds[k - 1]) / h_prev;
        let d_next = (speeds[k + 1] - speeds[k]) / h_next;
        if d_prev * d_next > 0.0 {
            let w1 = 2.0 * h_next + h_prev;
            let w2 = h_next + 2.0 * h_prev;
            slopes[k] = (w1 + w2) / (w1 / d_prev + w2 / d_next);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small periodic record with non-trivial values and slopes.
    fn periodic_example() -> WindRecord {
        let n = 16;
        let dt = 0.25;
        let period = n as f64 * dt;
        let w = 2.0 * std::f64::consts::PI / period;
        let speeds = (0..n)
            .map(|k| 7.0 + (w * k as f64 * dt).sin() + 0.3 * (3.0 * w * k as f64 * dt).cos())
            .collect();
        let slopes = (0..n)
            .map(|k| w * (w * k as f64 * dt).cos() - 0.9 * w * (3.0 * w * k as f64 * dt).sin())
            .collect();
        WindRecord::periodic_uniform(10.0, dt, speeds, slopes).unwrap()
    }

    fn held_example() -> WindRecord {
        WindRecord::held_samples(
            vec![0.0, 0.5, 2.0, 2.2, 4.0, 5.0],
            vec![6.0, 7.5, 7.4, 9.0, 9.0, 5.0],
        )
        .unwrap()
    }

    #[test]
    fn eval_at_nodes_returns_node_values_and_slopes() {
        for record in [periodic_example(), held_example()] {
            for i in 0..record.len() {
                let t = record.node_time(i).unwrap();
                let (v, dv) = record.eval(t);
                assert!((v - record.node_speeds()[i]).abs() < 1e-12, "node {i}");
                let held_end = record.continuation() == Continuation::Held
                    && (i == 0 || i + 1 == record.len());
                if !held_end {
                    assert!((dv - record.node_slopes()[i]).abs() < 1e-12, "node {i}");
                }
            }
        }
    }

    #[test]
    fn dv_dt_is_the_derivative_of_v() {
        let h = 1e-6;
        for record in [periodic_example(), held_example()] {
            let t_start = record.start_time() - 1.0;
            let t_end = record.start_time() + 2.0 * record.duration() + 1.0;
            let samples = 997;
            for s in 0..samples {
                let t = t_start + (t_end - t_start) * s as f64 / samples as f64 + 1.234e-3;
                let (_, dv) = record.eval(t);
                let (v_plus, _) = record.eval(t + h);
                let (v_minus, _) = record.eval(t - h);
                let central = (v_plus - v_minus) / (2.0 * h);
                assert!(
                    (dv - central).abs() < 1e-5 * (1.0 + dv.abs()),
                    "t = {t}: dv_dt = {dv}, central difference = {central}"
                );
            }
        }
    }

    #[test]
    fn v_and_dv_dt_are_continuous_at_nodes() {
        let eps = 1e-9;
        for record in [periodic_example(), held_example()] {
            for i in 0..record.len() {
                let t = record.node_time(i).unwrap();
                let (v_left, dv_left) = record.eval(t - eps);
                let (v_right, dv_right) = record.eval(t + eps);
                assert!((v_left - v_right).abs() < 1e-7, "v jumps at node {i}");
                assert!(
                    (dv_left - dv_right).abs() < 1e-6,
                    "dv_dt jumps at node {i}: {dv_left} vs {dv_right}"
                );
            }
        }
    }

    #[test]
    fn periodic_record_wraps() {
        let record = periodic_example();
        let period = record.duration();
        assert!((period - 4.0).abs() < 1e-15);
        for s in 0..50 {
            let t = record.start_time() + 0.0813 * s as f64;
            let (v, dv) = record.eval(t);
            for shift in [-3.0, -1.0, 1.0, 7.0, 1000.0] {
                let (v_shifted, dv_shifted) = record.eval(t + shift * period);
                assert!((v - v_shifted).abs() < 1e-9, "t = {t}, shift {shift}");
                assert!((dv - dv_shifted).abs() < 1e-8, "t = {t}, shift {shift}");
            }
        }
        // Smooth across the seam between the last node and the first.
        let seam = record.start_time() + period;
        let (v_before, dv_before) = record.eval(seam - 1e-9);
        let (v_after, dv_after) = record.eval(seam + 1e-9);
        assert!((v_before - record.node_speeds()[0]).abs() < 1e-7);
        assert!((v_before - v_after).abs() < 1e-7);
        assert!((dv_before - dv_after).abs() < 1e-6);
        assert!(record.eval(f64::NAN).0.is_nan());
        assert!(record.eval(f64::INFINITY).0.is_nan());
    }

    #[test]
    fn periodic_hermite_reproduces_a_smooth_signal() {
        // With exact slopes, cubic Hermite error is O(h^4): check it is small.
        let record = periodic_example();
        let w = 2.0 * std::f64::consts::PI / record.duration();
        for s in 0..200 {
            let tau = 0.0197 * s as f64;
            let exact = 7.0 + (w * tau).sin() + 0.3 * (3.0 * w * tau).cos();
            let (v, _) = record.eval(record.start_time() + tau);
            assert!((v - exact).abs() < 2e-3, "tau = {tau}: {v} vs {exact}");
        }
    }

    #[test]
    fn held_record_holds_its_end_values() {
        let record = held_example();
        assert_eq!(record.continuation(), Continuation::Held);
        assert_eq!(record.eval(-10.0), (6.0, 0.0));
        assert_eq!(record.eval(0.0), (6.0, 0.0));
        assert_eq!(record.eval(5.0), (5.0, 0.0));
        assert_eq!(record.eval(1e9), (5.0, 0.0));
        assert_eq!(record.eval(f64::NEG_INFINITY), (6.0, 0.0));
        assert!((record.duration() - 5.0).abs() < 1e-15);
    }

    #[test]
    fn pchip_playback_never_overshoots() {
        // Step-like data, where an ordinary cubic spline would ring.
        let times: Vec<f64> = (0..12)
            .map(|k| k as f64 * 0.7 + 0.01 * (k * k) as f64)
            .collect();
        let speeds = vec![5.0, 5.0, 5.0, 9.0, 9.0, 9.1, 4.0, 4.0, 4.2, 4.1, 10.0, 10.0];
        let record = WindRecord::held_samples(times.clone(), speeds.clone()).unwrap();
        for i in 0..times.len() - 1 {
            let lo = speeds[i].min(speeds[i + 1]);
            let hi = speeds[i].max(speeds[i + 1]);
            for s in 0..=100 {
                let t = times[i] + (times[i + 1] - times[i]) * s as f64 / 100.0;
                let (v, _) = record.eval(t);
                assert!(
                    v >= lo - 1e-12 && v <= hi + 1e-12,
                    "overshoot in interval {i} at t = {t}: {v} outside [{lo}, {hi}]"
                );
            }
        }
    }

    #[test]
    fn pchip_is_exact_for_linear_data_in_interior_intervals() {
        let times = vec![0.0, 1.0, 1.5, 3.0, 4.0];
        let speeds: Vec<f64> = times.iter().map(|t| 4.0 + 2.0 * t).collect();
        let slopes = pchip_slopes(&times, &speeds);
        assert_eq!(slopes[0], 0.0);
        assert_eq!(slopes[4], 0.0);
        for m in &slopes[1..4] {
            assert!((m - 2.0).abs() < 1e-12);
        }
        let record = WindRecord::held_samples(times, speeds).unwrap();
        let (v, dv) = record.eval(2.2);
        assert!((v - 8.4).abs() < 1e-12 && (dv - 2.0).abs() < 1e-12);
    }

    #[test]
    fn constructors_refuse_bad_input() {
        assert!(WindRecord::held_samples(vec![0.0], vec![1.0]).is_err());
        assert!(WindRecord::held_samples(vec![0.0, 1.0], vec![1.0]).is_err());
        let err = WindRecord::held_samples(vec![0.0, 1.0, 1.0], vec![1.0, 2.0, 3.0]).unwrap_err();
        assert!(err.contains("strictly increasing"), "{err}");
        assert!(WindRecord::held_samples(vec![0.0, 1.0], vec![1.0, f64::NAN]).is_err());
        assert!(WindRecord::periodic_uniform(0.0, 0.0, vec![1.0, 2.0], vec![0.0, 0.0]).is_err());
        assert!(WindRecord::periodic_uniform(0.0, 0.1, vec![1.0, 2.0], vec![0.0]).is_err());
        assert!(WindRecord::periodic_uniform(0.0, 0.1, vec![1.0], vec![0.0]).is_err());
        assert!(pchip_slopes(&[0.0, 0.0], &[1.0, 2.0]).is_empty());
    }

    #[test]
    fn mean_and_std_of_nodes() {
        let record =
            WindRecord::held_samples(vec![0.0, 1.0, 2.0, 3.0], vec![1.0, 3.0, 1.0, 3.0]).unwrap();
        let (mean, std) = record.mean_and_std();
        assert!((mean - 2.0).abs() < 1e-15 && (std - 1.0).abs() < 1e-15);
    }
}
