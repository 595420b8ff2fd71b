//! Overrides `KEY=VALUE` (the command line's `--set planner.dt=0.02`), applied to the parsed
//! document before it is checked, so an overridden value meets exactly the rules of a value in
//! the file and its problems come out in the same form.
//!
//! `KEY` is a key path as problems name them: `planner.dt`, `formation.spacing`,
//! `drones[0].goal`, `seed`. A missing table on the way is created (`planner` in a file without
//! `[planner]`); an array entry must exist. `VALUE` is a TOML value (`0.02`, `"full"`, `true`,
//! `[1.0, 2.0, 3.0]`, `{ center = [0, 0, 5], radius = 1 }`); a bare word that is not one
//! (`full`, `off`) is taken as a string, so `--set planner.method=escape` needs no quotes.
//! Later overrides of the same key win.
//!
//! A problem at an overridden key (or inside a table an override created) is reported under the
//! path `--set KEY`, without a file location: `--set planner.dt = -1: must be in (0, 1] seconds`.

use super::keys::{Node, join};
use super::tree::{Segment, TomlNode, segments};
use crate::error::Problem;
use std::fmt;
use toml::de::DeValue;

/// Prefix of the path of a problem that comes from an override.
const ORIGIN: &str = "--set";

/// One override `KEY=VALUE`, its key checked, its value still text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Override {
    key: String,
    value: String,
}

impl Override {
    /// Parses `KEY=VALUE`: the key must be a key path (`planner.dt`, `drones[0].goal`); the
    /// value is parsed when the override is applied, so that its problems are listed with the
    /// file's.
    ///
    /// ```
    /// use swarmfield::scenario::Override;
    /// let o = Override::parse("planner.dt=0.02").unwrap();
    /// assert_eq!((o.key(), o.value()), ("planner.dt", "0.02"));
    /// assert!(Override::parse("planner.dt").is_err());
    /// assert!(Override::parse("drones[x].goal=[0, 0, 0]").is_err());
    /// ```
    ///
    /// # Errors
    /// The rule broken, in words, when there is no `=` or the key is not a key path.
    pub fn parse(text: &str) -> Result<Self, String> {
        let Some((key, value)) = text.split_once('=') else {
            return Err("must be KEY=VALUE, e.g. planner.dt=0.02".to_owned());
        };
        let key = key.trim();
        let parts = segments(key);
        if parts.is_empty() || path_of(&parts) != key {
            return Err(format!("{key:?} is not a key path such as planner.dt or drones[0].goal"));
        }
        Ok(Self { key: key.to_owned(), value: value.trim().to_owned() })
    }

    /// The key path.
    #[must_use]
    pub fn key(&self) -> &str {
        &self.key
    }

    /// The value, as written.
    #[must_use]
    pub fn value(&self) -> &str {
        &self.value
    }

    /// The value as TOML text: a bare word that is not a TOML value becomes a string.
    fn toml_text(&self) -> String {
        let v = self.value.as_str();
        let bare = v.starts_with(|c: char| c.is_ascii_alphabetic())
            && v.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
            && !matches!(v, "true" | "false" | "inf" | "nan");
        if bare { format!("\"{v}\"") } else { v.to_owned() }
    }

    fn problem(&self, rule: impl Into<String>) -> Problem {
        Problem { path: format!("{ORIGIN} {}", self.key), value: self.value.clone(), rule: rule.into(), location: None }
    }
}

impl fmt::Display for Override {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}={}", self.key, self.value)
    }
}

/// A key path from its segments, written as problems write it.
fn path_of(parts: &[Segment]) -> String {
    parts.iter().fold(String::new(), |path, s| match s {
        Segment::Key(k) => join(&path, k),
        Segment::Index(i) => format!("{path}[{i}]"),
    })
}

/// The TOML sources of the overrides' values, to be parsed by [`toml_values`]. They are kept by
/// the caller so that the parsed values may borrow them for as long as the document lives.
pub(super) fn toml_sources(overrides: &[Override]) -> Vec<String> {
    overrides.iter().map(Override::toml_text).collect()
}

/// Each override's value parsed, or the problem saying why it is not a value.
pub(super) fn toml_values<'s>(overrides: &[Override], sources: &'s [String]) -> Vec<Result<TomlNode<'s>, Problem>> {
    overrides
        .iter()
        .zip(sources)
        .map(|(o, text)| {
            toml::de::DeValue::parse(text).map_err(|e| {
                o.problem(format!("is not a TOML value (a number, \"text\", true, [1, 2]): {}", e.message().trim()))
            })
        })
        .collect()
}

