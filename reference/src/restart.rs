//! The restart-file container: one state per file, with a header that names the writer, the
//! case and the time, and a checksum.
//!
//! Every restart file of the project (the coupler's, the participants', a standalone fluid
//! run's) has this layout (little-endian):
//!
//! | offset | field |
//! |---|---|
//! | 0 | magic `FSIRSTRT` (8 bytes) |
//! | 8 | [`FORMAT_VERSION`] (u32) |
//! | 12 | length of the writer's name (u32) |
//! | 16 | case hash (u64, `fsi_cases::Case::hash` of the run's `case.toml`) |
//! | 24 | window index n (u64; a standalone run stores its step count) |
//! | 32 | time t of the state (f64) |
//! | 40 | payload length (u64) |
//! | 48 | CRC-32 (IEEE) of the whole file with this field zero (u32), then 4 zero bytes |
//! | 56 | the writer's name (UTF-8), then the payload: the state, `postcard`-encoded (serde) |
//!
//! f64 values are stored as their bit patterns, so a restored run continues bit for bit.
//! Reading checks magic, version, length, checksum, writer and case hash, and every error
//! names the file. Files are replaced atomically ([`write_atomic`]): a crash while writing
//! leaves the previous file intact.

use std::fs::File;
use std::path::{Path, PathBuf};

use crate::rundir::RunDirError;

use serde::Serialize;
use serde::de::DeserializeOwned;

/// Version of the container and of the states inside it. Bump on any change of a serialized
/// state type.
/// (2: the coupler state carries the run's timing totals, session 6; 3: a standalone fluid
/// run's state carries the per-body force impulses and series, session 14.)
pub const FORMAT_VERSION: u32 = 3;

const MAGIC: [u8; 8] = *b"FSIRSTRT";
const HEADER_LEN: usize = 56;

/// The sub-directory of the run directory that holds the restart files.
pub const CHECKPOINT_DIR: &str = "checkpoint";

/// Errors of writing or reading a restart file; each names the file.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// The operating system failed.
    #[error("{action} {path}: {source}")]
    Io {
        /// What was done.
        action: &'static str,
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// Not a restart file, or cut short, or its checksum does not match.
    #[error("{path}: not a valid restart file ({why})")]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        why: String,
    },
    /// Written by another version of the program.
    #[error("{path}: restart format version {found}, this program reads version {FORMAT_VERSION}")]
    Version {
        /// The file.
        path: PathBuf,
        /// Its version.
        found: u32,
    },
    /// The case changed since the checkpoint was written.
    #[error(
        "{path}: written for a case with hash {found:#018x}, but the run's case.toml now hashes to \
         {expected:#018x}: the case was changed after the checkpoint; resuming needs the case it \
         was written with"
    )]
    CaseChanged {
        /// The file.
        path: PathBuf,
        /// Hash in the file.
        found: u64,
        /// Hash of the case now.
        expected: u64,
    },
    /// A valid file that does not belong here (other writer, window or time).
    #[error("{path}: {what}")]
    Mismatch {
        /// The file.
        path: PathBuf,
        /// What does not match.
        what: String,
    },
    /// The state could not be encoded or decoded.
    #[error("{path}: state {action} failed: {source}")]
    Encoding {
        /// The file.
        path: PathBuf,
        /// "encoding" or "decoding".
        action: &'static str,
        /// The serde error.
        source: postcard::Error,
    },
}

/// What the container header says about a restart file.
#[derive(Debug, Clone, PartialEq)]
pub struct FileHeader {
    /// Who wrote it (`coupler`, `fluid-sph`, `solid-fem` …).
    pub writer: String,
    /// Hash of the case.
    pub case_hash: u64,
    /// Index of the window the state is at the start of.
    pub window: u64,
    /// Its start time [s].
    pub t: f64,
}

/// `RUN/checkpoint/`.
pub fn dir(run_dir: &Path) -> PathBuf {
    run_dir.join(CHECKPOINT_DIR)
}

fn io_error(action: &'static str, path: &Path) -> impl FnOnce(std::io::Error) -> CheckpointError {
    let path = path.to_path_buf();
    move |source| CheckpointError::Io {
        action,
        path,
        source,
    }
}

/// Encodes `state` with `header` into the container bytes.
pub fn encode<T: Serialize>(
    path: &Path,
    header: &FileHeader,
    state: &T,
) -> Result<Vec<u8>, CheckpointError> {
    let payload = postcard::to_allocvec(state).map_err(|source| CheckpointError::Encoding {
        path: path.to_path_buf(),
        action: "encoding",
        source,
    })?;
    Ok(encode_raw(header, &payload))
}

