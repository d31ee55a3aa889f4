//! The same bits on every machine. Digests of the dynamics (kernel and generic, one state and
//! in lanes), of the membership functions and switching that use `exp`, `powf` and `tanh`, of
//! the paper's closed loops and of a sampled study are compared with
//! `tests/fixtures/determinism.txt`, written on x86-64 under the portable instruction set.
//!
//! The test command runs this natively, where every result must be the same under every
//! instruction set this CPU has (portable, AVX2, AVX-512), and built for aarch64 under qemu,
//! where the lanes are NEON and the C library is another build of glibc. A result that depended
//! on the CPU, the instruction set or the platform's libm would show here.
//!
//! To write the file anew (after a change that moves results on purpose):
//! `FVSC_BLESS=1 FVSC_ISA=portable cargo test -p fvsc-sim --test determinism`.

use fvsc_core::control::sliding::Switching;
use fvsc_core::fuzzy::Term;
use fvsc_sim::dyn_law::simulate_all_on;
use fvsc_sim::scenario::PAPER_CONTROLLERS;
use fvsc_sim::study::{run_study, StudySpec};
use fvsc_sim::{Record, ScenarioSpec, SimResult};
use puma_dyn::nalgebra::{Matrix3, Vector3};
use puma_dyn::{
    aba, aba_batch, crba, model_from_urdf_file, puma560, rnea, rnea_batch, AbaBatchData, Data, Isa,
    Model, RneaBatchData,
};
use std::collections::BTreeMap;
use std::path::PathBuf;

const FIXTURE: &str = "tests/fixtures/determinism.txt";

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// FNV-1a over the bits of `f64`s (and of text): a digest that any changed bit changes.
struct Digest(u64);

impl Digest {
    fn new() -> Self {
        Digest(0xcbf2_9ce4_8422_2325)
    }
    fn bytes(&mut self, b: &[u8]) {
        for x in b {
            self.0 = (self.0 ^ u64::from(*x)).wrapping_mul(0x0100_0000_01b3);
        }
    }
    fn floats(&mut self, x: &[f64]) {
        for v in x {
            self.bytes(&v.to_bits().to_le_bytes());
        }
    }
    fn hex(&self) -> String {
        format!("{:016x}", self.0)
    }
}

/// Inputs from integer arithmetic only (no libm): `n` values in `[lo, hi)`.
fn inputs(seed: u64, n: usize, lo: f64, hi: f64) -> Vec<f64> {
    let mut s = seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1;
    (0..n)
        .map(|_| {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            lo + (hi - lo) * ((s >> 11) as f64 / (1u64 << 53) as f64)
        })
        .collect()
}

fn isas() -> Vec<Isa> {
    [Isa::Portable, Isa::Avx2, Isa::Avx512]
        .into_iter()
        .filter(|i| i.available())
        .collect()
}

/// Every digest, keyed by name; a result computed more than once (alone and in lanes, under
/// each instruction set) must give the same digest each time.
#[derive(Default)]
struct Digests(BTreeMap<String, String>);

impl Digests {
    fn agree(&mut self, name: String, d: Digest) {
        let hex = d.hex();
        if let Some(before) = self.0.insert(name.clone(), hex.clone()) {
            assert_eq!(
                before, hex,
                "{name}: alone, in lanes or under another instruction set, other bits"
            );
        }
    }
}

fn digests() -> BTreeMap<String, String> {
    let mut out = Digests::default();

    // The dynamics: the built-in PUMA (generated kernel), the PUMA with a payload (its plant
    // kernel) and a URDF arm on the generic algorithms (odd axes, rpy placements), on 19
    // states (two lane groups and a tail).
    let odd = model_from_urdf_file(root().join("tests/fixtures/urdf/odd_arm.urdf")).unwrap();
    let payload =
        (puma560().with_payload(2.0, Vector3::new(0.0, 0.0, 0.05), Matrix3::zeros())).unwrap();
    assert!(payload.plant_kernel().is_some());
    for (label, model) in [
        ("puma560", puma560()),
        ("puma560 with a payload", payload),
        ("odd_arm", odd),
    ] {
        dynamics(&mut out, label, &model);
    }

    // The membership functions and switching with transcendental functions, f64 and f32.
    let xs = inputs(7, 257, -3.0, 3.0);
    let terms = [
        Term::Gaussian {
            mean: 0.3,
            sigma: 0.7,
        },
        Term::Bell {
            center: -0.2,
            width: 1.1,
            slope: 2.5,
        },
        Term::Sigmoid {
            inflection: 0.4,
            slope: -3.0,
        },
    ];
    let mut d = Digest::new();
    for t in &terms {
        d.floats(&xs.iter().map(|x| t.membership(*x)).collect::<Vec<_>>());
    }
    d.floats(
        &xs.iter()
            .map(|x| Switching::Tanh.apply(*x, 0.8))
            .collect::<Vec<_>>(),
    );
    let f32s: Vec<f64> = xs
        .iter()
        .map(|x| {
            let x = *x as f32;
            f64::from(
                Term::Gaussian {
                    mean: 0.3f32,
                    sigma: 0.7,
                }
                .membership(x)
                    + Switching::Tanh.apply(x, 0.8f32),
            )
        })
        .collect();
    d.floats(&f32s);
    out.agree("fuzzy terms and tanh switching".into(), d);

    // The paper's closed loops, 1 s with measurement noise: every controller, alone and in
    // lanes under each instruction set.
    let mut spec = ScenarioSpec::paper();
    spec.duration = 1.0;
    let scenario = spec.build().unwrap();
    let case = "paper_fig_noise";
    for ctl in PAPER_CONTROLLERS {
        let alone = scenario.run(case, ctl, 3, None, Record::All, None).unwrap();
        out.agree(format!("{case}/{ctl}"), result_digest(&alone));
    }
    for isa in isas() {
        let mut jobs: Vec<_> = PAPER_CONTROLLERS
            .iter()
            .map(|ctl| {
                scenario
                    .prepared(case, ctl, 3, None, Record::All, None)
                    .unwrap()
            })
            .collect();
        let batch = simulate_all_on(&mut jobs, Some(isa));
        for (ctl, got) in PAPER_CONTROLLERS.iter().zip(batch) {
            out.agree(format!("{case}/{ctl}"), result_digest(&got.unwrap()));
        }
    }

    // A study whose points differ in the plant and whose factors are sampled through `ln` and
    // `exp` (normal and log-uniform), its rows as the run files keep them.
    let text =
        "base = \"paper\"\ncases = [\"paper_fig_noise\"]\ncontrollers = [\"pd\", \"pd_fvsc\"]\n\
         runs = 6\nseed = 11\nsampling = \"lhs\"\n\
         [[factors]]\npath = \"plant.payload.mass\"\nnormal = [2.5, 0.5]\n\
         [[factors]]\npath = \"plant.mass_scale\"\nlog_uniform = [0.8, 1.25]\n";
    let mut study = StudySpec::from_toml(text, None).unwrap();
    study.scenario.duration = 0.5;
    let rows = run_study(&study, None, None, None).unwrap();
    let mut d = Digest::new();
    for r in &rows {
        assert!(r.error.is_none(), "study run {}: {:?}", r.run, r.error);
        d.bytes(serde_json::to_string(r).unwrap().as_bytes());
    }
    out.agree("study rows".into(), d);
    out.0
}

