//! Specifications: the serde form of everything a run is built from, with its defaults and its
//! checks in one place. TOML files, the CLI and Python (a dict) all go through these types;
//! errors name the field path (`controllers.pd_fvsc.gamma[2]: must be >= 0, got -1`).

use std::fmt;

use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::{Deserialize, Serialize, Serializer};

use crate::error::{Result, SimError};

/// A per-joint value: one number for every joint, or one per joint.
#[derive(Clone, Debug, PartialEq)]
pub enum PerJoint {
    /// The same value on every joint.
    One(f64),
    /// One value per joint.
    Each(Vec<f64>),
}

impl Default for PerJoint {
    fn default() -> Self {
        PerJoint::One(0.0)
    }
}

impl From<f64> for PerJoint {
    fn from(x: f64) -> Self {
        PerJoint::One(x)
    }
}

impl From<Vec<f64>> for PerJoint {
    fn from(v: Vec<f64>) -> Self {
        PerJoint::Each(v)
    }
}

impl Serialize for PerJoint {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        match self {
            PerJoint::One(x) => s.serialize_f64(*x),
            PerJoint::Each(v) => v.serialize(s),
        }
    }
}

struct PerJointVisitor;

impl<'de> Visitor<'de> for PerJointVisitor {
    type Value = PerJoint;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a number or a list of numbers (one per joint)")
    }
    fn visit_f64<E: de::Error>(self, v: f64) -> std::result::Result<PerJoint, E> {
        Ok(PerJoint::One(v))
    }
    fn visit_i64<E: de::Error>(self, v: i64) -> std::result::Result<PerJoint, E> {
        Ok(PerJoint::One(v as f64))
    }
    fn visit_u64<E: de::Error>(self, v: u64) -> std::result::Result<PerJoint, E> {
        Ok(PerJoint::One(v as f64))
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<PerJoint, A::Error> {
        let mut v = Vec::with_capacity(seq.size_hint().unwrap_or(0).min(4096));
        while let Some(x) = seq.next_element::<f64>()? {
            v.push(x);
        }
        Ok(PerJoint::Each(v))
    }
}

impl<'de> Deserialize<'de> for PerJoint {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        d.deserialize_any(PerJointVisitor)
    }
}

impl PerJoint {
    /// The values as given.
    pub fn values(&self) -> &[f64] {
        match self {
            PerJoint::One(x) => std::slice::from_ref(x),
            PerJoint::Each(v) => v,
        }
    }
    /// The joint count this value implies (`None` for a single number).
    pub fn dof(&self) -> Option<usize> {
        match self {
            PerJoint::One(_) => None,
            PerJoint::Each(v) if v.len() == 1 => None,
            PerJoint::Each(v) => Some(v.len()),
        }
    }
    /// `n` values: the one number repeated, or the list if it has `n` (or one) values.
    pub fn resolve(&self, n: usize, path: &str) -> Result<Vec<f64>> {
        match self.values() {
            [x] => Ok(vec![*x; n]),
            v if v.len() == n => Ok(v.to_vec()),
            v => Err(SimError::SizeMismatch {
                what: path.to_string(),
                expected: n,
                got: v.len(),
            }),
        }
    }
    /// [`PerJoint::resolve`] into an array.
    pub fn array<const N: usize>(&self, path: &str) -> Result<[f64; N]> {
        let v = self.resolve(N, path)?;
        Ok(std::array::from_fn(|i| v[i]))
    }
    /// The joint count that `fields` imply together, or an error naming the first that
    /// disagrees.
    pub fn implied(fields: &[(&str, &PerJoint)]) -> Result<Option<usize>> {
        let mut dof: Option<(usize, &str)> = None;
        for (name, v) in fields {
            if let Some(d) = v.dof() {
                match dof {
                    Some((e, first)) if e != d => {
                        return Err(SimError::LengthsDisagree {
                            first: first.to_string(),
                            first_len: e,
                            second: name.to_string(),
                            second_len: d,
                        })
                    }
                    _ => dof = Some((d, name)),
                }
            }
        }
        Ok(dof.map(|(d, _)| d))
    }
}

/// The domain a number must lie in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rule {
    /// Finite.
    Finite,
    /// Finite and ≥ 0.
    NonNegative,
    /// Finite and > 0.
    Positive,
    /// > 0, infinity allowed (a limit that may be absent).
    PositiveOrInf,
}

