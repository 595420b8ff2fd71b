//! The structural pass: every unknown key and every wrong type in a parsed document, not only
//! the first one serde would stop at.
//!
//! The known keys of each table are read from the serde structs of [`super::file`] themselves
//! (see [`fields_of`]), so a key added there is known here without any edit. Which key holds a
//! sub-table or an array of tables is declared once, in [`root`]. Each leaf key is type-checked by
//! decoding a one-key table into the table's struct: every field is optional, so that decode
//! fails exactly when this key's value has the wrong type, with serde's own message.
//!
//! The pass also returns a cleaned copy of the document without the offending keys, so the
//! semantic checks of [`super::validate`] still run on everything else and `validate` reports
//! every problem in one go.

use super::file::{BoundsFile, DroneFile, FormationFile, ObstacleFile, PlannerFile, ScenarioFile, WorldFile};
use super::validate::{MAX_DRONES, MAX_OBSTACLES};
use crate::error::Problem;
use serde::de::{self, DeserializeOwned, Visitor};

/// A parsed document tree (TOML or JSON) as the structural pass sees it.
pub(super) trait Node: Clone + Sized {
    /// The entries when this is a table (in file order where the format keeps it).
    fn entries(&self) -> Option<Vec<(&str, &Self)>>;
    /// The items when this is an array.
    fn items(&self) -> Option<&[Self]>;
    /// Whether this is a table.
    fn is_table(&self) -> bool {
        self.entries().is_some()
    }
    /// The value of `key` when this is a table that has it.
    fn entry_mut(&mut self, key: &str) -> Option<&mut Self>;
    /// Item `i` when this is an array that long.
    fn item_mut(&mut self, i: usize) -> Option<&mut Self>;
    /// Sets `key` to `value` (replacing its value, keeping its place); `false` when this is not
    /// a table.
    fn insert(&mut self, key: &str, value: Self) -> bool;
    /// A table built from entries.
    fn table(entries: Vec<(String, Self)>) -> Self;
    /// An array built from items.
    fn array(items: Vec<Self>) -> Self;
    /// The value as the user wrote it, shortened for a message.
    fn describe(&self) -> String;
    /// Decodes into `T`; the error is serde's message.
    fn decode<T: DeserializeOwned>(&self) -> Result<T, String>;
}

/// What a key of a table holds, when it is not a leaf.
#[derive(Clone, Copy)]
pub(super) enum Child {
    /// A table (`[planner]`).
    Table,
    /// An array of tables (`[[drones]]`) of at most this many entries.
    Array {
        /// The limit, checked before any entry is decoded.
        max: usize,
    },
}

/// The schema of one table: its known keys, how to type-check a one-key table, and its
/// sub-tables.
pub(super) struct Schema<N> {
    fields: &'static [&'static str],
    accepts: fn(&N) -> Result<(), String>,
    child: ChildOf<N>,
}

/// What a key of a table holds (`None`: a leaf).
type ChildOf<N> = fn(&str) -> Option<(Child, Schema<N>)>;

fn schema<T: DeserializeOwned, N: Node>(child: ChildOf<N>) -> Schema<N> {
    Schema { fields: fields_of::<T>(), accepts: |n| n.decode::<T>().map(drop), child }
}

fn leaves<N>(_: &str) -> Option<(Child, Schema<N>)> {
    None
}

/// The scenario file's shape: the one place that says which key holds which table.
pub(super) fn root<N: Node>() -> Schema<N> {
    schema::<ScenarioFile, N>(|key| match key {
        "planner" => Some((Child::Table, schema::<PlannerFile, N>(leaves))),
        "formation" => Some((Child::Table, schema::<FormationFile, N>(leaves))),
        "world" => Some((
            Child::Table,
            schema::<WorldFile, N>(|key| match key {
                "bounds" => Some((Child::Table, schema::<BoundsFile, N>(leaves))),
                _ => None,
            }),
        )),
        "obstacles" => Some((Child::Array { max: MAX_OBSTACLES }, schema::<ObstacleFile, N>(leaves))),
        "drones" => Some((Child::Array { max: MAX_DRONES }, schema::<DroneFile, N>(leaves))),
        _ => None,
    })
}

/// Whether a top-level array of tables is longer than its limit. The typed decode is then
/// skipped, so the structural pass refuses it before any entry is decoded.
pub(super) fn over_limit<N: Node>(document: &N) -> bool {
    let schema = root::<N>();
    document.entries().is_some_and(|entries| {
        entries.iter().any(|(key, value)| match (schema.child)(key) {
            Some((Child::Array { max }, _)) => value.items().is_some_and(|items| items.len() > max),
            _ => false,
        })
    })
}

