//! The everyday damage library cached on disk (issue #6), keyed by the hash of everything its
//! samples depend on, so that a second run of a study, or of a study that differs only in what
//! the library does not see (realisations, traffic volume, resistance, corrosion, S-N curves,
//! the hurricane hazard), skips the library's simulations.
//!
//! **Key**: xxHash64 of the cache format, the crate version, the library's seed (`[library]
//! seed`, else the run's, `--seed` included), the service life (road levels), the study's
//! detail names in order, and the resolved inputs the library's simulations read, as the
//! resolve typed them (their `Debug` text, so that formatting, comments, key order and a
//! default written out do not change the key): of the scene plan the bridge model, the local
//! deck details, `[aero]`, `[site]`, `[wind]`, `[road]`, `[vehicles]`, the approach length and
//! the wander; the `[library]` settings (their seed given as above); and the storm traffic
//! thresholds (the traffic states of the wind bins); with the adaptive filling (`[library]
//! target_cov` > 0), also what its sample counts depend on: the service life's mean crossings
//! per road level, its everyday hours and the details' reference S-N curves (so a study that
//! changes its traffic volume or a curve gets a library filled for it); and the sha256 of the
//! bytes of every data file the resolve read. Not in the key, so that sweeps of them reuse one
//! library: realisations, the traffic volume (without the filling), resistance, corrosion,
//! S-N curves (without the filling), the hurricane hazard and the study's name.
//!
//! **Content**: the key, a label (the study's name and the library's seed) and the simulated
//! samples of every cell ([`Samples`]), in that order, in postcard's binary form (f64 as its 8
//! little-endian bytes, integers and lengths as varints: the numbers read back are the bits
//! written, so a library reduced from the cache is identical to a freshly simulated one)
//! compressed with zstd (level 3). The label is the file's prefix, so `cache list` reads it
//! without decoding the samples. A file that does not read, or whose key or shape does not
//! match, is ignored and replaced, and the run says so. Writes are atomic (temporary file,
//! then rename).
//!
//! **Housekeeping** (issue #19): a library read from the cache has its modification time set
//! to now, so the files' times say when each was last used; after storing a library, a run
//! removes the least recently used others until the folder's libraries fit its size cap
//! (`run --library-cache-max-mb`, default [`DEFAULT_MAX_MB`]). `stormlife cache list|clean`
//! shows and removes them ([`entries`], [`remove_older_than`]).
//!
//! **Deck panels** (issue #18): the same folder holds the influence surfaces of a study's
//! orthotropic deck panel (`deckpanel-<key>.postcard.zst`, `crate::scene::local`), written and
//! read by this module's helpers ([`write_entry`], [`read_entry`], [`digest_of`]): listed,
//! evicted and cleaned with the libraries.

use super::blocks::digest;
use super::library::{BuildSettings, Samples};
use crate::fields::hurricane::TrafficThresholds;
use crate::input::{DataError, FileKind};
use crate::output::{AtomicFile, OutputError};
use crate::study::check::DataFile;
use crate::study::physics::{LibrarySettings, ScenePlan};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Bumped whenever the samples' meaning or format changes, and whenever the simulation that
/// produces them does within one crate version (2: rainflow of the response with refined
/// peaks, `ResponseCounter`, and the wind synthesis' single-precision FFT; 3: the passage
/// solver's 3 steps per period and look-ahead aeroelastic refresh, the detail stresses summed
/// per detail).
/// 4: zstd-compressed, with the study's name and the library's seed.
/// 5: samples per cell (their counts vary with the adaptive filling), gross weights drawn in
/// strata (issue #16).
/// 6: the key from the resolved plan, not from the study's text (issue #13; the samples are
/// unchanged).
/// 7: postcard's binary form instead of JSON inside the zstd stream (issue #19).
/// 8: the multiple-presence windows' samples (issue #16).
const FORMAT: u32 = 8;

