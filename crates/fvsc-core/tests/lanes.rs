//! Controllers in lanes (`control::lanes`): eight PD + fuzzy VSC laws whose gains, rates,
//! bounds, leaks, dead-zones and θ all differ, stepped together on samples that differ, equal
//! the same laws stepped alone bit for bit (terms, θ, state), for f32 and f64, every number
//! of terms, both structures, every switching function, with and without the equivalent
//! control; and a lane reports exactly the steps on which its law alone fails (non-finite
//! samples, a failing model, θ or the torque overflowing), without advancing.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::panic,
    clippy::indexing_slicing
)]

use fvsc_core::control::adaptive::{AdaptationLaw, AdaptiveFuzzy};
use fvsc_core::control::lanes::{LaneLaw, PdFvscLanes, LANES};
use fvsc_core::control::pd_fvsc::{PdFvsc, Structure};
use fvsc_core::control::sliding::Switching;
use fvsc_core::control::{Controller, ModelTerms, Sample, Terms};
use fvsc_core::{Error, Real, Result};

const N: usize = 3;

/// xorshift64*: the test's own numbers, the same on every machine.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    /// Uniform on [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
    fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }
}

/// A small nominal model: `M = diag(1 + q²)`, `N = q q̇ + 2`; it fails when `q_0 > 2.5`.
struct Toy;

impl<R: Real> ModelTerms<R, N> for Toy {
    fn mass_matrix(&mut self, q: &[R; N], out: &mut [[R; N]; N]) -> Result<()> {
        if q[0] > R::lit(2.5) {
            return Err(Error::NonFinite {
                what: "toy model",
                index: 0,
                value: q[0].to_f64_lossless(),
            });
        }
        *out = [[R::zero(); N]; N];
        for j in 0..N {
            out[j][j] = R::one() + q[j] * q[j];
        }
        Ok(())
    }
    fn nonlinear_effects(&mut self, q: &[R; N], qd: &[R; N], out: &mut [R; N]) -> Result<()> {
        for j in 0..N {
            out[j] = q[j] * qd[j] + R::lit(2.0);
        }
        Ok(())
    }
    fn gravity(&mut self, _: &[R; N], out: &mut [R; N]) -> Result<()> {
        *out = [R::lit(2.0); N];
        Ok(())
    }
}

/// A law with parameters drawn for one lane: some without projection, leak or dead-zone, some
/// with torque limits that saturate, one in four with a rate that overflows θ.
fn law<R: Real, const M: usize>(
    rng: &mut Rng,
    structure: Structure,
    switching: Switching,
    equivalent: bool,
) -> PdFvsc<R, N, M> {
    fn per<R: Real>(rng: &mut Rng, lo: f64, hi: f64) -> [R; N] {
        [(); N].map(|_| R::lit(rng.range(lo, hi)))
    }
    let (kp, kv, lambda, k, phi) = (
        per(rng, 10.0, 900.0),
        per(rng, 1.0, 60.0),
        per(rng, 0.5, 20.0),
        per(rng, 0.0, 5.0),
        per(rng, 0.05, 1.0),
    );
    let est_phi = per(rng, 0.01, 2.0);
    let mut gamma = per(rng, 0.0, 2000.0);
    let limit = if rng.chance(0.5) {
        [R::infinity(); N]
    } else {
        per(rng, 5.0, 100.0)
    };
    if rng.chance(0.25) {
        gamma[1] = R::max_value() / R::lit(10.0);
    }
    let bound = rng.range(1.0, 50.0);
    let law = AdaptationLaw {
        projection: rng.chance(0.6).then(|| (R::lit(-bound), R::lit(bound))),
        sigma: if rng.chance(0.5) {
            R::lit(rng.range(0.1, 10.0))
        } else {
            R::zero()
        },
        dead_zone: if rng.chance(0.3) {
            R::lit(rng.range(0.0, 0.2))
        } else {
            R::zero()
        },
    };
    let mut theta0 = [[R::zero(); M]; N];
    for row in &mut theta0 {
        for t in row.iter_mut() {
            *t = R::lit(rng.range(-bound, bound) * 0.5);
        }
    }
    let est = AdaptiveFuzzy::new(est_phi, gamma, theta0, law).unwrap();
    PdFvsc::new(kp, kv, lambda, k, phi, limit, structure, est)
        .unwrap()
        .with_switching(switching)
        .with_equivalent(equivalent)
}

