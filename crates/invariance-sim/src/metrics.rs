//! The metrics of SPEC 8, computed from a run's series, so that runs compare across
//! laws, tools and implementations. Each function takes the plain series and is
//! tested on a hand-made one.

use serde::Serialize;

/// Threshold on `||u_k - u_no,k||_inf` above which sample `k` counts as corrective.
pub const CORRECTIVE_THRESHOLD: f64 = 1e-9;

/// All metrics of one run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Metrics {
    /// Max over constraints, samples and inter-sample points of `max(0, h_i)`.
    pub max_violation: f64,
    /// Samples with `||u_k - u_no,k||_inf > 1e-9`.
    pub corrective_steps: usize,
    /// Samples `k >= 1` whose corrective flag differs from sample `k - 1`.
    pub switches: usize,
    /// `sum_{k>=1} ||u_k - u_{k-1}||_1`.
    pub total_variation_u: f64,
    /// The largest force jump, `max_{k>=1} ||u_k - u_{k-1}||_inf`.
    pub max_command_jump: f64,
    /// Root mean square of `||y_out(t_{k+1}) - y_des(t_{k+1})||`.
    pub rms_tracking: f64,
    /// Median controller time per step, seconds.
    pub step_time_median_s: f64,
    /// 99th percentile of the controller time per step, seconds.
    pub step_time_p99_s: f64,
    /// 99.9th percentile of the controller time per step, seconds (nearest rank:
    /// with fewer than 1000 samples, the largest).
    pub step_time_p999_s: f64,
    /// Largest controller time per step, seconds.
    pub step_time_max_s: f64,
    /// Samples where the input limits changed the command (SPEC 10); 0 without
    /// limits.
    pub saturated_steps: usize,
    /// Per constraint, the samples at which the state was outside its invariant
    /// set, `Phi_i(xi_i, gamma_i) > 0` (case 1 of (26)): braking with `gamma_i`
    /// no longer keeps the constraint, for example after a wall came in faster
    /// than the plant can brake (SPEC 11). Counted from the filter's outputs, so
    /// zeros for the unfiltered run.
    pub outside_invariant_set_steps: Vec<usize>,
    /// With the true plant's model (SPEC 14): the largest `|z_true,i - (a_i^T u +
    /// b_i)|` over the samples and constraints of a filtered run, at the measured
    /// state and the applied command; 0 when the plant is the model or without a
    /// filter.
    pub max_model_error: f64,
    /// The largest `|z_true,i - (a_i^T u + b_i)| / eps_i` over the samples and
    /// constraints with a declared bound `eps_i > 0`: above 1 the declaration was
    /// wrong. `None` without the true plant's model or without a declared bound.
    pub max_model_error_over_bound: Option<f64>,
    /// Samples of a filtered run whose report does not claim the guarantee
    /// (`Report::guarantee_holds` false: a target missed, a row not enforced); 0
    /// without a filter.
    pub guarantee_lost_steps: usize,
    /// Samples whose report claims the guarantee while some constraint is above 0
    /// at the next sample or between the two: a claim the plant broke (the drift
    /// of SPEC 12 counts; a margin covers it).
    pub false_guarantee_steps: usize,
}

/// The largest `|v|`; 0 for none. NaN counts as infinite.
pub fn max_abs(values: &[f64]) -> f64 {
    values.iter().fold(0.0, |acc: f64, &v| {
        if v.is_nan() {
            f64::INFINITY
        } else {
            acc.max(v.abs())
        }
    })
}

/// `max |error_j| / bound_j` over the entries with `bound_j > 0`; `None` when
/// there is none (or the series differ in length: no bound recorded).
pub fn max_error_over_bound(error: &[f64], bound: &[f64]) -> Option<f64> {
    if error.len() != bound.len() {
        return None;
    }
    error
        .iter()
        .zip(bound)
        .filter(|(_, b)| **b > 0.0)
        .map(|(e, b)| {
            if e.is_nan() {
                f64::INFINITY
            } else {
                e.abs() / b
            }
        })
        .reduce(f64::max)
}

/// Samples `k` whose report claimed the guarantee (`claimed[k]`) while some
/// constraint is above 0 at sample `k + 1` (`values`, `N + 1` rows of `l`) or
/// inside the interval (`inter_sample_max`, `N` rows of `l`).
pub fn false_guarantee_steps(
    claimed: &[bool],
    values: &[f64],
    inter_sample_max: &[f64],
    l: usize,
) -> usize {
    let l = l.max(1);
    claimed
        .iter()
        .enumerate()
        .filter(|(k, &claim)| {
            let next = values.get((k + 1) * l..(k + 2) * l).unwrap_or(&[]);
            let between = inter_sample_max.get(k * l..(k + 1) * l).unwrap_or(&[]);
            claim && max_violation(next).max(max_violation(between)) > 0.0
        })
        .count()
}