/// Joins a key to a path: `""` + `planner` is `planner`, `drones[3]` + `goal` is `drones[3].goal`.
/// A key that is not bare (empty, or with characters other than letters, digits, `_` and `-`) is
/// quoted as a JSON string, as TOML writes it: `planner."my key"`, `""`.
pub(super) fn join(path: &str, key: &str) -> String {
    let bare = !key.is_empty() && key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    let key = if bare { key.to_owned() } else { serde_json::to_string(key).unwrap_or_else(|_| format!("{key:?}")) };
    if path.is_empty() { key } else { format!("{path}.{key}") }
}

fn problem(path: String, value: String, rule: String) -> Problem {
    Problem { path, value, rule, location: None }
}

/// Checks `node` against `schema` at `path`, pushing every problem; returns the node without
/// the keys that had one.
pub(super) fn check<N: Node>(node: &N, path: &str, schema: &Schema<N>, out: &mut Vec<Problem>) -> N {
    let Some(entries) = node.entries() else {
        let what = if path.is_empty() { "the document" } else { path };
        out.push(problem(path_or_file(path), node.describe(), format!("invalid type: {what} must be a table")));
        return N::table(Vec::new());
    };
    let mut kept = Vec::with_capacity(entries.len());
    for (key, value) in entries {
        let key_path = join(path, key);
        if !schema.fields.contains(&key) {
            out.push(problem(key_path, value.describe(), unknown_key_rule(key, schema)));
            continue;
        }
        match (schema.child)(key) {
            Some((Child::Table, sub)) => {
                if value.entries().is_some() {
                    kept.push((key.to_owned(), check(value, &key_path, &sub, out)));
                } else {
                    out.push(problem(key_path, value.describe(), format!("invalid type: must be a table ([{key}])")));
                }
            }
            Some((Child::Array { max }, sub)) => match value.items() {
                None => out.push(problem(
                    key_path,
                    value.describe(),
                    format!("invalid type: must be an array of tables ([[{key}]] entries)"),
                )),
                Some(items) if items.len() > max => out.push(problem(
                    key_path,
                    format!("{} entries", items.len()),
                    format!("at most {max} entries are allowed (a limit that keeps memory bounded)"),
                )),
                Some(items) => {
                    let cleaned =
                        items.iter().enumerate().map(|(i, item)| check(item, &format!("{key_path}[{i}]"), &sub, out));
                    kept.push((key.to_owned(), N::array(cleaned.collect())));
                }
            },
            None => {
                let single = N::table(vec![(key.to_owned(), value.clone())]);
                match (schema.accepts)(&single) {
                    Ok(()) => kept.push((key.to_owned(), value.clone())),
                    Err(message) => out.push(problem(key_path, value.describe(), type_rule(&message))),
                }
            }
        }
    }
    N::table(kept)
}

/// serde's `invalid type: string "x", expected f64` as `invalid type: expected a number, found
/// string "x"`: what is expected first, in words.
fn type_rule(message: &str) -> String {
    let words = |s: &str| match s {
        "f64" | "f32" => "a number".to_owned(),
        "u64" | "u32" | "usize" => "a whole number >= 0".to_owned(),
        "a sequence" => "an array".to_owned(),
        other => other.to_owned(),
    };
    for prefix in ["invalid type: ", "invalid value: ", "invalid length "] {
        if let Some(rest) = message.strip_prefix(prefix)
            && let Some((found, expected)) = rest.rsplit_once(", expected ")
        {
            let (kind, found) = match prefix {
                "invalid type: " => ("invalid type", found.to_owned()),
                "invalid value: " => ("invalid value", found.to_owned()),
                _ => ("invalid length", format!("length {found}")),
            };
            return format!("{kind}: expected {}, found {found}", words(expected));
        }
    }
    format!("invalid type: {message}")
}

fn path_or_file(path: &str) -> String {
    if path.is_empty() { "(file)".to_owned() } else { path.to_owned() }
}

