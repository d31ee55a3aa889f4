//! Per-joint performance metrics of a run, computed online.
//!
//! [`MetricsAccumulator`] is the one implementation: it takes one control instant at a time
//! (so a run that keeps no trace still gets every metric in constant memory), and
//! [`joint_metrics`] feeds it a recorded trace. The one exception is
//! [`JointMetrics::high_frequency_share`], a periodogram of the whole torque signal: it is
//! computed only where the whole signal is at hand (a fully recorded run, or
//! [`joint_metrics`]), and is `None` otherwise.

use serde::Serialize;

/// Metrics of one joint, SI units (rad, N m, s).
#[derive(Clone, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct JointMetrics {
    /// Overshoot in %. Tracking: how far `q`, *with its bias removed* (`q + bias`, so that a
    /// steady offset such as gravity sag is not counted), goes beyond the reference's own
    /// extremes, in % of the reference's half range `h = (max q_d − min q_d)/2`:
    /// `100·max(0, max q + bias − max q_d, min q_d − min q − bias) / h`, after the transient.
    /// Step: the classical `100·max(0, peak beyond the target) / |target − initial|`.
    pub overshoot_pct: f64,
    /// Tracking: `100·max(0, max q − max q_d) / h` after the transient — how far `q` goes
    /// beyond the reference's maxima (bias included); `None` for steps.
    pub crest_overshoot_pct: Option<f64>,
    /// Tracking: `100·max(0, min q_d − min q) / h` after the transient — how far `q` goes
    /// below the reference's minima (bias included: a sagging arm shows here); `None` for steps.
    pub trough_overshoot_pct: Option<f64>,
    /// Mean error `e = q_d − q` after the transient (rad): a steady offset, e.g. gravity sag.
    pub bias: f64,
    /// `max e − min e` after the transient (rad).
    pub peak_to_peak_error: f64,
    /// Steps: 10–90 % rise time (s), `None` if `q` never reaches 90 % of the step (and for
    /// tracking).
    pub rise_time: Option<f64>,
    /// RMS of the error `e = q_d − q` over the whole run, start-up included (window: every
    /// control instant).
    pub rms_error: f64,
    /// RMS of the error after the transient (window: `metrics.transient` s to the end; the
    /// whole run when `transient` is 0).
    #[serde(default)]
    pub rms_error_settled: f64,
    /// Largest |e|.
    pub max_abs_error: f64,
    /// ∫|e| dt (trapezoidal).
    pub iae: f64,
    /// ∫e² dt.
    pub ise: f64,
    /// ∫t|e| dt.
    pub itae: f64,
    /// Mean error over the last 10 % of the samples.
    pub steady_state_error: f64,
    /// 2 % settling time for steps: the first time after which |q − target| stays within 2 %
    /// of the step (the last time if it never settles); `None` for tracking.
    pub settling_time: Option<f64>,
    /// RMS torque.
    pub rms_torque: f64,
    /// Largest |τ| (N m).
    pub peak_torque: f64,
    /// Largest |τ| after the transient (N m): the level the `relative` noise is sized on, so
    /// that a start-up spike does not set it.
    pub settled_peak_torque: f64,
    /// RMS τ after the transient (N m): `settled_rms_torque²` is the mean power the
    /// `relative_power` noise is sized on.
    pub settled_rms_torque: f64,
    /// Chattering: total variation of τ per second over the whole run, start-up included
    /// (N m / s; window: every control instant).
    pub chattering: f64,
    /// Chattering after the transient: total variation of τ between consecutive instants
    /// both past `metrics.transient`, per second of that window (N m / s).
    #[serde(default)]
    pub chattering_settled: f64,
    /// Share of the torque's power (mean removed, zero-padded periodogram) above the cut-off
    /// frequency, in [0, 1]; `None` when the run kept no full torque trace.
    pub high_frequency_share: Option<f64>,
}

