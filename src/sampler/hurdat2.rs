//! The NHC Atlantic hurricane database HURDAT2 (Landsea & Franklin 2013, Mon. Wea. Rev. 141,
//! 3576–3592; field layout from the NHC's "HURDAT2 format" description): a strict parser and
//! the copy the crate ships (`data/hurdat2/`, revision of 27 February 2026, see its README).
//!
//! * A storm is a header line `AL092021,                IDA,     40,` (basin `AL`, number 09,
//!   season 2021; name; number of data lines) followed by exactly that many data lines.
//! * A data line has 21 comma-separated fields: date `YYYYMMDD`, time `hhmm` (UTC), record
//!   identifier (blank or one of `C G I L P R S T W`; `L` = landfall), status (`HU TS TD EX SS SD
//!   LO WV DB`), latitude `28.0N`, longitude `94.8W` (west negative here), maximum sustained wind
//!   (kt, 1-min, 10 m), minimum central pressure (mb), 34/50/64-kt wind radii in the NE, SE, SW,
//!   NW quadrants (nmi), radius of maximum wind (nmi). Files of the older 20-field layout (no
//!   radius of maximum wind) and a trailing comma are accepted.
//! * Missing values are `-999` (`-99` for some maximum winds) and become `None`.
//! * Strict: every header's count must match its data lines; a record's date must lie in the
//!   storm's season or the next calendar year (storms that cross 31 December); the times of a
//!   storm's records increase strictly. Any other content is a [`Hurdat2Error`] naming the line
//!   number (1-based) and the field.
//!
//! The parser takes text; reading a file given by path is `crate::input::read_hurdat2`.

use std::fmt;
use std::io::Read as _;

/// File name of the shipped NHC revision (the compressed copy adds `.zst`).
pub const SHIPPED_FILE_NAME: &str = "hurdat2-1851-2025-02272026.txt";

/// sha256 of the uncompressed shipped text, as published in `data/hurdat2/README.md`.
pub const SHIPPED_SHA256: &str = "1b9b0c7beed5b4505838658b1d30e159fc84330c60891a58cfcf43ae55c37202";

/// Size of the uncompressed shipped text (bytes).
pub const SHIPPED_BYTES: usize = 7_082_381;

/// The shipped copy, zstd level 19.
static SHIPPED_ZST: &[u8] = include_bytes!("../../data/hurdat2/hurdat2-1851-2025-02272026.txt.zst");

/// Nautical mile (m), exact by definition (international nautical mile, 1929).
pub const NMI_M: f64 = 1852.0;

/// A HURDAT2 text that cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum Hurdat2Error {
    /// A field that is not what the format allows.
    #[error("line {line}: {field} `{value}`: {expected}")]
    Field {
        line: usize,
        field: &'static str,
        value: String,
        expected: String,
    },
    /// A line with the wrong number of comma-separated fields.
    #[error("line {line}: {found} fields; a HURDAT2 {kind} line has {expected}")]
    FieldCount {
        line: usize,
        kind: &'static str,
        found: usize,
        expected: &'static str,
    },
    /// A header that announces more data lines than follow it.
    #[error(
        "line {line}: storm {id} (header at line {header_line}) announces {announced} records but only {found} follow"
    )]
    Truncated {
        line: usize,
        header_line: usize,
        id: String,
        announced: usize,
        found: usize,
    },
    /// A data line after a storm's announced records.
    #[error(
        "line {line}: a data line after the {announced} records that storm {id} (header at line {header_line}) announces"
    )]
    Overlong {
        line: usize,
        header_line: usize,
        id: String,
        announced: usize,
    },
    /// A blank line before the end of the text.
    #[error("line {line}: a blank line inside the record (allowed only at the end)")]
    Blank { line: usize },
    /// Text with no storm at all.
    #[error("no HURDAT2 storm header in the text")]
    Empty,
    /// The embedded copy cannot be decompressed (a build problem, not the user's input).
    #[error("the shipped HURDAT2 copy {SHIPPED_FILE_NAME}.zst cannot be decompressed: {0}")]
    Shipped(#[source] std::io::Error),
}

