//! Reference trajectories for the convergence study: a lone tracer carried by
//! the capillary flow, `dr/dt = v_r(r, t)`, integrated independently of the
//! simulator's explicit Euler stepper by an adaptive Dormand-Prince 5(4) method.
//!
//! With `u = -ln(1 - t / t_max) / 4` the flow equation becomes autonomous,
//! `d rt / du = rt f(rt)` with `f = 1 / (s (1 + s)) + 1`, `s = sqrt(1 - rt^2)`
//! (see [`crate::model::physics::radial_velocity_over_radius`]), which removes the
//! `1 / (t_max - t)` singularity from the integration variable.

/// `d rt / du`.
fn rate(rt: f64) -> f64 {
    let s = (1.0 - rt * rt).max(0.0).sqrt();
    rt * (1.0 / (s * (1.0 + s)) + 1.0)
}

/// Scaled radius `r / R` at `time_fraction = t / t_max` of a tracer released at
/// `rt0` at `t = 0`, to a relative accuracy of about 1e-12; `None` if it
/// reaches the contact line first.
pub fn tracer_scaled_radius(rt0: f64, time_fraction: f64) -> Option<f64> {
    let u_end = -(1.0 - time_fraction).ln() / 4.0;
    let tolerance = 1e-13;
    let (mut u, mut y, mut h) = (0.0f64, rt0, 1e-4f64);
    while u < u_end {
        h = h.min(u_end - u);
        let k1 = rate(y);
        let k2 = rate(y + h * (k1 / 5.0));
        let k3 = rate(y + h * (3.0 / 40.0 * k1 + 9.0 / 40.0 * k2));
        let k4 = rate(y + h * (44.0 / 45.0 * k1 - 56.0 / 15.0 * k2 + 32.0 / 9.0 * k3));
        let k5 = rate(
            y + h
                * (19372.0 / 6561.0 * k1 - 25360.0 / 2187.0 * k2 + 64448.0 / 6561.0 * k3
                    - 212.0 / 729.0 * k4),
        );
        let k6 = rate(
            y + h
                * (9017.0 / 3168.0 * k1 - 355.0 / 33.0 * k2
                    + 46732.0 / 5247.0 * k3
                    + 49.0 / 176.0 * k4
                    - 5103.0 / 18656.0 * k5),
        );
        let y5 = y + h
            * (35.0 / 384.0 * k1 + 500.0 / 1113.0 * k3 + 125.0 / 192.0 * k4 - 2187.0 / 6784.0 * k5
                + 11.0 / 84.0 * k6);
        if !(y5.is_finite() && y5 < 1.0) {
            // A stage reached the contact line, where the rate diverges.
            if h < 1e-15 {
                return None;
            }
            h *= 0.25;
            continue;
        }
        let k7 = rate(y5);
        let y4 = y + h
            * (5179.0 / 57600.0 * k1 + 7571.0 / 16695.0 * k3 + 393.0 / 640.0 * k4
                - 92097.0 / 339200.0 * k5
                + 187.0 / 2100.0 * k6
                + k7 / 40.0);
        let error = (y5 - y4).abs() / (tolerance * y5.abs().max(1e-300));
        if !error.is_finite() {
            if h < 1e-15 {
                return None;
            }
            h *= 0.25;
            continue;
        }
        if error <= 1.0 {
            u += h;
            y = y5;
        } else if h < 1e-15 {
            return None;
        }
        h *= (0.9 * error.max(1e-10).powf(-0.2)).clamp(0.2, 5.0);
    }
    Some(y)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_radius_grows_as_the_linearised_flow_says() {
        // For rt -> 0, f -> 3/2: rt = rt0 (1 - t/t_max)^(-3/8).
        let rt = tracer_scaled_radius(1e-8, 0.5).unwrap();
        assert!((rt / (1e-8 * 0.5f64.powf(-3.0 / 8.0)) - 1.0).abs() < 1e-10);
    }

    #[test]
    fn agrees_with_fine_fixed_step_rk4() {
        for &(rt0, f) in &[(0.1, 0.8), (0.3, 0.5), (0.5, 0.3)] {
            let u_end = -(1.0f64 - f).ln() / 4.0;
            let n = 200_000;
            let h = u_end / n as f64;
            let mut y = rt0;
            for _ in 0..n {
                let k1 = rate(y);
                let k2 = rate(y + 0.5 * h * k1);
                let k3 = rate(y + 0.5 * h * k2);
                let k4 = rate(y + h * k3);
                y += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            }
            let adaptive = tracer_scaled_radius(rt0, f).unwrap();
            assert!(
                (adaptive - y).abs() / y < 1e-11,
                "rt0 {rt0}, f {f}: {adaptive} vs {y}"
            );
        }
    }

    #[test]
    fn reaching_the_contact_line_is_reported() {
        assert_eq!(tracer_scaled_radius(0.9, 0.9), None);
    }
}
