//! Studies (convergence ladders, stability cases) run a bundled experiment file with a few
//! fields changed. The change is a JSON merge patch (RFC 7386) on the file's text, and the
//! result goes through the same parser and validation as the file itself, so a bad patch is
//! refused with the field named, exactly as a bad file would be.

use super::{parse, validate::Refusal, ConfigError};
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

/// Read an experiment file as JSON, naming the file on error.
pub fn read(path: &Path) -> Result<Value, ConfigError> {
    let p = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
        path: p.clone(),
        source,
    })?;
    parse(&text, &p)
}

/// The file at `path` with `patches` applied in order, parsed and validated by `check`;
/// errors name `label` (the study and case the patch came from) and the field.
pub fn load<T: for<'de> Deserialize<'de>>(
    path: &Path,
    patches: &[&Value],
    label: &str,
    check: impl Fn(&T) -> Result<(), Refusal>,
) -> Result<T, ConfigError> {
    let mut v = read(path)?;
    for p in patches.iter().filter(|p| !p.is_null()) {
        merge(&mut v, p);
    }
    let where_ = format!("{} ({label})", path.display());
    let exp: T = parse(&v.to_string(), &where_)?;
    check(&exp).map_err(|(field, reason)| ConfigError::Invalid {
        path: where_,
        field,
        reason,
    })?;
    Ok(exp)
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