/// Decodes container `bytes` read from `path`, checking magic, version, lengths and checksum.
pub fn decode<T: DeserializeOwned>(
    path: &Path,
    bytes: &[u8],
) -> Result<(FileHeader, T), CheckpointError> {
    let (header, payload) = decode_raw(path, bytes)?;
    let state = postcard::from_bytes(payload).map_err(|source| CheckpointError::Encoding {
        path: path.to_path_buf(),
        action: "decoding",
        source,
    })?;
    Ok((header, state))
}

/// Copies the restart file `src` (written by `writer` for the case with hash `case_hash`) to
/// `dst` with a new header `header` (same writer), the payload unchanged: a forked run
/// (`fsi run --fork-from`) takes over a participant's state under its own case hash and window
/// numbering. Returns the bytes written.
pub fn copy_with_header(
    src: &Path,
    dst: &Path,
    case_hash: u64,
    header: &FileHeader,
) -> Result<u64, CheckpointError> {
    let bytes = std::fs::read(src).map_err(io_error("reading", src))?;
    let (old, payload) = decode_raw(src, &bytes)?;
    check_origin(src, &old, &header.writer, case_hash)?;
    let out = encode_raw(header, payload);
    write_atomic(dst, &out)
}

/// Reads the container header of the restart file `path` (magic, version, lengths and
/// checksum checked; the payload is not decoded).
pub fn read_header(path: &Path) -> Result<FileHeader, CheckpointError> {
    let bytes = std::fs::read(path).map_err(io_error("reading", path))?;
    decode_raw(path, &bytes).map(|(header, _)| header)
}

/// Re-stamps the restart file `path`, written by `writer` for the case with hash `from`, with
/// the case hash `to`, in place and atomically, the payload unchanged: a run continued past
/// its end time (`fsi run --resume RUN_DIR --set run.end_time=T`) keeps its saved state under
/// the hash of its extended case. A file that already carries `to` is left as it is, so an
/// extension stopped half-way can be repeated. Returns the header as it now is.
pub fn restamp(
    path: &Path,
    writer: &str,
    from: u64,
    to: u64,
) -> Result<FileHeader, CheckpointError> {
    let bytes = std::fs::read(path).map_err(io_error("reading", path))?;
    let (old, payload) = decode_raw(path, &bytes)?;
    if old.writer == writer && old.case_hash == to {
        return Ok(old);
    }
    check_origin(path, &old, writer, from)?;
    let header = FileHeader {
        case_hash: to,
        ..old
    };
    write_atomic(path, &encode_raw(&header, payload))?;
    Ok(header)
}

/// Checks that the file `path` with header `header` was written by `writer` for the case with
/// hash `case_hash`.
fn check_origin(
    path: &Path,
    header: &FileHeader,
    writer: &str,
    case_hash: u64,
) -> Result<(), CheckpointError> {
    if header.writer != writer {
        return Err(CheckpointError::Mismatch {
            path: path.to_path_buf(),
            what: format!("written by `{}`, expected `{writer}`", header.writer),
        });
    }
    if header.case_hash != case_hash {
        return Err(CheckpointError::CaseChanged {
            path: path.to_path_buf(),
            found: header.case_hash,
            expected: case_hash,
        });
    }
    Ok(())
}

fn encode_raw(header: &FileHeader, payload: &[u8]) -> Vec<u8> {
    let name = header.writer.as_bytes();
    let mut out = Vec::with_capacity(HEADER_LEN + name.len() + payload.len());
    out.extend_from_slice(&MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(name.len() as u32).to_le_bytes());
    out.extend_from_slice(&header.case_hash.to_le_bytes());
    out.extend_from_slice(&header.window.to_le_bytes());
    out.extend_from_slice(&header.t.to_bits().to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&[0u8; 8]);
    out.extend_from_slice(name);
    out.extend_from_slice(payload);
    let crc = crc32fast::hash(&out);
    out[48..52].copy_from_slice(&crc.to_le_bytes());
    out
}

