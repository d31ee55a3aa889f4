//! `LawSpec`'s deserialiser: a map whose unknown key is an error at that key, listing the
//! parameters of the law named so far (see [`LawSpec`]).

use serde::Deserialize;

use crate::law::{fields, name_of, LawKind, LawSpec};

/// Every parameter of some law, for the error of a key that is none.
macro_rules! law_spec_fields {
    ($($field:ident),* $(,)?) => {
        /// Every parameter name, in the struct's order (`law` aside).
        const ALL_FIELDS: &[&str] = &[$(stringify!($field)),*];

        impl<'de> Deserialize<'de> for LawSpec {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
                struct Fields;
                impl<'de> serde::de::Visitor<'de> for Fields {
                    type Value = LawSpec;
                    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                        f.write_str("a law: a table with `law` and its parameters")
                    }
                    fn visit_map<A: serde::de::MapAccess<'de>>(
                        self,
                        mut map: A,
                    ) -> std::result::Result<LawSpec, A::Error> {
                        let mut s = LawSpec::new(LawKind::Pd);
                        let mut law: Option<LawKind> = None;
                        let mut seen: Vec<String> = Vec::new();
                        while let Some(key) = map.next_key_seed(Key(law))? {
                            if seen.contains(&key) {
                                return Err(serde::de::Error::custom(format!(
                                    "duplicate field `{key}`"
                                )));
                            }
                            match key.as_str() {
                                "law" => law = Some(map.next_value()?),
                                $(stringify!($field) => s.$field = Some(map.next_value()?),)*
                                _ => {} // Key lets only the names above through
                            }
                            seen.push(key);
                        }
                        s.law = law.ok_or_else(|| serde::de::Error::missing_field("law"))?;
                        Ok(s)
                    }
                }
                d.deserialize_map(Fields)
            }
        }
    };
}

law_spec_fields!(
    kp,
    kv,
    lambda,
    k,
    phi,
    switching,
    surface,
    equivalent,
    phi_s,
    phi_ds,
    operators,
    gamma,
    estimator_phi,
    n_terms,
    theta0,
    theta_bound,
    sigma,
    dead_zone,
    structure,
    input_scale,
    form,
    torque_limit,
);

/// A law spec's key: `law` or a parameter of some law, else an error at the key itself that
/// lists the parameters of the law named so far.
struct Key(Option<LawKind>);

impl<'de> serde::de::DeserializeSeed<'de> for Key {
    type Value = String;
    fn deserialize<D: serde::Deserializer<'de>>(
        self,
        d: D,
    ) -> std::result::Result<String, D::Error> {
        let key = String::deserialize(d)?;
        if key == "law" || ALL_FIELDS.contains(&key.as_str()) {
            Ok(key)
        } else {
            Err(serde::de::Error::custom(unknown_field(&key, self.0)))
        }
    }
}

/// The message of key `name` that is no law's parameter: the parameters of `law` when it is
/// known, else every parameter of every law.
fn unknown_field(name: &str, law: Option<LawKind>) -> String {
    let quote = |v: &mut dyn Iterator<Item = &str>| {
        v.map(|f| format!("`{f}`")).collect::<Vec<_>>().join(", ")
    };
    match law {
        Some(kind) => format!(
            "unknown field `{name}`: law {} takes {}",
            name_of(kind),
            quote(&mut fields(kind).iter().map(|(f, _)| *f))
        ),
        None => format!(
            "unknown field `{name}`: not a parameter of any law (they are {}; name `law` first \
             to list only its own)",
            quote(&mut ALL_FIELDS.iter().copied())
        ),
    }
}
