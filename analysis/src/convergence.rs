//! Convergence order: the slope of log(error) against log(resolution), with its confidence;
//! and the relative L1 difference of two runs' fields, the time error's step-halving estimate.

use serde::{Deserialize, Serialize};

/// The fitted power law error ≈ C · resolution^(−order).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct OrderFit {
    /// The order p (positive when the error falls as the resolution grows).
    pub order: f64,
    /// C, the error extrapolated to resolution 1.
    pub constant: f64,
    /// Standard error of p from the residual scatter (NaN with two points).
    pub standard_error: f64,
    /// Half-width of the 95% confidence interval of p (Student t, n − 2 degrees of freedom).
    pub ci95: f64,
    /// Coefficient of determination of the log–log line.
    pub r_squared: f64,
    /// Points used (positive, finite errors).
    pub points: usize,
}

/// Two-sided 95% Student t quantile for `dof` degrees of freedom.
fn t95(dof: usize) -> f64 {
    const TABLE: [f64; 10] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
    ];
    match dof {
        0 => f64::NAN,
        1..=10 => TABLE[dof - 1],
        // Cornish–Fisher-style tail: within 0.3% of the exact quantile beyond 10 dof.
        _ => 1.96 + 2.4 / dof as f64,
    }
}

/// Fit error = C · resolution^(−p) by least squares in log–log space; points whose error is
/// not positive and finite are left out. None with fewer than two usable points.
pub fn fit_order(resolution: &[f64], error: &[f64]) -> Option<OrderFit> {
    let pts: Vec<(f64, f64)> = resolution
        .iter()
        .zip(error)
        .filter(|(r, e)| r.is_finite() && **r > 0.0 && e.is_finite() && **e > 0.0)
        .map(|(r, e)| (r.ln(), e.ln()))
        .collect();
    let n = pts.len();
    if n < 2 {
        return None;
    }
    let nf = n as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / nf;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / nf;
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let slope = sxy / sxx;
    let intercept = my - slope * mx;
    let ss_res: f64 = pts
        .iter()
        .map(|p| (p.1 - intercept - slope * p.0).powi(2))
        .sum();
    let ss_tot: f64 = pts.iter().map(|p| (p.1 - my).powi(2)).sum();
    let se = if n > 2 {
        (ss_res / (nf - 2.0) / sxx).sqrt()
    } else {
        f64::NAN
    };
    Some(OrderFit {
        order: -slope,
        constant: intercept.exp(),
        standard_error: se,
        ci95: se * t95(n.saturating_sub(2)),
        r_squared: if ss_tot > 0.0 {
            1.0 - ss_res / ss_tot
        } else {
            1.0
        },
        points: n,
    })
}

/// The largest |e / e_other(r) − 1| over the points (resolution, error) of `this` that lie in
/// the range of `other`, with e_other interpolated as a power law between `other`'s two
/// neighbouring resolutions (exact for a series C r^−p); returns (gap, resolution). Points
/// whose error is not positive and finite are left out; None when no point overlaps.
pub fn largest_gap(this: &[(f64, f64)], other: &[(f64, f64)]) -> Option<(f64, f64)> {
    let usable = |p: &&(f64, f64)| p.0 > 0.0 && p.1.is_finite() && p.1 > 0.0;
    let mut o: Vec<(f64, f64)> = other.iter().filter(usable).copied().collect();
    o.sort_by(|a, b| a.0.total_cmp(&b.0));
    let at = |r: f64| -> Option<f64> {
        let k = o.windows(2).position(|w| w[0].0 <= r && r <= w[1].0)?;
        let ((ra, ea), (rb, eb)) = (o[k], o[k + 1]);
        let slope = (eb / ea).ln() / (rb / ra).ln();
        Some(ea * (r / ra).powf(slope))
    };
    this.iter()
        .filter(usable)
        .filter_map(|&(r, e)| at(r).map(|eo| ((e / eo - 1.0).abs(), r)))
        .max_by(|a, b| a.0.total_cmp(&b.0))
}

