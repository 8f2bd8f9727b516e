//! Internally tagged JSON objects (`{"type": "sphere", ...}`) with error paths that reach inside.
//!
//! serde's derived internally tagged enums buffer the object and lose the path of an error inside
//! it (`objects[2]` instead of `objects[2].radius`). Here the object is read as a JSON value, the
//! tag is dispatched by hand, and the variant is deserialized with `serde_path_to_error`; the
//! inner path travels up inside the error message behind a marker and is joined to the outer path
//! by [`join_marked`].

use serde::de::DeserializeOwned;
use serde_json::Value;

/// Separates an inner JSON path from its message inside a serde error string.
const MARK: char = '\u{1f}';

/// `msg` tagged with the JSON path (relative to the current value) where it happened.
pub(crate) fn marked(path: &str, msg: &str) -> String {
    let (inner_path, inner_msg) = split_marked(msg);
    let full = join_paths(path, &inner_path);
    format!("{MARK}{full}{MARK}{inner_msg}")
}

/// Split a possibly marked message into (relative path, message).
pub(crate) fn split_marked(msg: &str) -> (String, String) {
    if let Some(rest) = msg.strip_prefix(MARK)
        && let Some((path, m)) = rest.split_once(MARK)
    {
        return (path.to_owned(), m.to_owned());
    }
    (String::new(), msg.to_owned())
}

/// Join an outer and an inner path: `a` + `b` → `a.b`, `a` + `[0].b` → `a[0].b`.
pub(crate) fn join_paths(outer: &str, inner: &str) -> String {
    let outer = if outer == "." { "" } else { outer };
    let inner = if inner == "." { "" } else { inner };
    match (outer.is_empty(), inner.is_empty()) {
        (true, _) => inner.to_owned(),
        (_, true) => outer.to_owned(),
        _ if inner.starts_with('[') => format!("{outer}{inner}"),
        _ => format!("{outer}.{inner}"),
    }
}

/// Full path and message of a top-level `serde_path_to_error` error.
pub(crate) fn flatten_error<E: std::fmt::Display>(
    err: serde_path_to_error::Error<E>,
) -> (String, String) {
    let outer = err.path().to_string();
    let (inner_path, msg) = split_marked(&err.into_inner().to_string());
    let mut path = join_paths(&outer, &inner_path);
    // serde reports a missing field at its parent; point at the field itself.
    if inner_path.is_empty()
        && let Some(rest) = msg.strip_prefix("missing field `")
        && let Some((field, _)) = rest.split_once('`')
    {
        path = join_paths(&path, field);
    }
    (path, msg)
}

/// Read `value` as an object and remove its string tag field `tag`.
pub(crate) fn take_tag<E: serde::de::Error>(
    mut value: Value,
    tag: &'static str,
) -> Result<(String, Value), E> {
    let Some(obj) = value.as_object_mut() else {
        return Err(E::custom(format!(
            "invalid type: {}, expected an object with a \"{tag}\" field",
            kind(&value)
        )));
    };
    match obj.remove(tag) {
        None => Err(E::custom(marked(tag, &format!("missing field `{tag}`")))),
        Some(Value::String(s)) => Ok((s, value)),
        Some(other) => Err(E::custom(marked(
            tag,
            &format!("invalid type: {}, expected a string", kind(&other)),
        ))),
    }
}

/// Deserialize a variant body, keeping the inner path in the error message.
pub(crate) fn variant<T: DeserializeOwned, E: serde::de::Error>(value: Value) -> Result<T, E> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let (path, msg) = flatten_error(e);
        E::custom(marked(&path, &msg))
    })
}

/// The error for an unknown tag value.
pub(crate) fn unknown_tag<E: serde::de::Error>(
    tag: &'static str,
    got: &str,
    expected: &[&str],
) -> E {
    E::custom(marked(
        tag,
        &format!(
            "unknown {tag} \"{got}\", expected one of: {}",
            expected.join(", ")
        ),
    ))
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "boolean",
        Value::Number(_) => "number",
        Value::String(_) => "string",
        Value::Array(_) => "array",
        Value::Object(_) => "object",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_join_with_dots_and_brackets() {
        assert_eq!(join_paths("objects[2]", "radius"), "objects[2].radius");
        assert_eq!(join_paths("sdf", "[0].radius"), "sdf[0].radius");
        assert_eq!(join_paths(".", "radius"), "radius");
        assert_eq!(join_paths("a", ""), "a");
        let m = marked("children[0]", &marked("radius", "bad"));
        assert_eq!(
            split_marked(&m),
            ("children[0].radius".to_owned(), "bad".to_owned())
        );
    }
}
