//! The one law factory: a [`LawSpec`] (TOML table, Python dict, JSON) is normalised (the
//! defaults filled in), checked field by field, and built into an [`AnyLaw`] for `N` joints,
//! or a [`crate::DynLaw`] whose joint count is chosen at run time.
//!
//! | `law` | fvsc-core type | parameters (defaults) |
//! | --- | --- | --- |
//! | `pd` | `Pd` (eq. 5) | `kp`, `kv` |
//! | `pd_gravity` | `Pd::with_gravity_compensation` (eq. 41) | `kp`, `kv` |
//! | `computed_torque` | `ComputedTorque` | `kp`, `kv` |
//! | `sliding_mode` | `SlidingMode` (eqs. 16–28) | `lambda`, `k`, `phi` (0.1), `switching` (`saturation`), `surface` (`pd`), `equivalent` (true) |
//! | `fuzzy_sliding_mode` | `FuzzySlidingMode` | `lambda`, `k`, `phi_s` (1), `phi_ds` (1), `operators` (`max_min`), `equivalent` (true) |
//! | `adaptive_fuzzy_sliding_mode` | `AdaptiveFuzzySlidingMode` (eqs. 55, 60, 65–70) | `lambda`, `gamma`, `estimator_phi` (1), `n_terms` (7), `theta0` (0), `theta_bound` (none), `sigma` (0), `dead_zone` (0), `equivalent` (true), `form` (`nominal`; `eq60`: eq. 60 as written) |
//! | `fuzzy_decomposed` | `FuzzyDecomposed` (eqs. 50–54) | `kp`, `kv`, `lambda`, `gamma`, `input_scale` (`[q, qd, qdd_r, qdd]`, default `[1, 1, 10, 10]`), `theta_bound` (none), `sigma` (0), `equivalent` (true) |
//! | `pd_fvsc` | `PdFvsc` (eqs. 55–77) | `kp`, `kv`, `lambda`, `gamma`, `structure` (`additive`), `k` (0), `phi` (1), `switching` (`saturation`), `equivalent` (false additive, true serial), `estimator_phi` (1), `n_terms` (7), `theta0` (0 additive, 1 serial), `theta_bound`, `sigma` (leak toward `theta0`), `dead_zone` |
//!
//! Every law also takes `torque_limit` (per joint, none by default).

use fvsc_core::control::adaptive::{AdaptationLaw, AdaptiveFuzzy};
use fvsc_core::control::adaptive_sliding::{AdaptiveFuzzySlidingMode, EquivalentForm};
use fvsc_core::control::decomposed::FuzzyDecomposed;
use fvsc_core::control::fuzzy_sliding::FuzzySlidingMode;
use fvsc_core::control::pd::{ComputedTorque, Pd};
use fvsc_core::control::pd_fvsc::{PdFvsc, Structure};
use fvsc_core::control::sliding::{SlidingMode, Surface, Switching};
use fvsc_core::fuzzy::OperatorSet;
use serde::{Deserialize, Serialize};

pub use crate::any_law::AnyLaw;
use crate::error::{Result, SimError};
use crate::spec::{PerJoint, Rule};

/// The control laws, by their specification name.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LawKind {
    /// Independent-joint PD.
    Pd,
    /// PD plus the model's gravity.
    PdGravity,
    /// Computed torque.
    ComputedTorque,
    /// Sliding mode.
    SlidingMode,
    /// Fuzzy sliding mode (the 49-rule table).
    FuzzySlidingMode,
    /// Adaptive fuzzy sliding mode.
    AdaptiveFuzzySlidingMode,
    /// The paper's PD + fuzzy VSC.
    PdFvsc,
    /// Eqs. 50–54: model part + F¹ + F² + F³ + PD.
    FuzzyDecomposed,
}

/// Every law name, in the table's order.
pub const LAW_NAMES: [&str; 8] = [
    "pd",
    "pd_gravity",
    "computed_torque",
    "sliding_mode",
    "fuzzy_sliding_mode",
    "adaptive_fuzzy_sliding_mode",
    "pd_fvsc",
    "fuzzy_decomposed",
];