/// Every metric's unit, in [`JointMetrics::values`]'s order (angles in rad; a prismatic joint's
/// are in m, its torques in N).
pub const UNITS: [(&str, &str); 21] = [
    ("overshoot_pct", "%"),
    ("crest_overshoot_pct", "%"),
    ("trough_overshoot_pct", "%"),
    ("bias", "rad"),
    ("peak_to_peak_error", "rad"),
    ("rise_time", "s"),
    ("rms_error", "rad"),
    ("max_abs_error", "rad"),
    ("iae", "rad s"),
    ("ise", "rad² s"),
    ("itae", "rad s²"),
    ("steady_state_error", "rad"),
    ("settling_time", "s"),
    ("rms_torque", "N m"),
    ("peak_torque", "N m"),
    ("settled_peak_torque", "N m"),
    ("settled_rms_torque", "N m"),
    ("chattering", "N m/s"),
    ("high_frequency_share", "fraction"),
    ("rms_error_settled", "rad"),
    ("chattering_settled", "N m/s"),
];

impl JointMetrics {
    /// Every metric by name (`None` where it does not apply), in a fixed order.
    pub fn values(&self) -> [(&'static str, Option<f64>); 21] {
        [
            ("overshoot_pct", Some(self.overshoot_pct)),
            ("crest_overshoot_pct", self.crest_overshoot_pct),
            ("trough_overshoot_pct", self.trough_overshoot_pct),
            ("bias", Some(self.bias)),
            ("peak_to_peak_error", Some(self.peak_to_peak_error)),
            ("rise_time", self.rise_time),
            ("rms_error", Some(self.rms_error)),
            ("max_abs_error", Some(self.max_abs_error)),
            ("iae", Some(self.iae)),
            ("ise", Some(self.ise)),
            ("itae", Some(self.itae)),
            ("steady_state_error", Some(self.steady_state_error)),
            ("settling_time", self.settling_time),
            ("rms_torque", Some(self.rms_torque)),
            ("peak_torque", Some(self.peak_torque)),
            ("settled_peak_torque", Some(self.settled_peak_torque)),
            ("settled_rms_torque", Some(self.settled_rms_torque)),
            ("chattering", Some(self.chattering)),
            ("high_frequency_share", self.high_frequency_share),
            ("rms_error_settled", Some(self.rms_error_settled)),
            ("chattering_settled", Some(self.chattering_settled)),
        ]
    }

    /// Fails on the first metric that overflowed (errors or torques too large to square).
    pub fn check_finite(&self, joint: usize) -> crate::Result<()> {
        match self
            .values()
            .into_iter()
            .find(|(_, v)| v.is_some_and(|x| !x.is_finite()))
        {
            Some((name, v)) => Err(crate::SimError::bad(
                format!("metrics.{name}[{joint}]"),
                "overflowed (the errors or torques are too large)",
                v.unwrap_or(f64::NAN),
            )),
            None => Ok(()),
        }
    }
}

/// What the metrics need besides the signals.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MetricsOptions {
    /// Seconds excluded from the tracking overshoot (start-up is not overshoot).
    #[serde(default)]
    pub transient: f64,
    /// Cut-off (Hz) of [`JointMetrics::high_frequency_share`].
    #[serde(default = "default_cutoff")]
    pub cutoff_hz: f64,
}

fn default_cutoff() -> f64 {
    50.0
}

impl Default for MetricsOptions {
    fn default() -> Self {
        Self {
            transient: 0.0,
            cutoff_hz: default_cutoff(),
        }
    }
}

impl MetricsOptions {
    /// Checks the options (`transient ≥ 0`, `cutoff_hz > 0`, both finite).
    pub fn validate(&self, path: &str) -> crate::Result<()> {
        use crate::spec::Rule;
        Rule::NonNegative.check(&format!("{path}transient"), &[self.transient])?;
        Rule::Positive.check(&format!("{path}cutoff_hz"), &[self.cutoff_hz])
    }
}

