//! Checkpoint container: a versioned, checksummed file holding any serde state, written
//! atomically and read back bit-exactly.
//!
//! # Format (version 1)
//! | bytes | content |
//! |---|---|
//! | 8  | magic `IGNISCKP` |
//! | 4  | container format version, `u32` little-endian (= [`CHECKPOINT_FORMAT_VERSION`]) |
//! | 4  | state schema version chosen by the caller, `u32` LE (the run loop bumps it when its state struct changes) |
//! | 8  | payload length in bytes, `u64` LE |
//! | 32 | SHA-256 of the payload |
//! | n  | payload: the state as RON text (UTF-8) |
//!
//! # Why RON text
//! ron writes every `f64` with Rust's shortest round-trip formatting (`{:?}`) and parses it
//! with the standard library's correctly rounded parser, so every finite `f64` — negative zero
//! and subnormals included — comes back with the same bits (infinities and NaN are written as
//! `inf`/`NaN` and read back as such; NaN payloads are not kept). It needs no new dependency,
//! handles any serde type (enums, options, maps) and a checkpoint can be inspected with a text
//! viewer. (serde_json without its `float_roundtrip` feature is *not* bit-exact on parsing.)
//! The cost is size and speed (~20 bytes per number): fine for the state sizes of ignis
//! (10⁴–10⁵ particles); revisit if checkpoints become large.
//!
//! Writing is atomic ([`crate::output::atomic_write`]): a kill during a checkpoint leaves the
//! previous checkpoint intact.

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::Serialize;
use sha2::{Digest, Sha256};

/// First bytes of every checkpoint file.
pub const CHECKPOINT_MAGIC: &[u8; 8] = b"IGNISCKP";
/// Version of the container layout written by this code.
pub const CHECKPOINT_FORMAT_VERSION: u32 = 1;
const HEADER_LEN: usize = 8 + 4 + 4 + 8 + 32;

/// Errors writing or reading a checkpoint.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// Operating-system I/O error.
    #[error("{path}: {source}")]
    Io {
        /// File concerned.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// Not a checkpoint, truncated, or corrupted.
    #[error("{path}: not a valid ignis checkpoint: {reason}")]
    Corrupt {
        /// File concerned.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// Written by another container or state version.
    #[error("{path}: checkpoint {what} version {found}, this ignis reads version {expected}")]
    Version {
        /// File concerned.
        path: PathBuf,
        /// `"format"` or `"state"`.
        what: &'static str,
        /// Version in the file.
        found: u32,
        /// Version expected.
        expected: u32,
    },
    /// The state could not be encoded or decoded.
    #[error("{path}: state (de)serialization failed: {message}")]
    Serde {
        /// File concerned.
        path: PathBuf,
        /// ron's message.
        message: String,
    },
}

/// Encodes `state` as a checkpoint container (see the module documentation).
pub fn encode<T: Serialize + ?Sized>(state_version: u32, state: &T) -> Result<Vec<u8>, String> {
    let payload = ron::to_string(state).map_err(|e| e.to_string())?;
    let payload = payload.as_bytes();
    let mut out = Vec::with_capacity(HEADER_LEN + payload.len());
    out.extend_from_slice(CHECKPOINT_MAGIC);
    out.extend_from_slice(&CHECKPOINT_FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&state_version.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&Sha256::digest(payload));
    out.extend_from_slice(payload);
    Ok(out)
}

/// Decodes a checkpoint container, checking magic, versions, length and checksum.
pub fn decode<T: DeserializeOwned>(
    path: &Path,
    bytes: &[u8],
    expected_state_version: u32,
) -> Result<T, CheckpointError> {
    let corrupt = |reason: &str| CheckpointError::Corrupt {
        path: path.to_path_buf(),
        reason: reason.to_owned(),
    };
    if bytes.len() < HEADER_LEN {
        return Err(corrupt("shorter than the header"));
    }
    if &bytes[..8] != CHECKPOINT_MAGIC {
        return Err(corrupt("wrong magic bytes"));
    }
    let u32_at =
        |k: usize| u32::from_le_bytes([bytes[k], bytes[k + 1], bytes[k + 2], bytes[k + 3]]);
    let format = u32_at(8);
    if format != CHECKPOINT_FORMAT_VERSION {
        return Err(CheckpointError::Version {
            path: path.to_path_buf(),
            what: "format",
            found: format,
            expected: CHECKPOINT_FORMAT_VERSION,
        });
    }
    let state_version = u32_at(12);
    if state_version != expected_state_version {
        return Err(CheckpointError::Version {
            path: path.to_path_buf(),
            what: "state",
            found: state_version,
            expected: expected_state_version,
        });
    }
    let mut len = [0u8; 8];
    len.copy_from_slice(&bytes[16..24]);
    let len = u64::from_le_bytes(len);
    let payload = &bytes[HEADER_LEN..];
    if payload.len() as u64 != len {
        return Err(corrupt(&format!(
            "payload has {} bytes, header says {len}",
            payload.len()
        )));
    }
    if Sha256::digest(payload).as_slice() != &bytes[24..56] {
        return Err(corrupt("checksum mismatch"));
    }
    let text = std::str::from_utf8(payload).map_err(|_| corrupt("payload is not UTF-8"))?;
    ron::from_str(text).map_err(|e| CheckpointError::Serde {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

/// Writes `state` to `path` atomically (temporary file, fsync, rename).
pub fn write_checkpoint<T: Serialize + ?Sized>(
    path: &Path,
    state_version: u32,
    state: &T,
) -> Result<(), CheckpointError> {
    let bytes = encode(state_version, state).map_err(|message| CheckpointError::Serde {
        path: path.to_path_buf(),
        message,
    })?;
    crate::output::atomic_write(path, &bytes).map_err(|source| CheckpointError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Reads a checkpoint written by [`write_checkpoint`] with state version
/// `expected_state_version`.
pub fn read_checkpoint<T: DeserializeOwned>(
    path: &Path,
    expected_state_version: u32,
) -> Result<T, CheckpointError> {
    let bytes = std::fs::read(path).map_err(|source| CheckpointError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    decode(path, &bytes, expected_state_version)
}