/// The initial adaptive parameters θ(0): one number, `n_terms` numbers (every joint),
/// `dof × n_terms` numbers (row-major), or one row per joint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Theta0 {
    /// One row per joint.
    Rows(Vec<Vec<f64>>),
    /// One number, or a flat list.
    Flat(PerJoint),
}

impl Theta0 {
    fn table<const N: usize, const M: usize>(&self, path: &str) -> Result<[[f64; M]; N]> {
        let rows = self.rows(N, M, path)?;
        Ok(std::array::from_fn(|j| std::array::from_fn(|k| rows[j][k])))
    }

    /// θ(0) as `n` rows of `m` terms (`path` names the field in errors).
    pub fn rows(&self, n: usize, m: usize, path: &str) -> Result<Vec<Vec<f64>>> {
        let flat: Vec<f64> = match self {
            Theta0::Rows(r) => {
                if r.len() != n {
                    return Err(SimError::SizeMismatch {
                        what: format!("{path} (rows, one per joint)"),
                        expected: n,
                        got: r.len(),
                    });
                }
                if let Some((j, row)) = r.iter().enumerate().find(|(_, row)| row.len() != m) {
                    return Err(SimError::SizeMismatch {
                        what: format!("{path}[{j}] (one value per term)"),
                        expected: m,
                        got: row.len(),
                    });
                }
                r.iter().flatten().copied().collect()
            }
            Theta0::Flat(p) => p.values().to_vec(),
        };
        Rule::Finite.check(path, &flat)?;
        match flat.len() {
            1 => Ok(vec![vec![flat[0]; m]; n]),
            l if l == m => Ok(vec![flat.clone(); n]),
            l if l == n * m => Ok(flat.chunks(m).map(<[f64]>::to_vec).collect()),
            l => Err(SimError::SizeMismatch {
                what: format!("{path} (1, n_terms = {m} or dof × n_terms = {})", n * m),
                expected: n * m,
                got: l,
            }),
        }
    }
}

/// A control law as a specification: `law` names it, the other fields are its parameters
/// (see the module's table). Fields a law does not take are an error; the ones it takes but
/// are not given get their defaults in [`LawSpec::normalised`].
///
/// It deserialises from a map (a TOML table, a dict): a key that is no parameter of any law is
/// an error at that key, listing the parameters of the law named so far (`law` first gives the
/// shortest list), or every law's parameters if `law` is not yet known.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[allow(missing_docs)]
pub struct LawSpec {
    /// Which law.
    pub law: LawKind,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kp: Option<PerJoint>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kv: Option<PerJoint>,
    /// Surface slope λ.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lambda: Option<PerJoint>,
    /// Switching gain.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k: Option<PerJoint>,
    /// Boundary layer.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phi: Option<PerJoint>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub switching: Option<Switching>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub surface: Option<Surface>,
    /// Whether to add the model-based equivalent control.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub equivalent: Option<bool>,
    /// Input scale of `S` (fuzzy sliding mode).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phi_s: Option<PerJoint>,
    /// Input scale of `Ṡ` (fuzzy sliding mode).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phi_ds: Option<PerJoint>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub operators: Option<OperatorSet>,
    /// Adaptation rate γ.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gamma: Option<PerJoint>,
    /// Input scale of the estimator (`S/φ` onto its partition of [−1, 1]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub estimator_phi: Option<PerJoint>,
    /// Fuzzy terms per joint: 3, 5, 7, 9 or 11.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub n_terms: Option<u32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta0: Option<Theta0>,
    /// Projection of θ onto `±theta_bound` (absent or infinite: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub theta_bound: Option<f64>,
    /// σ-modification.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma: Option<f64>,
    /// Dead zone on |S| below which θ is frozen.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dead_zone: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub structure: Option<Structure>,
    /// Input scales of `fuzzy_decomposed`: `[q, qd, qdd_r, qdd]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub input_scale: Option<PerJoint>,
    /// The adaptive sliding law's model part: `nominal` or `eq60`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub form: Option<EquivalentForm>,
    /// Per-joint torque limits (absent or infinite: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_limit: Option<PerJoint>,
}