fn dynamics(out: &mut Digests, label: &str, model: &Model) {
    let (n, rows) = (model.nv(), 19);
    let q = inputs(1, rows * n, -3.0, 3.0);
    let qd = inputs(2, rows * n, -2.0, 2.0);
    let qdd = inputs(3, rows * n, -5.0, 5.0);
    let tau = inputs(4, rows * n, -40.0, 40.0);
    let mut data = Data::new(model);
    let (mut d_rnea, mut d_crba, mut d_aba) = (Digest::new(), Digest::new(), Digest::new());
    for r in 0..rows {
        let s = r * n..(r + 1) * n;
        let (q, qd) = (&q[s.clone()], &qd[s.clone()]);
        d_rnea.floats(
            rnea(model, &mut data, q, qd, &qdd[s.clone()])
                .unwrap()
                .as_slice(),
        );
        d_crba.floats(crba(model, &mut data, q).unwrap().as_slice());
        d_aba.floats(aba(model, &mut data, q, qd, &tau[s]).unwrap().as_slice());
    }
    out.agree(format!("{label} rnea"), d_rnea);
    out.agree(format!("{label} crba"), d_crba);
    out.agree(format!("{label} aba"), d_aba);
    for isa in isas() {
        let mut t = vec![0.0; rows * n];
        let mut data = RneaBatchData::with_isa(model, isa).unwrap();
        rnea_batch(model, &mut data, &q, &qd, &qdd, &mut t).unwrap();
        let mut d = Digest::new();
        d.floats(&t);
        out.agree(format!("{label} rnea_batch"), d);
        let mut data = AbaBatchData::with_isa(model, isa).unwrap();
        aba_batch(model, &mut data, &q, &qd, &tau, &mut t).unwrap();
        let mut d = Digest::new();
        d.floats(&t);
        out.agree(format!("{label} aba_batch"), d);
    }
}

fn result_digest(r: &SimResult) -> Digest {
    let mut d = Digest::new();
    let t = &r.trace;
    for column in [
        &t.t,
        &t.q,
        &t.qd,
        &t.q_des,
        &t.error,
        &t.tau,
        &t.disturbance,
    ] {
        d.floats(column);
    }
    d.bytes(serde_json::to_string(&r.metrics).unwrap().as_bytes());
    d
}

#[test]
fn results_are_the_same_bits_on_every_machine_and_instruction_set() {
    let got = digests();
    let text: String = got.iter().map(|(k, v)| format!("{v} {k}\n")).collect();
    let path = root().join(FIXTURE);
    if std::env::var_os("FVSC_BLESS").is_some() {
        let head = "# @generated by crates/fvsc-sim/tests/determinism.rs (FVSC_BLESS=1 FVSC_ISA=portable,\n\
                    # x86-64): FNV-1a digests of result bits; every machine must compute these.\n";
        std::fs::write(&path, format!("{head}{text}")).unwrap();
        return;
    }
    let committed = std::fs::read_to_string(&path).unwrap();
    let want: BTreeMap<&str, &str> = committed
        .lines()
        .filter(|l| !l.starts_with('#'))
        .filter_map(|l| l.split_once(' ').map(|(v, k)| (k, v)))
        .collect();
    let differ: Vec<String> = got
        .iter()
        .filter(|(k, v)| want.get(k.as_str()) != Some(&v.as_str()))
        .map(|(k, v)| format!("{k}: got {v}, committed {:?}", want.get(k.as_str())))
        .collect();
    assert!(
        differ.is_empty() && want.len() == got.len(),
        "results differ from {FIXTURE} ({} on {}):\n{}",
        std::env::consts::ARCH,
        Isa::best().name(),
        differ.join("\n")
    );
}
