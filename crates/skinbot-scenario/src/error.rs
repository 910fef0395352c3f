//! Errors of the scenario layer: reading, TOML syntax and types (with line and column), and
//! the mapping of a core [`ParamError`] onto the field's TOML path.

use skinbot_core::ParamError;

/// A scenario could not be read or was refused. Every message is one line naming the file,
/// the field (its TOML path), the value and what is allowed.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{file}: cannot read: {message}")]
    Io {
        /// The file.
        file: String,
        /// The OS error.
        message: String,
    },
    /// Not valid TOML, an unknown field, or a value of the wrong type.
    #[error("{file}: {path}: {message}")]
    Parse {
        /// The file.
        file: String,
        /// TOML path of the field (`.` for the whole file).
        path: String,
        /// What is wrong (one line).
        message: String,
    },
    /// A value refused by the validated type it builds (the message is the core's
    /// [`ParamError`], with the field's TOML path in front).
    #[error("{file}: {}", param_message(.table, .error, *.written))]
    Param {
        /// The file.
        file: String,
        /// TOML path of the table (`controller.blf`), or of the array element for values in
        /// arrays of tables (`disturbance.terms[1]`).
        table: String,
        /// The core's error.
        error: Box<ParamError>,
        /// The value as the file wrote it, when the core saw it converted (degrees).
        written: Option<f64>,
    },
    /// A mission the planner refuses: `field` names the waypoint or the value.
    #[error("{file}: {field}: {message}")]
    Mission {
        /// The file.
        file: String,
        /// TOML path (`mission.path[2]`, `mission.step`).
        field: String,
        /// What is wrong.
        message: String,
    },
    /// A combination of values that is not allowed (a start outside the barrier, both
    /// forms of a table given at once).
    #[error("{file}: {field} = {value}: must be {allowed}")]
    Invalid {
        /// The file.
        file: String,
        /// TOML path of the field, with an index for array elements.
        field: String,
        /// The refused value as written (in the user's units).
        value: String,
        /// What is allowed.
        allowed: String,
    },
}

/// The TOML key of a parameter in its table: the core's name, with the unit suffix that the
/// scenario format puts on angles and times.
fn key(param: &str) -> &str {
    match param {
        "alpha" => "alpha_deg",
        "pitch_max" => "pitch_max_deg",
        "phase" => "phase_deg",
        "period" => "period_s",
        "rate" => "control_rate_hz",
        "duration" => "duration_s",
        other => other,
    }
}

/// `table.key[i][j] = value: must be limit`, angles in degrees as the `_deg` fields are.
fn param_message(table: &str, e: &ParamError, written: Option<f64>) -> String {
    let mut s = String::new();
    if !table.is_empty() {
        s.push_str(table);
        s.push('.');
    }
    s.push_str(key(e.param));
    // writing to a String cannot fail
    let _ = e.write_index(&mut s);
    s.push_str(" = ");
    match written {
        Some(v) => {
            s.push_str(&v.to_string());
            let _ = e.write_limit(&mut s, "");
        }
        None => {
            let _ = e.write_value_and_limit(&mut s, "");
        }
    }
    s
}

/// Maps core errors of the table at `table` in `file`.
pub(crate) struct At<'a> {
    pub file: &'a str,
}

impl At<'_> {
    /// The error `e` of a value in `table`.
    pub fn param(&self, table: impl Into<String>, e: ParamError) -> ScenarioError {
        ScenarioError::Param {
            file: self.file.to_string(),
            table: table.into(),
            error: Box::new(e),
            written: None,
        }
    }

    /// The error `e` of an angle the file gave in degrees: `degrees` finds the value as
    /// written from the error's index and component (the core saw it in radians).
    pub fn angle(
        &self,
        table: impl Into<String>,
        e: ParamError,
        degrees: impl Fn(&ParamError) -> Option<f64>,
    ) -> ScenarioError {
        ScenarioError::Param {
            file: self.file.to_string(),
            table: table.into(),
            written: if e.angle { degrees(&e) } else { None },
            error: Box::new(e),
        }
    }

    /// A closure for `map_err` on values of `table`.
    pub fn in_table<'s>(&'s self, table: &'s str) -> impl Fn(ParamError) -> ScenarioError + 's {
        move |e| self.param(table, e)
    }

    /// A combination that is not allowed.
    pub fn invalid(
        &self,
        field: &str,
        value: impl Into<String>,
        allowed: impl Into<String>,
    ) -> ScenarioError {
        ScenarioError::Invalid {
            file: self.file.to_string(),
            field: field.to_string(),
            value: value.into(),
            allowed: allowed.into(),
        }
    }
}

