//! Typed errors of the library.

use serde::Serialize;
use std::fmt;

/// A position in a source file (1-based line and column).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct Location {
    /// 1-based line.
    pub line: usize,
    /// 1-based column (in characters).
    pub column: usize,
}

impl Location {
    /// Location of the byte `offset` in `text`.
    ///
    /// ```
    /// use swarmfield::error::Location;
    /// assert_eq!(Location::from_offset("ab\ncd", 4), Location { line: 2, column: 2 });
    /// ```
    #[must_use]
    pub fn from_offset(text: &str, offset: usize) -> Self {
        let offset = offset.min(text.len());
        let before = text.get(..offset).unwrap_or(text);
        let line = before.matches('\n').count() + 1;
        let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        Self { line, column }
    }
}

/// One problem found in a scenario: the key path, the offending value and the rule it breaks.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Problem {
    /// Key path, e.g. `drones[3].goal` (0-based indices, as in the file's order).
    pub path: String,
    /// The offending value as written (or `(missing)`).
    pub value: String,
    /// The rule, in words, e.g. `must be > 0`.
    pub rule: String,
    /// Where in the file, when the format gives it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub location: Option<Location>,
}

impl fmt::Display for Problem {
    /// `line:column: path = value: rule` (without the location when there is none).
    ///
    /// ```
    /// use swarmfield::error::{Location, Problem};
    /// let p = Problem { path: "planner.dt".into(), value: "0".into(), rule: "must be > 0".into(),
    ///                   location: Some(Location { line: 4, column: 1 }) };
    /// assert_eq!(p.to_string(), "4:1: planner.dt = 0: must be > 0");
    /// ```
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(loc) = self.location {
            write!(f, "{}:{}: ", loc.line, loc.column)?;
        }
        write!(f, "{} = {}: {}", self.path, self.value, self.rule)
    }
}

/// Errors of the swarmfield library.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not valid TOML/JSON or does not have the scenario's structure.
    #[error("{source_name}:{}:{}: {message}", location.line, location.column)]
    Parse {
        /// The file (or `<input>`).
        source_name: String,
        /// Where the parser stopped.
        location: Location,
        /// The parser's message.
        message: String,
    },
    /// The file parsed but breaks one or more rules. Displayed as one line per problem, each
    /// `file:line:column: path = value: rule` like a compiler's diagnostics.
    #[error("{source_name}: {} problem(s):\n{}", problems.len(), format_problems(source_name, problems))]
    Invalid {
        /// The file (or `<input>`).
        source_name: String,
        /// Every problem found, not only the first.
        problems: Vec<Problem>,
    },
    /// The file extension names no supported format.
    #[error("{path}: unsupported scenario format `{extension}` (use .toml or .json)")]
    UnsupportedFormat {
        /// The file.
        path: String,
        /// Its extension.
        extension: String,
    },
    /// A parameter given through the API (not a file) breaks a rule.
    #[error("{field} = {value}: {rule}")]
    InvalidParameter {
        /// The parameter.
        field: String,
        /// Its value.
        value: String,
        /// The rule it breaks.
        rule: String,
    },
    /// A scene generator could not place a drone or an obstacle under its rules.
    #[cfg(feature = "scenes")]
    #[error(
        "cannot place {what} #{placed} after {tries} tries: the scene is too dense for its volume (fewer drones or obstacles, smaller radii, or a larger --size)"
    )]
    GenerationFailed {
        /// What could not be placed.
        what: String,
        /// How many of that kind were placed before (0-based index of the one that failed).
        placed: usize,
        /// Tries spent on it.
        tries: usize,
    },
}

fn format_problems(source_name: &str, problems: &[Problem]) -> String {
    let line = |p: &Problem| {
        if p.location.is_some() { format!("  {source_name}:{p}") } else { format!("  {source_name}: {p}") }
    };
    problems.iter().map(line).collect::<Vec<_>>().join("\n")
}

/// Result alias of the crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