/// The fields each law takes: `(name, required)`.
pub(crate) fn fields(kind: LawKind) -> &'static [(&'static str, bool)] {
    const PD: &[(&str, bool)] = &[("kp", true), ("kv", true), ("torque_limit", false)];
    match kind {
        LawKind::Pd | LawKind::PdGravity | LawKind::ComputedTorque => PD,
        LawKind::SlidingMode => &[
            ("lambda", true),
            ("k", true),
            ("phi", false),
            ("switching", false),
            ("surface", false),
            ("equivalent", false),
            ("torque_limit", false),
        ],
        LawKind::FuzzySlidingMode => &[
            ("lambda", true),
            ("k", true),
            ("phi_s", false),
            ("phi_ds", false),
            ("operators", false),
            ("equivalent", false),
            ("torque_limit", false),
        ],
        LawKind::AdaptiveFuzzySlidingMode => &[
            ("lambda", true),
            ("gamma", true),
            ("estimator_phi", false),
            ("n_terms", false),
            ("theta0", false),
            ("theta_bound", false),
            ("sigma", false),
            ("dead_zone", false),
            ("equivalent", false),
            ("form", false),
            ("torque_limit", false),
        ],
        LawKind::FuzzyDecomposed => &[
            ("kp", true),
            ("kv", true),
            ("lambda", true),
            ("gamma", true),
            ("input_scale", false),
            ("theta_bound", false),
            ("sigma", false),
            ("equivalent", false),
            ("torque_limit", false),
        ],
        LawKind::PdFvsc => &[
            ("kp", true),
            ("kv", true),
            ("lambda", true),
            ("gamma", true),
            ("structure", false),
            ("k", false),
            ("phi", false),
            ("switching", false),
            ("equivalent", false),
            ("estimator_phi", false),
            ("n_terms", false),
            ("theta0", false),
            ("theta_bound", false),
            ("sigma", false),
            ("dead_zone", false),
            ("torque_limit", false),
        ],
    }
}

pub(crate) fn name_of(kind: LawKind) -> &'static str {
    LAW_NAMES[kind as usize]
}

impl LawSpec {
    /// A spec of `law` with no parameters set (fill them in, then [`normalised`](Self::normalised)).
    pub fn new(law: LawKind) -> Self {
        Self {
            law,
            kp: None,
            kv: None,
            lambda: None,
            k: None,
            phi: None,
            switching: None,
            surface: None,
            equivalent: None,
            phi_s: None,
            phi_ds: None,
            operators: None,
            gamma: None,
            estimator_phi: None,
            n_terms: None,
            theta0: None,
            theta_bound: None,
            sigma: None,
            dead_zone: None,
            structure: None,
            input_scale: None,
            form: None,
            torque_limit: None,
        }
    }

    /// The fields that are set (those it serialises: unset ones are skipped), `law` aside.
    fn given(&self) -> Vec<String> {
        match serde_json::to_value(self) {
            Ok(serde_json::Value::Object(m)) => m
                .into_iter()
                .map(|(k, _)| k)
                .filter(|k| k != "law")
                .collect(),
            _ => Vec::new(),
        }
    }

