//! The run cache that lets an interrupted study resume.
//!
//! A finished run is stored as one small JSON file named by the SHA-256 of everything
//! that determines its result: the case text, the sorted `--set` overrides, the hot-spot
//! temperature (its exact bits) and a `code` identity string (the caller passes the hash
//! of the model's sources, so that changed model code never reuses a stale result).
//! Files are written atomically (temporary file + rename), so a study killed mid-write
//! leaves either the whole record or none.
//!
//! A record is a [`RunRecord`] in JSON, with the run's thinned history (`history`: time,
//! max solid temperature, burnt fraction) for the study's history picture. Entries written
//! before histories were kept have no `history` key: they are read as before (no history),
//! and a study that draws histories (`cargo xtask critical-temp`) treats such an entry as a
//! miss, runs it again and stores the record with its history in its place.

use crate::bisect::RunRecord;
use sha2::{Digest, Sha256};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A directory of cached run records.
#[derive(Debug, Clone)]
pub struct RunCache {
    dir: PathBuf,
    enabled: bool,
}

impl RunCache {
    /// A cache in `dir` (created on first store). With `enabled = false` nothing is read
    /// (`--no-cache`), but results are still stored for later studies.
    pub fn new(dir: impl Into<PathBuf>, enabled: bool) -> Self {
        Self {
            dir: dir.into(),
            enabled,
        }
    }

    /// The key of one run.
    pub fn key(case_text: &str, overrides: &[String], temperature_k: f64, code: &str) -> String {
        let mut sorted: Vec<&String> = overrides.iter().collect();
        sorted.sort();
        let mut h = Sha256::new();
        for part in [code.as_bytes(), b"\0", case_text.as_bytes(), b"\0"] {
            h.update(part);
        }
        for o in sorted {
            h.update(o.as_bytes());
            h.update(b"\0");
        }
        h.update(temperature_k.to_bits().to_le_bytes());
        hex(&h.finalize())
    }

    fn path(&self, key: &str) -> PathBuf {
        self.dir.join(format!("{key}.json"))
    }

    /// The stored record for `key`, marked `cached`, if any (and if enabled).
    pub fn get(&self, key: &str) -> Option<RunRecord> {
        if !self.enabled {
            return None;
        }
        let text = fs::read_to_string(self.path(key)).ok()?;
        let mut rec: RunRecord = serde_json::from_str(&text).ok()?;
        rec.cached = true;
        Some(rec)
    }

    /// Stores `rec` under `key`.
    pub fn put(&self, key: &str, rec: &RunRecord) -> std::io::Result<()> {
        fs::create_dir_all(&self.dir)?;
        let mut stored = rec.clone();
        stored.cached = false;
        let tmp = self.dir.join(format!(".{key}.tmp"));
        {
            let mut f = fs::File::create(&tmp)?;
            f.write_all(serde_json::to_string_pretty(&stored)?.as_bytes())?;
            f.sync_all()?;
        }
        fs::rename(&tmp, self.path(key))
    }
}