/// Per constraint, the number of samples flagged in `flags` (`l` flags per
/// sample, row after row).
pub fn flagged_steps(flags: &[bool], l: usize) -> Vec<usize> {
    let mut counts = vec![0; l];
    for row in flags.chunks_exact(l.max(1)) {
        for (count, &flag) in counts.iter_mut().zip(row) {
            *count += usize::from(flag);
        }
    }
    counts
}

/// `max(0, max_j v_j)` over all constraint values given (samples and inter-sample
/// points alike). NaN counts as an infinite violation.
pub fn max_violation(values: &[f64]) -> f64 {
    values.iter().fold(0.0, |acc: f64, &h| {
        if h.is_nan() {
            f64::INFINITY
        } else {
            acc.max(h)
        }
    })
}

/// The corrective flag of each sample: `||u_k - u_no,k||_inf > 1e-9`. `u` and
/// `u_no` hold `m` entries per sample, row after row.
pub fn corrective_flags(u: &[f64], u_no: &[f64], m: usize) -> Vec<bool> {
    u.chunks_exact(m)
        .zip(u_no.chunks_exact(m))
        .map(|(a, b)| {
            a.iter()
                .zip(b)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max)
                > CORRECTIVE_THRESHOLD
        })
        .collect()
}

/// Number of corrective samples.
pub fn corrective_steps(flags: &[bool]) -> usize {
    flags.iter().filter(|&&f| f).count()
}

/// Number of samples `k >= 1` whose flag differs from sample `k - 1`.
pub fn switches(flags: &[bool]) -> usize {
    flags.windows(2).filter(|w| w[0] != w[1]).count()
}

/// `sum_{k>=1} ||u_k - u_{k-1}||_1` for `m` inputs per sample.
pub fn total_variation(u: &[f64], m: usize) -> f64 {
    u.chunks_exact(m)
        .zip(u.chunks_exact(m).skip(1))
        .map(|(a, b)| a.iter().zip(b).map(|(x, y)| (y - x).abs()).sum::<f64>())
        .sum()
}

/// `max_{k>=1} ||u_k - u_{k-1}||_inf` for `m` inputs per sample: the largest jump
/// of any input between two samples; 0 for fewer than two samples.
pub fn max_command_jump(u: &[f64], m: usize) -> f64 {
    u.chunks_exact(m)
        .zip(u.chunks_exact(m).skip(1))
        .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (y - x).abs()))
        .fold(0.0, f64::max)
}

/// Root mean square of the Euclidean norms of the rows of `errors` (`p` entries
/// per row); 0 for no rows.
pub fn rms_norm(errors: &[f64], p: usize) -> f64 {
    let rows = errors.len() / p;
    if rows == 0 {
        return 0.0;
    }
    let sum: f64 = errors.iter().map(|e| e * e).sum();
    (sum / rows as f64).sqrt()
}

/// `sqrt(sum / rows)`: the RMS from a sum of squared norms; 0 for no rows.
pub fn rms_of_squares(sum: f64, rows: usize) -> f64 {
    if rows == 0 {
        0.0
    } else {
        (sum / rows as f64).sqrt()
    }
}

/// Median, 99th and 99.9th percentiles and maximum of `times` (nearest-rank percentiles on
/// the sorted values; the median of an even count is the mean of the two middle
/// values). Zeros for no values.
pub fn timing_statistics(times: &[f64]) -> StepTimes {
    if times.is_empty() {
        return StepTimes::default();
    }
    let mut sorted = times.to_vec();
    sorted.sort_by(f64::total_cmp);
    let n = sorted.len();
    let median = if n % 2 == 1 {
        sorted[n / 2]
    } else {
        0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
    };
    // Nearest rank: the smallest value with at least the fraction q of the values
    // at or below it.
    let rank = |q: f64| sorted[((q * n as f64).ceil() as usize).clamp(1, n) - 1];
    StepTimes {
        median,
        p99: rank(0.99),
        p999: rank(0.999),
        max: sorted[n - 1],
    }
}