/// Root mean square.
pub fn rms(x: &[f64]) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

/// Running sums of one joint.
#[derive(Clone, Debug)]
struct Joint {
    n: usize,
    sum_e2: f64,
    max_abs: f64,
    // Trapezoids: dt·(Σ f − (f_first + f_last)/2).
    sum_abs: f64,
    sum_t_abs: f64,
    first: (f64, f64, f64),
    last: (f64, f64, f64),
    tail_sum: f64,
    tail_n: usize,
    // Tracking overshoot, after the transient.
    q_des_range: (f64, f64),
    q_range: (f64, f64),
    window_sum_e: f64,
    window_sum_e2: f64,
    window_tv: f64,
    window_n: usize,
    e_range: (f64, f64),
    t10: Option<f64>,
    t90: Option<f64>,
    // Step overshoot and settling.
    beyond: f64,
    last_violation: Option<usize>,
    settled_at: Option<f64>,
    t_first: f64,
    t_last: f64,
    sum_tau2: f64,
    peak_tau: f64,
    window_sum_tau2: f64,
    window_peak_tau: f64,
    total_variation: f64,
    tau_prev: f64,
}

impl Joint {
    fn new() -> Self {
        Self {
            n: 0,
            sum_e2: 0.0,
            max_abs: 0.0,
            sum_abs: 0.0,
            sum_t_abs: 0.0,
            first: (0.0, 0.0, 0.0),
            last: (0.0, 0.0, 0.0),
            tail_sum: 0.0,
            tail_n: 0,
            q_des_range: (f64::INFINITY, f64::NEG_INFINITY),
            q_range: (f64::INFINITY, f64::NEG_INFINITY),
            window_sum_e: 0.0,
            window_sum_e2: 0.0,
            window_tv: 0.0,
            window_n: 0,
            e_range: (f64::INFINITY, f64::NEG_INFINITY),
            t10: None,
            t90: None,
            beyond: 0.0,
            last_violation: None,
            settled_at: None,
            t_first: 0.0,
            t_last: 0.0,
            sum_tau2: 0.0,
            peak_tau: 0.0,
            window_sum_tau2: 0.0,
            window_peak_tau: 0.0,
            total_variation: 0.0,
            tau_prev: 0.0,
        }
    }
}

/// Online metrics of every joint of a run whose length is known in advance.
///
/// Feed it every control instant with [`push`](Self::push), then [`finish`](Self::finish).
/// Memory is constant unless `keep_torque` asks for the torque columns (for the
/// high-frequency share).
#[derive(Clone, Debug)]
pub struct MetricsAccumulator {
    dt: f64,
    skip: usize,
    tail_start: usize,
    step: Option<Vec<(f64, f64)>>,
    cutoff_hz: f64,
    joints: Vec<Joint>,
    torque: Option<Vec<Vec<f64>>>,
    /// The FFT's workspace for the high-frequency share (with the torque columns), allocated
    /// up front so that a run too long for memory fails before it starts, not at its finish.
    fft: Option<FftScratch>,
}

/// Real and imaginary parts and the twiddle factors of one FFT.
#[derive(Clone, Debug, Default)]
struct FftScratch {
    re: Vec<f64>,
    im: Vec<f64>,
    twiddles: Vec<(f64, f64)>,
}

/// A vector of `n` zeros, or an [`crate::SimError::OutOfMemory`] naming `what`.
fn try_zeros<T: Clone + Default>(n: usize, what: &str) -> crate::Result<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(n)
        .map_err(|_| crate::SimError::OutOfMemory {
            what: what.to_string(),
            bytes: n as f64 * std::mem::size_of::<T>() as f64,
        })?;
    v.resize(n, T::default());
    Ok(v)
}

