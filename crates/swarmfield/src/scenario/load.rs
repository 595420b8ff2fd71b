//! Reading scenario text: TOML or JSON, chosen by extension, with every problem located.
//!
//! Three passes, so that one run of `validate` reports everything:
//! 1. parse into a generic tree (a syntax error stops here, with its line and column);
//! 2. when the tree does not decode into a [`ScenarioFile`] at once, the structural pass of
//!    [`super::keys`] lists every unknown key (with the nearest known one) and every wrong type,
//!    and drops them;
//! 3. the semantic checks of [`super::validate`] run on what is left.
//!
//! Problems are then given the line and column of their key and sorted by position.

use super::keys::{self, Node};
use super::overrides::{self, Applied, Override, covers};
use super::tree::{self, LineIndex, TomlNode};
use super::{Scenario, ScenarioFile, validate};
use crate::error::{Error, Location, Problem, Result};
use std::io::Read;
use std::path::Path;

/// Scenario files larger than this are rejected before they are read into memory.
pub const MAX_FILE_BYTES: u64 = 64 * 1024 * 1024;

/// Scenario file formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// TOML (`.toml`).
    Toml,
    /// JSON (`.json`), the same structure as TOML.
    Json,
}

impl Format {
    /// Format for a path's extension, if supported.
    ///
    /// ```
    /// use swarmfield::scenario::Format;
    /// assert_eq!(Format::from_path("a/b.JSON".as_ref()), Some(Format::Json));
    /// assert_eq!(Format::from_path("a/b.yaml".as_ref()), None);
    /// ```
    #[must_use]
    pub fn from_path(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "toml" => Some(Self::Toml),
            "json" => Some(Self::Json),
            _ => None,
        }
    }
}

fn too_large(source_name: &str, size: String) -> Error {
    Error::Invalid {
        source_name: source_name.to_owned(),
        problems: vec![Problem {
            path: "(file)".into(),
            value: size,
            rule: format!("scenario files are limited to {} MiB ({MAX_FILE_BYTES} bytes)", MAX_FILE_BYTES >> 20),
            location: None,
        }],
    }
}

pub(super) fn from_path(path: &Path, overrides: &[Override]) -> Result<Scenario> {
    let name = path.display().to_string();
    let io = |source| Error::Io { path: name.clone(), source };
    // What the path is comes first: a missing file or a folder is not a question of extension.
    if std::fs::metadata(path).map_err(io)?.is_dir() {
        return Err(io(std::io::Error::new(
            std::io::ErrorKind::IsADirectory,
            "is a folder, not a scenario file (give a .toml or .json file)",
        )));
    }
    let format = Format::from_path(path).ok_or_else(|| Error::UnsupportedFormat {
        path: name.clone(),
        extension: path.extension().map_or_else(String::new, |e| e.to_string_lossy().into_owned()),
    })?;
    let file = std::fs::File::open(path).map_err(io)?;
    if let Ok(meta) = file.metadata()
        && meta.len() > MAX_FILE_BYTES
    {
        return Err(too_large(&name, format!("{} bytes", meta.len())));
    }
    // `take` also bounds what is read from a file that grows, or from a pipe.
    let mut bytes = Vec::new();
    file.take(MAX_FILE_BYTES + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(too_large(&name, format!("more than {MAX_FILE_BYTES} bytes")));
    }
    let text = String::from_utf8(bytes).map_err(|e| {
        let bytes = e.as_bytes();
        let valid = e.utf8_error().valid_up_to();
        Error::Parse {
            source_name: name.clone(),
            location: Location::from_offset(std::str::from_utf8(&bytes[..valid]).unwrap_or(""), valid),
            message: "the file is not valid UTF-8 text".into(),
        }
    })?;
    from_text(&text, format, &name, overrides)
}

/// Parses `text`, applies the overrides and validates the result, reporting every problem with
/// its location.
pub(super) fn from_text(text: &str, format: Format, source_name: &str, overrides: &[Override]) -> Result<Scenario> {
    if text.len() as u64 > MAX_FILE_BYTES {
        return Err(too_large(source_name, format!("{} bytes", text.len())));
    }
    let lines = LineIndex::new(text);
    match format {
        Format::Toml => {
            // Before the document, so that the values parsed from them live as long as it does.
            let sources = overrides::toml_sources(overrides);
            let root = toml::de::DeTable::parse(text).map_err(|e| {
                let location = e.span().map_or(Location { line: 1, column: 1 }, |s| lines.location(s.start));
                Error::Parse {
                    source_name: source_name.to_owned(),
                    location,
                    message: with_source_line(e.message().trim(), text, location),
                }
            })?;
            let mut root: TomlNode<'_> = toml::Spanned::new(root.span(), toml::de::DeValue::Table(root.into_inner()));
            let mut early = Vec::new();
            let values = overrides::toml_values(overrides, &sources);
            let applied = overrides::apply(&mut root, overrides, values, &mut early);
            checked(&root, source_name, early, &applied, |paths| {
                paths.iter().map(|p| tree::toml_offset(&root, p).map(|o| lines.location(o))).collect()
            })
        }
        Format::Json => {
            let mut root: serde_json::Value = serde_json::from_str(text).map_err(|e| {
                let location = Location { line: e.line().max(1), column: e.column().max(1) };
                Error::Parse {
                    source_name: source_name.to_owned(),
                    location,
                    message: with_source_line(&e.to_string(), text, location),
                }
            })?;
            let mut early = Vec::new();
            let values = overrides::json_values(overrides, &overrides::toml_sources(overrides));
            let applied = overrides::apply(&mut root, overrides, values, &mut early);
            checked(&root, source_name, early, &applied, |paths| {
                let offsets = tree::json_offsets(text, paths);
                paths.iter().map(|p| tree::lookup(&offsets, p).map(|o| lines.location(o))).collect()
            })
        }
    }
}