impl Hurdat2Error {
    /// True for errors in the text (exit status 2); false for a broken shipped copy.
    pub fn is_bad_input(&self) -> bool {
        !matches!(self, Self::Shipped(_))
    }
}

/// System status of a record (NHC "HURDAT2 format").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Status {
    /// `HU`: tropical cyclone of hurricane intensity (≥ 64 kt).
    Hurricane,
    /// `TS`: tropical cyclone of tropical storm intensity (34–63 kt).
    TropicalStorm,
    /// `TD`: tropical cyclone of tropical depression intensity (< 34 kt).
    TropicalDepression,
    /// `EX`: extratropical cyclone.
    Extratropical,
    /// `SS`: subtropical cyclone of subtropical storm intensity (≥ 34 kt).
    SubtropicalStorm,
    /// `SD`: subtropical cyclone of subtropical depression intensity (< 34 kt).
    SubtropicalDepression,
    /// `LO`: a low that is neither tropical, subtropical nor extratropical.
    Low,
    /// `WV`: tropical wave.
    Wave,
    /// `DB`: disturbance.
    Disturbance,
}

impl Status {
    const ALL: [Self; 9] = [
        Self::Hurricane,
        Self::TropicalStorm,
        Self::TropicalDepression,
        Self::Extratropical,
        Self::SubtropicalStorm,
        Self::SubtropicalDepression,
        Self::Low,
        Self::Wave,
        Self::Disturbance,
    ];

    /// The two-letter HURDAT2 code.
    pub fn code(self) -> &'static str {
        match self {
            Self::Hurricane => "HU",
            Self::TropicalStorm => "TS",
            Self::TropicalDepression => "TD",
            Self::Extratropical => "EX",
            Self::SubtropicalStorm => "SS",
            Self::SubtropicalDepression => "SD",
            Self::Low => "LO",
            Self::Wave => "WV",
            Self::Disturbance => "DB",
        }
    }

    pub fn from_code(code: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.code() == code)
    }
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.code())
    }
}

/// A UTC date and time to the minute (proleptic Gregorian calendar).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct DateTime {
    pub year: i32,
    pub month: u8,
    pub day: u8,
    pub hour: u8,
    pub minute: u8,
}

impl DateTime {
    /// Seconds since 1970-01-01T00:00Z (negative before), from the day number of
    /// [`days_from_civil`].
    pub fn epoch_s(&self) -> i64 {
        days_from_civil(self.year.into(), self.month.into(), self.day.into()) * 86_400
            + i64::from(self.hour) * 3600
            + i64::from(self.minute) * 60
    }

    /// Hours since 1970-01-01T00:00Z.
    pub fn epoch_h(&self) -> f64 {
        self.epoch_s() as f64 / 3600.0
    }

    /// The date and time of `epoch_s` seconds since 1970-01-01T00:00Z, rounded down to the
    /// minute (inverse of [`DateTime::epoch_s`] via [`civil_from_days`]).
    pub fn from_epoch_s(epoch_s: i64) -> Self {
        let days = epoch_s.div_euclid(86_400);
        let rest = epoch_s.rem_euclid(86_400);
        let (year, month, day) = civil_from_days(days);
        Self {
            year: year as i32,
            month: month as u8,
            day: day as u8,
            hour: (rest / 3600) as u8,
            minute: (rest % 3600 / 60) as u8,
        }
    }
}

impl fmt::Display for DateTime {
    /// ISO 8601, `2005-08-29T11:10Z`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{:04}-{:02}-{:02}T{:02}:{:02}Z",
            self.year, self.month, self.day, self.hour, self.minute
        )
    }
}

/// Days from 1970-01-01 to the proleptic Gregorian date `y-m-d` (H. Hinnant, "chrono-Compatible
/// Low-Level Date Algorithms", `days_from_civil`).
pub fn days_from_civil(y: i64, m: i64, d: i64) -> i64 {
    let y = if m <= 2 { y - 1 } else { y };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let mp = (m + 9) % 12;
    let doy = (153 * mp + 2) / 5 + d - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

/// The proleptic Gregorian date of day `z` since 1970-01-01 (Hinnant, `civil_from_days`).
pub fn civil_from_days(z: i64) -> (i64, i64, i64) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    (yoe + era * 400 + i64::from(m <= 2), m, d)
}

