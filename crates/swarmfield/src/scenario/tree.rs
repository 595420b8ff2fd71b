//! The two document trees (TOML with spans, JSON) behind one [`Node`] interface, and where in
//! the text a key path such as `drones[3].goal` is.
//!
//! TOML keeps byte spans of every key and value, so a path is found by walking the tree. JSON's
//! parser keeps none; once a JSON text has parsed, a small scanner walks the text itself and
//! records the byte offset of each path asked for. Offsets become 1-based line and column
//! (in characters) through [`LineIndex`]. A path that cannot be found (a missing key) is
//! located at its deepest existing parent.

use super::keys::{Node, shorten};
use crate::error::Location;
use serde::de::{DeserializeOwned, IntoDeserializer};
use std::borrow::Cow;
use std::collections::{HashMap, HashSet};
use toml::Spanned;
use toml::de::{DeArray, DeTable, DeValue};

/// A TOML value with its span.
pub(super) type TomlNode<'i> = Spanned<DeValue<'i>>;

impl Node for TomlNode<'_> {
    fn entries(&self) -> Option<Vec<(&str, &Self)>> {
        match self.get_ref() {
            DeValue::Table(t) => Some(t.iter().map(|(k, v)| (k.get_ref().as_ref(), v)).collect()),
            _ => None,
        }
    }

    fn items(&self) -> Option<&[Self]> {
        match self.get_ref() {
            DeValue::Array(a) => Some(a),
            _ => None,
        }
    }

    fn entry_mut(&mut self, key: &str) -> Option<&mut Self> {
        match self.get_mut() {
            DeValue::Table(t) => t.get_mut(key),
            _ => None,
        }
    }

    fn item_mut(&mut self, i: usize) -> Option<&mut Self> {
        match self.get_mut() {
            DeValue::Array(a) => a.get_mut(i),
            _ => None,
        }
    }

    fn insert(&mut self, key: &str, value: Self) -> bool {
        let DeValue::Table(t) = self.get_mut() else { return false };
        match t.get_mut(key) {
            Some(old) => *old = value,
            None => {
                t.insert(Spanned::new(0..0, Cow::Owned(key.to_owned())), value);
            }
        }
        true
    }

    fn table(entries: Vec<(String, Self)>) -> Self {
        let mut t = DeTable::new();
        for (k, v) in entries {
            t.insert(Spanned::new(0..0, Cow::Owned(k)), v);
        }
        Spanned::new(0..0, DeValue::Table(t))
    }

    fn array(items: Vec<Self>) -> Self {
        let mut a = DeArray::new();
        for item in items {
            a.push(item);
        }
        Spanned::new(0..0, DeValue::Array(a))
    }

    fn describe(&self) -> String {
        shorten(describe_toml(self.get_ref()))
    }

    fn decode<T: DeserializeOwned>(&self) -> Result<T, String> {
        T::deserialize(self.clone().into_deserializer()).map_err(|e| e.message().trim().to_owned())
    }
}

fn describe_toml(v: &DeValue<'_>) -> String {
    match v {
        DeValue::String(s) => format!("{s:?}"),
        DeValue::Integer(i) => i.as_str().to_owned(),
        DeValue::Float(f) => f.as_str().to_owned(),
        DeValue::Boolean(b) => b.to_string(),
        DeValue::Datetime(d) => d.to_string(),
        DeValue::Array(a) => {
            let parts: Vec<String> = a.iter().take(8).map(|x| describe_toml(x.get_ref())).collect();
            let more = if a.len() > 8 { ", ..." } else { "" };
            format!("[{}{more}]", parts.join(", "))
        }
        DeValue::Table(t) => format!("(a table of {} key(s))", t.len()),
    }
}

impl Node for serde_json::Value {
    fn entries(&self) -> Option<Vec<(&str, &Self)>> {
        self.as_object().map(|m| m.iter().map(|(k, v)| (k.as_str(), v)).collect())
    }

    fn items(&self) -> Option<&[Self]> {
        self.as_array().map(Vec::as_slice)
    }

    fn entry_mut(&mut self, key: &str) -> Option<&mut Self> {
        self.as_object_mut()?.get_mut(key)
    }

    fn item_mut(&mut self, i: usize) -> Option<&mut Self> {
        self.as_array_mut()?.get_mut(i)
    }

    fn insert(&mut self, key: &str, value: Self) -> bool {
        let Some(map) = self.as_object_mut() else { return false };
        map.insert(key.to_owned(), value);
        true
    }

    fn table(entries: Vec<(String, Self)>) -> Self {
        Self::Object(entries.into_iter().collect())
    }

    fn array(items: Vec<Self>) -> Self {
        Self::Array(items)
    }

    fn describe(&self) -> String {
        shorten(self.to_string())
    }

    fn decode<T: DeserializeOwned>(&self) -> Result<T, String> {
        T::deserialize(self).map_err(|e| e.to_string())
    }
}