/// The controller times of a run ([`timing_statistics`]), seconds.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepTimes {
    /// The median.
    pub median: f64,
    /// The 99th percentile (nearest rank).
    pub p99: f64,
    /// The 99.9th percentile (nearest rank).
    pub p999: f64,
    /// The largest.
    pub max: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn model_error_metrics_read_the_declared_bounds() {
        assert_eq!(max_abs(&[0.5, -2.0, 1.0]), 2.0);
        assert_eq!(max_abs(&[]), 0.0);
        assert_eq!(max_abs(&[f64::NAN]), f64::INFINITY);
        // Only entries with a bound count: 1.5 / 1 here, not 3 / 0.
        assert_eq!(
            max_error_over_bound(&[-1.5, 3.0, 0.2], &[1.0, 0.0, 0.4]),
            Some(1.5)
        );
        assert_eq!(max_error_over_bound(&[1.0], &[0.0]), None);
        assert_eq!(max_error_over_bound(&[1.0], &[]), None);
        // Two constraints, three samples: the claim at sample 0 is broken at
        // sample 1, the one at sample 1 between samples 1 and 2; sample 2 claims
        // nothing.
        let values = [-1.0, -1.0, 0.0, 0.1, -1.0, -1.0, -1.0, -1.0];
        let between = [-1.0, -0.5, 0.2, -1.0, 0.3, 0.3];
        assert_eq!(
            false_guarantee_steps(&[true, true, false], &values, &between, 2),
            2
        );
        assert_eq!(
            false_guarantee_steps(&[false, false, false], &values, &between, 2),
            0
        );
    }

    #[test]
    fn max_violation_ignores_satisfied_constraints_and_flags_nan() {
        assert_eq!(max_violation(&[-1.0, -0.5]), 0.0);
        assert_eq!(max_violation(&[-1.0, 2e-7, 1e-7]), 2e-7);
        assert_eq!(max_violation(&[]), 0.0);
        assert_eq!(max_violation(&[-1.0, f64::NAN]), f64::INFINITY);
    }

    #[test]
    fn corrective_flags_use_the_infinity_norm_and_the_threshold() {
        let u_no = [1.0, 2.0, 1.0, 2.0, 1.0, 2.0];
        let u = [1.0, 2.0 + 5e-10, 1.0, 2.0 + 2e-9, 0.0, 2.0];
        assert_eq!(corrective_flags(&u, &u_no, 2), vec![false, true, true]);
    }

    #[test]
    fn switches_count_changes_of_the_flag() {
        let flags = [false, true, true, false, true, false, false];
        assert_eq!(corrective_steps(&flags), 3);
        assert_eq!(switches(&flags), 4);
        assert_eq!(switches(&[true]), 0);
        assert_eq!(switches(&[]), 0);
    }

    #[test]
    fn total_variation_is_the_sum_of_one_norms_of_increments() {
        let u = [0.0, 0.0, 1.0, -2.0, 1.0, 1.0];
        // |1| + |-2| + |0| + |3|
        assert_eq!(total_variation(&u, 2), 6.0);
        assert_eq!(total_variation(&u[..2], 2), 0.0);
    }

    #[test]
    fn max_command_jump_is_the_largest_increment_of_any_input() {
        // Increments (2, -1) and (0, 3): the largest absolute entry is 3.
        let u = [1.0, 1.0, 3.0, 0.0, 3.0, 3.0];
        assert_eq!(max_command_jump(&u, 2), 3.0);
        assert_eq!(max_command_jump(&u[..2], 2), 0.0);
    }

    #[test]
    fn rms_tracking_is_the_root_mean_square_of_norms() {
        // Norms 5 and 0: sqrt((25 + 0) / 2).
        let e = [3.0, 4.0, 0.0, 0.0];
        assert!((rms_norm(&e, 2) - (12.5f64).sqrt()).abs() < 1e-15);
        assert_eq!(rms_norm(&[], 2), 0.0);
        assert!((rms_of_squares(25.0, 2) - (12.5f64).sqrt()).abs() < 1e-15);
        assert_eq!(rms_of_squares(1.0, 0), 0.0);
    }

    #[test]
    fn flagged_steps_count_per_constraint() {
        let flags = [true, false, true, true, false, false];
        assert_eq!(flagged_steps(&flags, 2), vec![2, 1]);
        assert_eq!(flagged_steps(&[], 3), vec![0, 0, 0]);
    }

    #[test]
    fn timing_statistics_on_a_known_series() {
        let times: Vec<f64> = (1..=200).map(|i| i as f64).collect();
        let t = timing_statistics(&times);
        assert_eq!(
            (t.median, t.p99, t.p999, t.max),
            (100.5, 198.0, 200.0, 200.0)
        );
        let t = timing_statistics(&[3.0, 1.0, 2.0]);
        assert_eq!((t.median, t.p99, t.p999, t.max), (2.0, 3.0, 3.0, 3.0));
        // 2000 values: the 99.9th percentile is the 1998th, below the largest.
        let times: Vec<f64> = (1..=2000).rev().map(|i| i as f64).collect();
        let t = timing_statistics(&times);
        assert_eq!((t.p99, t.p999, t.max), (1980.0, 1998.0, 2000.0));
    }
}