    /// The spec with every default filled in, after checking that each field belongs to the
    /// law, the required ones are there, and every value is in its domain. `path` prefixes
    /// field names in errors (`controllers.pd_fvsc.`).
    pub fn normalised(&self, path: &str) -> Result<LawSpec> {
        let allowed = fields(self.law);
        let given = self.given();
        for name in &given {
            if !allowed.iter().any(|(a, _)| a == name) {
                return Err(SimError::spec(
                    format!("{path}{name}"),
                    format!("not a parameter of law {}", name_of(self.law)),
                ));
            }
        }
        for (name, required) in allowed {
            if *required && !given.iter().any(|g| g == name) {
                return Err(SimError::spec(
                    format!("{path}{name}"),
                    format!("law {} needs this parameter", name_of(self.law)),
                ));
            }
        }
        let mut s = self.clone();
        let one = |x: f64| Some(PerJoint::One(x));
        match s.law {
            LawKind::Pd | LawKind::PdGravity | LawKind::ComputedTorque => {}
            LawKind::FuzzyDecomposed => {
                s.input_scale = s
                    .input_scale
                    .or(Some(PerJoint::Each(vec![1.0, 1.0, 10.0, 10.0])));
                s.sigma = s.sigma.or(Some(0.0));
                s.equivalent = s.equivalent.or(Some(true));
            }
            LawKind::SlidingMode => {
                s.phi = s.phi.or(one(0.1));
                s.switching = s.switching.or(Some(Switching::Saturation));
                s.surface = s.surface.or(Some(Surface::Pd));
                s.equivalent = s.equivalent.or(Some(true));
            }
            LawKind::FuzzySlidingMode => {
                s.phi_s = s.phi_s.or(one(1.0));
                s.phi_ds = s.phi_ds.or(one(1.0));
                s.operators = s.operators.or(Some(OperatorSet::MaxMin));
                s.equivalent = s.equivalent.or(Some(true));
            }
            LawKind::AdaptiveFuzzySlidingMode | LawKind::PdFvsc => {
                if s.law == LawKind::PdFvsc {
                    s.structure = s.structure.or(Some(Structure::Additive));
                    s.k = s.k.or(one(0.0));
                    s.phi = s.phi.or(one(1.0));
                    s.switching = s.switching.or(Some(Switching::Saturation));
                    s.equivalent = s
                        .equivalent
                        .or(Some(s.structure == Some(Structure::Serial)));
                } else {
                    s.equivalent = s.equivalent.or(Some(true));
                    s.form = s.form.or(Some(EquivalentForm::Nominal));
                }
                s.estimator_phi = s.estimator_phi.or(one(1.0));
                s.n_terms = s.n_terms.or(Some(7));
                let theta0 = if s.structure == Some(Structure::Serial) {
                    1.0
                } else {
                    0.0
                };
                s.theta0 = s.theta0.or(Some(Theta0::Flat(PerJoint::One(theta0))));
                s.sigma = s.sigma.or(Some(0.0));
                s.dead_zone = s.dead_zone.or(Some(0.0));
            }
        }
        if s.theta_bound.is_some_and(|b| b == f64::INFINITY) {
            s.theta_bound = None;
        }
        if let Some(l) = &s.torque_limit {
            if l.values().iter().all(|x| *x == f64::INFINITY) {
                s.torque_limit = None;
            }
        }
        s.check(path)?;
        Ok(s)
    }

    /// The per-joint fields that are set, with their names.
    fn per_joint(&self) -> Vec<(&'static str, &PerJoint)> {
        [
            ("kp", &self.kp),
            ("kv", &self.kv),
            ("lambda", &self.lambda),
            ("k", &self.k),
            ("phi", &self.phi),
            ("phi_s", &self.phi_s),
            ("phi_ds", &self.phi_ds),
            ("gamma", &self.gamma),
            ("estimator_phi", &self.estimator_phi),
            ("torque_limit", &self.torque_limit),
        ]
        .into_iter()
        .filter_map(|(n, v)| v.as_ref().map(|v| (n, v)))
        .collect()
    }

    fn check(&self, path: &str) -> Result<()> {
        for (name, v) in self.per_joint() {
            let rule = match name {
                "phi" | "phi_s" | "phi_ds" | "estimator_phi" => Rule::Positive,
                "torque_limit" => Rule::PositiveOrInf,
                _ => Rule::NonNegative,
            };
            if v.values().is_empty() {
                return Err(SimError::spec(format!("{path}{name}"), "is empty"));
            }
            rule.check(&format!("{path}{name}"), v.values())?;
        }
        if let Some(m) = self.n_terms {
            if ![3, 5, 7, 9, 11].contains(&m) {
                return Err(SimError::BadChoice {
                    path: format!("{path}n_terms"),
                    allowed: "3, 5, 7, 9, 11",
                    got: m.to_string(),
                });
            }
        }
        if let Some(b) = self.theta_bound {
            Rule::Positive.check(&format!("{path}theta_bound"), &[b])?;
        }
        if let Some(v) = &self.input_scale {
            let p = format!("{path}input_scale");
            if v.values().len() != 4 {
                return Err(SimError::SizeMismatch {
                    what: format!("{p} ([q, qd, qdd_r, qdd])"),
                    expected: 4,
                    got: v.values().len(),
                });
            }
            Rule::Positive.check(&p, v.values())?;
        }
        for (name, v) in [("sigma", self.sigma), ("dead_zone", self.dead_zone)] {
            if let Some(v) = v {
                Rule::NonNegative.check(&format!("{path}{name}"), &[v])?;
            }
        }
        self.dof(path)?;
        Ok(())
    }