/// One step of a key path.
#[derive(Debug, PartialEq)]
pub(super) enum Segment {
    Key(String),
    Index(usize),
}

/// Splits `drones[3].goal` into `drones`, `3`, `goal`; a quoted key (`planner."a.b"`, see
/// [`super::keys::join`]) is one segment.
pub(super) fn segments(path: &str) -> Vec<Segment> {
    let mut out = Vec::new();
    let bytes = path.as_bytes();
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b'.' => i += 1,
            b'[' => {
                let end = path[i..].find(']').map_or(path.len(), |e| i + e);
                if let Ok(n) = path[i + 1..end].parse() {
                    out.push(Segment::Index(n));
                }
                i = end + 1;
            }
            b'"' => {
                let mut end = i + 1;
                while end < bytes.len() && bytes[end] != b'"' {
                    end += if bytes[end] == b'\\' { 2 } else { 1 };
                }
                let end = end.min(bytes.len().saturating_sub(1));
                let raw = path.get(i..=end).unwrap_or("");
                out.push(Segment::Key(serde_json::from_str(raw).unwrap_or_default()));
                i = end + 1;
            }
            _ => {
                let end = path[i..].find(['.', '[']).map_or(path.len(), |e| i + e);
                out.push(Segment::Key(path[i..end].to_owned()));
                i = end;
            }
        }
    }
    out
}

/// Byte offset of `path` (or of its deepest existing parent) in a TOML document: the key's
/// position for a table entry, the value's for an array item.
pub(super) fn toml_offset(root: &TomlNode<'_>, path: &str) -> Option<usize> {
    let mut node = root;
    let mut found = None;
    for seg in segments(path) {
        match (seg, node.get_ref()) {
            (Segment::Key(key), DeValue::Table(t)) => {
                let Some((k, v)) = t.iter().find(|(k, _)| k.get_ref().as_ref() == key) else { break };
                // Keys of tables built by the structural pass have no span (0..0).
                found = Some(if k.span().end > 0 { k.span().start } else { v.span().start });
                node = v;
            }
            (Segment::Index(i), DeValue::Array(a)) => {
                let Some(item) = a.get(i) else { break };
                found = Some(item.span().start);
                node = item;
            }
            _ => break,
        }
    }
    found
}

/// Byte offsets of the wanted paths (and of all their parents) in a JSON text that parsed.
pub(super) fn json_offsets(text: &str, paths: &[&str]) -> HashMap<String, usize> {
    let mut wanted = HashSet::new();
    for p in paths {
        let mut cut = p.len();
        loop {
            wanted.insert(p[..cut].to_owned());
            match p[..cut].rfind(['.', '[']) {
                Some(i) => cut = i,
                None => break,
            }
        }
    }
    let mut scan = JsonScan { bytes: text.as_bytes(), text, at: 0, wanted, out: HashMap::new() };
    scan.value("", 0);
    scan.out
}

/// Byte offset of `path` or of its deepest parent in the result of [`json_offsets`].
pub(super) fn lookup(offsets: &HashMap<String, usize>, path: &str) -> Option<usize> {
    let mut cut = path.len();
    loop {
        if let Some(&o) = offsets.get(&path[..cut]) {
            return Some(o);
        }
        cut = path[..cut].rfind(['.', '['])?;
    }
}

struct JsonScan<'a> {
    bytes: &'a [u8],
    text: &'a str,
    at: usize,
    wanted: HashSet<String>,
    out: HashMap<String, usize>,
}

impl JsonScan<'_> {
    fn peek(&self) -> Option<u8> {
        self.bytes.get(self.at).copied()
    }

    fn skip_ws(&mut self) {
        while self.peek().is_some_and(|b| b.is_ascii_whitespace()) {
            self.at += 1;
        }
    }

    fn record(&mut self, path: &str, offset: usize) {
        if self.wanted.contains(path) {
            self.out.insert(path.to_owned(), offset);
        }
    }

    /// Skips one value; records the offsets of wanted keys inside it. `depth` is bounded by
    /// serde_json's own recursion limit, since the text already parsed.
    fn value(&mut self, path: &str, depth: usize) {
        self.skip_ws();
        match self.peek() {
            Some(b'{') if depth < 256 => {
                self.at += 1;
                loop {
                    self.skip_ws();
                    match self.peek() {
                        Some(b'"') => {}
                        Some(b'}') | None => break,
                        Some(_) => {
                            self.at += 1;
                            continue;
                        }
                    }
                    let start = self.at;
                    let key = self.string();
                    let key_path = super::keys::join(path, &key);
                    self.record(&key_path, start);
                    self.skip_ws();
                    if self.peek() == Some(b':') {
                        self.at += 1;
                    }
                    self.value(&key_path, depth + 1);
                    self.skip_ws();
                    if self.peek() == Some(b',') {
                        self.at += 1;
                    }
                }
                self.at += 1;
            }
            Some(b'[') if depth < 256 => {
                self.at += 1;
                let mut n = 0usize;
                loop {
                    self.skip_ws();
                    if matches!(self.peek(), Some(b']') | None) {
                        break;
                    }
                    let item_path = format!("{path}[{n}]");
                    self.record(&item_path, self.at);
                    let before = self.at;
                    self.value(&item_path, depth + 1);
                    self.skip_ws();
                    // Past the comma; or past one byte, so that the scan always progresses.
                    if self.peek() == Some(b',') || self.at == before {
                        self.at += 1;
                    }
                    n += 1;
                }
                self.at += 1;
            }
            Some(b'"') => {
                let _ = self.string();
            }
            _ => {
                while self.peek().is_some_and(|b| !matches!(b, b',' | b'}' | b']') && !b.is_ascii_whitespace()) {
                    self.at += 1;
                }
            }
        }
    }

    /// Reads a string starting at its opening quote; returns it unescaped.
    fn string(&mut self) -> String {
        let start = self.at;
        self.at += 1;
        while let Some(b) = self.peek() {
            self.at += 1;
            match b {
                b'\\' => self.at += 1,
                b'"' => break,
                _ => {}
            }
        }
        let raw = self.text.get(start..self.at.min(self.text.len())).unwrap_or("");
        serde_json::from_str(raw).unwrap_or_else(|_| raw.trim_matches('"').to_owned())
    }
}

