//! The study schema as data: every table and key a study file may hold, with unit, type,
//! default, allowed range, meaning and the source of the default ([`keys::TABLES`]).
//!
//! One source of truth, checked against the code from both sides: each table names the raw
//! type that reads it ([`Table::probe`]), and a test asks serde for that type's field list,
//! so a field the table misses (or a key the parser does not know) fails the test; another
//! test resolves the shipped studies recording every range check the resolvers make
//! ([`super::check::record_checks`]) and compares each with the documented range.
//! `docs/STUDY.md` holds [`markdown`] between markers (a test fails when it is stale:
//! `STORMLIFE_BLESS=1 cargo test --release --test cli schema_doc` rewrites it), and
//! `stormlife check --explain KEY` prints one entry ([`explain`]).

mod keys;

pub use keys::TABLES;

/// One table of the study file (`[traffic]`, `[[bridge.model.frame]]`, ...).
pub struct Table {
    /// Where the table sits, as dotted paths; `[]` marks an array of tables. A table type used
    /// in several places (a material, a section) lists them all.
    pub at: &'static [&'static str],
    /// What the table describes.
    pub meaning: &'static str,
    /// Its keys, in the order of the raw type's fields.
    pub keys: &'static [Key],
    /// The deserialiser's answer to a table holding one unknown key: serde's list of the
    /// fields of the raw type that reads this table (for the coverage test).
    pub probe: fn() -> String,
}

/// One key of a table.
pub struct Key {
    pub name: &'static str,
    /// SI unit (the key's suffix says the same), or "" for a pure number or a word.
    pub unit: &'static str,
    /// TOML type: number, integer, string, boolean, path, array of ..., table, scalar (a
    /// number or a distribution table).
    pub kind: &'static str,
    /// "required", or the default the resolver applies when the key is absent.
    pub default: &'static str,
    /// Allowed values or range ("" when any value of the type is taken).
    pub range: &'static str,
    pub meaning: &'static str,
    /// Where the default (or the model behind the key) comes from.
    pub source: &'static str,
}

/// The serde error of `T` read from a table holding only the key `__probe__` (an unknown key
/// sorts first, so serde names it before any missing field).
fn probe<T: serde::de::DeserializeOwned>() -> String {
    match toml::from_str::<T>("__probe__ = 0\n") {
        Ok(_) => String::new(),
        Err(e) => e.to_string(),
    }
}

/// Every documented key as (dotted path with `[]` for arrays of tables, table, key).
pub fn entries() -> impl Iterator<Item = (String, &'static Table, &'static Key)> {
    TABLES.iter().flat_map(|t| {
        t.at.iter().flat_map(move |at| {
            t.keys.iter().map(move |k| {
                let path = if at.is_empty() {
                    k.name.to_string()
                } else {
                    format!("{at}.{}", k.name)
                };
                (path, t, k)
            })
        })
    })
}

/// A key as a user writes it (`vehicles.lane[1].share`, `vehicles.lane.0.share`,
/// `[bridge.model.frame]`) in the schema's form (`vehicles.lane[].share`), array indices
/// dropped.
fn normalised(key: &str) -> String {
    let key = key.trim().trim_matches(|c| c == '[' || c == ']');
    key.split('.')
        .filter(|part| !part.is_empty() && !part.chars().all(|c| c.is_ascii_digit()))
        .map(|part| part.split('[').next().unwrap_or(part))
        .collect::<Vec<_>>()
        .join(".")
}

fn plain(path: &str) -> String {
    path.replace("[]", "")
}

