//! Study files: TOML → raw schema (serde, unknown keys rejected) → resolve → typed [`Plan`].
//!
//! * Raw types mirror the file: unit-suffixed keys (`service_life_y`, `thickness_mm`), every
//!   struct `#[serde(deny_unknown_fields)]`, optional sections as `Option`.
//! * `resolve` is the only code that fails on user input. Its errors ([`StudyError`]) name the
//!   file, the key path (`traffic.adtt_per_day`), the value and what is allowed.
//! * Resolved types hold validated values in SI units and model choices as enums.
//!
//! Relative data-file paths in a study are resolved against the study file's folder.

pub mod aero;
pub mod bridge;
pub mod check;
pub mod fields;
pub mod lifecycle;
pub mod physics;
pub mod plan;
mod raw;
pub mod scalar;
pub mod vehicles;

pub use self::check::Ctx;
pub use self::plan::{Overrides, Plan};
pub use self::raw::RawStudy;

use std::path::{Path, PathBuf};

/// The study schema this build reads.
pub const STUDY_SCHEMA_VERSION: u32 = 1;

/// A study file that cannot be read, parsed or resolved (exit status 2).
#[derive(Debug, thiserror::Error)]
pub enum StudyError {
    #[error("cannot read study {path}: {source}")]
    Unreadable {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: {key}: {message}")]
    Parse {
        path: PathBuf,
        key: String,
        message: String,
    },
    #[error("{path}: {key} = {value}: {allowed}")]
    Invalid {
        path: PathBuf,
        key: String,
        value: String,
        allowed: String,
    },
    #[error("{path}: {key}: {message}")]
    Inconsistent {
        path: PathBuf,
        key: String,
        message: String,
    },
    #[error("{path}: {key}: {source}")]
    DataFile {
        path: PathBuf,
        key: String,
        /// Boxed: keeps `StudyError` under clippy's `result_large_err` threshold.
        #[source]
        source: Box<crate::input::DataError>,
    },
}

/// Read and parse a study file into its raw schema, naming the key path of any error. A study
/// that `extends` another is composed first ([`compose`]); the text returned is then the
/// composed study, so that the output metadata holds everything the run used.
pub fn load_raw(path: &Path) -> Result<(RawStudy, String), StudyError> {
    let text = compose(path, 0)?;
    let raw = parse_raw(path, &text)?;
    Ok((raw, text))
}

/// Longest chain of `extends`.
pub const MAX_EXTENDS_DEPTH: usize = 8;

/// A companion study: `extends = "base.toml"` (relative to this file's folder) takes every
/// section of the base; `remove = ["hurricanes", "wind.everyday"]` deletes tables or keys of
/// the base by their dotted paths (each must exist: a misspelt name is an error, never a
/// silent no-op); then this file's tables are merged in, key by key (tables recursively,
/// values and arrays replacing the base's). Data-file paths resolve against the folder of the
/// file being run, so a companion lives next to its base. A study without `extends` is read
/// as written (its text is returned unchanged).
pub fn compose(path: &Path, depth: usize) -> Result<String, StudyError> {
    let text = std::fs::read_to_string(path).map_err(|source| StudyError::Unreadable {
        path: path.to_path_buf(),
        source,
    })?;
    let parse_error = |key: &str, message: String| StudyError::Parse {
        path: path.to_path_buf(),
        key: key.into(),
        message,
    };
    let mut table: toml::Table =
        toml::from_str(&text).map_err(|e| parse_error("(file)", one_line(&e.to_string())))?;
    let Some(base) = table.remove("extends") else {
        if table.contains_key("remove") {
            return Err(parse_error(
                "remove",
                "`remove` needs `extends` (it deletes parts of the study extended)".into(),
            ));
        }
        return Ok(text);
    };
    let invalid = |key: &str, value: String, allowed: &str| StudyError::Invalid {
        path: path.to_path_buf(),
        key: key.into(),
        value,
        allowed: allowed.into(),
    };
    let Some(base_name) = base.as_str() else {
        return Err(invalid(
            "extends",
            base.to_string(),
            "the path of the study extended, a string",
        ));
    };
    if depth >= MAX_EXTENDS_DEPTH {
        return Err(invalid(
            "extends",
            format!("\"{base_name}\""),
            "at most 8 studies deep (is there a cycle?)",
        ));
    }
    let base_path = path.parent().unwrap_or(Path::new(".")).join(base_name);
    let base_text = compose(&base_path, depth + 1)?;
    let mut composed: toml::Table = toml::from_str(&base_text).map_err(|e| StudyError::Parse {
        path: base_path.clone(),
        key: "(file)".into(),
        message: one_line(&e.to_string()),
    })?;
    if let Some(list) = table.remove("remove") {
        let names: Vec<&str> = list
            .as_array()
            .map(|a| a.iter().filter_map(toml::Value::as_str).collect())
            .filter(|v: &Vec<&str>| v.len() == list.as_array().map_or(0, Vec::len))
            .ok_or_else(|| {
                invalid(
                    "remove",
                    list.to_string(),
                    "a list of dotted names of tables or keys, e.g. [\"hurricanes\", \"wind.everyday\"]",
                )
            })?;
        for name in names {
            if !remove_path(&mut composed, name) {
                return Err(invalid(
                    "remove",
                    format!("\"{name}\""),
                    &format!("not a table or key of {}", base_path.display()),
                ));
            }
        }
    }
    merge_tables(&mut composed, table);
    toml::to_string(&composed).map_err(|e| parse_error("(composed study)", e.to_string()))
}

/// Delete the table or key at a dotted path; false if there is none.
fn remove_path(table: &mut toml::Table, dotted: &str) -> bool {
    match dotted.split_once('.') {
        None => table.remove(dotted).is_some(),
        Some((head, rest)) => table
            .get_mut(head)
            .and_then(toml::Value::as_table_mut)
            .is_some_and(|t| remove_path(t, rest)),
    }
}

/// Merge `over` into `base`: tables recursively, anything else replaced.
fn merge_tables(base: &mut toml::Table, over: toml::Table) {
    for (key, value) in over {
        match (base.get_mut(&key), value) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge_tables(b, o),
            (_, v) => {
                base.insert(key, v);
            }
        }
    }
}