impl MetricsAccumulator {
    /// For `dof` joints over `samples` instants at spacing `dt`; `step` gives `(initial,
    /// target)` per joint for a set-point reference (step metrics), `None` for tracking;
    /// `keep_torque` keeps the torque columns for the high-frequency share. Fails with
    /// [`crate::SimError::OutOfMemory`] when those buffers cannot be allocated.
    pub fn new(
        dof: usize,
        samples: usize,
        dt: f64,
        options: &MetricsOptions,
        step: Option<Vec<(f64, f64)>>,
        keep_torque: bool,
    ) -> crate::Result<Self> {
        // Every buffer whose size `samples` sets (the torque columns and the FFT workspace of
        // the high-frequency share) is allocated here, fallibly: a run too long for memory is
        // `OutOfMemory` before its first instant, not an abort at its finish.
        let (torque, fft) = if !keep_torque {
            (None, None)
        } else {
            let mut cols = Vec::with_capacity(dof);
            for _ in 0..dof {
                let mut c = Vec::new();
                c.try_reserve_exact(samples)
                    .map_err(|_| crate::SimError::OutOfMemory {
                        what: "the metrics' torque columns".into(),
                        bytes: samples as f64 * dof as f64 * 8.0,
                    })?;
                cols.push(c);
            }
            let n = samples.max(4).next_power_of_two();
            let what = "the high-frequency share's FFT";
            let fft = FftScratch {
                re: try_zeros(n, what)?,
                im: try_zeros(n, what)?,
                twiddles: try_zeros(n / 2, what)?,
            };
            (Some(cols), Some(fft))
        };
        let skip = if options.transient > 0.0 {
            (options.transient / dt).round() as usize
        } else {
            0
        };
        Ok(Self {
            dt,
            // The overshoot is measured over at least the last sample.
            skip: skip.min(samples.saturating_sub(1)),
            tail_start: samples - (samples / 10).max(1).min(samples),
            step,
            cutoff_hz: options.cutoff_hz,
            joints: (0..dof).map(|_| Joint::new()).collect(),
            torque,
            fft,
        })
    }

    /// Instant `k` (0, 1, 2, … in order) at time `t`: positions, desired positions, torques.
    pub fn push(&mut self, k: usize, t: f64, q: &[f64], q_des: &[f64], tau: &[f64]) {
        for (j, acc) in self.joints.iter_mut().enumerate() {
            let (qj, dj, tj) = (q[j], q_des[j], tau[j]);
            let e = dj - qj;
            let a = e.abs();
            acc.sum_e2 += e * e;
            acc.max_abs = acc.max_abs.max(a);
            acc.sum_abs += a;
            acc.sum_t_abs += t * a;
            let cur = (a, e * e, t * a);
            if acc.n == 0 {
                acc.first = cur;
                acc.t_first = t;
            }
            acc.last = cur;
            acc.t_last = t;
            if k >= self.tail_start {
                acc.tail_sum += e;
                acc.tail_n += 1;
            }
            if k >= self.skip {
                acc.q_des_range = (acc.q_des_range.0.min(dj), acc.q_des_range.1.max(dj));
                acc.q_range = (acc.q_range.0.min(qj), acc.q_range.1.max(qj));
                acc.window_sum_e += e;
                acc.window_sum_e2 += e * e;
                if acc.window_n > 0 {
                    acc.window_tv += (tj - acc.tau_prev).abs();
                }
                acc.window_n += 1;
                acc.e_range = (acc.e_range.0.min(e), acc.e_range.1.max(e));
                acc.window_sum_tau2 += tj * tj;
                acc.window_peak_tau = acc.window_peak_tau.max(tj.abs());
            }
            if let Some(steps) = &self.step {
                let (initial, target) = steps[j];
                let span = target - initial;
                acc.beyond = acc.beyond.max((qj - target) * span.signum());
                if span != 0.0 {
                    let done = (qj - initial) / span;
                    if acc.t10.is_none() && done >= 0.1 {
                        acc.t10 = Some(t);
                    }
                    if acc.t90.is_none() && done >= 0.9 {
                        acc.t90 = Some(t);
                    }
                }
                if (qj - target).abs() > 0.02 * span.abs() {
                    acc.last_violation = Some(k);
                } else if acc.last_violation.is_some_and(|v| v + 1 == k) {
                    acc.settled_at = Some(t);
                }
            }
            acc.sum_tau2 += tj * tj;
            acc.peak_tau = acc.peak_tau.max(tj.abs());
            if acc.n > 0 {
                acc.total_variation += (tj - acc.tau_prev).abs();
            }
            acc.tau_prev = tj;
            acc.n += 1;
            if let Some(cols) = self.torque.as_mut() {
                cols[j].push(tj);
            }
        }
    }

