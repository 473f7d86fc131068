//! Validation helpers used by every `resolve`: each failure names the file, the key path, the
//! value and what is allowed.

use super::StudyError;
use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::rc::Rc;

/// Where in the study file a value sits: the file and the dotted key path. The contexts of one
/// resolve share a record of the data files it names ([`Ctx::data_path`]), from which the run's
/// identity digests their bytes ([`DataFile`]).
#[derive(Debug, Clone)]
pub struct Ctx<'a> {
    pub file: &'a Path,
    pub key: String,
    files: Rc<RefCell<Vec<(PathBuf, PathBuf)>>>,
}

/// A data file a study read: the path as the study names it and the sha256 of its bytes (as
/// `sha256sum` prints it, so a user can check a file against a run's metadata).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DataFile {
    pub name: PathBuf,
    pub digest: String,
}

/// The sha256 (FIPS 180-4) of some bytes as 64 lowercase hex digits.
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest as _;
    sha2::Sha256::digest(bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

/// The xxHash64 of some bytes as 16 hex digits: the digest of data files and run identities
/// (a change detector, not a cryptographic hash).
pub fn digest(bytes: &[u8]) -> String {
    format!("{:016x}", twox_hash::XxHash64::oneshot(0, bytes))
}

impl DataFile {
    /// The metadata entry naming this file in a run's identity (`data_file:<name>`).
    pub fn meta_key(&self) -> String {
        format!("data_file:{}", self.name.display())
    }
}

impl<'a> Ctx<'a> {
    pub fn root(file: &'a Path) -> Self {
        Self {
            file,
            key: String::new(),
            files: Rc::default(),
        }
    }

    /// The context of a child key (`traffic` → `traffic.adtt_per_day`).
    pub fn at(&self, key: &str) -> Ctx<'a> {
        let key = if self.key.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.key)
        };
        Ctx {
            file: self.file,
            key,
            files: Rc::clone(&self.files),
        }
    }

    /// The context of an array element (`vehicle_class` → `vehicle_class[2]`).
    pub fn index(&self, i: usize) -> Ctx<'a> {
        Ctx {
            file: self.file,
            key: format!("{}[{i}]", self.key),
            files: Rc::clone(&self.files),
        }
    }

    /// A data file path given in the study, taken relative to the study's folder; the file is
    /// recorded for [`Ctx::data_files`].
    pub fn data_path(&self, relative: &Path) -> PathBuf {
        let path = if relative.is_absolute() {
            relative.to_path_buf()
        } else {
            self.file.parent().unwrap_or(Path::new(".")).join(relative)
        };
        let mut files = self.files.borrow_mut();
        if !files.iter().any(|(name, _)| name == relative) {
            files.push((relative.to_path_buf(), path.clone()));
        }
        path
    }

    /// The data files this resolve named, each with the digest of its bytes as they are now,
    /// in the order first named. A file that cannot be read again is an error naming it.
    pub fn data_files(&self) -> Result<Vec<DataFile>, StudyError> {
        self.files
            .borrow()
            .iter()
            .map(|(name, path)| {
                let bytes = std::fs::read(path).map_err(|e| {
                    self.invalid(path.display(), format!("cannot read the data file: {e}"))
                })?;
                Ok(DataFile {
                    name: name.clone(),
                    digest: sha256_hex(&bytes),
                })
            })
            .collect()
    }

    pub fn invalid(&self, value: impl std::fmt::Display, allowed: impl Into<String>) -> StudyError {
        StudyError::Invalid {
            path: self.file.to_path_buf(),
            key: self.key.clone(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }

    pub fn inconsistent(&self, message: impl Into<String>) -> StudyError {
        StudyError::Inconsistent {
            path: self.file.to_path_buf(),
            key: self.key.clone(),
            message: message.into(),
        }
    }

    pub fn data_error(&self, source: crate::input::DataError) -> StudyError {
        StudyError::DataFile {
            path: self.file.to_path_buf(),
            key: self.key.clone(),
            source: Box::new(source),
        }
    }

    /// A finite value.
    pub fn finite(&self, v: f64) -> Result<f64, StudyError> {
        self.note(|| "finite".into());
        if v.is_finite() {
            Ok(v)
        } else {
            Err(self.invalid(shown(v), "a finite number is needed"))
        }
    }

    /// A finite value > 0.
    pub fn positive(&self, v: f64) -> Result<f64, StudyError> {
        self.note(|| "> 0".into());
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(self.invalid(shown(v), "must be a finite number > 0"))
        }
    }

    /// A finite value ≥ 0.
    pub fn non_negative(&self, v: f64) -> Result<f64, StudyError> {
        self.note(|| "≥ 0".into());
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(self.invalid(shown(v), "must be a finite number ≥ 0"))
        }
    }

    /// A finite value in the closed interval [lo, hi].
    pub fn within(&self, v: f64, lo: f64, hi: f64) -> Result<f64, StudyError> {
        self.note(|| format!("{lo} to {hi}"));
        if v.is_finite() && v >= lo && v <= hi {
            Ok(v)
        } else {
            Err(self.invalid(shown(v), format!("allowed range is {lo} to {hi}")))
        }
    }

    /// An integer in the closed interval [lo, hi].
    pub fn within_int<T: PartialOrd + std::fmt::Display + Copy>(
        &self,
        v: T,
        lo: T,
        hi: T,
    ) -> Result<T, StudyError> {
        self.note(|| format!("{lo} to {hi}"));
        if v >= lo && v <= hi {
            Ok(v)
        } else {
            Err(self.invalid(v, format!("allowed range is {lo} to {hi}")))
        }
    }
}

/// A range check a resolver made: the key path and the rule (`> 0`, `≥ 0`, `finite`,
/// `0 to 1`), for the schema's test that the documented ranges are the ones applied.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Checked {
    pub key: String,
    pub rule: String,
}

thread_local! {
    static RECORD: RefCell<Option<Vec<Checked>>> = const { RefCell::new(None) };
}

/// Run `f`, recording every range check the [`Ctx`] helpers make on this thread.
pub fn record_checks<R>(f: impl FnOnce() -> R) -> (R, Vec<Checked>) {
    RECORD.with(|r| *r.borrow_mut() = Some(Vec::new()));
    let out = f();
    let checks = RECORD.with(|r| r.borrow_mut().take()).unwrap_or_default();
    (out, checks)
}

impl Ctx<'_> {
    /// Record a check when [`record_checks`] is on (a no-op otherwise).
    fn note(&self, rule: impl FnOnce() -> String) {
        RECORD.with(|r| {
            if let Some(list) = r.borrow_mut().as_mut() {
                list.push(Checked {
                    key: self.key.clone(),
                    rule: rule(),
                });
            }
        });
    }
}

/// A number as a message shows it: in exponent form when very large or small (`1e300`, not
/// three hundred digits).
fn shown(v: f64) -> String {
    if v.is_finite() && v != 0.0 && !(1e-6..1e9).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        v.to_string()
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn numbers_in_messages_stay_short() {
        assert_eq!(super::shown(1e300), "1e300");
        assert_eq!(super::shown(-2.5e-9), "-2.5e-9");
        assert_eq!(super::shown(0.25), "0.25");
        assert_eq!(super::shown(150.0), "150");
        assert_eq!(super::shown(f64::NAN), "NaN");
    }

    /// FIPS 180-2 Appendix B.1: the sha256 of "abc".
    #[test]
    fn sha256_of_abc_is_the_standard_example() {
        assert_eq!(
            super::sha256_hex(b"abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
    }
}