/// The entry of one key (or of one table, with its keys), as `check --explain` prints it;
/// for an unknown key, the documented keys closest to it (edit distance on the dotted path,
/// and keys whose last part is the same).
pub fn explain(key: &str) -> Result<String, Vec<String>> {
    let wanted = normalised(key);
    if let Some((path, table, k)) = entries().find(|(p, _, _)| plain(p) == wanted) {
        let mut out = format!("{path}\n");
        let mut field = |name: &str, value: &str| {
            if !value.is_empty() {
                out.push_str(&format!("  {name:<8} {value}\n"));
            }
        };
        field("type", k.kind);
        field("unit", k.unit);
        field("default", k.default);
        field("allowed", k.range);
        field("meaning", k.meaning);
        field("source", k.source);
        field("in", table.meaning);
        if let Some(sub) = table_at(&path) {
            out.push_str(&format!("  keys     {}\n", key_names(sub)));
        }
        return Ok(out);
    }
    if wanted.is_empty() {
        return Ok(format!(
            "(top level)\n  keys     {}\n",
            key_names(&TABLES[0])
        ));
    }
    let last = wanted.rsplit('.').next().unwrap_or(&wanted);
    let mut scored: Vec<(f64, String)> = entries()
        .map(|(p, _, k)| {
            let p = plain(&p);
            let mut score = strsim::normalized_damerau_levenshtein(&p, &wanted);
            if k.name == last {
                score += 0.5;
            }
            (score, p)
        })
        .collect();
    scored.sort_by(|a, b| b.0.total_cmp(&a.0).then_with(|| a.1.cmp(&b.1)));
    scored.dedup_by(|a, b| a.1 == b.1);
    Err(scored.into_iter().take(5).map(|(_, p)| p).collect())
}

/// The table that sits at a documented path, if the path names a table.
pub fn table_at(path: &str) -> Option<&'static Table> {
    let with_array = format!("{path}[]");
    TABLES
        .iter()
        .find(|t| t.at.iter().any(|a| *a == path || *a == with_array))
}

fn key_names(table: &Table) -> String {
    table
        .keys
        .iter()
        .map(|k| k.name)
        .collect::<Vec<_>>()
        .join(", ")
}

/// The header of a table as a study file writes it: `[traffic]`, `[[bridge.model.frame]]`.
fn header(at: &str) -> String {
    if at.is_empty() {
        "top level".into()
    } else if let Some(array) = at.strip_suffix("[]") {
        format!("`[[{}]]`", array.replace("[]", ""))
    } else {
        format!("`[{}]`", at.replace("[]", ""))
    }
}

fn cell(text: &str) -> String {
    if text.is_empty() {
        "—".into()
    } else {
        text.replace('|', "\\|").replace('\n', " ")
    }
}

/// The reference part of `docs/STUDY.md`: one section per table, one row per key.
pub fn markdown() -> String {
    let mut out = String::from(
        "<!-- Generated from src/study/schema (stormlife check --schema); edit the table there. -->\n",
    );
    for table in TABLES {
        let headers: Vec<String> = table.at.iter().map(|a| header(a)).collect();
        // A scalar's table is written inline at its key (`speed_mps = { … }`), not as a section.
        let scalar =
            entries().any(|(p, _, k)| k.kind == "scalar" && table.at.contains(&p.as_str()));
        if scalar {
            let keys: Vec<String> = table.at.iter().map(|a| format!("`{a}`")).collect();
            out.push_str(&format!("\n### Scalars: {}\n\n", keys.join(", ")));
        } else {
            out.push_str(&format!("\n### {}\n\n", headers.join(", ")));
        }
        if !table.meaning.is_empty() {
            out.push_str(&format!("{}\n\n", table.meaning));
        }
        out.push_str("| key | type | unit | default | allowed | meaning | source |\n");
        out.push_str("|---|---|---|---|---|---|---|\n");
        for k in table.keys {
            out.push_str(&format!(
                "| `{}` | {} | {} | {} | {} | {} | {} |\n",
                k.name,
                cell(k.kind),
                cell(k.unit),
                cell(k.default),
                cell(k.range),
                cell(k.meaning),
                cell(k.source)
            ));
        }
    }
    out
}

/// The markers around the generated part of `docs/STUDY.md`.
pub const BEGIN: &str = "<!-- schema:begin -->";
pub const END: &str = "<!-- schema:end -->";

/// `doc` with the text between [`BEGIN`] and [`END`] replaced by [`markdown`]; `None` when
/// the markers are missing.
pub fn with_markdown(doc: &str) -> Option<String> {
    let start = doc.find(BEGIN)? + BEGIN.len();
    let end = start + doc[start..].find(END)?;
    Some(format!("{}\n{}{}", &doc[..start], markdown(), &doc[end..]))
}