/// Default size cap of a cache folder (MB, 10⁶ bytes).
pub const DEFAULT_MAX_MB: u64 = 2000;

/// File names of the cache's libraries: `library-<key>` and this suffix.
const SUFFIX: &str = ".postcard.zst";
/// The suffix of the JSON libraries of formats 4–6: still the cache's files (listed, evicted
/// and cleaned), never read.
const OLD_SUFFIX: &str = ".json.zst";
const PREFIX: &str = "library-";
/// File names of the cache's deck-panel surfaces: `deckpanel-<key>` and [`SUFFIX`].
const PANEL_PREFIX: &str = "deckpanel-";

/// What a cache file holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// An everyday damage library.
    Library,
    /// The influence surfaces of a deck panel (`crate::scene::local`).
    DeckPanel,
}

impl Kind {
    fn prefix(self) -> &'static str {
        match self {
            Kind::Library => PREFIX,
            Kind::DeckPanel => PANEL_PREFIX,
        }
    }

    /// How `cache list` names it.
    pub fn label(self) -> &'static str {
        match self {
            Kind::Library => "library",
            Kind::DeckPanel => "deck_panel",
        }
    }
}

/// What a cache file says of itself besides its samples (for `stormlife cache list`).
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Label {
    /// The study's name.
    pub study: String,
    /// The seed the library's simulations drew from.
    pub seed: u64,
}

/// A cache file's fields in their order ([`StoredRef`] writes them).
#[derive(serde::Deserialize)]
struct Stored {
    key: String,
    /// Read by `label_of` (through its `Head`); here it is only passed over.
    _label: Label,
    samples: Samples,
}

#[derive(serde::Serialize)]
struct StoredRef<'a> {
    key: &'a str,
    label: &'a Label,
    samples: &'a Samples,
}

/// What a physics study's library depends on, resolved (module doc).
#[derive(Debug, Clone, Copy)]
pub struct KeyInputs<'a> {
    pub scene: &'a ScenePlan,
    pub library: &'a LibrarySettings,
    pub thresholds: TrafficThresholds,
    /// The library's seed: `[library] seed`, else the run's.
    pub seed: u64,
    pub service_life_y: u32,
    /// The study's detail names, in order.
    pub details: &'a [String],
    /// What the adaptive filling's counts depend on besides the samples (null without it).
    pub fill: &'a serde_json::Value,
    /// The data files the resolve read, with the digests of their bytes.
    pub data_files: &'a [DataFile],
}

/// The cache key of a physics study's library (module doc).
pub fn key(inputs: &KeyInputs<'_>) -> String {
    let s = inputs.scene;
    // The scene's parts the library's simulations read: not its name or seed (the library's
    // seed is its own, below), not the traffic volume, the hurricane hazard, or the S-N curve
    // `crossing` defaults to.
    let scene = format!(
        "{:?}",
        (
            &s.bridge,
            &s.local,
            &s.aero,
            &s.site,
            &s.wind,
            &s.road,
            &s.vehicles,
            s.approach_m,
            &s.wander
        )
    );
    let library = format!(
        "{:?}",
        LibrarySettings {
            seed: None,
            ..inputs.library.clone()
        }
    );
    let id = serde_json::json!({
        "format": FORMAT,
        "crate": env!("CARGO_PKG_VERSION"),
        "seed": inputs.seed,
        "service_life_y": inputs.service_life_y,
        "details": inputs.details,
        "scene": scene,
        "library": library,
        "thresholds": format!("{:?}", inputs.thresholds),
        "fill": inputs.fill,
        // The bytes of the data files the resolve read ([aero] derivatives, vehicle models).
        "data_files": inputs.data_files
            .iter()
            .map(|f| [f.name.display().to_string(), f.digest.clone()])
            .collect::<Vec<_>>(),
    });
    digest_of(&id)
}