fn days_in_month(year: i32, month: u8) -> u8 {
    match month {
        4 | 6 | 9 | 11 => 30,
        2 if (year % 4 == 0 && year % 100 != 0) || year % 400 == 0 => 29,
        2 => 28,
        _ => 31,
    }
}

/// Wind radii (nmi) of one threshold in the NE, SE, SW, NW quadrants.
pub type QuadrantRadii = [Option<f64>; 4];

/// One fix of a storm's track.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    pub time: DateTime,
    /// Record identifier; `Some('L')` is a landfall.
    pub identifier: Option<char>,
    pub status: Status,
    /// Latitude (degrees, north positive).
    pub lat_deg: f64,
    /// Longitude (degrees, east positive: west longitudes are negative).
    pub lon_deg: f64,
    /// Maximum sustained 1-min wind at 10 m (kt).
    pub max_wind_kt: Option<f64>,
    /// Minimum central pressure (mb = hPa).
    pub min_pressure_mb: Option<f64>,
    /// Radii of 34-, 50- and 64-kt winds (nmi); 0 where the wind does not reach the threshold.
    pub radii_34_nmi: QuadrantRadii,
    pub radii_50_nmi: QuadrantRadii,
    pub radii_64_nmi: QuadrantRadii,
    /// Radius of maximum wind (nmi), field 21: from 2021 on and in some reanalysed records.
    pub rmax_nmi: Option<f64>,
}

impl Record {
    pub fn is_landfall(&self) -> bool {
        self.identifier == Some('L')
    }
}

/// One storm: its header and its fixes in time order.
#[derive(Debug, Clone, PartialEq)]
pub struct Storm {
    /// ATCF identifier, e.g. `AL092021`.
    pub id: String,
    /// Name as the NHC writes it (`IDA`, `UNNAMED`).
    pub name: String,
    /// Season (the year in the identifier).
    pub year: i32,
    pub records: Vec<Record>,
}

/// Parse a whole HURDAT2 text (strict; see the module doc).
pub fn parse(text: &str) -> Result<Vec<Storm>, Hurdat2Error> {
    let mut lines = text
        .split('\n')
        .map(|l| l.strip_suffix('\r').unwrap_or(l))
        .enumerate()
        .map(|(i, l)| (i + 1, l))
        .peekable();
    let mut storms = Vec::new();
    while let Some((line, text)) = lines.next() {
        if text.trim().is_empty() {
            // Blank lines are allowed only at the end of the text.
            if let Some(&(next, _)) = lines.peek().filter(|(_, l)| !l.trim().is_empty()) {
                return Err(Hurdat2Error::Blank { line: next - 1 });
            }
            continue;
        }
        let (id, name, year, announced) = parse_header(line, text, storms.last())?;
        let mut records = Vec::with_capacity(announced);
        for found in 0..announced {
            match lines.peek() {
                Some(&(l, t)) if !t.trim().is_empty() && !looks_like_header(t) => {
                    lines.next();
                    let record = parse_record(l, t, year)?;
                    if let Some(prev) = records.last().map(|r: &Record| r.time)
                        && record.time <= prev
                    {
                        return Err(Hurdat2Error::Field {
                            line: l,
                            field: "date and time",
                            value: record.time.to_string(),
                            expected: format!("later than the storm's previous record ({prev})"),
                        });
                    }
                    records.push(record);
                }
                other => {
                    return Err(Hurdat2Error::Truncated {
                        line: other.map_or(line + found + 1, |&(l, _)| l),
                        header_line: line,
                        id,
                        announced,
                        found,
                    });
                }
            }
        }
        storms.push(Storm {
            id,
            name,
            year,
            records,
        });
    }
    if storms.is_empty() {
        return Err(Hurdat2Error::Empty);
    }
    Ok(storms)
}

/// Decompress and parse the shipped copy (about 0.4 MB embedded, 7.1 MB of text).
pub fn shipped() -> Result<Vec<Storm>, Hurdat2Error> {
    parse(&shipped_text()?)
}