/// The parser's message followed by the offending source line.
fn with_source_line(message: &str, text: &str, location: Location) -> String {
    match text.lines().nth(location.line.saturating_sub(1)) {
        Some(line) if !line.trim().is_empty() => {
            let shown: String = line.chars().take(200).collect();
            format!("{message}\n  {} | {}", location.line, shown.trim_end())
        }
        _ => message.to_owned(),
    }
}

/// Validates an in-memory file with overrides: the file as a JSON document, then the same passes
/// as a file's text, without locations.
pub(super) fn from_file(file: &ScenarioFile, source_name: &str, overrides: &[Override]) -> Result<Scenario> {
    if overrides.is_empty() {
        return validate::validate(file, source_name);
    }
    // JSON has no NaN or infinity (they become null): when the document does not decode back to
    // the same file, the plain validation names the value that does not convert.
    let document = serde_json::to_value(file).ok().filter(|v| v.decode::<ScenarioFile>().as_ref() == Ok(file));
    let Some(mut root) = document else {
        validate::validate(file, source_name)?;
        return Err(Error::Invalid {
            source_name: source_name.to_owned(),
            problems: vec![Problem {
                path: "(file)".into(),
                value: String::new(),
                rule: "cannot apply the overrides: the scenario does not convert to a document".into(),
                location: None,
            }],
        });
    };
    let mut early = Vec::new();
    let values = overrides::json_values(overrides, &overrides::toml_sources(overrides));
    let applied = overrides::apply(&mut root, overrides, values, &mut early);
    checked(&root, source_name, early, &applied, |paths| vec![None; paths.len()])
}

/// Passes 2 and 3 on a parsed tree; `locate` maps key paths to locations. `early` are the
/// problems of overrides that could not be applied; `applied` says which paths came from the
/// ones that were.
fn checked<N: Node>(
    root: &N,
    source_name: &str,
    early: Vec<Problem>,
    applied: &Applied,
    locate: impl FnOnce(&[&str]) -> Vec<Option<Location>>,
) -> Result<Scenario> {
    let mut problems = Vec::new();
    let fast = if keys::over_limit(root) { Err(String::new()) } else { root.decode::<ScenarioFile>() };
    let file = match fast {
        Ok(file) => Some(file),
        Err(first) => {
            let cleaned = keys::check(root, "", &keys::root(), &mut problems);
            match cleaned.decode::<ScenarioFile>() {
                Ok(file) => Some(file),
                Err(e) => {
                    // Not expected: the structural pass drops every key that fails to decode.
                    problems.push(Problem {
                        path: "(file)".into(),
                        value: String::new(),
                        rule: if problems.is_empty() { first } else { e },
                        location: None,
                    });
                    None
                }
            }
        }
    };
    if let Some(file) = file {
        match validate::validate(&file, source_name) {
            Ok(scenario) if problems.is_empty() && early.is_empty() => return Ok(scenario),
            Ok(_) => {}
            Err(Error::Invalid { problems: semantic, .. }) => {
                // A key the structural pass already reported (and dropped) may look missing now.
                let structural: Vec<String> = problems.iter().map(|p| p.path.clone()).collect();
                problems.extend(semantic.into_iter().filter(|p| !structural.iter().any(|s| covers(s, &p.path))));
            }
            Err(other) => return Err(other),
        }
    }
    let paths: Vec<&str> = problems.iter().map(|p| p.path.as_str()).collect();
    let locations = locate(&paths);
    for (p, loc) in problems.iter_mut().zip(locations) {
        p.location = p.location.or(loc);
    }
    applied.relabel(&mut problems);
    problems.extend(early);
    // By position in the file; problems without one (whole-file rules) last.
    problems.sort_by_key(|p| p.location.map_or((usize::MAX, usize::MAX), |l| (l.line, l.column)));
    Err(Error::Invalid { source_name: source_name.to_owned(), problems })
}