/// Lower-case hex of `bytes`.
pub fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// SHA-256 of a file's bytes, as hex.
pub fn file_sha256(path: &Path) -> std::io::Result<String> {
    Ok(hex(&Sha256::digest(fs::read(path)?)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bisect::{find_tc, RunRecord, SearchError, SearchParams, Verdict};

    fn tempdir() -> PathBuf {
        let d = std::env::temp_dir().join(format!(
            "ignis-xtask-cache-{}-{:?}",
            std::process::id(),
            std::thread::current().id()
        ));
        let _ = fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn keys_depend_on_every_input_but_not_override_order() {
        let o = vec!["a=1".to_string(), "b=2".to_string()];
        let r = vec!["b=2".to_string(), "a=1".to_string()];
        let k = RunCache::key("case", &o, 600.0, "exe");
        assert_eq!(k, RunCache::key("case", &r, 600.0, "exe"));
        assert_ne!(k, RunCache::key("case2", &o, 600.0, "exe"));
        assert_ne!(k, RunCache::key("case", &o[..1], 600.0, "exe"));
        assert_ne!(k, RunCache::key("case", &o, 600.0000000001, "exe"));
        assert_ne!(k, RunCache::key("case", &o, 600.0, "exe2"));
    }

    /// Stored temperatures come back bit for bit: the k-section computes the next
    /// temperatures from them, and a temperature one ulp off misses the cache (seen:
    /// 948.9711934156378 K read back as …379 re-ran a 27 s run; serde_json needs its
    /// `float_roundtrip` feature for exact parsing).
    #[test]
    fn stored_temperatures_round_trip_exactly() {
        let dir = tempdir().join("roundtrip");
        let cache = RunCache::new(&dir, true);
        let mut t = 948.9711934156378f64;
        for k in 0..200 {
            // Awkward values: k-section points of irregular brackets.
            t = t + (t / 3.0 - 300.0) / 7.0 * if k % 2 == 0 { 1.0 } else { -1.0 };
            let rec = RunRecord {
                temperature_k: t,
                verdict: Verdict::NoGo,
                ignition_time_s: Some(t * 1e-5 / 3.0),
                wall_time_s: t / 11.0,
                cached: false,
                failure: None,
                history: None,
            };
            let key = RunCache::key("case", &[], t, "exe");
            cache.put(&key, &rec).unwrap();
            let back = cache.get(&key).unwrap();
            assert_eq!(back.temperature_k.to_bits(), t.to_bits(), "{t:?}");
            assert_eq!(
                back.ignition_time_s.map(f64::to_bits),
                rec.ignition_time_s.map(f64::to_bits)
            );
        }
        let _ = fs::remove_dir_all(&dir);
    }

    /// A study interrupted after a few runs resumes without repeating them, and reaches
    /// the same answer as an uninterrupted study.
    #[test]
    fn interrupted_study_resumes_from_cache() {
        let dir = tempdir();
        let cache = RunCache::new(&dir, true);
        let tc = 599.3;
        let mut executed = Vec::new();
        let mut budget;
        let study = |cache: &RunCache, executed: &mut Vec<f64>, budget: &mut usize| {
            let mut eval = |temps: &[f64]| -> Result<Vec<RunRecord>, SearchError> {
                let mut out = Vec::new();
                for &t in temps {
                    let key = RunCache::key("case", &[], t, "exe");
                    if let Some(rec) = cache.get(&key) {
                        out.push(rec);
                        continue;
                    }
                    if *budget == 0 {
                        return Err(SearchError::Run {
                            temperature: t,
                            message: "interrupted".into(),
                        });
                    }
                    *budget -= 1;
                    executed.push(t);
                    let rec = RunRecord {
                        temperature_k: t,
                        verdict: if t >= tc { Verdict::Go } else { Verdict::NoGo },
                        ignition_time_s: None,
                        wall_time_s: 1.0,
                        cached: false,
                        failure: None,
                        history: None,
                    };
                    cache.put(&key, &rec).unwrap();
                    out.push(rec);
                }
                Ok(out)
            };
            find_tc(&SearchParams::default(), &mut eval, &mut |_| {})
        };
        budget = 4;
        assert!(study(&cache, &mut executed, &mut budget).is_err());
        let first = executed.clone();
        assert_eq!(first.len(), 4);
        budget = usize::MAX;
        executed.clear();
        let s = study(&cache, &mut executed, &mut budget).unwrap();
        assert!(
            executed.iter().all(|t| !first.contains(t)),
            "repeated a cached run"
        );
        assert_eq!(s.runs.iter().filter(|r| r.cached).count(), 4);
        assert!((s.tc_k - tc).abs() <= 0.5);
        // --no-cache repeats everything.
        let nocache = RunCache::new(&dir, false);
        executed.clear();
        let s2 = study(&nocache, &mut executed, &mut budget).unwrap();
        assert_eq!(executed.len(), s2.runs.len());
        assert_eq!(s2.tc_k, s.tc_k);
        fs::remove_dir_all(&dir).unwrap();
    }
}
