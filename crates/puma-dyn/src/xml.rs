//! A non-recursive pass over URDF text before the XML parser sees it: it bounds the element
//! depth (the parser below urdf-rs recurses per level, and deep enough nesting overflows the
//! stack) and drops what the dynamics never reads — `<visual>`, `<collision>`, `<material>`,
//! `<gazebo>` and `<transmission>` subtrees — so that an oddity there (a texture without a
//! file name, a mesh that is missing) never refuses a robot.

use std::borrow::Cow;

use crate::error::{Error, Result};

/// Deepest element nesting accepted (real URDFs nest a handful of levels).
pub const MAX_DEPTH: usize = 256;

/// Elements (and everything inside them) that the dynamics does not read.
const DROPPED: [&str; 5] = ["visual", "collision", "material", "gazebo", "transmission"];

/// Where `pat` starts in `s` at or after `from`.
fn find(s: &str, from: usize, pat: &str) -> Option<usize> {
    s.get(from..)?.find(pat).map(|i| from + i)
}

/// The end (one past `>`) of the tag starting at `start`, skipping quoted attribute values.
fn tag_end(s: &str, start: usize) -> Option<usize> {
    let bytes = s.as_bytes();
    let mut quote: Option<u8> = None;
    let mut i = start + 1;
    while i < bytes.len() {
        let c = bytes[i];
        match quote {
            Some(q) if c == q => quote = None,
            Some(_) => {}
            None if c == b'"' || c == b'\'' => quote = Some(c),
            None if c == b'>' => return Some(i + 1),
            None => {}
        }
        i += 1;
    }
    None
}

/// The element name of the start or end tag at `start` (`<name` or `</name`).
fn tag_name(s: &str, start: usize) -> &str {
    let rest = &s[start + 1..];
    let rest = rest.strip_prefix('/').unwrap_or(rest);
    let end = rest
        .find(|c: char| c.is_whitespace() || c == '>' || c == '/')
        .unwrap_or(rest.len());
    &rest[..end]
}

/// `text` with the dropped subtrees removed, after checking the nesting depth. Text that is
/// not well-formed enough to scan is passed on unchanged for the parser to report.
pub fn prepare(text: &str) -> Result<Cow<'_, str>> {
    let mut cut: Vec<(usize, usize)> = Vec::new();
    let mut depth = 0usize;
    // (start of the dropped element, the depth outside it)
    let mut dropping: Option<(usize, usize)> = None;
    let mut i = 0;
    while let Some(lt) = find(text, i, "<") {
        let rest = &text[lt..];
        let next = if rest.starts_with("<!--") {
            find(text, lt + 4, "-->").map(|e| e + 3)
        } else if rest.starts_with("<![CDATA[") {
            find(text, lt + 9, "]]>").map(|e| e + 3)
        } else if rest.starts_with("<?") {
            find(text, lt + 2, "?>").map(|e| e + 2)
        } else if rest.starts_with("<!") {
            tag_end(text, lt)
        } else if rest.starts_with("</") {
            let end = tag_end(text, lt);
            depth = depth.saturating_sub(1);
            if let (Some(e), Some((s, d))) = (end, dropping) {
                if depth == d {
                    cut.push((s, e));
                    dropping = None;
                }
            }
            end
        } else {
            let end = tag_end(text, lt);
            if let Some(e) = end {
                let self_closing = text.as_bytes().get(e.wrapping_sub(2)) == Some(&b'/');
                let drop = dropping.is_none() && DROPPED.contains(&tag_name(text, lt));
                if self_closing {
                    if drop {
                        cut.push((lt, e));
                    }
                } else {
                    if drop {
                        dropping = Some((lt, depth));
                    }
                    depth += 1;
                    if depth > MAX_DEPTH {
                        return Err(Error::Parse {
                            reason: format!(
                                "elements are nested deeper than {MAX_DEPTH} levels (at byte {lt})"
                            ),
                        });
                    }
                }
            }
            end
        };
        match next {
            Some(n) => i = n,
            // Unterminated markup: the parser reports it.
            None => return Ok(Cow::Borrowed(text)),
        }
    }
    if cut.is_empty() {
        return Ok(Cow::Borrowed(text));
    }
    let mut out = String::with_capacity(text.len());
    let mut at = 0;
    for (s, e) in cut {
        out.push_str(&text[at..s]);
        at = e;
    }
    out.push_str(&text[at..]);
    Ok(Cow::Owned(out))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drops_what_the_dynamics_never_reads_and_bounds_the_depth() {
        let t = r#"<robot name="r"><material name="m"><texture/></material><link name="a"><visual><geometry><mesh filename="x>y"/></geometry><material name="m"/></visual><inertial/></link><!-- <visual> --><gazebo/></robot>"#;
        assert_eq!(
            prepare(t).unwrap(),
            r#"<robot name="r"><link name="a"><inertial/></link><!-- <visual> --></robot>"#
        );
        let deep = format!("<robot>{}{}</robot>", "<a>".repeat(300), "</a>".repeat(300));
        assert!(prepare(&deep)
            .unwrap_err()
            .to_string()
            .contains("deeper than 256"));
        let fine = format!("<robot>{}{}</robot>", "<a>".repeat(200), "</a>".repeat(200));
        assert!(prepare(&fine).is_ok());
        assert!(matches!(
            prepare("<robot><link"),
            Ok(Cow::Borrowed("<robot><link"))
        ));
    }
}