/// Σ_i |a_i − b_i| / Σ_i |r_i| over vectors (Euclidean length per entry), for two runs of the
/// same particles; NaN when the lengths differ or the reference sums to zero. A scheme of order p
/// in time leaves a difference C Δt^p (1 − 2^−p) between runs at Δt and Δt/2, so a ladder of
/// such differences fits the order without a reference solution.
pub fn relative_l1_difference<const D: usize>(
    a: &[[f64; D]],
    b: &[[f64; D]],
    r: &[[f64; D]],
) -> f64 {
    if a.len() != b.len() || a.len() != r.len() {
        return f64::NAN;
    }
    let length = |v: [f64; D]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
    let diff: f64 = a
        .iter()
        .zip(b)
        .map(|(x, y)| length(std::array::from_fn(|k| x[k] - y[k])))
        .sum();
    let norm: f64 = r.iter().map(|&v| length(v)).sum();
    if norm > 0.0 {
        diff / norm
    } else {
        f64::NAN
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn the_gap_to_another_power_law_is_read_between_its_neighbours() {
        // The other series is exactly 2 r^-2.5 at 32, 48, 64, 96; this one is 1.3× it at 34,
        // equal at 50, 0.9× at 66 and off its range at 130 (left out, however far).
        let other: Vec<(f64, f64)> = [32.0, 48.0, 64.0, 96.0]
            .iter()
            .map(|&r: &f64| (r, 2.0 * r.powf(-2.5)))
            .collect();
        let law = |r: f64| 2.0 * r.powf(-2.5);
        let this = [
            (34.0, 1.3 * law(34.0)),
            (50.0, law(50.0)),
            (66.0, 0.9 * law(66.0)),
            (130.0, 100.0),
        ];
        let (gap, r) = largest_gap(&this, &other).unwrap();
        assert_relative_eq!(gap, 0.3, epsilon = 1e-12);
        assert_eq!(r, 34.0);
        let (gap, r) = largest_gap(&this[1..], &other).unwrap();
        assert_relative_eq!(gap, 0.1, epsilon = 1e-12);
        assert_eq!(r, 66.0);
        // A resolution of the other series itself is compared with its own error; a failed
        // run (NaN) of either is left out.
        let (gap, _) = largest_gap(&[(48.0, 1.05 * law(48.0)), (64.0, f64::NAN)], &other).unwrap();
        assert_relative_eq!(gap, 0.05, epsilon = 1e-12);
        assert_eq!(largest_gap(&[(130.0, 1.0)], &other), None);
        assert_eq!(largest_gap(&this, &other[..1]), None);
    }

    #[test]
    fn exact_power_law_gives_its_order() {
        let n = [16.0, 24.0, 36.0, 54.0, 81.0];
        let e: Vec<f64> = n.iter().map(|&r: &f64| 3.0 * r.powf(-2.0)).collect();
        let f = fit_order(&n, &e).unwrap();
        assert_relative_eq!(f.order, 2.0, epsilon = 1e-12);
        assert_relative_eq!(f.constant, 3.0, epsilon = 1e-10);
        assert!(f.standard_error < 1e-10);
        assert_relative_eq!(f.r_squared, 1.0, epsilon = 1e-12);
    }

    #[test]
    fn noisy_order_lies_within_its_confidence_interval() {
        // First order with ±10% multiplicative scatter: the interval must hold p = 1 and
        // must not be so wide that it says nothing.
        let n = [10.0, 15.0, 22.0, 33.0, 50.0, 75.0];
        let scatter = [1.1, 0.92, 1.05, 0.9, 1.08, 0.97];
        let e: Vec<f64> = n.iter().zip(scatter).map(|(r, s)| s * 0.5 / r).collect();
        let f = fit_order(&n, &e).unwrap();
        assert!((f.order - 1.0).abs() <= f.ci95, "{f:?}");
        assert!(f.ci95 < 0.3, "{f:?}");
    }

    #[test]
    fn unusable_points_are_left_out() {
        let f = fit_order(&[10.0, 20.0, 40.0], &[0.1, f64::NAN, 0.00625]).unwrap();
        assert_eq!(f.points, 2);
        assert_relative_eq!(f.order, 2.0, epsilon = 1e-12);
        assert!(f.standard_error.is_nan());
        assert!(fit_order(&[10.0], &[0.1]).is_none());
    }

    #[test]
    fn l1_difference_of_fields_is_relative_to_the_reference() {
        let r = [[3.0, 4.0], [0.0, 5.0]];
        let a = [[3.0, 4.0], [0.0, 5.0]];
        let b = [[3.0, 4.0 + 0.6], [0.8, 5.0]];
        assert_eq!(relative_l1_difference(&a, &a, &r), 0.0);
        assert_relative_eq!(
            relative_l1_difference(&a, &b, &r),
            1.4 / 10.0,
            epsilon = 1e-15
        );
        assert!(relative_l1_difference(&a, &b[..1], &r).is_nan());
        assert!(relative_l1_difference(&a, &b, &[[0.0, 0.0]; 2]).is_nan());
    }

    /// Runs u(Δt) = u* + c Δt^p at Δt and Δt/2 differ by |c| Δt^p (1 − 2^−p): fitted over a
    /// Δt ladder (resolution 1/Δt) the differences give p.
    #[test]
    fn step_halving_differences_fit_the_time_order() {
        let exact = [[1.0, -2.0], [0.5, 0.25], [-1.0, 0.0]];
        let c = [[0.3, 0.1], [-0.2, 0.4], [0.05, -0.5]];
        let run = |dt: f64, p: f64| -> Vec<[f64; 2]> {
            exact
                .iter()
                .zip(&c)
                .map(|(u, c)| [u[0] + c[0] * dt.powf(p), u[1] + c[1] * dt.powf(p)])
                .collect()
        };
        for p in [1.0, 2.0] {
            let steps = [1.0, 2.0, 4.0, 8.0];
            let d: Vec<f64> = steps
                .iter()
                .map(|k| relative_l1_difference(&run(0.1 / k, p), &run(0.05 / k, p), &exact))
                .collect();
            let fit = fit_order(&steps, &d).unwrap();
            assert_relative_eq!(fit.order, p, epsilon = 1e-10);
        }
    }
}