/// The uncompressed shipped text.
pub fn shipped_text() -> Result<String, Hurdat2Error> {
    let mut text = String::with_capacity(SHIPPED_BYTES);
    zstd::stream::read::Decoder::new(SHIPPED_ZST)
        .and_then(|mut d| d.read_to_string(&mut text))
        .map_err(Hurdat2Error::Shipped)?;
    Ok(text)
}

/// Comma-separated fields, trimmed; one trailing empty field (a trailing comma) dropped.
fn fields(text: &str) -> Vec<&str> {
    let mut f: Vec<&str> = text.split(',').map(str::trim).collect();
    if f.len() > 1 && f.last().is_some_and(|s| s.is_empty()) {
        f.pop();
    }
    f
}

/// A header starts with two letters (the basin); a data line with the date's digits.
fn looks_like_header(text: &str) -> bool {
    text.trim_start()
        .chars()
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic())
}

fn bad(line: usize, field: &'static str, value: &str, expected: impl Into<String>) -> Hurdat2Error {
    Hurdat2Error::Field {
        line,
        field,
        value: value.to_string(),
        expected: expected.into(),
    }
}

fn parse_header(
    line: usize,
    text: &str,
    previous: Option<&Storm>,
) -> Result<(String, String, i32, usize), Hurdat2Error> {
    if !looks_like_header(text) {
        let data_line = text.trim_start().starts_with(|c: char| c.is_ascii_digit());
        return Err(match previous.filter(|_| data_line) {
            Some(p) => Hurdat2Error::Overlong {
                line,
                header_line: line - p.records.len() - 1,
                id: p.id.clone(),
                announced: p.records.len(),
            },
            None => bad(
                line,
                "header",
                text.trim(),
                "a storm header such as `AL092021, IDA, 40,`",
            ),
        });
    }
    let f = fields(text);
    if f.len() != 3 {
        return Err(Hurdat2Error::FieldCount {
            line,
            kind: "header",
            found: f.len(),
            expected: "3 (identifier, name, number of records)",
        });
    }
    let id = f[0];
    let b = id.as_bytes();
    let valid_id = b.len() == 8
        && b[..2].iter().all(u8::is_ascii_uppercase)
        && b[2..].iter().all(u8::is_ascii_digit);
    if !valid_id {
        return Err(bad(
            line,
            "storm identifier",
            id,
            "basin, number and season, e.g. AL092021",
        ));
    }
    let year: i32 = id[4..]
        .parse()
        .map_err(|_| bad(line, "storm identifier", id, "a four-digit season"))?;
    if f[1].is_empty() {
        return Err(bad(line, "name", f[1], "a name (UNNAMED if none)"));
    }
    let count: usize = f[2]
        .parse()
        .ok()
        .filter(|&n| n > 0)
        .ok_or_else(|| bad(line, "number of records", f[2], "an integer ≥ 1"))?;
    Ok((id.to_string(), f[1].to_string(), year, count))
}

fn parse_record(line: usize, text: &str, season: i32) -> Result<Record, Hurdat2Error> {
    let f = fields(text);
    if f.len() != 21 && f.len() != 20 {
        return Err(Hurdat2Error::FieldCount {
            line,
            kind: "data",
            found: f.len(),
            expected: "21 (20 in files before the radius of maximum wind)",
        });
    }
    let time = parse_time(line, f[0], f[1], season)?;
    let identifier = match f[2] {
        "" => None,
        s if s.len() == 1 && "CGILPRSTW".contains(s) => s.chars().next(),
        s => {
            return Err(bad(
                line,
                "record identifier",
                s,
                "blank or one of C, G, I, L, P, R, S, T, W",
            ));
        }
    };
    let status = Status::from_code(f[3]).ok_or_else(|| {
        bad(
            line,
            "status",
            f[3],
            "one of HU, TS, TD, EX, SS, SD, LO, WV, DB",
        )
    })?;
    let lat_deg = parse_coordinate(line, "latitude", f[4], 'N', 'S', 90.0)?;
    let lon_deg = parse_coordinate(line, "longitude", f[5], 'E', 'W', 180.0)?;
    let max_wind_kt = parse_value(line, "maximum wind", f[6], &[-99, -999], 0.0, 300.0)?;
    let min_pressure_mb = parse_value(line, "minimum pressure", f[7], &[-999], 800.0, 1100.0)?;
    let mut radii = [[None; 4]; 3];
    const RADII: [[&str; 4]; 3] = [
        [
            "34-kt radius NE",
            "34-kt radius SE",
            "34-kt radius SW",
            "34-kt radius NW",
        ],
        [
            "50-kt radius NE",
            "50-kt radius SE",
            "50-kt radius SW",
            "50-kt radius NW",
        ],
        [
            "64-kt radius NE",
            "64-kt radius SE",
            "64-kt radius SW",
            "64-kt radius NW",
        ],
    ];
    for (k, threshold) in radii.iter_mut().enumerate() {
        for (q, r) in threshold.iter_mut().enumerate() {
            *r = parse_value(line, RADII[k][q], f[8 + 4 * k + q], &[-999], 0.0, 2000.0)?;
        }
    }
    let rmax_nmi = match f.get(20) {
        Some(s) => parse_value(line, "radius of maximum wind", s, &[-999], 0.0, 500.0)?,
        None => None,
    };
    Ok(Record {
        time,
        identifier,
        status,
        lat_deg,
        lon_deg,
        max_wind_kt,
        min_pressure_mb,
        radii_34_nmi: radii[0],
        radii_50_nmi: radii[1],
        radii_64_nmi: radii[2],
        rmax_nmi,
    })
}

