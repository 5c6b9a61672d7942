//! The one door to YAML. serde_yaml is archived upstream; keeping every use behind this module
//! means replacing it touches one file.

use serde::{de::DeserializeOwned, Serialize};

use crate::error::{Error, Result};

/// A parsed YAML value (sweep axes, `--set` values).
pub type Value = serde_yaml::Value;

/// A YAML mapping (a learner's section of a specification, in the order written).
pub type Mapping = serde_yaml::Mapping;

/// Converts a parsed value into `T`; the error is serde_yaml's message.
pub fn from_value<T: DeserializeOwned>(value: Value) -> std::result::Result<T, String> {
    serde_yaml::from_value(value).map_err(|e| e.to_string())
}

/// Parses `text` into `T`; errors name `origin` (a file path) and carry serde_yaml's line and
/// column.
pub fn parse<T: DeserializeOwned>(text: &str, origin: &str) -> Result<T> {
    serde_yaml::from_str(text).map_err(|e| Error::Yaml {
        path: origin.to_string(),
        message: e.to_string(),
    })
}

/// Reads and parses a YAML file.
pub fn parse_file<T: DeserializeOwned>(path: &std::path::Path) -> Result<T> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    parse(&text, &path.display().to_string())
}

/// Parses one scalar or flow value as typed on a command line (`4`, `0.5`, `[1, 2]`, `null`).
pub fn parse_value(text: &str) -> std::result::Result<Value, String> {
    serde_yaml::from_str(text).map_err(|e| e.to_string())
}

/// Serialises to YAML (block style).
pub fn to_string<T: Serialize>(value: &T) -> String {
    serde_yaml::to_string(value).expect("our types serialise to YAML")
}

/// Serialises to one line of YAML (flow style for sequences).
pub fn to_inline(value: &Value) -> String {
    match value {
        Value::Sequence(items) => format!(
            "[{}]",
            items.iter().map(to_inline).collect::<Vec<_>>().join(", ")
        ),
        other => to_string(other).trim().to_string(),
    }
}

/// `value` as a YAML value, with the fields for which `omit(name, field)` holds left out.
pub fn to_value_without<T: Serialize>(value: &T, omit: impl Fn(&str, &Value) -> bool) -> Value {
    let mut v = serde_yaml::to_value(value).expect("our types serialise to YAML");
    if let Value::Mapping(m) = &mut v {
        m.retain(|k, f| !k.as_str().is_some_and(|k| omit(k, f)));
    }
    v
}

/// The fields of a struct that serialises to a mapping, by name.
pub fn field_names<T: Serialize>(value: &T) -> Vec<String> {
    match serde_yaml::to_value(value) {
        Ok(Value::Mapping(m)) => m
            .keys()
            .filter_map(|k| k.as_str().map(String::from))
            .collect(),
        _ => Vec::new(),
    }
}

/// The value of field `name` of a struct, if it has one.
pub fn field<T: Serialize>(value: &T, name: &str) -> Option<Value> {
    match serde_yaml::to_value(value) {
        Ok(Value::Mapping(m)) => m.get(Value::String(name.to_string())).cloned(),
        _ => None,
    }
}

/// `value` with field `name` replaced by `new`. Errors name `prefix` + `name`: unknown names list
/// the valid ones, ill-typed values quote serde's complaint and `expected`.
pub fn with_field<T: Serialize + DeserializeOwned>(
    value: &T,
    name: &str,
    new: Value,
    prefix: &str,
    expected: &str,
) -> Result<T> {
    let mut map = match serde_yaml::to_value(value) {
        Ok(Value::Mapping(m)) => m,
        _ => unreachable!("with_field is used on structs"),
    };
    let key = Value::String(name.to_string());
    let known = map.contains_key(&key);
    let valid: Vec<String> = map
        .keys()
        .filter_map(|k| k.as_str().map(String::from))
        .collect();
    let shown = to_inline(&new);
    map.insert(key, new);
    serde_yaml::from_value(Value::Mapping(map)).map_err(|e| {
        // A field left out of the serialised form at its default is still known to the
        // deserialiser (deny_unknown_fields names every field it accepts).
        let msg = e.to_string();
        if !known && msg.contains("unknown field") {
            let listed = msg
                .split_once("expected one of ")
                .map(|(_, l)| l.replace('`', ""))
                .map(|l| l.split(" at line").next().unwrap_or(&l).trim().to_string());
            return Error::unknown(
                &format!("{prefix}{name}"),
                &listed.unwrap_or_else(|| valid.join(", ")),
            );
        }
        let reason = if expected.is_empty() {
            msg
        } else {
            format!("{msg}; expected {expected}")
        };
        Error::param(&format!("{prefix}{name}"), shown, reason)
    })
}

/// Applies `name=value` assignments (YAML values) to a struct, in order.
pub fn apply_assignments<T: Serialize + DeserializeOwned>(
    mut value: T,
    sets: &[String],
    prefix: &str,
    example: &str,
) -> Result<T> {
    for s in sets {
        let (name, text) = s.split_once('=').ok_or_else(|| {
            Error::param(
                &format!("{prefix}{s}"),
                "",
                format!("expected name=value, e.g. {example}"),
            )
        })?;
        let (name, text) = (name.trim(), text.trim());
        let v = parse_value(text).map_err(|e| {
            Error::param(
                &format!("{prefix}{name}"),
                text,
                format!("not a YAML value: {e}"),
            )
        })?;
        value = with_field(&value, name, v, prefix, "")?;
    }
    Ok(value)
}