    /// Checks that every per-joint list has `dof` values (or one); the error names the first
    /// list that does not, with `path` before it.
    pub fn check_joints(&self, dof: usize, path: &str) -> Result<()> {
        for (name, v) in self.per_joint() {
            if let Some(d) = v.dof() {
                if d != dof {
                    return Err(SimError::SizeMismatch {
                        what: format!("{path}{name}"),
                        expected: dof,
                        got: d,
                    });
                }
            }
        }
        Ok(())
    }

    /// The joint count the per-joint values imply (`None` when each is a single number);
    /// an error naming both lists when two of them disagree.
    pub fn dof(&self, path: &str) -> Result<Option<usize>> {
        PerJoint::implied(&self.per_joint()).map_err(|e| e.within(path.trim_end_matches('.')))
    }

    /// Whether the law cannot step without a nominal model.
    pub fn needs_model(&self) -> bool {
        match self.law {
            LawKind::PdGravity | LawKind::ComputedTorque => true,
            LawKind::SlidingMode
            | LawKind::FuzzySlidingMode
            | LawKind::AdaptiveFuzzySlidingMode
            | LawKind::FuzzyDecomposed => self.equivalent.unwrap_or(true),
            LawKind::PdFvsc => self
                .equivalent
                .unwrap_or(self.structure == Some(Structure::Serial)),
            LawKind::Pd => false,
        }
    }

    /// Whether the law uses a nominal model (the same as [`Self::needs_model`]: every law that
    /// can use one must be given one).
    pub fn uses_model(&self) -> bool {
        self.needs_model()
    }

    /// The law for `N` joints: normalises, checks and builds (`path` prefixes errors).
    pub fn build<const N: usize>(&self, path: &str) -> Result<AnyLaw<N>> {
        let s = self.normalised(path)?;
        let arr = |v: &Option<PerJoint>, name: &str| joints::<N>(v, path, name);
        let limit = match &s.torque_limit {
            Some(l) => l.array::<N>(&format!("{path}torque_limit"))?,
            None => [f64::INFINITY; N],
        };
        let core = core_error(path);
        Ok(match s.law {
            LawKind::Pd => {
                AnyLaw::Pd(Pd::new(arr(&s.kp, "kp")?, arr(&s.kv, "kv")?, limit).map_err(core)?)
            }
            LawKind::PdGravity => AnyLaw::Pd(
                Pd::new(arr(&s.kp, "kp")?, arr(&s.kv, "kv")?, limit)
                    .map_err(core)?
                    .with_gravity_compensation(),
            ),
            LawKind::ComputedTorque => AnyLaw::ComputedTorque(
                ComputedTorque::new(arr(&s.kp, "kp")?, arr(&s.kv, "kv")?, limit).map_err(core)?,
            ),
            LawKind::SlidingMode => AnyLaw::SlidingMode(
                SlidingMode::new(
                    arr(&s.lambda, "lambda")?,
                    arr(&s.k, "k")?,
                    arr(&s.phi, "phi")?,
                    limit,
                    s.surface.unwrap_or(Surface::Pd),
                    s.switching.unwrap_or(Switching::Saturation),
                    s.equivalent.unwrap_or(true),
                )
                .map_err(core)?,
            ),
            LawKind::FuzzySlidingMode => AnyLaw::FuzzySlidingMode(Box::new(
                FuzzySlidingMode::new(
                    arr(&s.lambda, "lambda")?,
                    arr(&s.k, "k")?,
                    arr(&s.phi_s, "phi_s")?,
                    arr(&s.phi_ds, "phi_ds")?,
                    limit,
                    s.operators.unwrap_or(OperatorSet::MaxMin),
                    s.equivalent.unwrap_or(true),
                )
                .map_err(core)?,
            )),
            LawKind::FuzzyDecomposed => {
                // `check` has made it 4 positive values.
                let scale = joints::<4>(&s.input_scale, path, "input_scale")?;
                AnyLaw::FuzzyDecomposed(Box::new(
                    FuzzyDecomposed::new(
                        arr(&s.kp, "kp")?,
                        arr(&s.kv, "kv")?,
                        arr(&s.lambda, "lambda")?,
                        arr(&s.gamma, "gamma")?,
                        scale,
                        s.theta_bound.unwrap_or(f64::INFINITY),
                        s.sigma.unwrap_or(0.0),
                        limit,
                        s.equivalent.unwrap_or(true),
                    )
                    .map_err(core)?,
                ))
            }
            LawKind::AdaptiveFuzzySlidingMode | LawKind::PdFvsc => {
                crate::with_const!(s.n_terms.unwrap_or(7), M, [3 5 7 9] => adaptive::<N, M>(&s, path, limit)?,
                    adaptive::<N, 11>(&s, path, limit)?)
            }
        })
    }
}

