//! Overrides of a scenario's values, `key.path=value` (`skinbot run --set`, the cases of a
//! sweep): applied to the file's TOML tree before it is read, so a value set this way goes
//! through the same types, rules and messages as one written in the file.

use toml::{Table, Value};

use crate::error::ScenarioError;

/// One override: a TOML key path (`robot.m1`, `controller.blf.k1`, `disturbance.terms.0.omega`:
/// a number indexes an array) and the value to put there.
#[derive(Clone, Debug, PartialEq)]
pub struct Override {
    /// The key path, as given.
    pub key: String,
    /// The value.
    pub value: Value,
}

/// Longest key path accepted, in segments.
const MAX_DEPTH: usize = 8;

impl Override {
    /// `key=value`: the value is read as TOML (`7.5`, `[8, 8, 8]`, `true`, `"smc"`), and as a
    /// string when it is not TOML (`controller.kind=smc`). Refused: no `=`, an empty key or
    /// segment, a key longer than 8 segments.
    pub fn parse(text: &str) -> Result<Self, String> {
        let (key, value) = text
            .split_once('=')
            .ok_or_else(|| format!("--set {text:?}: must be KEY=VALUE, e.g. robot.m1=7.5"))?;
        let key = Override::key(key).map_err(|m| format!("--set {text:?}: {m}"))?;
        Ok(Override {
            key: key.to_string(),
            value: value_of(value.trim()),
        })
    }

    /// `key` as a key path (trimmed): a dotted TOML path of at most 8 segments, none empty,
    /// the rule of `--set`, a sweep's keys and Python's overrides alike.
    pub fn key(key: &str) -> Result<&str, String> {
        let key = key.trim();
        let segments: Vec<&str> = key.split('.').collect();
        if key.is_empty() || segments.iter().any(|s| s.trim().is_empty()) {
            return Err(format!(
                "the key {key:?} must be a dotted TOML path such as robot.m1"
            ));
        }
        if segments.len() > MAX_DEPTH {
            return Err(format!(
                "the key has {} segments, at most {MAX_DEPTH}",
                segments.len()
            ));
        }
        Ok(key)
    }

    /// `key=value`, with the value as TOML writes it.
    pub fn shown(&self) -> String {
        format!("{}={}", self.key, self.value)
    }
}

/// `text` as a TOML value, or as a string when it is not one.
pub fn value_of(text: &str) -> Value {
    match format!("v = {text}").parse::<Table>() {
        Ok(mut t) => t.remove("v").unwrap_or(Value::String(text.to_string())),
        Err(_) => Value::String(text.to_string()),
    }
}

/// Applies `overrides` to `table` in order. `file` names the scenario in errors.
pub(crate) fn apply(
    table: &mut Table,
    overrides: &[Override],
    file: &str,
) -> Result<(), ScenarioError> {
    for o in overrides {
        set(table, o).map_err(|message| ScenarioError::Parse {
            file: file.to_string(),
            path: o.key.clone(),
            message: format!("--set {}: {message}", o.shown()),
        })?;
    }
    Ok(())
}

/// Puts `value` at `slot`: a table into a table merges key by key (`adhesion={vacuum=4e4}`
/// changes the vacuum and keeps the file's other adhesion fields); anything else replaces.
fn assign(slot: &mut Value, value: &Value) {
    match (slot, value) {
        (Value::Table(old), Value::Table(new)) => {
            for (k, v) in new {
                match old.get_mut(k) {
                    Some(existing) => assign(existing, v),
                    None => {
                        old.insert(k.clone(), v.clone());
                    }
                }
            }
        }
        (slot, value) => *slot = value.clone(),
    }
}