/// `unknown field; did you mean ...?` with the nearest known key, or the list of known keys.
fn unknown_key_rule<N>(key: &str, schema: &Schema<N>) -> String {
    if let Some(near) = nearest(key, schema.fields) {
        return format!("unknown field; did you mean `{near}`?");
    }
    // A key of a sub-table written at this level (e.g. `dt` at the top instead of in [planner]).
    for field in schema.fields {
        if let Some((_, sub)) = (schema.child)(field)
            && sub.fields.contains(&key)
        {
            return format!("unknown field here; `{key}` belongs in `{field}`");
        }
    }
    format!("unknown field; known keys here: {}", schema.fields.join(", "))
}

/// The known key nearest to `key` when it is plausibly a misspelling: within two edits, or
/// within a third of its length (Damerau-Levenshtein, so a swapped pair counts as one edit).
#[must_use]
pub(super) fn nearest<'a>(key: &str, known: &[&'a str]) -> Option<&'a str> {
    let lower = key.to_ascii_lowercase();
    known
        .iter()
        .map(|k| (strsim::damerau_levenshtein(&lower, k), *k))
        .filter(|&(d, k)| d <= 2.max(k.len().max(lower.len()) / 3))
        .min_by_key(|&(d, _)| d)
        .map(|(_, k)| k)
}

/// The field names a serde-derived struct expects, obtained by asking it to deserialize from a
/// deserializer that only records the names (`deserialize_struct` receives them).
#[must_use]
pub(super) fn fields_of<T: DeserializeOwned>() -> &'static [&'static str] {
    match T::deserialize(FieldNames) {
        Err(FieldNamesError(Some(fields))) => fields,
        _ => &[],
    }
}

struct FieldNames;

#[derive(Debug)]
struct FieldNamesError(Option<&'static [&'static str]>);

impl std::fmt::Display for FieldNamesError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("field names recorded")
    }
}

impl std::error::Error for FieldNamesError {}

impl de::Error for FieldNamesError {
    fn custom<M: std::fmt::Display>(_: M) -> Self {
        Self(None)
    }
}

impl<'de> de::Deserializer<'de> for FieldNames {
    type Error = FieldNamesError;

    fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, Self::Error> {
        Err(FieldNamesError(None))
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _: &'static str,
        fields: &'static [&'static str],
        _: V,
    ) -> Result<V::Value, Self::Error> {
        Err(FieldNamesError(Some(fields)))
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf option unit
        unit_struct newtype_struct seq tuple tuple_struct map enum identifier ignored_any
    }
}

/// Shortens a rendered value for a message.
pub(super) fn shorten(mut s: String) -> String {
    const MAX: usize = 80;
    if s.len() > MAX {
        let mut cut = MAX;
        while !s.is_char_boundary(cut) {
            cut -= 1;
        }
        s.truncate(cut);
        s.push_str("...");
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn field_names_come_from_the_structs() {
        let planner = fields_of::<PlannerFile>();
        assert!(planner.contains(&"influence_distance") && planner.contains(&"dt"));
        assert!(fields_of::<ScenarioFile>().contains(&"drones"));
        assert!(fields_of::<DroneFile>().contains(&"goal"));
    }

    #[test]
    fn suggestions_are_close_and_only_close() {
        let known = fields_of::<PlannerFile>();
        assert_eq!(nearest("influence_distnace", known), Some("influence_distance"));
        assert_eq!(nearest("safety_raduis", known), Some("safety_radius"));
        assert_eq!(nearest("DT", known), Some("dt"));
        assert_eq!(nearest("colour", known), None);
    }

    #[test]
    fn odd_keys_are_quoted_so_the_path_names_them() {
        assert_eq!(join("", ""), "\"\"");
        assert_eq!(join("planner", "my key"), "planner.\"my key\"");
        assert_eq!(join("drones[0]", "a.b"), "drones[0].\"a.b\"");
        assert_eq!(join("drones[0]", "goal"), "drones[0].goal");
    }

    #[test]
    fn type_rules_read_well() {
        assert_eq!(
            type_rule("invalid type: string \"x\", expected f64"),
            "invalid type: expected a number, found string \"x\""
        );
        assert_eq!(
            type_rule("invalid value: integer `-4`, expected u64"),
            "invalid value: expected a whole number >= 0, found integer `-4`"
        );
        assert_eq!(
            type_rule("invalid length 2, expected an array of length 3"),
            "invalid length: expected an array of length 3, found length 2"
        );
        assert_eq!(type_rule("odd"), "invalid type: odd");
    }

    #[test]
    fn shorten_keeps_char_boundaries() {
        let s = shorten("é".repeat(100));
        assert!(s.ends_with("...") && s.len() <= 83);
    }
}
