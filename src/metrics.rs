//! Per-joint performance metrics of a run.

use serde::Serialize;

/// Metrics of one joint, SI units (rad, N m, s).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct JointMetrics {
    /// Overshoot in % (see [`overshoot_tracking`] and [`overshoot_step`]).
    pub overshoot_pct: f64,
    /// RMS of the error.
    pub rms_error: f64,
    /// Largest |error|.
    pub max_abs_error: f64,
    /// ∫|e| dt.
    pub iae: f64,
    /// ∫e² dt.
    pub ise: f64,
    /// ∫t|e| dt.
    pub itae: f64,
    /// Mean error over the last 10 % of the run.
    pub steady_state_error: f64,
    /// 2 % settling time for steps (the run length if it never settles); `None` for tracking.
    pub settling_time: Option<f64>,
    /// RMS torque.
    pub rms_torque: f64,
    /// Chattering: total variation of τ per second (N m / s).
    pub chattering: f64,
    /// Share of the torque's power (mean removed) above the cut-off frequency, in [0, 1].
    pub high_frequency_share: f64,
}

/// Root mean square.
pub fn rms(x: &[f64]) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

/// Trapezoidal ∫ f dt over samples at spacing `dt`.
fn integral(f: impl Iterator<Item = f64>, dt: f64) -> f64 {
    let v: Vec<f64> = f.collect();
    if v.len() < 2 {
        return 0.0;
    }
    dt * (v.iter().sum::<f64>() - 0.5 * (v[0] + v[v.len() - 1]))
}

/// Tracking overshoot: how far the joint goes beyond the reference's own extremes, in % of
/// the reference's half range: `100·max(0, max q − max q_d, min q_d − min q) / ((max q_d −
/// min q_d)/2)`, measured after `skip` samples (the initial transient is not overshoot).
pub fn overshoot_tracking(q: &[f64], q_des: &[f64], skip: usize) -> f64 {
    let (q, qd) = (&q[skip.min(q.len())..], &q_des[skip.min(q_des.len())..]);
    if qd.is_empty() {
        return 0.0;
    }
    let (dmin, dmax) = qd
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let (qmin, qmax) = q
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    let half = (dmax - dmin) / 2.0;
    if half <= 0.0 {
        return 0.0;
    }
    100.0 * (qmax - dmax).max(dmin - qmin).max(0.0) / half
}

/// Step overshoot: `100·max(0, peak beyond the target) / |target − initial|`.
pub fn overshoot_step(q: &[f64], initial: f64, target: f64) -> f64 {
    let span = target - initial;
    if span == 0.0 {
        return 0.0;
    }
    let beyond = q
        .iter()
        .map(|x| (x - target) * span.signum())
        .fold(0.0f64, f64::max);
    100.0 * beyond / span.abs()
}

/// 2 % settling time: the first time after which |q − target| stays within 2 % of the step.
pub fn settling_time(t: &[f64], q: &[f64], initial: f64, target: f64) -> f64 {
    let band = 0.02 * (target - initial).abs();
    match q.iter().rposition(|x| (x - target).abs() > band) {
        None => t.first().copied().unwrap_or(0.0),
        Some(k) if k + 1 < t.len() => t[k + 1],
        Some(_) => t.last().copied().unwrap_or(0.0),
    }
}

/// Total variation of `x` per unit time.
pub fn total_variation_rate(x: &[f64], dt: f64) -> f64 {
    if x.len() < 2 {
        return 0.0;
    }
    x.windows(2).map(|w| (w[1] - w[0]).abs()).sum::<f64>() / (dt * (x.len() - 1) as f64)
}

/// In-place radix-2 FFT of (re, im), length a power of two.
fn fft(re: &mut [f64], im: &mut [f64]) {
    let n = re.len();
    let mut j = 0;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            re.swap(i, j);
            im.swap(i, j);
        }
    }
    let mut len = 2;
    while len <= n {
        let ang = -2.0 * std::f64::consts::PI / len as f64;
        for start in (0..n).step_by(len) {
            for k in 0..len / 2 {
                let (s, c) = (ang * k as f64).sin_cos();
                let (a, b) = (start + k, start + k + len / 2);
                let (tr, ti) = (re[b] * c - im[b] * s, re[b] * s + im[b] * c);
                re[b] = re[a] - tr;
                im[b] = im[a] - ti;
                re[a] += tr;
                im[a] += ti;
            }
        }
        len <<= 1;
    }
}

/// Share of the signal's power (mean removed, zero-padded periodogram) above `cutoff` Hz.
pub fn high_frequency_share(x: &[f64], dt: f64, cutoff: f64) -> f64 {
    if x.len() < 4 {
        return 0.0;
    }
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let n = x.len().next_power_of_two();
    let mut re = vec![0.0; n];
    let mut im = vec![0.0; n];
    for (r, v) in re.iter_mut().zip(x) {
        *r = v - mean;
    }
    fft(&mut re, &mut im);
    let (mut total, mut high) = (0.0, 0.0);
    for k in 1..=n / 2 {
        let p = re[k] * re[k] + im[k] * im[k];
        total += p;
        if k as f64 / (n as f64 * dt) > cutoff {
            high += p;
        }
    }
    if total > 0.0 {
        high / total
    } else {
        0.0
    }
}

/// All metrics of one joint from its columns at spacing `dt` (from t = t[0]).
#[allow(clippy::too_many_arguments)]
pub fn joint_metrics(
    t: &[f64],
    q: &[f64],
    q_des: &[f64],
    tau: &[f64],
    dt: f64,
    step: Option<(f64, f64)>,
    skip: usize,
    cutoff: f64,
) -> JointMetrics {
    let e: Vec<f64> = q_des.iter().zip(q).map(|(d, x)| d - x).collect();
    let n = e.len();
    let tail = &e[n - (n / 10).max(1).min(n)..];
    let (overshoot_pct, settling) = match step {
        Some((a, b)) => (overshoot_step(q, a, b), Some(settling_time(t, q, a, b))),
        None => (overshoot_tracking(q, q_des, skip), None),
    };
    JointMetrics {
        overshoot_pct,
        rms_error: rms(&e),
        max_abs_error: e.iter().fold(0.0f64, |m, x| m.max(x.abs())),
        iae: integral(e.iter().map(|x| x.abs()), dt),
        ise: integral(e.iter().map(|x| x * x), dt),
        itae: integral(e.iter().zip(t).map(|(x, ti)| ti * x.abs()), dt),
        steady_state_error: if tail.is_empty() {
            0.0
        } else {
            tail.iter().sum::<f64>() / tail.len() as f64
        },
        settling_time: settling,
        rms_torque: rms(tau),
        chattering: total_variation_rate(tau, dt),
        high_frequency_share: high_frequency_share(tau, dt, cutoff),
    }
}