/// The JSON forms of the overrides' values (for a JSON document or an in-memory file).
pub(super) fn json_values(overrides: &[Override], sources: &[String]) -> Vec<Result<serde_json::Value, Problem>> {
    toml_values(overrides, sources)
        .into_iter()
        .zip(overrides)
        .map(|(v, o)| {
            v.and_then(|node| {
                // JSON has no NaN or infinity: decoded, they would become null, which reads as
                // a key left out (its default) instead of the value refused.
                if non_finite(node.get_ref()) {
                    return Err(o.problem("every number must be finite"));
                }
                node.decode().map_err(|e| o.problem(format!("cannot be used here: {e}")))
            })
        })
        .collect()
}

/// Whether a TOML value holds a NaN or an infinite float, at any depth.
fn non_finite(v: &DeValue<'_>) -> bool {
    match v {
        DeValue::Float(f) => {
            let text = f.as_str().replace('_', "");
            !text.parse::<f64>().is_ok_and(f64::is_finite)
        }
        DeValue::Array(a) => a.iter().any(|x| non_finite(x.get_ref())),
        DeValue::Table(t) => t.values().any(|x| non_finite(x.get_ref())),
        _ => false,
    }
}

/// Where the problems of the applied overrides are reported: the shallowest path each one
/// created or replaced.
#[derive(Default)]
pub(super) struct Applied {
    origins: Vec<String>,
}

impl Applied {
    /// Rewrites each problem at or below an override's path to `--set PATH`, without location.
    pub(super) fn relabel(&self, problems: &mut [Problem]) {
        for p in problems {
            if self.origins.iter().any(|o| covers(o, &p.path)) {
                p.path = format!("{ORIGIN} {}", p.path);
                p.location = None;
            }
        }
    }
}

/// Whether a problem at `outer` covers one at `inner` (the same key or a key below it).
pub(super) fn covers(outer: &str, inner: &str) -> bool {
    inner.strip_prefix(outer).is_some_and(|rest| rest.is_empty() || rest.starts_with(['.', '[']))
}

/// Applies the overrides in order to `root`; `values` are their parsed values (converted to the
/// document's tree). An override that cannot be applied becomes a problem in `problems`.
pub(super) fn apply<N: Node>(
    root: &mut N,
    overrides: &[Override],
    values: Vec<Result<N, Problem>>,
    problems: &mut Vec<Problem>,
) -> Applied {
    let mut origins = Vec::new();
    for (o, value) in overrides.iter().zip(values) {
        let applied = value.and_then(|v| set(root, &segments(&o.key), v).map_err(|rule| o.problem(rule)));
        match applied {
            Ok(origin) => origins.push(origin),
            Err(problem) => problems.push(problem),
        }
    }
    Applied { origins }
}

/// Sets the value at `parts` in `root`, creating missing tables on the way; returns the
/// shallowest path it created or replaced.
fn set<N: Node>(root: &mut N, parts: &[Segment], value: N) -> Result<String, String> {
    let Some((last, parents)) = parts.split_last() else { return Err("is an empty key".to_owned()) };
    let mut node = root;
    let mut created: Option<usize> = None;
    for (depth, part) in parents.iter().enumerate() {
        let here = path_of(&parts[..depth]);
        node = match part {
            Segment::Key(k) => {
                if !node.is_table() {
                    return Err(not_a(&here, "table"));
                }
                if node.entry_mut(k).is_none() {
                    created.get_or_insert(depth);
                    node.insert(k, N::table(Vec::new()));
                }
                node.entry_mut(k).ok_or_else(|| not_a(&here, "table"))?
            }
            Segment::Index(i) => index_mut(node, &here, *i)?,
        };
    }
    let here = path_of(parents);
    match last {
        Segment::Key(k) => {
            if !node.insert(k, value) {
                return Err(not_a(&here, "table"));
            }
        }
        Segment::Index(i) => *index_mut(node, &here, *i)? = value,
    }
    Ok(path_of(&parts[..=created.unwrap_or(parents.len())]))
}

fn index_mut<'n, N: Node>(node: &'n mut N, here: &str, i: usize) -> Result<&'n mut N, String> {
    let len = node.items().map(<[N]>::len).ok_or_else(|| not_a(here, "array"))?;
    let entries = if len == 1 { "entry" } else { "entries" };
    node.item_mut(i).ok_or_else(|| format!("there is no {here}[{i}] ({here} has {len} {entries})"))
}