/// A sample: mostly small errors, sometimes huge ones (beyond the partition and the limits),
/// rarely a non-finite field.
fn sample<R: Real>(rng: &mut Rng) -> Sample<R, N> {
    let mut v = |scale: f64| -> [R; N] {
        [(); N].map(|_| {
            let x = if rng.chance(0.05) {
                rng.range(-1e6, 1e6)
            } else {
                rng.range(-scale, scale)
            };
            R::lit(x)
        })
    };
    let mut s = Sample {
        q: v(1.5),
        qd: v(2.0),
        q_des: v(1.5),
        qd_des: v(2.0),
        qdd_des: v(5.0),
    };
    if rng.chance(0.001) {
        s.qd[2] = R::nan();
    }
    if rng.chance(0.001) {
        s.q_des[1] = R::infinity();
    }
    // Read only by the equivalent control, yet the law alone fails on it.
    if rng.chance(0.001) {
        s.qdd_des[2] = R::neg_infinity();
    }
    s
}

fn bits<R: Real>(x: &[R]) -> Vec<u64> {
    x.iter().map(|v| v.to_f64_lossless().to_bits()).collect()
}

fn same_terms<R: Real>(a: &Terms<R, N>, b: &Terms<R, N>) -> bool {
    bits(&a.pd) == bits(&b.pd)
        && bits(&a.model) == bits(&b.model)
        && bits(&a.switching) == bits(&b.switching)
        && bits(&a.torque) == bits(&b.torque)
        && a.saturated == b.saturated
}

/// Eight lanes against eight laws alone over `steps` steps; returns how many lane steps were
/// taken in lanes and how many failed.
fn lanes_equal_alone<R: Real, const M: usize>(
    seed: u64,
    structure: Structure,
    switching: Switching,
    equivalent: bool,
    steps: usize,
) -> (usize, usize) {
    let what =
        format!("M = {M}, {structure:?}, {switching:?}, equivalent {equivalent}, seed {seed}");
    let mut rng = Rng(seed);
    let mut alone: Vec<PdFvsc<R, N, M>> = (0..LANES)
        .map(|_| law(&mut rng, structure, switching, equivalent))
        .collect();
    let mut inlanes = alone.clone();
    let mut lanes = PdFvscLanes::<R, N>::new();
    for (l, law) in inlanes.iter().enumerate() {
        assert!(law.load_lane(&mut lanes, l), "{what}: load");
    }
    let dt = R::lit(1e-3);
    let mut running = [true; LANES];
    let (mut stepped_total, mut failed) = (0, 0);
    for step in 0..steps {
        // Now and then a lane sits a step out (a run that ended or failed elsewhere).
        let mut active = running;
        if step % 7 == 3 {
            active[step % LANES] = false;
        }
        let samples: [Sample<R, N>; LANES] = std::array::from_fn(|_| sample(&mut rng));
        let mut toys: [Toy; LANES] = std::array::from_fn(|_| Toy);
        let mut models: Vec<Option<&mut dyn ModelTerms<R, N>>> = toys
            .iter_mut()
            .map(|t| Some(t as &mut dyn ModelTerms<R, N>))
            .collect();
        let stepped = lanes.step(&samples, &active, dt, &mut models);
        for l in 0..LANES {
            if !active[l] {
                assert!(!stepped[l], "{what}: an inactive lane stepped");
                continue;
            }
            let want = alone[l].step(&samples[l], dt, Some(&mut Toy)).copied();
            if stepped[l] {
                stepped_total += 1;
                let want = want.unwrap_or_else(|e| {
                    panic!("{what}: lane {l} stepped at {step} where the law fails: {e}")
                });
                assert!(
                    same_terms(lanes.terms(l).unwrap(), &want),
                    "{what}: lane {l} step {step}: {:?} against {want:?}",
                    lanes.terms(l)
                );
            } else {
                // The lane did not advance; the law takes the step itself.
                let err = want.expect_err(&format!(
                    "{what}: lane {l} did not step at {step} where the law alone does"
                ));
                inlanes[l].store_lane(&lanes, l);
                let got = inlanes[l].step(&samples[l], dt, Some(&mut Toy)).copied();
                // Debug, since a NaN in the error is not equal to itself.
                assert_eq!(
                    format!("{:?}", got.err()),
                    format!("{:?}", Some(err)),
                    "{what}: lane {l} step {step}"
                );
                failed += 1;
                running[l] = false;
            }
        }
    }
    for (l, law) in inlanes.iter_mut().enumerate() {
        if running[l] {
            law.store_lane(&lanes, l);
            let mut a = vec![R::zero(); law.state_len()];
            let mut b = a.clone();
            law.save_state(&mut a).unwrap();
            alone[l].save_state(&mut b).unwrap();
            assert_eq!(bits(&a), bits(&b), "{what}: lane {l}'s state");
        }
    }
    (stepped_total, failed)
}