fn digits(s: &str, n: usize) -> bool {
    s.len() == n && s.bytes().all(|b| b.is_ascii_digit())
}

fn parse_time(line: usize, date: &str, time: &str, season: i32) -> Result<DateTime, Hurdat2Error> {
    if !digits(date, 8) {
        return Err(bad(line, "date", date, "YYYYMMDD"));
    }
    // Eight ASCII digits: the slices parse.
    let year: i32 = date[..4].parse().unwrap_or_default();
    let month: u8 = date[4..6].parse().unwrap_or_default();
    let day: u8 = date[6..].parse().unwrap_or_default();
    if !(1..=12).contains(&month) || day == 0 || day > days_in_month(year, month) {
        return Err(bad(line, "date", date, "a calendar date YYYYMMDD"));
    }
    if year != season && year != season + 1 {
        return Err(bad(
            line,
            "date",
            date,
            format!(
                "a date in the storm's season {season} or in {} (storms crossing 31 December)",
                season + 1
            ),
        ));
    }
    if !digits(time, 4) {
        return Err(bad(line, "time", time, "hhmm (UTC)"));
    }
    let hour: u8 = time[..2].parse().unwrap_or_default();
    let minute: u8 = time[2..].parse().unwrap_or_default();
    if hour > 23 || minute > 59 {
        return Err(bad(line, "time", time, "hhmm with hh 00–23 and mm 00–59"));
    }
    Ok(DateTime {
        year,
        month,
        day,
        hour,
        minute,
    })
}

/// `28.0N` → 28.0, `94.8W` → −94.8 (the hemisphere letter last, magnitude ≤ `max`).
fn parse_coordinate(
    line: usize,
    field: &'static str,
    s: &str,
    positive: char,
    negative: char,
    max: f64,
) -> Result<f64, Hurdat2Error> {
    let expected = || format!("degrees to 0.1 with {positive} or {negative}, at most {max}°");
    let (number, sign) = match s.chars().last() {
        Some(c) if c == positive => (&s[..s.len() - 1], 1.0),
        Some(c) if c == negative => (&s[..s.len() - 1], -1.0),
        _ => return Err(bad(line, field, s, expected())),
    };
    let numeric = !number.is_empty() && number.bytes().all(|b| b.is_ascii_digit() || b == b'.');
    match number.parse::<f64>() {
        Ok(v) if numeric && v <= max => Ok(sign * v),
        _ => Err(bad(line, field, s, expected())),
    }
}

/// An integer field: one of the `missing` sentinels → `None`, else a value in [lo, hi].
fn parse_value(
    line: usize,
    field: &'static str,
    s: &str,
    missing: &[i64],
    lo: f64,
    hi: f64,
) -> Result<Option<f64>, Hurdat2Error> {
    let sentinels = missing
        .iter()
        .map(i64::to_string)
        .collect::<Vec<_>>()
        .join(" or ");
    match s.parse::<i64>() {
        Ok(v) if missing.contains(&v) => Ok(None),
        Ok(v) if (lo..=hi).contains(&(v as f64)) => Ok(Some(v as f64)),
        _ => Err(bad(
            line,
            field,
            s,
            format!("an integer from {lo} to {hi}, or {sentinels} for missing"),
        )),
    }
}