/// A cache key: xxHash64 of the JSON text of `id` ([`key`]; the deck panel's key).
pub fn digest_of(id: &serde_json::Value) -> String {
    digest(id.to_string().as_bytes())
}

/// The file of `key` in the cache folder `dir`.
pub fn path(dir: &Path, key: &str) -> PathBuf {
    path_of(dir, Kind::Library, key)
}

/// The file of a `kind` of entry `key` in the cache folder `dir`.
pub fn path_of(dir: &Path, kind: Kind, key: &str) -> PathBuf {
    dir.join(format!("{}{key}{SUFFIX}", kind.prefix()))
}

/// How a run uses the library cache (issue #20: the library-first cluster workflow).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum LibraryUse {
    /// Read the cached library if it is there, else simulate it and store it (the default).
    #[default]
    ReadWrite,
    /// Read the cached library; a missing or unusable one is an error, and nothing is written
    /// to the cache (`run --library-read-only`: the tasks of a job array after the library job).
    ReadOnly,
    /// Make sure the library is in the cache (read it, or simulate and store it), then stop
    /// without running realisations or touching an output folder (`run --library-only`).
    BuildOnly,
}

/// What [`load`] found.
pub enum Lookup {
    Hit(Samples),
    Miss,
    /// A file was there but unusable: why (it will be replaced).
    Unusable(String),
}

/// The cached samples of `key`, if a usable file holds them for `cells` × `settings`.
pub fn load(
    dir: &Path,
    key: &str,
    cells: usize,
    wind_bins: usize,
    settings: BuildSettings,
) -> Lookup {
    let p = path(dir, key);
    let text = match read_entry(&p) {
        Ok(Some(t)) => t,
        Ok(None) => return Lookup::Miss,
        Err(why) => return Lookup::Unusable(why),
    };
    match postcard::from_bytes::<Stored>(&text) {
        Err(e) => Lookup::Unusable(format!("{}: {e}", p.display())),
        Ok(s) if s.key != key => Lookup::Unusable(format!(
            "{}: it holds library {}, not {key}",
            p.display(),
            s.key
        )),
        Ok(s) if !s.samples.fits(cells, wind_bins, settings) => Lookup::Unusable(format!(
            "{}: its samples do not fit the library's cells",
            p.display()
        )),
        Ok(s) => {
            touch(&p);
            Lookup::Hit(s.samples)
        }
    }
}

/// The postcard bytes of the cache file `p`, decompressed: None if there is no such file, an
/// error (why, naming the file) if it is not a regular file or not zstd data.
pub fn read_entry(p: &Path) -> Result<Option<Vec<u8>>, String> {
    // The folder is the user's (`--library-cache`): a FIFO or a device there is never read.
    let compressed = match crate::input::read_regular(p, FileKind::LIBRARY_CACHE) {
        Ok(t) => t,
        Err(DataError::Unreadable { source, .. })
            if source.kind() == std::io::ErrorKind::NotFound =>
        {
            return Ok(None);
        }
        Err(e) => return Err(e.to_string()),
    };
    zstd::stream::decode_all(compressed.as_slice())
        .map(Some)
        .map_err(|e| format!("{}: not zstd data: {e}", p.display()))
}

/// Mark the cache file `p` as used now (the eviction order); a cache on a read-only file
/// system stays as it is, which only makes the order less exact.
pub fn touch(p: &Path) {
    if let Ok(f) = std::fs::File::options().append(true).open(p) {
        let _ = f.set_modified(std::time::SystemTime::now());
    }
}