/// Byte offsets to 1-based line and column, with one pass over the text to find line starts.
pub(super) struct LineIndex<'a> {
    text: &'a str,
    starts: Vec<usize>,
}

impl<'a> LineIndex<'a> {
    pub(super) fn new(text: &'a str) -> Self {
        let starts = std::iter::once(0).chain(text.match_indices('\n').map(|(i, _)| i + 1)).collect();
        Self { text, starts }
    }

    pub(super) fn location(&self, offset: usize) -> Location {
        let offset = offset.min(self.text.len());
        let line = self.starts.partition_point(|&s| s <= offset).max(1);
        let start = self.starts[line - 1];
        let column = self.text.get(start..offset).map_or(offset - start, |s| s.chars().count()) + 1;
        Location { line, column }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_split_into_segments() {
        let key = |k: &str| Segment::Key(k.to_owned());
        assert_eq!(segments("drones[3].goal"), vec![key("drones"), Segment::Index(3), key("goal")]);
        assert_eq!(segments("a[1][2]"), vec![key("a"), Segment::Index(1), Segment::Index(2)]);
        assert_eq!(segments(r#"planner."x.[y\"".z"#), vec![key("planner"), key("x.[y\""), key("z")]);
        assert_eq!(segments(r#""""#), vec![key("")]);
        assert_eq!(segments(r#"a."unterminated"#), vec![key("a"), key("")]);
    }

    #[test]
    fn json_paths_are_located() {
        let text = "{\n  \"drones\": [\n    {\"start\": [0, 0, 0]},\n    {\"goal\": [1, 2, 3], \"i\\\"d\": 1}\n  ]\n}";
        let odd = super::super::keys::join("drones[1]", "i\"d");
        let offsets = json_offsets(text, &["drones[1].goal", &odd, "drones[0].start[2]"]);
        let index = LineIndex::new(text);
        let at = |p: &str| index.location(lookup(&offsets, p).unwrap());
        assert_eq!(at("drones[1].goal"), Location { line: 4, column: 6 });
        assert_eq!(at(&odd), Location { line: 4, column: 25 });
        assert_eq!(at("drones[0].start[2]"), Location { line: 3, column: 22 });
        // A missing key falls back to its parent.
        assert_eq!(at("drones[0].goal"), Location { line: 3, column: 5 });
    }

    #[test]
    fn toml_paths_are_located() {
        let text = "[planner]\ndt = 0.1\n\n[[drones]]\nstart = [0, 0, 0]\n\n[[drones]]\n  goal = [1, 2, 3]\n";
        let root = DeTable::parse(text).unwrap();
        let root: TomlNode<'_> = Spanned::new(root.span(), DeValue::Table(root.into_inner()));
        let index = LineIndex::new(text);
        let at = |p: &str| toml_offset(&root, p).map(|o| index.location(o));
        assert_eq!(at("planner.dt"), Some(Location { line: 2, column: 1 }));
        assert_eq!(at("drones[1].goal"), Some(Location { line: 8, column: 3 }));
        assert_eq!(at("drones[0].goal").map(|l| l.line), Some(4).or(at("drones[0]").map(|l| l.line)));
    }

    #[test]
    fn line_index_counts_characters() {
        let index = LineIndex::new("é = 1\nab");
        assert_eq!(index.location(3), Location { line: 1, column: 3 });
        assert_eq!(index.location(7), Location { line: 2, column: 1 });
        assert_eq!(index.location(999), Location { line: 2, column: 3 });
    }
}
