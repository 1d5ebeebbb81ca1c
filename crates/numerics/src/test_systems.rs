//! Test systems with known solutions, shared by the methods' tests.

use crate::system::OdeSystem;

/// `y' = -k y`, autonomous, with its analytic Jacobian.
pub(crate) struct Decay(pub f64);

impl OdeSystem<1> for Decay {
    fn is_autonomous(&self) -> bool {
        true
    }
    fn rhs(&self, _t: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
        dy[0] = -self.0 * y[0];
    }
    fn jacobian(&self, _t: f64, _y: &[f64; 1], _f: &[f64; 1], jac: &mut [[f64; 1]; 1]) {
        jac[0][0] = -self.0;
    }
}

/// Damped oscillator `x'' + 2 ζ ω x' + ω² x = 0` as `(x, x')`, forward
/// differences for its Jacobian and `df/dt`.
pub(crate) struct Oscillator {
    /// ω [rad/s].
    pub w: f64,
    /// ζ, below 1.
    pub z: f64,
}

impl Oscillator {
    pub fn new(w: f64, z: f64) -> Self {
        Self { w, z }
    }

    /// `(x(t), x'(t))` from `x(0) = 1`, `x'(0) = 0`.
    pub fn exact(&self, t: f64) -> (f64, f64) {
        let (w, z) = (self.w, self.z);
        let wd = w * (1.0 - z * z).sqrt();
        let decay = (-z * w * t).exp();
        let x = decay * ((wd * t).cos() + z * w / wd * (wd * t).sin());
        let v = -decay * w * w / wd * (wd * t).sin();
        (x, v)
    }
}

impl OdeSystem<2> for Oscillator {
    fn rhs(&self, _t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
        dy[0] = y[1];
        dy[1] = -self.w * self.w * y[0] - 2.0 * self.z * self.w * y[1];
    }
}

/// Least-squares slope of log(err) against log(h): the measured order.
pub(crate) fn slope(hs: &[f64], errs: &[f64]) -> f64 {
    let n = hs.len() as f64;
    let (x, y): (Vec<f64>, Vec<f64>) = hs.iter().zip(errs).map(|(h, e)| (h.ln(), e.ln())).unzip();
    let (mx, my) = (x.iter().sum::<f64>() / n, y.iter().sum::<f64>() / n);
    let sxy: f64 = x.iter().zip(&y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}