/// Write `value` to the cache file `p` (its folder created if needed) in postcard's binary
/// form compressed with zstd (level 3), atomically (temporary file, then rename).
pub fn write_entry<T: serde::Serialize>(p: &Path, value: &T) -> Result<PathBuf, OutputError> {
    let io = |e: std::io::Error| OutputError::Io {
        path: p.to_path_buf(),
        source: e,
    };
    if let Some(dir) = p.parent() {
        std::fs::create_dir_all(dir).map_err(|source| OutputError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
    }
    let binary = postcard::to_allocvec(value).map_err(|e| io(std::io::Error::other(e)))?;
    let bytes = zstd::stream::encode_all(binary.as_slice(), 3).map_err(io)?;
    let mut file = AtomicFile::create(p)?;
    file.write_all(&bytes).map_err(io)?;
    file.commit()
}

/// Store `samples` under `key` in `dir` (created if needed), atomically.
pub fn store(
    dir: &Path,
    key: &str,
    samples: &Samples,
    label: &Label,
) -> Result<PathBuf, OutputError> {
    write_entry(
        &path(dir, key),
        &StoredRef {
            key,
            label,
            samples,
        },
    )
}

/// One file of a cache folder: a library or a deck panel's surfaces.
#[derive(Debug, Clone)]
pub struct Entry {
    pub path: PathBuf,
    pub kind: Kind,
    pub key: String,
    pub bytes: u64,
    /// When it was last stored or read.
    pub last_used: std::time::SystemTime,
    /// What the file says of itself; None if it does not read (it is still listed and cleaned).
    pub label: Option<Label>,
}

/// The cache files of `dir` (none if the folder does not exist), least recently used first.
/// Only regular files named `library-<key>.postcard.zst` (or `.json.zst`, the JSON form of
/// earlier versions) and `deckpanel-<key>.postcard.zst` are the cache's; anything else is
/// left.
pub fn entries(dir: &Path, with_labels: bool) -> std::io::Result<Vec<Entry>> {
    let read = match std::fs::read_dir(dir) {
        Ok(r) => r,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(e),
    };
    let mut out = Vec::new();
    for item in read {
        let item = item?;
        let name = item.file_name().to_string_lossy().into_owned();
        let library = name.strip_prefix(PREFIX).and_then(|n| {
            n.strip_suffix(SUFFIX)
                .or_else(|| n.strip_suffix(OLD_SUFFIX))
        });
        let panel = name
            .strip_prefix(PANEL_PREFIX)
            .and_then(|n| n.strip_suffix(SUFFIX));
        let (kind, key) = match (library, panel) {
            (Some(k), _) => (Kind::Library, k),
            (None, Some(k)) => (Kind::DeckPanel, k),
            (None, None) => continue,
        };
        let meta = item.metadata()?;
        if !meta.is_file() {
            continue;
        }
        let label = with_labels.then(|| label_of(&item.path())).flatten();
        out.push(Entry {
            path: item.path(),
            kind,
            key: key.to_string(),
            bytes: meta.len(),
            last_used: meta.modified()?,
            label,
        });
    }
    out.sort_by(|a, b| a.last_used.cmp(&b.last_used).then(a.key.cmp(&b.key)));
    Ok(out)
}

/// The label of a cache file, if it reads (a library's and a deck panel's both begin with
/// their key and label).
fn label_of(path: &Path) -> Option<Label> {
    /// The prefix of [`Stored`]: postcard reads it and leaves the samples' bytes.
    #[derive(serde::Deserialize)]
    struct Head {
        _key: String,
        label: Label,
    }
    let bytes = crate::input::read_regular(path, FileKind::LIBRARY_CACHE).ok()?;
    let text = zstd::stream::decode_all(bytes.as_slice()).ok()?;
    postcard::take_from_bytes::<Head>(&text)
        .ok()
        .map(|(h, _)| h.label)
}

/// Remove the least recently used files of `dir` (libraries and deck panels) other than
/// `keep` (a key) until the folder's files take at most `max_bytes` (None: no cap). The removed
/// files.
pub fn evict(dir: &Path, max_bytes: Option<u64>, keep: &str) -> std::io::Result<Vec<PathBuf>> {
    let Some(max) = max_bytes else {
        return Ok(Vec::new());
    };
    let all = entries(dir, false)?;
    let mut total: u64 = all.iter().map(|e| e.bytes).sum();
    let mut removed = Vec::new();
    for e in all {
        if total <= max {
            break;
        }
        if e.key == keep {
            continue;
        }
        std::fs::remove_file(&e.path)?;
        total -= e.bytes;
        removed.push(e.path);
    }
    Ok(removed)
}

/// Remove the cache files of `dir` (libraries and deck panels) last used before `cutoff`
/// (None: all of them). The removed entries.
pub fn remove_older_than(
    dir: &Path,
    cutoff: Option<std::time::SystemTime>,
) -> std::io::Result<Vec<Entry>> {
    let mut removed = Vec::new();
    for e in entries(dir, false)? {
        if cutoff.is_none_or(|c| e.last_used < c) {
            std::fs::remove_file(&e.path)?;
            removed.push(e);
        }
    }
    Ok(removed)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The size cap removes the least recently used files first (libraries and deck panels
    /// alike), never the one just stored, and never a file that is not the cache's.
    #[test]
    fn eviction_removes_the_least_recently_used_first() {
        let dir = std::env::temp_dir().join(format!("stormlife-evict-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let now = std::time::SystemTime::now();
        for (key, age_s) in [
            ("old", 300),
            ("panel", 250),
            ("mid", 200),
            ("new", 100),
            ("kept", 400),
        ] {
            let kind = if key == "panel" {
                Kind::DeckPanel
            } else {
                Kind::Library
            };
            let p = path_of(&dir, kind, key);
            std::fs::write(&p, [0u8; 100]).unwrap();
            let f = std::fs::File::options().append(true).open(&p).unwrap();
            f.set_modified(now - std::time::Duration::from_secs(age_s))
                .unwrap();
        }
        std::fs::write(dir.join("library-notes.txt"), [0u8; 1000]).unwrap();
        let keys = |v: Vec<Entry>| v.into_iter().map(|e| e.key).collect::<Vec<_>>();
        assert_eq!(
            keys(entries(&dir, false).unwrap()),
            ["kept", "old", "panel", "mid", "new"]
        );
        // 500 bytes over a cap of 250: "old", the panel and "mid" go ("kept" is the one just
        // stored).
        let removed = evict(&dir, Some(250), "kept").unwrap();
        assert_eq!(
            removed,
            [
                path(&dir, "old"),
                path_of(&dir, Kind::DeckPanel, "panel"),
                path(&dir, "mid")
            ]
        );
        assert_eq!(keys(entries(&dir, false).unwrap()), ["kept", "new"]);
        assert!(evict(&dir, None, "kept").unwrap().is_empty());
        assert!(dir.join("library-notes.txt").exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    /// A missing cache file is a miss; a FIFO or a folder in its place is unusable, never
    /// read (a FIFO would block the run forever).
    #[cfg(unix)]
    #[test]
    fn only_a_regular_cache_file_is_read() {
        let dir = std::env::temp_dir().join(format!("stormlife-cache-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let settings = BuildSettings::plain(1, 1, 60.0);
        assert!(matches!(load(&dir, "k", 1, 1, settings), Lookup::Miss));
        let c = std::ffi::CString::new(path(&dir, "k").to_str().unwrap()).unwrap();
        // SAFETY: a valid NUL-terminated path.
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        match load(&dir, "k", 1, 1, settings) {
            Lookup::Unusable(why) => assert!(why.contains("a FIFO"), "{why}"),
            _ => panic!("a FIFO is not a cache file"),
        }
        std::fs::remove_file(path(&dir, "k")).unwrap();
        std::fs::create_dir(path(&dir, "k")).unwrap();
        assert!(matches!(
            load(&dir, "k", 1, 1, settings),
            Lookup::Unusable(_)
        ));
    }

    /// A stored library reads back bit for bit (awkward f64s: 0.1 + 0.2, a subnormal, the
    /// largest finite), its label reads from the file's prefix alone, a truncated file is
    /// unusable, and a JSON file of an earlier format is listed (so it is evicted and cleaned)
    /// but never read.
    #[test]
    fn a_stored_library_reads_back_bit_for_bit() {
        use super::super::library::CrossingSample;
        use crate::fatigue::spectrum::Spectrum;
        let dir = std::env::temp_dir().join(format!("stormlife-bits-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let odd = [
            0.1 + 0.2,
            5e-324,
            f64::MAX,
            1.0 / 3.0,
            12.345_678_901_234_567,
        ];
        let spectrum = Spectrum::from_pairs(odd.iter().map(|&r| (r, r.sqrt())));
        let sample = CrossingSample {
            with_vehicle: vec![spectrum.clone(), Spectrum::default()],
            wind_alone: vec![Spectrum::default(), spectrum.clone()],
            duration_s: 0.1 + 0.7,
            steps: u64::MAX,
        };
        let samples = Samples {
            crossings: vec![vec![sample.clone(), sample]],
            winds: vec![vec![(vec![spectrum.clone()], 7)]],
            presence: vec![vec![super::super::presence::PresenceSample {
                together: vec![spectrum.clone()],
                alone: vec![Spectrum::default()],
                counted_s: 300.0 + 0.1,
                vehicles: u32::MAX,
                steps: 3,
            }]],
        };
        let label = Label {
            study: "bits".into(),
            seed: u64::MAX - 1,
        };
        let settings = BuildSettings::plain(2, 1, 60.0);
        let p = store(&dir, "k1", &samples, &label).unwrap();
        assert!(p.to_string_lossy().ends_with(".postcard.zst"));
        match load(&dir, "k1", 1, 1, settings) {
            Lookup::Hit(back) => {
                let bits = |s: &Samples| {
                    let mut v = Vec::new();
                    for c in s.crossings.iter().flatten() {
                        for sp in c.with_vehicle.iter().chain(&c.wind_alone) {
                            v.extend(sp.pairs().flat_map(|(r, n)| [r.to_bits(), n.to_bits()]));
                        }
                        v.extend([c.duration_s.to_bits(), c.steps]);
                    }
                    v
                };
                assert_eq!(bits(&back), bits(&samples));
                let p = &back.presence[0][0];
                assert_eq!(p.counted_s.to_bits(), (300.0_f64 + 0.1).to_bits());
                assert_eq!(p.together[0], samples.presence[0][0].together[0]);
                assert_eq!(back, samples);
            }
            _ => panic!("the stored library reads back"),
        }
        // Another key's file under this name, a shape that does not fit, a truncated file.
        assert!(matches!(load(&dir, "k2", 1, 1, settings), Lookup::Miss));
        std::fs::copy(path(&dir, "k1"), path(&dir, "k2")).unwrap();
        assert!(matches!(
            load(&dir, "k2", 1, 1, settings),
            Lookup::Unusable(_)
        ));
        assert!(matches!(
            load(&dir, "k1", 2, 1, settings),
            Lookup::Unusable(_)
        ));
        let bytes = std::fs::read(path(&dir, "k1")).unwrap();
        std::fs::write(path(&dir, "k3"), &bytes[..bytes.len() / 2]).unwrap();
        assert!(matches!(
            load(&dir, "k3", 1, 1, settings),
            Lookup::Unusable(_)
        ));
        std::fs::write(dir.join(format!("{PREFIX}old{OLD_SUFFIX}")), b"{}").unwrap();
        let listed = entries(&dir, true).unwrap();
        let label_of_key = |k: &str| listed.iter().find(|e| e.key == k).map(|e| e.label.clone());
        assert_eq!(label_of_key("k1"), Some(Some(label)));
        assert_eq!(label_of_key("old"), Some(None));
        assert!(matches!(load(&dir, "old", 1, 1, settings), Lookup::Miss));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