/// The checked header and the payload bytes of a container.
fn decode_raw<'a>(path: &Path, bytes: &'a [u8]) -> Result<(FileHeader, &'a [u8]), CheckpointError> {
    let corrupt = |why: String| CheckpointError::Corrupt {
        path: path.to_path_buf(),
        why,
    };
    if bytes.len() < HEADER_LEN || bytes[..8] != MAGIC {
        return Err(corrupt(format!(
            "{} bytes, no FSIRSTRT header",
            bytes.len()
        )));
    }
    let u32_at = |o: usize| u32::from_le_bytes(bytes[o..o + 4].try_into().unwrap_or([0; 4]));
    let u64_at = |o: usize| u64::from_le_bytes(bytes[o..o + 8].try_into().unwrap_or([0; 8]));
    let version = u32_at(8);
    if version != FORMAT_VERSION {
        return Err(CheckpointError::Version {
            path: path.to_path_buf(),
            found: version,
        });
    }
    let name_len = u32_at(12) as usize;
    let payload_len = u64_at(40) as usize;
    let expected = HEADER_LEN
        .checked_add(name_len)
        .and_then(|n| n.checked_add(payload_len));
    if expected != Some(bytes.len()) {
        return Err(corrupt(format!(
            "{} bytes, the header announces {}",
            bytes.len(),
            expected.map_or("more than fits".to_string(), |n| n.to_string())
        )));
    }
    let stored = u32_at(48);
    let mut hasher = crc32fast::Hasher::new();
    hasher.update(&bytes[..48]);
    hasher.update(&[0u8; 8]);
    hasher.update(&bytes[HEADER_LEN..]);
    let crc = hasher.finalize();
    if crc != stored {
        return Err(corrupt(format!(
            "checksum {crc:#010x}, the header says {stored:#010x}: the file is damaged"
        )));
    }
    let writer = std::str::from_utf8(&bytes[HEADER_LEN..HEADER_LEN + name_len])
        .map_err(|_| corrupt("writer name is not UTF-8".into()))?
        .to_owned();
    let header = FileHeader {
        writer,
        case_hash: u64_at(16),
        window: u64_at(24),
        t: f64::from_bits(u64_at(32)),
    };
    Ok((header, &bytes[HEADER_LEN + name_len..]))
}

/// Writes `bytes` to `path` atomically and durably: a temporary file in the same directory,
/// fsync, rename over `path`, fsync of the directory. Returns the bytes written.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<u64, CheckpointError> {
    let parent = path.parent().unwrap_or(Path::new("."));
    std::fs::create_dir_all(parent).map_err(io_error("creating", parent))?;
    // temporary file, fsync, rename: the run directory's writer
    crate::rundir::write_atomic(path, bytes).map_err(|e| match e {
        RunDirError::Io {
            action,
            path,
            source,
        } => CheckpointError::Io {
            action,
            path,
            source,
        },
        other => CheckpointError::Io {
            action: "writing",
            path: path.to_path_buf(),
            source: std::io::Error::other(other.to_string()),
        },
    })?;
    // The rename itself is durable once the directory is synced.
    if let Ok(d) = File::open(parent) {
        let _ = d.sync_all();
    }
    Ok(bytes.len() as u64)
}

/// Encodes and writes a restart file atomically; returns its size in bytes.
pub fn write_file<T: Serialize>(
    path: &Path,
    header: &FileHeader,
    state: &T,
) -> Result<u64, CheckpointError> {
    let bytes = encode(path, header, state)?;
    write_atomic(path, &bytes)
}