fn set(table: &mut Table, o: &Override) -> Result<(), String> {
    let segments: Vec<&str> = o.key.split('.').map(str::trim).collect();
    let Some((last, parents)) = segments.split_last() else {
        return Err("an empty key".into());
    };
    let mut node: &mut Value = table
        .entry(parents.first().copied().unwrap_or(*last))
        .or_insert_with(|| Value::Table(Table::new()));
    if parents.is_empty() {
        assign(node, &o.value);
        return Ok(());
    }
    let mut at = parents[0].to_string();
    for seg in parents.iter().skip(1).chain(std::iter::once(last)) {
        let is_last = std::ptr::eq(seg, last);
        node = match node {
            Value::Table(t) => {
                let next = t
                    .entry(seg.to_string())
                    .or_insert_with(|| Value::Table(Table::new()));
                if is_last {
                    assign(next, &o.value);
                    return Ok(());
                }
                next
            }
            Value::Array(items) => {
                let len = items.len();
                let i: usize = seg.parse().map_err(|_| {
                    format!(
                        "{at} is an array: index it with a number from 0 to {}",
                        len.saturating_sub(1)
                    )
                })?;
                let item = items.get_mut(i).ok_or_else(|| {
                    format!("{at} has {len} elements: the index {i} is past its end")
                })?;
                if is_last {
                    assign(item, &o.value);
                    return Ok(());
                }
                item
            }
            other => {
                return Err(format!(
                    "{at} is a {}, not a table: it has no key {seg:?}",
                    other.type_str()
                ))
            }
        };
        at = format!("{at}.{seg}");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tree(text: &str) -> Table {
        text.parse().unwrap()
    }

    #[test]
    fn values_are_toml_or_strings() {
        assert_eq!(value_of("7.5"), Value::Float(7.5));
        assert_eq!(value_of("3"), Value::Integer(3));
        assert_eq!(value_of("smc"), Value::String("smc".into()));
        assert_eq!(value_of("\"smc\""), Value::String("smc".into()));
        assert_eq!(
            value_of("[8, 8.5]"),
            Value::Array(vec![Value::Integer(8), Value::Float(8.5)])
        );
        assert_eq!(value_of("true"), Value::Boolean(true));
    }

    #[test]
    fn keys_reach_tables_and_array_elements() {
        let mut t =
            tree("name = \"a\"\n[robot]\nm1 = 6.0\n[[disturbance.terms]]\nomega = [1, 1, 1]\n");
        let set = |t: &mut Table, s: &str| apply(t, &[Override::parse(s).unwrap()], "f.toml");
        set(&mut t, "robot.m1=7.5").unwrap();
        assert_eq!(t["robot"]["m1"], Value::Float(7.5));
        set(&mut t, "controller.blf.k1=[8,8,8]").unwrap();
        assert_eq!(t["controller"]["blf"]["k1"].as_array().unwrap().len(), 3);
        set(&mut t, "disturbance.terms.0.omega=[2,2,2]").unwrap();
        assert_eq!(t["disturbance"]["terms"][0]["omega"][0], Value::Integer(2));
        set(&mut t, "name=b").unwrap();
        assert_eq!(t["name"], Value::String("b".into()));
        // a table merges into a table
        set(&mut t, "robot={k = 2.0}").unwrap();
        assert_eq!(t["robot"]["m1"], Value::Float(7.5), "kept");
        assert_eq!(t["robot"]["k"], Value::Float(2.0));
        let e = set(&mut t, "disturbance.terms.3.omega=1").unwrap_err();
        assert_eq!(
            e.to_string(),
            "f.toml: disturbance.terms.3.omega: --set disturbance.terms.3.omega=1: disturbance.terms has 1 elements: the index 3 is past its end"
        );
        let e = set(&mut t, "robot.m1.x=1").unwrap_err();
        assert!(
            e.to_string()
                .ends_with("robot.m1 is a float, not a table: it has no key \"x\""),
            "{e}"
        );
        assert!(Override::parse("robot.m1").is_err());
        assert!(Override::parse("robot..m1=1").is_err());
        assert!(Override::parse("=1").is_err());
    }
}
