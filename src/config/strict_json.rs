//! What serde alone lets through in an input file: a key given twice (the last one silently
//! wins), text after the document (ignored), and an array where an object belongs (its
//! values taken as the fields in declaration order). Each would run something other than
//! what the file appears to say, so each is refused before the typed parse.

use serde::de::{self, DeserializeSeed, MapAccess, SeqAccess, Visitor};
use std::collections::HashSet;
use std::fmt;

/// The first of those faults in `text`, as (dotted field path, reason); None when there is none.
/// Syntax errors are left to the typed parse that follows, which names their field.
pub fn fault(text: &str) -> Option<(String, String)> {
    let mut de = serde_json::Deserializer::from_str(text);
    let mut found = None;
    let top = Node {
        path: String::new(),
        found: &mut found,
    };
    if top.deserialize(&mut de).is_err() {
        return found;
    }
    if let Err(e) = de.end() {
        return Some((
            ".".into(),
            format!("malformed JSON: {e}: a file holds one JSON object and nothing after it"),
        ));
    }
    None
}

/// One value of the document at `path` ("" for the document itself).
struct Node<'a> {
    path: String,
    found: &'a mut Option<(String, String)>,
}

impl Node<'_> {
    fn fail<E: de::Error>(self, field: String, reason: String) -> E {
        *self.found = Some((field, reason));
        E::custom("refused")
    }

    fn scalar<E: de::Error>(self, kind: &str) -> Result<(), E> {
        if self.path.is_empty() {
            Err(self.fail(
                ".".into(),
                format!("the file must be one JSON object {{…}}, not {kind}"),
            ))
        } else {
            Ok(())
        }
    }
}

impl<'de> DeserializeSeed<'de> for Node<'_> {
    type Value = ();

    fn deserialize<D: de::Deserializer<'de>>(self, d: D) -> Result<(), D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Node<'_> {
    type Value = ();

    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a JSON value")
    }

    fn visit_bool<E: de::Error>(self, _: bool) -> Result<(), E> {
        self.scalar("a boolean")
    }
    fn visit_i64<E: de::Error>(self, _: i64) -> Result<(), E> {
        self.scalar("a number")
    }
    fn visit_u64<E: de::Error>(self, _: u64) -> Result<(), E> {
        self.scalar("a number")
    }
    fn visit_f64<E: de::Error>(self, _: f64) -> Result<(), E> {
        self.scalar("a number")
    }
    fn visit_str<E: de::Error>(self, _: &str) -> Result<(), E> {
        self.scalar("a string")
    }
    fn visit_unit<E: de::Error>(self) -> Result<(), E> {
        self.scalar("null")
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<(), A::Error> {
        if self.path.is_empty() {
            return Err(self.fail(
                ".".into(),
                "the file must be one JSON object {…}, not an array (whose values would be taken as the fields in order)".into(),
            ));
        }
        let mut i = 0;
        loop {
            let child = Node {
                path: format!("{}[{i}]", self.path),
                found: &mut *self.found,
            };
            if seq.next_element_seed(child)?.is_none() {
                return Ok(());
            }
            i += 1;
        }
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<(), A::Error> {
        let mut seen = HashSet::new();
        while let Some(key) = map.next_key::<String>()? {
            let path = if self.path.is_empty() {
                key.clone()
            } else {
                format!("{}.{key}", self.path)
            };
            if !seen.insert(key) {
                return Err(self.fail(
                    path,
                    "given twice; each key may appear once (JSON parsers would keep only the last)"
                        .into(),
                ));
            }
            map.next_value_seed(Node {
                path,
                found: &mut *self.found,
            })?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::fault;

    #[test]
    fn a_plain_object_passes() {
        assert_eq!(fault(r#"{"a": 1, "b": {"c": [1, {"d": 2}]}}"#), None);
        assert_eq!(fault("  {}\n"), None);
    }

    #[test]
    fn a_key_given_twice_is_named_with_its_path() {
        let (field, reason) = fault(r#"{"a": {"b": [{"c": 1, "c": 2}]}}"#).unwrap();
        assert_eq!(field, "a.b[0].c");
        assert!(reason.contains("twice"), "{reason}");
        let (field, _) = fault(r#"{"a": 1, "a": 1}"#).unwrap();
        assert_eq!(field, "a");
    }

    #[test]
    fn text_after_the_object_and_a_top_level_array_are_faults() {
        let (field, reason) = fault(r#"{"a": 1} garbage"#).unwrap();
        assert_eq!(field, ".");
        assert!(reason.contains("trailing"), "{reason}");
        let (_, reason) = fault("[1, 2]").unwrap();
        assert!(reason.contains("not an array"), "{reason}");
        let (_, reason) = fault("3").unwrap();
        assert!(reason.contains("not a number"), "{reason}");
    }

    #[test]
    fn syntax_errors_are_left_to_the_typed_parse() {
        assert_eq!(fault(r#"{"a": 1,"#), None);
        assert_eq!(fault(r#"{"a" 1}"#), None);
    }
}