    /// The metrics of every joint.
    pub fn finish(&mut self) -> Vec<JointMetrics> {
        let dt = self.dt;
        let mut fft = self.fft.take();
        let out = self
            .joints
            .iter()
            .enumerate()
            .map(|(j, a)| {
                let n = a.n as f64;
                let trapezoid = |sum: f64, f: f64, l: f64| {
                    if a.n < 2 {
                        0.0
                    } else {
                        dt * (sum - 0.5 * (f + l))
                    }
                };
                let bias = if a.window_n == 0 {
                    0.0
                } else {
                    a.window_sum_e / a.window_n as f64
                };
                let peak_to_peak_error = if a.window_n == 0 {
                    0.0
                } else {
                    a.e_range.1 - a.e_range.0
                };
                let mut crest_trough = None;
                let (overshoot_pct, settling_time) = match &self.step {
                    Some(steps) => {
                        let (initial, target) = steps[j];
                        let span = target - initial;
                        let os = if span == 0.0 {
                            0.0
                        } else {
                            100.0 * a.beyond / span.abs()
                        };
                        let settle = match a.last_violation {
                            None => a.t_first,
                            Some(v) if v + 1 == a.n => a.t_last,
                            Some(_) => a.settled_at.unwrap_or(a.t_last),
                        };
                        (os, Some(settle))
                    }
                    None => {
                        let (dmin, dmax) = a.q_des_range;
                        let (qmin, qmax) = a.q_range;
                        let half = (dmax - dmin) / 2.0;
                        let pct = |x: f64| {
                            if a.n == 0 || !(half > 0.0) {
                                0.0
                            } else {
                                100.0 * x.max(0.0) / half
                            }
                        };
                        crest_trough = Some((pct(qmax - dmax), pct(dmin - qmin)));
                        let os = pct((qmax + bias - dmax).max(dmin - qmin - bias));
                        (os, None)
                    }
                };
                JointMetrics {
                    overshoot_pct,
                    crest_overshoot_pct: crest_trough.map(|c| c.0),
                    trough_overshoot_pct: crest_trough.map(|c| c.1),
                    bias,
                    peak_to_peak_error,
                    rise_time: match (a.t10, a.t90) {
                        (Some(a), Some(b)) if self.step.is_some() => Some(b - a),
                        _ => None,
                    },
                    rms_error: if a.n == 0 { 0.0 } else { (a.sum_e2 / n).sqrt() },
                    rms_error_settled: if a.window_n == 0 {
                        0.0
                    } else {
                        (a.window_sum_e2 / a.window_n as f64).sqrt()
                    },
                    max_abs_error: a.max_abs,
                    iae: trapezoid(a.sum_abs, a.first.0, a.last.0),
                    ise: trapezoid(a.sum_e2, a.first.1, a.last.1),
                    itae: trapezoid(a.sum_t_abs, a.first.2, a.last.2),
                    steady_state_error: if a.tail_n == 0 {
                        0.0
                    } else {
                        a.tail_sum / a.tail_n as f64
                    },
                    settling_time,
                    rms_torque: if a.n == 0 {
                        0.0
                    } else {
                        (a.sum_tau2 / n).sqrt()
                    },
                    peak_torque: a.peak_tau,
                    settled_peak_torque: a.window_peak_tau,
                    settled_rms_torque: if a.window_n == 0 {
                        0.0
                    } else {
                        (a.window_sum_tau2 / a.window_n as f64).sqrt()
                    },
                    chattering: if a.n < 2 {
                        0.0
                    } else {
                        a.total_variation / (dt * (n - 1.0))
                    },
                    chattering_settled: if a.window_n < 2 {
                        0.0
                    } else {
                        a.window_tv / (dt * (a.window_n as f64 - 1.0))
                    },
                    high_frequency_share: self.torque.as_ref().map(|c| match fft.as_mut() {
                        Some(w) => share_in(&c[j], dt, self.cutoff_hz, w),
                        None => high_frequency_share(&c[j], dt, self.cutoff_hz),
                    }),
                }
            })
            .collect();
        self.fft = fft;
        out
    }
}