#[cfg(test)]
mod tests {
    //! The shipped copy against the facts of `data/hurdat2/README.md` (sha256, storm and record
    //! counts, seasons) and NHC landfall values read off the raw file; the parser's strictness on
    //! small hand-made texts.
    use super::*;
    use sha2::{Digest, Sha256};
    use std::sync::OnceLock;

    fn storms() -> &'static [Storm] {
        static STORMS: OnceLock<Vec<Storm>> = OnceLock::new();
        STORMS.get_or_init(|| shipped().unwrap())
    }

    fn storm(id: &str) -> &'static Storm {
        storms().iter().find(|s| s.id == id).unwrap()
    }

    /// The landfall of `id` at `time` (yyyymmdd, hhmm) with its NHC values.
    fn landfall(id: &str, date: (i32, u8, u8), hm: (u8, u8)) -> &'static Record {
        let time = DateTime {
            year: date.0,
            month: date.1,
            day: date.2,
            hour: hm.0,
            minute: hm.1,
        };
        let r = storm(id).records.iter().find(|r| r.time == time).unwrap();
        assert!(r.is_landfall(), "{id} {time}");
        assert_eq!(r.status, Status::Hurricane);
        r
    }

    // README of data/hurdat2: sha256 of the uncompressed text; size 7,082,381 bytes.
    #[test]
    fn shipped_copy_sha256_matches_readme() {
        let text = shipped_text().unwrap();
        assert_eq!(text.len(), SHIPPED_BYTES);
        let digest = Sha256::digest(text.as_bytes());
        let hex: String = digest.iter().map(|b| format!("{b:02x}")).collect();
        assert_eq!(hex, SHIPPED_SHA256);
        let readme = include_str!("../../data/hurdat2/README.md");
        assert!(readme.contains(SHIPPED_SHA256));
    }

    // README: 2,004 storms, 55,605 records, the 175 seasons 1851–2025 all present.
    #[test]
    fn shipped_copy_counts_and_seasons() {
        let s = storms();
        assert_eq!(s.len(), 2004);
        assert_eq!(s.iter().map(|s| s.records.len()).sum::<usize>(), 55_605);
        let seasons: std::collections::BTreeSet<i32> = s.iter().map(|s| s.year).collect();
        assert_eq!(seasons.len(), 175);
        assert!(seasons.iter().copied().eq(1851..=2025));
        // The first line of the file: AL011851, UNNAMED, 14 records, first fix 28.0N 94.8W 80 kt.
        assert_eq!(
            (s[0].id.as_str(), s[0].name.as_str()),
            ("AL011851", "UNNAMED")
        );
        assert_eq!(s[0].records.len(), 14);
        let r = &s[0].records[0];
        assert_eq!(
            (r.lat_deg, r.lon_deg, r.max_wind_kt),
            (28.0, -94.8, Some(80.0))
        );
        assert_eq!(r.min_pressure_mb, None);
    }

    // NHC values in the raw file (grep of hurdat2-1851-2025-02272026.txt), as the README of
    // ../shared lists them: Louisiana landfalls of Katrina (Buras), Ida (Port Fourchon), Andrew,
    // Laura and Betsy.
    #[test]
    fn shipped_copy_louisiana_landfalls() {
        let k = landfall("AL122005", (2005, 8, 29), (11, 10));
        assert_eq!(storm("AL122005").name, "KATRINA");
        assert_eq!((k.lat_deg, k.lon_deg), (29.3, -89.6));
        assert_eq!(
            (k.max_wind_kt, k.min_pressure_mb),
            (Some(110.0), Some(920.0))
        );
        assert_eq!(k.rmax_nmi, Some(20.0));

        let i = landfall("AL092021", (2021, 8, 29), (16, 55));
        assert_eq!(storm("AL092021").name, "IDA");
        assert_eq!(storm("AL092021").records.len(), 40);
        assert_eq!((i.lat_deg, i.lon_deg), (29.1, -90.2));
        assert_eq!(
            (i.max_wind_kt, i.min_pressure_mb),
            (Some(130.0), Some(931.0))
        );
        assert_eq!(i.rmax_nmi, Some(10.0));
        assert_eq!(
            i.radii_34_nmi,
            [Some(130.0), Some(110.0), Some(80.0), Some(110.0)]
        );
        assert_eq!(
            i.radii_64_nmi,
            [Some(45.0), Some(35.0), Some(20.0), Some(30.0)]
        );

        let a = landfall("AL041992", (1992, 8, 26), (8, 30));
        assert_eq!(storm("AL041992").name, "ANDREW");
        assert_eq!((a.lat_deg, a.lon_deg), (29.6, -91.5));
        assert_eq!(
            (a.max_wind_kt, a.min_pressure_mb),
            (Some(100.0), Some(956.0))
        );

        let l = landfall("AL132020", (2020, 8, 27), (6, 0));
        assert_eq!(storm("AL132020").name, "LAURA");
        assert_eq!((l.lat_deg, l.lon_deg), (29.8, -93.3));
        assert_eq!(
            (l.max_wind_kt, l.min_pressure_mb),
            (Some(130.0), Some(939.0))
        );

        let b = landfall("AL031965", (1965, 9, 10), (4, 0));
        assert_eq!(storm("AL031965").name, "BETSY");
        assert_eq!((b.lat_deg, b.lon_deg), (29.2, -90.1));
        assert_eq!(
            (b.max_wind_kt, b.min_pressure_mb),
            (Some(115.0), Some(946.0))
        );
    }

    const HEADER: &str = "AL092021,                IDA,      2,";
    const FIX1: &str = "20210826, 1200,  , TD, 16.5N,  78.9W,  30, 1006,    0,    0,    0,    0,    0,    0,    0,    0,    0,    0,    0,    0,   60";
    const FIX2: &str = "20210826, 1800,  , TS, 17.4N,  79.5W,  35, 1006,   60,    0,    0,    0,    0,    0,    0,    0,    0,    0,    0,    0,   50";

    // Ida's first two fixes (raw file): all fields read, −999 → None in the older layout too.
    #[test]
    fn two_fixes_parse_with_all_fields() {
        let s = parse(&format!("{HEADER}\n{FIX1}\n{FIX2}\n")).unwrap();
        assert_eq!(s.len(), 1);
        let r = &s[0].records[1];
        assert_eq!(r.status, Status::TropicalStorm);
        assert_eq!(r.identifier, None);
        assert_eq!(r.radii_34_nmi[0], Some(60.0));
        assert_eq!(r.rmax_nmi, Some(50.0));
        assert_eq!(r.time.to_string(), "2021-08-26T18:00Z");
        // The 20-field layout (before 2022) with a trailing comma: no R_max.
        let old = "20210826, 1800,  , TS, 17.4N,  79.5W,  35, -999, -999, -999, -999, -999, -999, -999, -999, -999, -999, -999, -999, -999,";
        let s = parse(&format!("{HEADER}\n{FIX1}\n{old}")).unwrap();
        assert_eq!(s[0].records[1].rmax_nmi, None);
        assert_eq!(s[0].records[1].min_pressure_mb, None);
    }

    // A header announcing 3 records with 2 following, then the next storm: error at line 4.
    #[test]
    fn truncated_storm_names_its_lines() {
        let header3 = HEADER.replace("2,", "3,");
        let text = format!("{header3}\n{FIX1}\n{FIX2}\n{HEADER}\n{FIX1}\n{FIX2}");
        let e = parse(&text).unwrap_err();
        assert!(
            matches!(
                e,
                Hurdat2Error::Truncated {
                    line: 4,
                    header_line: 1,
                    announced: 3,
                    found: 2,
                    ..
                }
            ),
            "{e:?}"
        );
        assert!(e.to_string().starts_with("line 4: storm AL092021"), "{e}");
        // Truncated by the end of the text.
        let e = parse(&format!("{header3}\n{FIX1}\n{FIX2}")).unwrap_err();
        assert!(
            matches!(e, Hurdat2Error::Truncated { line: 4, .. }),
            "{e:?}"
        );
        // One data line too many.
        let header1 = HEADER.replace("2,", "1,");
        let e = parse(&format!("{header1}\n{FIX1}\n{FIX2}")).unwrap_err();
        assert!(
            matches!(
                e,
                Hurdat2Error::Overlong {
                    line: 3,
                    header_line: 1,
                    ..
                }
            ),
            "{e:?}"
        );
    }

    // A latitude without its hemisphere, or beyond 90°: error naming the line and the field.
    #[test]
    fn malformed_latitude_names_line_and_field() {
        for lat in ["16.5", "16.5X", "N", "96.5N", "1x.5N"] {
            let fix = FIX2.replace("17.4N", lat);
            let e = parse(&format!("{HEADER}\n{FIX1}\n{fix}")).unwrap_err();
            match &e {
                Hurdat2Error::Field {
                    line, field, value, ..
                } => {
                    assert_eq!((*line, *field, value.as_str()), (3, "latitude", lat));
                }
                other => panic!("{other:?}"),
            }
            assert!(e.to_string().starts_with("line 3: latitude"), "{e}");
        }
    }

    // Other fields: each bad value is named with its line.
    #[test]
    fn bad_fields_are_named() {
        let cases = [
            (FIX2.replace("20210826", "20211326"), "date"),
            (FIX2.replace("20210826", "20190826"), "date"),
            (FIX2.replace("1800", "1860"), "time"),
            (FIX2.replace(" TS,", " XX,"), "status"),
            (FIX2.replace("  ,", " Q,"), "record identifier"),
            (FIX2.replace("79.5W", "79.5N"), "longitude"),
            (FIX2.replace("  35,", " -35,"), "maximum wind"),
            (FIX2.replace("1006", "10x6"), "minimum pressure"),
            (FIX2.replace("   50", "  -50"), "radius of maximum wind"),
            (FIX2.replace("1800", "1200"), "date and time"),
        ];
        for (fix, field) in cases {
            let e = parse(&format!("{HEADER}\n{FIX1}\n{fix}")).unwrap_err();
            assert!(
                matches!(&e, Hurdat2Error::Field { line: 3, field: f, .. } if *f == field),
                "{field}: {e:?}"
            );
        }
        let e = parse(&format!("{HEADER}\n{FIX1}\n{FIX2}, 7")).unwrap_err();
        assert!(
            matches!(
                e,
                Hurdat2Error::FieldCount {
                    line: 3,
                    found: 22,
                    ..
                }
            ),
            "{e:?}"
        );
        let e = parse(&format!("AL09202, IDA, 2,\n{FIX1}\n{FIX2}")).unwrap_err();
        assert!(
            matches!(
                e,
                Hurdat2Error::Field {
                    line: 1,
                    field: "storm identifier",
                    ..
                }
            ),
            "{e:?}"
        );
        assert!(matches!(parse("\n\n"), Err(Hurdat2Error::Empty)));
        let e = parse(&format!("{HEADER}\n{FIX1}\n\n{FIX2}")).unwrap_err();
        assert!(
            matches!(e, Hurdat2Error::Truncated { line: 3, .. }),
            "{e:?}"
        );
    }

    // Hinnant's day numbers: 1970-01-01 is day 0, 2000-03-01 day 11017 (published example
    // values), and the inverse round-trips across 1851–2100 including 29 February.
    #[test]
    fn civil_day_numbers_hinnant() {
        assert_eq!(days_from_civil(1970, 1, 1), 0);
        assert_eq!(days_from_civil(2000, 3, 1), 11_017);
        assert_eq!(days_from_civil(1969, 12, 31), -1);
        for z in (days_from_civil(1851, 1, 1)..days_from_civil(2100, 1, 1)).step_by(7) {
            let (y, m, d) = civil_from_days(z);
            assert_eq!(days_from_civil(y, m, d), z);
        }
        let t = DateTime {
            year: 1852,
            month: 2,
            day: 29,
            hour: 18,
            minute: 45,
        };
        assert_eq!(DateTime::from_epoch_s(t.epoch_s()), t);
    }
}