fn not_a(path: &str, what: &str) -> String {
    if path.is_empty() { format!("the document is not a {what}") } else { format!("`{path}` is not a {what}") }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn apply_json(mut doc: serde_json::Value, args: &[&str]) -> (serde_json::Value, Vec<Problem>, Applied) {
        let overrides: Vec<Override> = args.iter().map(|a| Override::parse(a).unwrap()).collect();
        let values = json_values(&overrides, &toml_sources(&overrides));
        let mut problems = Vec::new();
        let applied = apply(&mut doc, &overrides, values, &mut problems);
        (doc, problems, applied)
    }

    #[test]
    fn keys_must_be_key_paths() {
        for bad in ["=1", "planner..dt=1", "drones[x].goal=1", "drones[0]x=1", "planner.dt"] {
            assert!(Override::parse(bad).is_err(), "{bad}");
        }
        let o = Override::parse(" drones[2].goal = [1, 2, 3] ").unwrap();
        assert_eq!((o.key(), o.value()), ("drones[2].goal", "[1, 2, 3]"));
        assert_eq!(Override::parse(r#"planner."odd key"=1"#).unwrap().key(), r#"planner."odd key""#);
    }

    #[test]
    fn a_non_finite_number_is_refused_on_a_json_document_not_dropped() {
        // Through JSON a NaN would become null, which reads as the key left out.
        for arg in ["planner.dt=nan", "planner.max_speed=+inf", "drones[0].goal=[-inf, 0, 5]", "planner={ dt = nan }"] {
            let doc = json!({ "planner": { "dt": 0.02, "max_speed": 1.0 }, "drones": [{ "goal": [1, 2, 3] }] });
            let (after, problems, _) = apply_json(doc.clone(), &[arg]);
            assert_eq!(after, doc, "{arg}: nothing is applied");
            assert_eq!(problems.len(), 1, "{arg}");
            assert!(
                problems[0].path.starts_with("--set ") && problems[0].rule.contains("finite"),
                "{arg}: {problems:?}"
            );
        }
        let (after, problems, _) = apply_json(json!({ "planner": {} }), &["planner.dt=1_0.5e-1"]);
        assert!(problems.is_empty() && after["planner"]["dt"] == json!(1.05), "{problems:?}");
    }

    #[test]
    fn values_are_toml_and_bare_words_are_strings() {
        let doc = json!({ "drones": [{ "start": [0, 0, 0] }] });
        let (doc, problems, _) = apply_json(
            doc,
            &[
                "planner.dt=0.02",
                "planner.method=escape",
                "planner.goal_weight_saturation=off",
                "seed=4",
                "drones[0].goal=[1.5, 2, 3]",
            ],
        );
        assert!(problems.is_empty(), "{problems:?}");
        assert_eq!(doc["planner"]["dt"], json!(0.02));
        assert_eq!(doc["planner"]["method"], json!("escape"));
        assert_eq!(doc["planner"]["goal_weight_saturation"], json!("off"));
        assert_eq!(doc["seed"], json!(4));
        assert_eq!(doc["drones"][0]["goal"], json!([1.5, 2, 3]));
        assert_eq!(doc["drones"][0]["start"], json!([0, 0, 0]), "the rest of the entry is kept");
    }

    #[test]
    fn overrides_that_cannot_apply_are_problems_under_their_key() {
        let doc = json!({ "name": "x", "drones": [{}] });
        let (_, problems, _) = apply_json(doc, &["drones[3].goal=[0, 0, 0]", "name.first=1", "planner.dt=[1,"]);
        let shown: Vec<String> = problems.iter().map(ToString::to_string).collect();
        assert_eq!(shown.len(), 3, "{shown:?}");
        assert!(shown[0].starts_with("--set drones[3].goal = [0, 0, 0]: there is no drones[3] (drones has 1 entry)"));
        assert!(shown[1].starts_with("--set name.first = 1: `name` is not a table"), "{shown:?}");
        assert!(shown[2].starts_with("--set planner.dt = [1,: is not a TOML value"), "{shown:?}");
    }

    #[test]
    fn problems_inside_what_an_override_set_or_created_are_relabelled() {
        let doc = json!({ "drones": [{}] });
        let (_, _, applied) = apply_json(doc, &["formation.spacing=2", "drones[0].goal=[1, 2, 3]"]);
        let at = |path: &str| Problem { path: path.into(), value: String::new(), rule: String::new(), location: None };
        let mut problems =
            vec![at("formation.shape"), at("drones[0].goal"), at("drones[0].start"), at("drones[0].goals")];
        applied.relabel(&mut problems);
        let paths: Vec<&str> = problems.iter().map(|p| p.path.as_str()).collect();
        assert_eq!(paths, ["--set formation.shape", "--set drones[0].goal", "drones[0].start", "drones[0].goals"]);
    }
}