/// In-place radix-2 FFT of (re, im), length a power of two. The twiddle factors are computed
/// once per call (`n/2` of them, into `twiddles`), not once per butterfly.
fn fft(re: &mut [f64], im: &mut [f64], twiddles: &mut [(f64, f64)]) {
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
    // e^{−2πik/n}, k < n/2; a stage of length `len` uses every (n/len)-th.
    let ang = -2.0 * std::f64::consts::PI / n as f64;
    for (k, w) in twiddles.iter_mut().enumerate().take(n / 2) {
        *w = puma_dyn::sin_cos(ang * k as f64);
    }
    let mut len = 2;
    while len <= n {
        let stride = n / len;
        for start in (0..n).step_by(len) {
            for k in 0..len / 2 {
                let (s, c) = twiddles[k * stride];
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
    let n = x.len().max(4).next_power_of_two();
    let mut w = FftScratch {
        re: vec![0.0; n],
        im: vec![0.0; n],
        twiddles: vec![(0.0, 0.0); n / 2],
    };
    share_in(x, dt, cutoff, &mut w)
}

/// [`high_frequency_share`] in the workspace `w` (at least the next power of two of `x.len()`).
fn share_in(x: &[f64], dt: f64, cutoff: f64, w: &mut FftScratch) -> f64 {
    if x.len() < 4 {
        return 0.0;
    }
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    let n = x.len().next_power_of_two();
    let (re, im) = (&mut w.re[..n], &mut w.im[..n]);
    re.fill(0.0);
    im.fill(0.0);
    for (r, v) in re.iter_mut().zip(x) {
        *r = v - mean;
    }
    fft(re, im, &mut w.twiddles[..n / 2]);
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

/// All metrics of one joint from its recorded columns at spacing `dt` (times `t`, from
/// `t[0]`); `step` is `(initial, target)` for a set-point reference. Runs the same
/// [`MetricsAccumulator`] the simulator runs online, plus the high-frequency share; its buffers
/// are allocated fallibly ([`MetricsAccumulator::new`]).
pub fn joint_metrics(
    t: &[f64],
    q: &[f64],
    q_des: &[f64],
    tau: &[f64],
    dt: f64,
    step: Option<(f64, f64)>,
    options: &MetricsOptions,
) -> crate::Result<JointMetrics> {
    let mut acc = MetricsAccumulator::new(1, t.len(), dt, options, step.map(|s| vec![s]), true)?;
    for k in 0..t.len() {
        acc.push(k, t[k], &q[k..=k], &q_des[k..=k], &tau[k..=k]);
    }
    Ok(acc.finish().remove(0))
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_metric_has_its_unit_in_the_same_order() {
        let names: Vec<&str> = super::JointMetrics::default()
            .values()
            .iter()
            .map(|(n, _)| *n)
            .collect();
        let units: Vec<&str> = super::UNITS.iter().map(|(n, _)| *n).collect();
        assert_eq!(names, units);
    }
}
