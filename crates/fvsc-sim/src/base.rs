//! Spec files that name their scenario (studies, comparisons): the `scenario` field read as a
//! table, `"paper"` or a scenario file's path (alias `base`), relative to the spec file.

use serde::Deserialize;

use crate::error::Result;
use crate::scenario::ScenarioSpec;

std::thread_local! {
    /// The folder a spec file's `base` path is relative to, while [`with_base_toml`] reads it.
    static BASE_DIR: std::cell::RefCell<Option<std::path::PathBuf>> =
        const { std::cell::RefCell::new(None) };
}

/// `deserialize_with` of the `scenario` field of a spec file that names its scenario (studies,
/// comparisons; the field's alias is `base`): a scenario table, `"paper"` (the built-in
/// scenario) or a scenario file's path (relative to the spec file's folder when read by
/// [`with_base_toml`], else to the working directory). Typed all the way, so field paths,
/// NaN and infinities survive from every format (no detour through a JSON value).
pub(crate) fn scenario_or_base<'de, D: serde::Deserializer<'de>>(
    d: D,
) -> std::result::Result<ScenarioSpec, D::Error> {
    struct Source;
    impl<'de> serde::de::Visitor<'de> for Source {
        type Value = ScenarioSpec;
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            f.write_str("a [scenario] table, or base = \"paper\" or a scenario file's path")
        }
        fn visit_str<E: serde::de::Error>(
            self,
            name: &str,
        ) -> std::result::Result<ScenarioSpec, E> {
            if name == "paper" {
                return Ok(ScenarioSpec::paper());
            }
            let path = BASE_DIR.with(|d| {
                d.borrow()
                    .as_ref()
                    .map_or_else(|| name.into(), |dir| dir.join(name))
            });
            ScenarioSpec::load(&path).map_err(E::custom)
        }
        fn visit_map<A: serde::de::MapAccess<'de>>(
            self,
            map: A,
        ) -> std::result::Result<ScenarioSpec, A::Error> {
            ScenarioSpec::deserialize(serde::de::value::MapAccessDeserializer::new(map))
        }
    }
    d.deserialize_any(Source)
}

/// `T` (a spec whose `scenario` field reads through [`scenario_or_base`]) from a spec file's
/// TOML text; `dir` resolves a `base` path.
pub(crate) fn with_base_toml<T: serde::de::DeserializeOwned>(
    text: &str,
    dir: Option<&std::path::Path>,
) -> Result<T> {
    struct Reset(Option<std::path::PathBuf>);
    impl Drop for Reset {
        fn drop(&mut self) {
            let old = self.0.take();
            BASE_DIR.with(|d| *d.borrow_mut() = old);
        }
    }
    let _reset = Reset(BASE_DIR.with(|d| d.replace(dir.map(std::path::Path::to_path_buf))));
    crate::spec::from_toml(text)
}
