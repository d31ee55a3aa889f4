//! Disturbances: Simulink-style band-limited white noise, load torques, measurement noise.
//!
//! Random numbers: SplitMix64 (Steele, Lea & Flood 2014) for uniforms and Box–Muller for
//! normals, with `ln`, `cos`, `sin` from the pure-Rust `libm` crate — integer arithmetic plus
//! IEEE-exact `sqrt` and a fixed libm, so a seed gives the same sequence on every platform.

/// A deterministic source of standard normal numbers.
#[derive(Clone, Debug)]
pub struct Normal {
    state: u64,
    spare: Option<f64>,
}

impl Normal {
    /// Seeded generator.
    pub fn new(seed: u64) -> Self {
        Self {
            state: seed,
            spare: None,
        }
    }
    fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in (0, 1].
    pub fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) + 1) as f64 / (1u64 << 53) as f64
    }
    /// Standard normal N(0, 1).
    pub fn sample(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        let (u1, u2) = (self.uniform(), self.uniform());
        let r = (-2.0 * libm::log(u1)).sqrt();
        let a = 2.0 * std::f64::consts::PI * u2;
        self.spare = Some(r * libm::sin(a));
        r * libm::cos(a)
    }
}

/// The seed of hold interval `k` of a stream seeded `seed` (SplitMix64's finaliser of the
/// pair): every interval's draw is a function of `(seed, k)` alone.
fn hold_seed(seed: u64, k: u64) -> u64 {
    let mut z = seed ^ k.wrapping_mul(0x9E37_79B9_7F4A_7C15).rotate_left(17);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Simulink's Band-Limited White Noise block, one channel per joint: every `sample_time` it
/// outputs `sqrt(power / sample_time)·N(0, 1)` and holds it (zero-order hold), so the output's
/// variance is `power / sample_time` and its power spectral density `power` below the
/// Nyquist frequency.
///
/// The draw of hold interval `k = ⌊t / sample_time⌋` is computed from `(seed, k)` directly
/// (a fresh generator per interval), so [`value`](Self::value) costs the same at any `t`, in
/// any order: no loop over the intervals in between (`k` saturates at `u64::MAX`).
#[derive(Clone, Debug)]
pub struct BandLimitedWhiteNoise {
    power: Vec<f64>,
    scale: Vec<f64>,
    sample_time: f64,
    seed: u64,
    held: Vec<f64>,
    index: Option<u64>,
}

impl BandLimitedWhiteNoise {
    /// Noise of `power` (per channel, ≥ 0) held for `sample_time` (> 0), seeded.
    pub fn new(power: Vec<f64>, sample_time: f64, seed: u64) -> crate::Result<Self> {
        if !(sample_time > 0.0 && sample_time.is_finite()) {
            return Err(crate::SimError::bad(
                "noise.sample_time",
                "must be finite and > 0",
                sample_time,
            ));
        }
        if let Some((i, p)) = power
            .iter()
            .enumerate()
            .find(|(_, p)| !(p.is_finite() && **p >= 0.0))
        {
            return Err(crate::SimError::bad(
                format!("noise.power[{i}]"),
                "must be finite and >= 0",
                *p,
            ));
        }
        let n = power.len();
        let scale: Vec<f64> = power.iter().map(|p| (p / sample_time).sqrt()).collect();
        if let Some((i, s)) = scale.iter().enumerate().find(|(_, s)| !s.is_finite()) {
            return Err(crate::SimError::bad(
                format!("noise.power[{i}] / sample_time"),
                "must stay finite (the output's variance overflows)",
                *s,
            ));
        }
        Ok(Self {
            power,
            scale,
            sample_time,
            seed,
            held: vec![0.0; n],
            index: None,
        })
    }
    /// The same block with each channel's standard deviation given instead of its power
    /// (`power = std² · sample_time`).
    pub fn with_std(std: &[f64], sample_time: f64, seed: u64) -> crate::Result<Self> {
        Self::new(
            std.iter().map(|s| s * s * sample_time).collect(),
            sample_time,
            seed,
        )
    }
    /// Output at time `t` (any order; times before 0 are in the first interval).
    pub fn value(&mut self, t: f64) -> &[f64] {
        // `as` saturates: NaN gives 0, beyond u64::MAX gives u64::MAX.
        let k = (t / self.sample_time).floor().max(0.0) as u64;
        if self.index != Some(k) {
            let mut rng = Normal::new(hold_seed(self.seed, k));
            for (h, s) in self.held.iter_mut().zip(&self.scale) {
                *h = s * rng.sample();
            }
            self.index = Some(k);
        }
        &self.held
    }
    /// The power of each channel.
    pub fn power(&self) -> &[f64] {
        &self.power
    }
    /// The hold time.
    pub fn sample_time(&self) -> f64 {
        self.sample_time
    }
}