/// Parse study text (for tests and for `check` on a string).
pub fn parse_raw(path: &Path, text: &str) -> Result<RawStudy, StudyError> {
    let de = toml::Deserializer::parse(text).map_err(|e| StudyError::Parse {
        path: path.to_path_buf(),
        key: "(file)".into(),
        message: one_line(&e.to_string()),
    })?;
    let raw: RawStudy = serde_path_to_error::deserialize(de).map_err(|e| {
        let key = e.path().to_string();
        StudyError::Parse {
            path: path.to_path_buf(),
            key: if key == "." {
                "(top level)".into()
            } else {
                key
            },
            message: one_line(&e.into_inner().to_string()),
        }
    })?;
    if raw.schema_version != STUDY_SCHEMA_VERSION {
        return Err(StudyError::Invalid {
            path: path.to_path_buf(),
            key: "schema_version".into(),
            value: raw.schema_version.to_string(),
            allowed: format!("this build reads schema_version = {STUDY_SCHEMA_VERSION}"),
        });
    }
    Ok(raw)
}

/// toml's messages span several lines with a source excerpt; keep the message, drop the art.
fn one_line(message: &str) -> String {
    let lines: Vec<&str> = message
        .lines()
        .map(str::trim)
        .filter(|l| {
            let excerpt = l
                .trim_start_matches(|c: char| c.is_ascii_digit())
                .trim_start()
                .starts_with('|');
            !l.is_empty() && !excerpt && !l.chars().all(|c| c == '^' || c == ' ')
        })
        .collect();
    lines.join("; ")
}

/// Rainflow options from a study's `residue` ("half_cycles" | "repeat") and `gate_mpa` keys.
pub fn rainflow_options(
    residue: Option<&str>,
    gate_mpa: Option<f64>,
    ctx: &Ctx,
) -> Result<crate::fatigue::rainflow::Options, StudyError> {
    use crate::fatigue::rainflow::{Options, Residue};
    let residue = match residue {
        None | Some("half_cycles") => Residue::HalfCycles,
        Some("repeat") => Residue::Repeat,
        Some(other) => {
            return Err(ctx.at("residue").invalid(
                format!("\"{other}\""),
                "allowed: \"half_cycles\", \"repeat\"",
            ));
        }
    };
    let gate = match gate_mpa {
        Some(g) => ctx.at("gate_mpa").non_negative(g)?,
        None => 0.0,
    };
    Ok(Options { residue, gate })
}
