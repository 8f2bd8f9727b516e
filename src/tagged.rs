//! Internally tagged JSON objects (`{"type": "sphere", "radius_m": 1}`) whose errors keep the JSON
//! path inside the object.
//!
//! serde's derived internally tagged enums buffer the object and lose the path of an error inside
//! it (`objects[2]` instead of `objects[2].radius_m`). Here a type derives serde's *externally*
//! tagged form as inherent functions (`#[serde(remote = "Self")]`), and [`internally_tagged!`]
//! implements `Serialize`/`Deserialize` by rewriting `{"tag": "name", ...rest}` ⇄
//! `{"name": {...rest}}` around them. Errors inside travel up inside the message behind a marker
//! and are joined to the outer path by [`flatten_error`].

use serde::de::DeserializeOwned;
use serde::{Serialize, de};
use serde_json::{Map, Value};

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

/// Deserialize `T` from `value`, keeping the inner path in the error message.
pub(crate) fn from_value<T: DeserializeOwned, E: de::Error>(value: Value) -> Result<T, E> {
    serde_path_to_error::deserialize(value).map_err(|e| {
        let (path, msg) = flatten_error(e);
        E::custom(marked(&path, &msg))
    })
}

/// `value` as a JSON object, or a type error naming what was expected.
pub(crate) fn into_object<E: de::Error>(
    value: Value,
    expected: &str,
) -> Result<Map<String, Value>, E> {
    match value {
        Value::Object(m) => Ok(m),
        other => Err(E::custom(format!(
            "invalid type: {}, expected {expected}",
            type_name(&other)
        ))),
    }
}

/// Remove and deserialize the optional field `key` of `obj` (error paths start at `key`).
pub(crate) fn take_field<T: DeserializeOwned, E: de::Error>(
    obj: &mut Map<String, Value>,
    key: &str,
) -> Result<Option<T>, E> {
    obj.remove(key)
        .map(|v| from_value(v).map_err(|e: E| E::custom(marked(key, &e.to_string()))))
        .transpose()
}

/// Deserialize `T` (whose `Deserialize` is serde's externally tagged form) from the internally
/// tagged object `{tag: "name", ...fields}`.
pub(crate) fn from_internally_tagged<T: DeserializeOwned, E: de::Error>(
    value: Value,
    tag: &str,
) -> Result<T, E> {
    let mut obj = into_object::<E>(value, &format!("an object with a \"{tag}\" field"))?;
    let name = match obj.remove(tag) {
        None => return Err(E::custom(marked(tag, &format!("missing field `{tag}`")))),
        Some(Value::String(s)) => s,
        Some(other) => {
            return Err(E::custom(marked(
                tag,
                &format!("invalid type: {}, expected a string", type_name(&other)),
            )));
        }
    };
    // A unit variant (`{"shape": "circle"}`) takes no fields.
    if let Ok(unit) = serde_json::from_value::<T>(Value::String(name.clone())) {
        return match obj.keys().next() {
            None => Ok(unit),
            Some(k) => Err(E::custom(marked(
                k,
                &format!("unknown field `{k}`: {tag} \"{name}\" takes no fields"),
            ))),
        };
    }
    let external = Value::Object(Map::from_iter([(name.clone(), Value::Object(obj))]));
    serde_path_to_error::deserialize(external).map_err(|e| {
        let (path, msg) = flatten_error(e);
        // The external form's first path segment is the variant name; the tag stands for it.
        let inner = path
            .strip_prefix(name.as_str())
            .map(|p| p.strip_prefix('.').unwrap_or(p));
        match inner {
            Some(p) if !p.is_empty() => E::custom(marked(p, &msg)),
            _ => E::custom(marked(tag, &unknown_variant(&msg, tag))),
        }
    })
}

/// serde's "unknown variant `x`, expected one of `a`, `b`" in the file's own words:
/// `unknown type "x", expected one of: a, b`.
fn unknown_variant(msg: &str, tag: &str) -> String {
    let Some((got, expected)) = msg
        .strip_prefix("unknown variant `")
        .and_then(|rest| rest.split_once("`, expected "))
    else {
        return msg.to_owned();
    };
    let names = expected
        .strip_prefix("one of ")
        .unwrap_or(expected)
        .replace('`', "");
    format!("unknown {tag} \"{got}\", expected one of: {names}")
}

/// Serialize `external` (serde's externally tagged form of an enum) as the internally tagged
/// object `{tag: "name", ...fields}`.
pub(crate) fn to_internally_tagged<T: Serialize, E: serde::ser::Error>(
    external: &T,
    tag: &str,
) -> Result<Value, E> {
    let value = serde_json::to_value(external).map_err(E::custom)?;
    let (name, body) = match value {
        Value::String(name) => (name, Map::new()),
        Value::Object(m) if m.len() == 1 => {
            let (name, body) = m.into_iter().next().expect("one entry");
            match body {
                Value::Object(b) => (name, b),
                other => {
                    return Err(E::custom(format!(
                        "variant `{name}` must serialize as an object, got {}",
                        type_name(&other)
                    )));
                }
            }
        }
        other => {
            return Err(E::custom(format!(
                "expected an externally tagged enum, got {}",
                type_name(&other)
            )));
        }
    };
    let mut out = Map::new();
    out.insert(tag.to_owned(), Value::String(name));
    out.extend(body);
    Ok(Value::Object(out))
}

fn type_name(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "boolean",
        Value::Number(_) => "number",
        Value::String(_) => "string",
        Value::Array(_) => "array",
        Value::Object(_) => "object",
    }
}

/// `impl Serialize + Deserialize` for an enum in the internally tagged JSON form
/// `{"<tag>": "variant", ...fields}`, with JSON paths inside kept in errors.
///
/// The enum derives serde's externally tagged form as inherent functions:
/// `#[derive(Serialize, Deserialize)] #[serde(remote = "Self", rename_all = "snake_case")]`,
/// then `internally_tagged!(Type, "tag");`. Variants may be unit, newtype (of a struct) or struct
/// variants.
macro_rules! internally_tagged {
    ($ty:ty, $tag:literal) => {
        impl serde::Serialize for $ty {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                struct External<'a>(&'a $ty);
                impl serde::Serialize for External<'_> {
                    fn serialize<S2: serde::Serializer>(&self, s: S2) -> Result<S2::Ok, S2::Error> {
                        <$ty>::serialize(self.0, s)
                    }
                }
                let value =
                    $crate::tagged::to_internally_tagged::<_, S::Error>(&External(self), $tag)?;
                serde::Serialize::serialize(&value, s)
            }
        }
        impl<'de> serde::Deserialize<'de> for $ty {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                struct External($ty);
                impl<'de2> serde::Deserialize<'de2> for External {
                    fn deserialize<D2: serde::Deserializer<'de2>>(
                        d: D2,
                    ) -> Result<Self, D2::Error> {
                        <$ty>::deserialize(d).map(External)
                    }
                }
                let value = <serde_json::Value as serde::Deserialize>::deserialize(d)?;
                $crate::tagged::from_internally_tagged::<External, D::Error>(value, $tag)
                    .map(|e| e.0)
            }
        }
    };
}
pub(crate) use internally_tagged;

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