/// Reads a restart file and checks that it was written by `writer` for the case with hash
/// `case_hash`.
pub fn read_file<T: DeserializeOwned>(
    path: &Path,
    writer: &str,
    case_hash: u64,
) -> Result<(FileHeader, T), CheckpointError> {
    let bytes = std::fs::read(path).map_err(io_error("reading", path))?;
    let (header, state) = decode(path, &bytes)?;
    check_origin(path, &header, writer, case_hash)?;
    Ok((header, state))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, PartialEq, serde::Serialize, serde::Deserialize)]
    struct State {
        x: Vec<f64>,
        n: u64,
        name: String,
    }

    fn sample() -> State {
        State {
            x: vec![0.1, -0.0, f64::MIN_POSITIVE, 1e300, f64::NAN],
            n: 42,
            name: "plate".into(),
        }
    }

    fn header() -> FileHeader {
        FileHeader {
            writer: "solid-fem".into(),
            case_hash: 0xfeed,
            window: 7,
            t: 0.007,
        }
    }

    fn tmp(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("fsi-ckpt-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn restamp_changes_only_the_case_hash_and_can_be_repeated() {
        let d = tmp("restamp");
        let p = d.join("a.bin");
        write_file(&p, &header(), &sample()).unwrap();
        // Wrong writer or wrong old hash: refused, the file untouched.
        let before = std::fs::read(&p).unwrap();
        assert!(matches!(
            restamp(&p, "fluid-sph", 0xfeed, 0xbeef),
            Err(CheckpointError::Mismatch { .. })
        ));
        assert!(matches!(
            restamp(&p, "solid-fem", 0xdead, 0xbeef),
            Err(CheckpointError::CaseChanged { found: 0xfeed, .. })
        ));
        assert_eq!(std::fs::read(&p).unwrap(), before);
        let h = restamp(&p, "solid-fem", 0xfeed, 0xbeef).unwrap();
        assert_eq!(
            h,
            FileHeader {
                case_hash: 0xbeef,
                ..header()
            }
        );
        assert_eq!(read_header(&p).unwrap(), h);
        let (_, state): (_, State) = read_file(&p, "solid-fem", 0xbeef).unwrap();
        assert_eq!(format!("{state:?}"), format!("{:?}", sample()));
        // Again (an extension repeated after a stop half-way): nothing to do.
        let after = std::fs::read(&p).unwrap();
        assert_eq!(restamp(&p, "solid-fem", 0xfeed, 0xbeef).unwrap(), h);
        assert_eq!(std::fs::read(&p).unwrap(), after);
    }

    #[test]
    fn round_trip_is_bit_exact_and_checks_writer_and_case() {
        let d = tmp("rt");
        let p = d.join("a.bin");
        let n = write_file(&p, &header(), &sample()).unwrap();
        assert_eq!(n, std::fs::metadata(&p).unwrap().len());
        assert!(!d.join("a.bin.tmp").exists());
        let (h, s): (FileHeader, State) = read_file(&p, "solid-fem", 0xfeed).unwrap();
        assert_eq!(h, header());
        assert_eq!(s.n, 42);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&s.x), bits(&sample().x));
        let e = read_file::<State>(&p, "solid-fem", 0xbeef).unwrap_err();
        assert!(matches!(e, CheckpointError::CaseChanged { .. }), "{e}");
        assert!(e.to_string().contains("a.bin"), "{e}");
        assert!(e.to_string().contains("case"), "{e}");
        let e = read_file::<State>(&p, "fluid-sph", 0xfeed).unwrap_err();
        assert!(e.to_string().contains("written by `solid-fem`"), "{e}");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn damaged_truncated_and_foreign_files_are_refused_naming_the_file() {
        let d = tmp("bad");
        let p = d.join("b.bin");
        let good = encode(&p, &header(), &sample()).unwrap();
        // One flipped bit anywhere: payload, header field, name.
        for at in [good.len() - 3, 30, HEADER_LEN + 1] {
            let mut bytes = good.clone();
            bytes[at] ^= 0x10;
            let e = decode::<State>(&p, &bytes).unwrap_err();
            assert!(matches!(e, CheckpointError::Corrupt { .. }), "{at}: {e}");
            assert!(e.to_string().contains("b.bin"), "{e}");
        }
        let e = decode::<State>(&p, &good[..good.len() - 1]).unwrap_err();
        assert!(e.to_string().contains("announces"), "{e}");
        let e = decode::<State>(&p, b"not a checkpoint at all, just some text..............")
            .unwrap_err();
        assert!(e.to_string().contains("no FSIRSTRT header"), "{e}");
        let mut other = good.clone();
        other[8] = 99;
        let e = decode::<State>(&p, &other).unwrap_err();
        assert!(
            matches!(e, CheckpointError::Version { found: 99, .. }),
            "{e}"
        );
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_copy_with_a_new_header_keeps_the_payload_and_checks_the_source() {
        let d = tmp("copy");
        let (src, dst) = (d.join("a.bin"), d.join("sub/b.bin"));
        write_file(&src, &header(), &sample()).unwrap();
        let new = FileHeader {
            writer: "solid-fem".into(),
            case_hash: 0xbeef,
            window: 3,
            t: 0.007,
        };
        copy_with_header(&src, &dst, 0xfeed, &new).unwrap();
        let (h, s): (FileHeader, State) = read_file(&dst, "solid-fem", 0xbeef).unwrap();
        assert_eq!(h, new);
        assert_eq!(s.x[3].to_bits(), sample().x[3].to_bits());
        assert_eq!(s.name, "plate");
        let e = copy_with_header(&src, &dst, 0xabc, &new).unwrap_err();
        assert!(matches!(e, CheckpointError::CaseChanged { .. }), "{e}");
        let other = FileHeader {
            writer: "fluid-sph".into(),
            ..new
        };
        let e = copy_with_header(&src, &dst, 0xfeed, &other).unwrap_err();
        assert!(e.to_string().contains("written by `solid-fem`"), "{e}");
        std::fs::remove_dir_all(&d).unwrap();
    }
}