/// Parameter `name` (under `path`) for `N` joints; a normalised spec always has it.
fn joints<const N: usize>(v: &Option<PerJoint>, path: &str, name: &str) -> Result<[f64; N]> {
    v.as_ref()
        .ok_or_else(|| SimError::spec(format!("{path}{name}"), "missing"))?
        .array::<N>(&format!("{path}{name}"))
}

/// An fvsc-core constructor's error as the error of the law at `path`.
fn core_error(path: &str) -> impl Fn(fvsc_core::Error) -> SimError + Copy + '_ {
    move |source| SimError::Core {
        path: path.trim_end_matches('.').to_string(),
        source,
    }
}

/// The adaptive laws with `M` terms per joint (`s` normalised).
fn adaptive<const N: usize, const M: usize>(
    s: &LawSpec,
    path: &str,
    limit: [f64; N],
) -> Result<AnyLaw<N>>
where
    AnyLaw<N>: From<AdaptiveFuzzySlidingMode<f64, N, M>> + From<PdFvsc<f64, N, M>>,
{
    let arr = |v: &Option<PerJoint>, name: &str| joints::<N>(v, path, name);
    let core = core_error(path);
    let law = AdaptationLaw {
        projection: s.theta_bound.map(|b| (-b, b)),
        sigma: s.sigma.unwrap_or(0.0),
        dead_zone: s.dead_zone.unwrap_or(0.0),
    };
    let theta0 = s
        .theta0
        .as_ref()
        .unwrap_or(&Theta0::Flat(PerJoint::One(0.0)))
        .table::<N, M>(&format!("{path}theta0"))?;
    if let Some(b) = s.theta_bound {
        if let Some(x) = theta0.iter().flatten().find(|x| x.abs() > b) {
            return Err(SimError::bad(
                format!("{path}theta0"),
                "must lie inside ±theta_bound",
                *x,
            ));
        }
    }
    let est = AdaptiveFuzzy::<f64, N, M>::new(
        arr(&s.estimator_phi, "estimator_phi")?,
        arr(&s.gamma, "gamma")?,
        theta0,
        law,
    )
    .map_err(core)?;
    Ok(match s.law {
        LawKind::AdaptiveFuzzySlidingMode => AdaptiveFuzzySlidingMode::new(
            arr(&s.lambda, "lambda")?,
            limit,
            est,
            s.equivalent.unwrap_or(true),
        )
        .map_err(core)?
        .with_form(s.form.unwrap_or_default())
        .into(),
        _ => PdFvsc::new(
            arr(&s.kp, "kp")?,
            arr(&s.kv, "kv")?,
            arr(&s.lambda, "lambda")?,
            arr(&s.k, "k")?,
            arr(&s.phi, "phi")?,
            limit,
            s.structure.unwrap_or(Structure::Additive),
            est,
        )
        .map_err(core)?
        .with_switching(s.switching.unwrap_or(Switching::Saturation))
        .with_equivalent(s.needs_model())
        .into(),
    })
}