fn every_form<R: Real, const M: usize>(seed: u64) {
    let mut stepped = 0;
    let mut failed = 0;
    for structure in [Structure::Additive, Structure::Serial] {
        for switching in [Switching::Sign, Switching::Saturation, Switching::Tanh] {
            for equivalent in [false, true] {
                let (s, f) = lanes_equal_alone::<R, M>(seed, structure, switching, equivalent, 400);
                stepped += s;
                failed += f;
            }
        }
    }
    // The comparison ran: most steps in lanes, and some failures on the way.
    assert!(stepped > 12 * 400, "M = {M}: {stepped} steps in lanes");
    assert!(failed > 0, "M = {M}: no lane failed");
}

#[test]
fn lanes_equal_their_laws_alone_f64() {
    every_form::<f64, 2>(1);
    every_form::<f64, 3>(2);
    every_form::<f64, 7>(3);
    every_form::<f64, 11>(4);
}

#[test]
fn lanes_equal_their_laws_alone_f32() {
    every_form::<f32, 3>(5);
    every_form::<f32, 7>(6);
}

#[test]
fn laws_of_another_kind_do_not_share_a_group() {
    let mut rng = Rng(9);
    let a: PdFvsc<f64, N, 7> = law(&mut rng, Structure::Additive, Switching::Sign, false);
    let b: PdFvsc<f64, N, 7> = law(&mut rng, Structure::Serial, Switching::Sign, false);
    let c: PdFvsc<f64, N, 5> = law(&mut rng, Structure::Additive, Switching::Sign, false);
    let mut lanes = PdFvscLanes::<f64, N>::new();
    assert!(lanes.key().is_none());
    assert!(a.load_lane(&mut lanes, 0));
    assert_eq!(lanes.key(), a.lane_key());
    assert!(!b.load_lane(&mut lanes, 1), "another structure");
    assert!(!c.load_lane(&mut lanes, 1), "another number of terms");
    assert!(!a.load_lane(&mut lanes, LANES), "a lane out of range");
    // More terms than the lanes hold: no lane form.
    let mut one: PdFvsc<f64, N, 12> = law(&mut rng, Structure::Additive, Switching::Sign, false);
    assert!(one.lane_key().is_none());
    assert!(one.lane_law().is_none());
    assert!(!one.load_lane(&mut lanes, 1));
    // Nothing loaded: nothing steps.
    let empty = PdFvscLanes::<f64, N>::new().step(
        &[sample(&mut rng); LANES],
        &[true; LANES],
        1e-3,
        &mut [],
    );
    assert_eq!(empty, [false; LANES]);
    // A bad period: no lane steps (each law alone reports it).
    let bad = lanes.step(
        &[sample(&mut rng); LANES],
        &[true; LANES],
        f64::NAN,
        &mut [],
    );
    assert_eq!(bad, [false; LANES]);
}