/// Keeps the first line of a parser message (toml adds a source excerpt below it).
fn one_line(s: &str) -> String {
    let first = s
        .lines()
        .find(|l| !l.trim().is_empty())
        .unwrap_or("")
        .trim();
    first.trim_start_matches("TOML parse error at ").to_string()
}

/// Parses TOML `text` into `T`, naming `file`, the field's path and the line and column.
pub(crate) fn parse<T: serde::de::DeserializeOwned>(
    text: &str,
    file: &str,
) -> Result<T, ScenarioError> {
    let at = |e: &toml::de::Error| match e.span() {
        Some(span) => {
            let before = text.get(..span.start).unwrap_or("");
            let line = before.matches('\n').count() + 1;
            let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            format!(" (line {line}, column {col})")
        }
        None => String::new(),
    };
    let de = toml::Deserializer::parse(text).map_err(|e| ScenarioError::Parse {
        file: file.to_string(),
        path: "(file)".to_string(),
        message: format!("not valid TOML: {}{}", one_line(e.message()), at(&e)),
    })?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = field_path(e.path());
        let inner = e.into_inner();
        ScenarioError::Parse {
            file: file.to_string(),
            path,
            message: format!("{}{}", one_line(inner.message()), at(&inner)),
        }
    })
}

/// The field's path as messages name it: "(top level)" for the document itself.
fn field_path(p: &serde_path_to_error::Path) -> String {
    let path = p.to_string();
    if path == "." {
        "(top level)".to_string()
    } else {
        path
    }
}

/// Reads `T` from a TOML tree (a file with `--set` overrides applied), naming `file` and the
/// field's path.
pub(crate) fn parse_tree<T: serde::de::DeserializeOwned>(
    tree: toml::Table,
    file: &str,
) -> Result<T, ScenarioError> {
    serde_path_to_error::deserialize(toml::Value::Table(tree)).map_err(|e| {
        let path = field_path(e.path());
        ScenarioError::Parse {
            file: file.to_string(),
            path,
            message: one_line(&e.into_inner().to_string()),
        }
    })
}

/// Largest scenario or robot file read, bytes (the paper's scenario is 3 kB).
pub const MAX_FILE_BYTES: u64 = 1 << 20;

/// Reads a regular file of at most [`MAX_FILE_BYTES`] as UTF-8, naming it in the error.
pub(crate) fn read(path: &std::path::Path) -> Result<(String, String), ScenarioError> {
    use std::io::Read;
    let file = path.display().to_string();
    let io = |message: String| ScenarioError::Io {
        file: file.clone(),
        message,
    };
    let f = skinbot_files::open_regular(path).map_err(io)?;
    let mut bytes = Vec::new();
    f.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| io(e.to_string()))?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(io(format!(
            "larger than {} KiB, the limit for a scenario or robot file",
            MAX_FILE_BYTES / 1024
        )));
    }
    let text = String::from_utf8(bytes).map_err(|e| {
        io(format!(
            "not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        ))
    })?;
    Ok((file, text))
}

#[cfg(test)]
mod tests {
    use super::*;
    use skinbot_core::validate::Limit;

    #[test]
    fn core_errors_get_their_toml_path() {
        let at = At { file: "s.toml" };
        let e = ParamError::new("b", 0.0, Limit::POSITIVE).at(1);
        assert_eq!(
            at.param("controller.blf", e).to_string(),
            "s.toml: controller.blf.b[1] = 0: must be finite and > 0"
        );
        let e = skinbot_core::Guards::<f64>::try_new(1.6, 1e-3, None).unwrap_err();
        assert_eq!(
            at.param("guards", e).to_string(),
            "s.toml: guards.pitch_max_deg = 91.6732472209: must be finite, in (0, 90) degrees"
        );
    }
}
