//! Studies (convergence ladders, stability cases) run a bundled experiment file with a few
//! fields changed. The change is a JSON merge patch (RFC 7386) on the file's text, and the
//! result goes through the same parser and validation as the file itself, so a bad patch is
//! refused with the field named, exactly as a bad file would be.

use super::ConfigError;
use serde::Deserialize;
use serde_json::Value;
use std::path::Path;

/// Apply `patch` to `target` (RFC 7386: objects merge key by key, `null` removes a key, any
/// other value replaces).
pub fn merge(target: &mut Value, patch: &Value) {
    let Value::Object(p) = patch else {
        *target = patch.clone();
        return;
    };
    if !target.is_object() {
        *target = Value::Object(Default::default());
    }
    let t = target.as_object_mut().expect("made an object above");
    for (k, v) in p {
        if v.is_null() {
            t.remove(k);
        } else {
            merge(t.entry(k.clone()).or_insert(Value::Null), v);
        }
    }
}

/// A `patch` field: a JSON object of the fields it changes (or null), refused where it is
/// read, since anything else would replace the whole experiment and be blamed on its file.
pub fn object<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Option<Value>, D::Error> {
    let v = Option::<Value>::deserialize(d)?;
    match &v {
        None | Some(Value::Object(_)) | Some(Value::Null) => Ok(v),
        Some(other) => Err(serde::de::Error::custom(format!(
            "a merge patch is a JSON object {{…}} of the fields it changes, not {other}"
        ))),
    }
}

/// Read an experiment file as JSON, naming the file on error.
pub fn read(path: &Path) -> Result<Value, ConfigError> {
    super::read(path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn merge_follows_rfc7386() {
        let mut a = json!({"a": 1, "b": {"c": 2, "d": 3}, "e": [1, 2]});
        merge(
            &mut a,
            &json!({"b": {"c": 5, "d": null}, "e": [9], "f": {"g": 1}}),
        );
        assert_eq!(a, json!({"a": 1, "b": {"c": 5}, "e": [9], "f": {"g": 1}}));
    }
}