impl Rule {
    /// Whether `x` obeys the rule.
    pub fn holds(self, x: f64) -> bool {
        match self {
            Rule::Finite => x.is_finite(),
            Rule::NonNegative => x.is_finite() && x >= 0.0,
            Rule::Positive => x.is_finite() && x > 0.0,
            Rule::PositiveOrInf => x > 0.0,
        }
    }
    /// The rule as an error message says it.
    pub fn says(self) -> &'static str {
        match self {
            Rule::Finite => "must be finite",
            Rule::NonNegative => "must be finite and >= 0",
            Rule::Positive => "must be finite and > 0",
            Rule::PositiveOrInf => "must be > 0",
        }
    }
    /// Checks that `values` has `n` entries, then every value.
    pub fn check_len(self, path: &str, values: &[f64], n: usize) -> Result<()> {
        if values.len() != n {
            return Err(SimError::SizeMismatch {
                what: path.to_string(),
                expected: n,
                got: values.len(),
            });
        }
        self.check(path, values)
    }

    /// Checks every value; errors name `path[i]` (or `path` for one value).
    pub fn check(self, path: &str, values: &[f64]) -> Result<()> {
        for (i, x) in values.iter().enumerate() {
            if !self.holds(*x) {
                let at = if values.len() == 1 {
                    path.to_string()
                } else {
                    format!("{path}[{i}]")
                };
                return Err(SimError::bad(at, self.says(), *x));
            }
        }
        Ok(())
    }
}

/// The message of a name that is not there, listing those that are:
/// `no controller named "x" (the scenario has "pd", "pd_fvsc")`.
pub fn not_found<'a>(what: &str, name: &str, have: impl IntoIterator<Item = &'a str>) -> String {
    let have: Vec<String> = have.into_iter().map(|s| format!("{s:?}")).collect();
    if have.is_empty() {
        format!("no {what} named {name:?} (the scenario has none)")
    } else {
        format!(
            "no {what} named {name:?} (the scenario has {})",
            have.join(", ")
        )
    }
}

/// The 1-based line and column (in characters) of byte `offset` of `text`.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[start..].chars().count() + 1)
}

/// Parses `T` from TOML text; errors name the field path and, as [`SimError::At`], the line
/// and column of the offending key or value (the toml parser's span).
pub fn from_toml<T: serde::de::DeserializeOwned>(text: &str) -> Result<T> {
    let de = toml::Deserializer::new(text);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        // The parser's message may span lines ("invalid table header\nexpected `.`, `]`").
        let message: Vec<&str> = inner.message().lines().map(str::trim).collect();
        let err = SimError::spec(path, message.join("; "));
        match inner.span() {
            Some(span) => {
                let (line, column) = line_column(text, span.start);
                SimError::At {
                    file: None,
                    line,
                    column,
                    source: Box::new(err),
                }
            }
            None => err,
        }
    })
}

/// Reads `path` and parses it with `parse` (text, the file's folder); errors name the file
/// (and keep the line and column [`from_toml`] found).
pub fn load_file<T>(
    path: &std::path::Path,
    parse: impl FnOnce(&str, Option<&std::path::Path>) -> Result<T>,
) -> Result<T> {
    let text = std::fs::read_to_string(path).map_err(|source| SimError::Io {
        path: path.display().to_string(),
        source,
    })?;
    parse(&text, path.parent()).map_err(|e| e.in_file(path))
}

/// Parses `T` from any serde deserializer (a Python dict through pythonize, JSON, ...);
/// errors name the field path.
pub fn from_deserializer<'de, T: Deserialize<'de>, D: Deserializer<'de>>(d: D) -> Result<T>
where
    D::Error: fmt::Display,
{
    serde_path_to_error::deserialize(d).map_err(|e| {
        let path = e.path().to_string();
        SimError::spec(path, e.into_inner())
    })
}

/// Parses `T` from JSON text; errors name the field path.
pub fn from_json<T: serde::de::DeserializeOwned>(text: &str) -> Result<T> {
    let mut de = serde_json::Deserializer::from_str(text);
    from_deserializer(&mut de)
}

impl PerJoint {
    /// Every value multiplied by `f`.
    pub fn scaled(&self, f: f64) -> PerJoint {
        match self {
            PerJoint::One(x) => PerJoint::One(x * f),
            PerJoint::Each(v) => PerJoint::Each(v.iter().map(|x| x * f).collect()),
        }
    }
}
