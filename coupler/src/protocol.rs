//! The coupler ↔ participant message model (DESIGN §3).
//!
//! Every message is one fixed, `#[repr(C)]` [`Header`] plus a slice of `f64` (the payload).
//! The coupler sends requests, a participant answers each one with exactly one reply:
//!
//! | command | request payload | reply payload (status Ok) |
//! |---|---|---|
//! | [`Command::Setup`] | whatever the coupler forwards (e.g. the fluid's interface points, for the solid) | the participant's contribution (e.g. its interface points) |
//! | [`Command::Advance`] | interface input of window `window`, iteration `iteration` | interface output, then [`ADVANCE_MONITORS`] monitor values |
//! | [`Command::Accept`] | – | the monitor values |
//! | [`Command::Write`] | – | – |
//! | [`Command::Finish`] | – | – |
//! | [`Command::Save`] | – | the size of the restart file written (bytes) |
//! | [`Command::Load`] | – | – |
//!
//! A window is accepted implicitly (protocol version 4): the first request that is not an
//! `Advance` of the open window (iteration 0 of the next window, `Write`, `Save`, `Load`,
//! `Finish`) commits the state the window's last `Advance` reached, before it is handled. The
//! monitor values the coupler logs per window (forces, a tip displacement) end every `Advance`
//! reply, so it keeps those of the iteration it accepts and sends nothing at the window's end.
//! An explicit [`Command::Accept`] still commits the open window and replies its monitors.
//!
//! A reply with status [`Status::Error`] carries an [`ErrorCode`] in the header and a UTF-8
//! message in the payload (packed eight bytes per `f64` word, see [`encode_text`]), so messages
//! are never truncated.
//!
//! Every header carries the [`MAGIC`] word, the [`PROTOCOL_VERSION`] and the case hash: a
//! participant refuses a request whose version or case hash differs from its own (reply
//! [`ErrorCode::VersionMismatch`] / [`ErrorCode::CaseHashMismatch`]) and the coupler checks the
//! same on every reply, so two processes built from different sources, or started on different
//! case files, cannot couple silently.
//!
//! This module depends on nothing else in the crate (only iceoryx2's `ZeroCopySend` derive), so
//! that it can move to a crate of its own if the participants ever need it without the coupler.

use iceoryx2::prelude::ZeroCopySend;

/// First word of every header: "FSIC" in ASCII, big-endian reading.
pub const MAGIC: u32 = 0x4653_4943;

/// Version of this message model. Bump on any change of [`Header`] or of the meaning of a
/// command or payload.
pub const PROTOCOL_VERSION: u32 = 4;

/// How many monitor values end every `Advance` reply (protocol version 4): what the
/// participant reports of the window as advanced so far (the fluid: drag, lift, fluid steps;
/// the solid: u_x(A), u_y(A), solver work). Before version 4 the `Accept` reply carried them,
/// and each window cost one more round trip to each participant.
pub const ADVANCE_MONITORS: usize = 3;

/// Header kind of a request (coupler → participant).
pub const KIND_REQUEST: u32 = 1;
/// Header kind of a reply (participant → coupler).
pub const KIND_REPLY: u32 = 2;

/// The fixed header of every message. Plain old data, shared between processes through
/// iceoryx2 as the user header of a request/response (hence `#[repr(C)]` and `ZeroCopySend`;
/// the explicit `type_name` keeps the wire identity independent of the Rust module path).
#[derive(Debug, Default, Clone, Copy, PartialEq, ZeroCopySend)]
#[type_name("fsi::protocol::Header")]
#[repr(C)]
pub struct Header {
    /// Always [`MAGIC`].
    pub magic: u32,
    /// [`PROTOCOL_VERSION`] of the sender.
    pub version: u32,
    /// [`KIND_REQUEST`] or [`KIND_REPLY`].
    pub kind: u32,
    /// The command ([`CommandCode`] as `u32`); a reply repeats the command it answers.
    pub command: u32,
    /// Reply status ([`Status`] as `u32`); 0 in requests.
    pub status: u32,
    /// [`ErrorCode`] as `u32` of an error reply; 0 otherwise.
    pub error_code: u32,
    /// Request number, counted by the coupler per participant from 1; a reply repeats it.
    pub sequence: u64,
    /// Coupling window index n (Advance, Accept).
    pub window: u64,
    /// Sub-iteration k inside the window (Advance).
    pub iteration: u64,
    /// Output step number (Write).
    pub step: u64,
    /// Time at the start of the window, or of the output (s).
    pub t: f64,
    /// Window length Δt_c (s).
    pub dt: f64,
    /// Replies: seconds the participant spent doing the command (its handler), so that the
    /// coupler can tell transport time from compute time; 0 in requests.
    pub busy_s: f64,
    /// Number of `f64` words in the payload.
    pub payload_len: u64,
    /// Number of UTF-8 bytes of text at the start of the payload (error replies); 0 otherwise.
    pub text_len: u64,
    /// Hash of the case both sides run (see [`case_hash`]).
    pub case_hash: u64,
}

/// Numeric codes of the commands (the `command` field of [`Header`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum CommandCode {
    /// See [`Command::Setup`].
    Setup = 1,
    /// See [`Command::Advance`].
    Advance = 2,
    /// See [`Command::Accept`].
    Accept = 3,
    // 4 was `Restore` in protocol version 2 (an `Advance` with iteration ≥ 1 now restores).
    /// See [`Command::Write`].
    Write = 5,
    /// See [`Command::Finish`].
    Finish = 6,
    /// See [`Command::Save`].
    Save = 7,
    /// See [`Command::Load`].
    Load = 8,
}

impl CommandCode {
    /// Decodes a header's `command` field.
    pub fn from_u32(code: u32) -> Option<Self> {
        Some(match code {
            1 => Self::Setup,
            2 => Self::Advance,
            3 => Self::Accept,
            5 => Self::Write,
            6 => Self::Finish,
            7 => Self::Save,
            8 => Self::Load,
            _ => return None,
        })
    }

    /// Lower-case name for messages.
    pub fn name(self) -> &'static str {
        match self {
            Self::Setup => "setup",
            Self::Advance => "advance",
            Self::Accept => "accept",
            Self::Write => "write",
            Self::Finish => "finish",
            Self::Save => "save",
            Self::Load => "load",
        }
    }
}

/// A decoded command (what a participant is asked to do).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Command {
    /// Hand-shake: check protocol version and case hash (done by the header check of every
    /// message), exchange interface data (points in material coordinates, volumes …).
    Setup,
    /// Advance the coupling window `[t, t + dt]` (index `window`, sub-iteration `iteration`)
    /// with the interface input in the payload; reply with the interface output followed by
    /// the [`ADVANCE_MONITORS`] monitor values. Iteration 0 of a new window first commits the
    /// open window, if any (implicit accept), and starts from that state (the participant
    /// keeps it); iteration k ≥ 1 of the same window first goes back to that state, so that a
    /// sub-iteration is one request. (Protocol version 2 had a separate `Restore` command
    /// before each repeated `Advance`: one more round trip to each participant per
    /// sub-iteration.)
    Advance {
        /// Window index n.
        window: u64,
        /// Window start time (s).
        t: f64,
        /// Window length (s).
        dt: f64,
        /// Sub-iteration k (0 for the first pass; k ≥ 1 restarts from the window's start).
        iteration: u64,
    },
    /// The window converged: commit the state reached, make it the new checkpoint; reply the
    /// monitor values of its last `Advance`. Optional since protocol version 4: any request
    /// other than an `Advance` of the open window commits it first (module docs).
    Accept {
        /// Window index n.
        window: u64,
    },
    /// Write output (probes, ParaView files) for output step `step` at time `t`.
    Write {
        /// Output step number.
        step: u64,
        /// Simulated time (s).
        t: f64,
    },
    /// End of the run: flush outputs and end the serve loop.
    Finish,
    /// Restart: write the state at the start of window `window` (time `t`; between windows,
    /// window − 1 accepted) to the participant's restart file for that window in
    /// the run directory (`checkpoint/NAME-WINDOW.bin`), atomically.
    Save {
        /// Index of the next window.
        window: u64,
        /// Its start time (s).
        t: f64,
    },
    /// Restart: after `Setup`, replace the state by the one of the restart file of window
    /// `window` (time `t`).
    Load {
        /// Index of the next window.
        window: u64,
        /// Its start time (s).
        t: f64,
    },
}

impl Command {
    /// The numeric code of this command.
    pub fn code(&self) -> CommandCode {
        match self {
            Self::Setup => CommandCode::Setup,
            Self::Advance { .. } => CommandCode::Advance,
            Self::Accept { .. } => CommandCode::Accept,
            Self::Write { .. } => CommandCode::Write,
            Self::Finish => CommandCode::Finish,
            Self::Save { .. } => CommandCode::Save,
            Self::Load { .. } => CommandCode::Load,
        }
    }
}

/// Reply status (the `status` field of [`Header`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum Status {
    /// The command was done; the payload is its output.
    Ok = 1,
    /// The command failed; `error_code` and the text in the payload say why.
    Error = 2,
}

/// Why a participant refused or failed a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum ErrorCode {
    /// The request's [`PROTOCOL_VERSION`] differs from the participant's.
    VersionMismatch = 1,
    /// The request's case hash differs from the participant's.
    CaseHashMismatch = 2,
    /// Malformed request: unknown command, bad kind, wrong payload length.
    BadRequest = 3,
    /// A command arrived in a state where it is not allowed (e.g. Advance before Setup).
    OutOfOrder = 4,
    /// The participant's solver failed (diverged, non-finite values, I/O error …).
    SolverFailure = 5,
    /// Anything else.
    Other = 6,
}

impl ErrorCode {
    /// Decodes a header's `error_code` field (unknown codes become [`ErrorCode::Other`]).
    pub fn from_u32(code: u32) -> Self {
        match code {
            1 => Self::VersionMismatch,
            2 => Self::CaseHashMismatch,
            3 => Self::BadRequest,
            4 => Self::OutOfOrder,
            5 => Self::SolverFailure,
            _ => Self::Other,
        }
    }

    /// Lower-case name for messages.
    pub fn name(self) -> &'static str {
        match self {
            Self::VersionMismatch => "protocol version mismatch",
            Self::CaseHashMismatch => "case hash mismatch",
            Self::BadRequest => "bad request",
            Self::OutOfOrder => "command out of order",
            Self::SolverFailure => "solver failure",
            Self::Other => "error",
        }
    }
}

/// A header that violates the message model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProtocolError {
    /// Wrong magic word: the peer does not speak this protocol at all.
    #[error("bad magic word {found:#010x} (expected {MAGIC:#010x}): not an fsi message")]
    BadMagic {
        /// The magic word received.
        found: u32,
    },
    /// Protocol versions differ.
    #[error("protocol version {found} received, this side speaks version {PROTOCOL_VERSION}")]
    VersionMismatch {
        /// The version received.
        found: u32,
    },
    /// Case hashes differ.
    #[error("case hash {found:#018x} received, this side runs case {expected:#018x}")]
    CaseHashMismatch {
        /// The hash this side expects.
        expected: u64,
        /// The hash received.
        found: u64,
    },
    /// A request was expected and something else came, or the other way round.
    #[error("message kind {found} received, expected {expected}")]
    BadKind {
        /// Kind expected.
        expected: u32,
        /// Kind received.
        found: u32,
    },
    /// Unknown command code.
    #[error("unknown command code {0}")]
    UnknownCommand(u32),
    /// Unknown status code.
    #[error("unknown status code {0}")]
    UnknownStatus(u32),
    /// The header's payload length and the payload disagree.
    #[error("header announces {announced} payload words, {received} received")]
    PayloadLength {
        /// `payload_len` of the header.
        announced: u64,
        /// Words actually received.
        received: usize,
    },
    /// An `Advance` reply too short to end with the [`ADVANCE_MONITORS`] monitor values.
    #[error(
        "`advance` reply of {received} values: it must end with {ADVANCE_MONITORS} monitor values"
    )]
    MissingMonitors {
        /// Values received.
        received: usize,
    },
    /// A reply answers another request than the one outstanding.
    #[error(
        "reply to request #{found} ({found_command}) received, request #{expected} ({expected_command}) outstanding"
    )]
    OutOfSequence {
        /// Sequence number outstanding.
        expected: u64,
        /// Command outstanding.
        expected_command: &'static str,
        /// Sequence number of the reply.
        found: u64,
        /// Command code of the reply.
        found_command: u32,
    },
}

impl Header {
    fn base(kind: u32, case_hash: u64) -> Self {
        Self {
            magic: MAGIC,
            version: PROTOCOL_VERSION,
            kind,
            command: 0,
            status: 0,
            error_code: 0,
            sequence: 0,
            window: 0,
            iteration: 0,
            step: 0,
            t: 0.0,
            dt: 0.0,
            busy_s: 0.0,
            payload_len: 0,
            text_len: 0,
            case_hash,
        }
    }

    /// The header of request number `sequence` for `command`, with `payload_len` words.
    pub fn request(command: &Command, sequence: u64, case_hash: u64, payload_len: usize) -> Self {
        let mut h = Self::base(KIND_REQUEST, case_hash);
        h.command = command.code() as u32;
        h.sequence = sequence;
        h.payload_len = payload_len as u64;
        match *command {
            Command::Setup | Command::Finish => {}
            Command::Advance {
                window,
                t,
                dt,
                iteration,
            } => {
                h.window = window;
                h.t = t;
                h.dt = dt;
                h.iteration = iteration;
            }
            Command::Accept { window } => h.window = window,
            Command::Write { step, t } => {
                h.step = step;
                h.t = t;
            }
            Command::Save { window, t } | Command::Load { window, t } => {
                h.window = window;
                h.t = t;
            }
        }
        h
    }

    /// The header of a successful reply to `request`, with `payload_len` words of output.
    /// The case hash is the replying side's own (`case_hash`), so the coupler can check it.
    pub fn reply_ok(request: &Header, case_hash: u64, payload_len: usize) -> Self {
        let mut h = Self::base(KIND_REPLY, case_hash);
        h.command = request.command;
        h.sequence = request.sequence;
        h.window = request.window;
        h.iteration = request.iteration;
        h.step = request.step;
        h.t = request.t;
        h.dt = request.dt;
        h.status = Status::Ok as u32;
        h.payload_len = payload_len as u64;
        h
    }

    /// The header of an error reply to `request`; the payload holds `text_len` bytes of text
    /// packed into `payload_len` words (see [`encode_text`]).
    pub fn reply_error(
        request: &Header,
        case_hash: u64,
        code: ErrorCode,
        text_len: usize,
        payload_len: usize,
    ) -> Self {
        let mut h = Self::reply_ok(request, case_hash, payload_len);
        h.status = Status::Error as u32;
        h.error_code = code as u32;
        h.text_len = text_len as u64;
        h
    }

    /// Checks magic word, protocol version and message kind.
    pub fn check_identity(&self, expected_kind: u32) -> Result<(), ProtocolError> {
        if self.magic != MAGIC {
            return Err(ProtocolError::BadMagic { found: self.magic });
        }
        if self.version != PROTOCOL_VERSION {
            return Err(ProtocolError::VersionMismatch {
                found: self.version,
            });
        }
        if self.kind != expected_kind {
            return Err(ProtocolError::BadKind {
                expected: expected_kind,
                found: self.kind,
            });
        }
        Ok(())
    }

    /// Checks the case hash against the one this side runs.
    pub fn check_case_hash(&self, expected: u64) -> Result<(), ProtocolError> {
        if self.case_hash != expected {
            return Err(ProtocolError::CaseHashMismatch {
                expected,
                found: self.case_hash,
            });
        }
        Ok(())
    }

    /// Checks that `received` payload words match the announced length.
    pub fn check_payload_len(&self, received: usize) -> Result<(), ProtocolError> {
        if self.payload_len != received as u64 {
            return Err(ProtocolError::PayloadLength {
                announced: self.payload_len,
                received,
            });
        }
        Ok(())
    }

    /// Decodes the command of a request header.
    pub fn decode_command(&self) -> Result<Command, ProtocolError> {
        let code = CommandCode::from_u32(self.command)
            .ok_or(ProtocolError::UnknownCommand(self.command))?;
        Ok(match code {
            CommandCode::Setup => Command::Setup,
            CommandCode::Advance => Command::Advance {
                window: self.window,
                t: self.t,
                dt: self.dt,
                iteration: self.iteration,
            },
            CommandCode::Accept => Command::Accept {
                window: self.window,
            },
            CommandCode::Write => Command::Write {
                step: self.step,
                t: self.t,
            },
            CommandCode::Finish => Command::Finish,
            CommandCode::Save => Command::Save {
                window: self.window,
                t: self.t,
            },
            CommandCode::Load => Command::Load {
                window: self.window,
                t: self.t,
            },
        })
    }

    /// Decodes the status of a reply header.
    pub fn decode_status(&self) -> Result<Status, ProtocolError> {
        match self.status {
            1 => Ok(Status::Ok),
            2 => Ok(Status::Error),
            s => Err(ProtocolError::UnknownStatus(s)),
        }
    }
}

/// Number of `f64` words that hold `bytes` bytes of text.
pub fn text_words(bytes: usize) -> usize {
    bytes.div_ceil(8)
}

/// Appends `text` to `out`, eight UTF-8 bytes per `f64` word (little-endian bit pattern,
/// zero-padded). Returns the number of bytes written. `f64::from_bits` / `to_bits` are exact
/// bit copies, so the round trip through shared memory is lossless.
pub fn encode_text(text: &str, out: &mut Vec<f64>) -> usize {
    for chunk in text.as_bytes().chunks(8) {
        let mut word = [0u8; 8];
        word[..chunk.len()].copy_from_slice(chunk);
        out.push(f64::from_bits(u64::from_le_bytes(word)));
    }
    text.len()
}

/// Inverse of [`encode_text`]: the first `len` bytes packed in `words` (invalid UTF-8 is
/// replaced, a too short payload is cut).
pub fn decode_text(words: &[f64], len: usize) -> String {
    let mut bytes = Vec::with_capacity(words.len() * 8);
    for w in words {
        bytes.extend_from_slice(&w.to_bits().to_le_bytes());
    }
    bytes.truncate(len.min(bytes.len()));
    String::from_utf8_lossy(&bytes).into_owned()
}

/// 64-bit FNV-1a hash of `bytes` (Fowler, Noll, Vo; offset basis 0xcbf29ce484222325, prime
/// 0x100000001b3). Stable across builds and platforms, unlike `std`'s `DefaultHasher`, so the
/// coupler and the participants can hash the same resolved case text independently.
pub fn case_hash(bytes: &[u8]) -> u64 {
    const OFFSET_BASIS: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    bytes
        .iter()
        .fold(OFFSET_BASIS, |h, &b| (h ^ u64::from(b)).wrapping_mul(PRIME))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn request_header_round_trips_every_command() {
        let commands = [
            Command::Setup,
            Command::Advance {
                window: 7,
                t: 0.125,
                dt: 1e-3,
                iteration: 3,
            },
            Command::Accept { window: 9 },
            Command::Write { step: 4, t: 2.5 },
            Command::Finish,
            Command::Save { window: 12, t: 0.5 },
            Command::Load {
                window: 13,
                t: 0.75,
            },
        ];
        for (i, c) in commands.iter().enumerate() {
            let h = Header::request(c, i as u64 + 1, 0xabc, 17);
            h.check_identity(KIND_REQUEST).unwrap();
            h.check_case_hash(0xabc).unwrap();
            h.check_payload_len(17).unwrap();
            assert_eq!(h.sequence, i as u64 + 1);
            assert_eq!(&h.decode_command().unwrap(), c);
        }
    }

    #[test]
    fn mismatches_are_detected() {
        let mut h = Header::request(&Command::Setup, 1, 5, 0);
        assert_eq!(
            h.check_case_hash(6),
            Err(ProtocolError::CaseHashMismatch {
                expected: 6,
                found: 5
            })
        );
        assert!(h.check_identity(KIND_REPLY).is_err());
        assert!(h.check_payload_len(1).is_err());
        h.version += 1;
        assert!(matches!(
            h.check_identity(KIND_REQUEST),
            Err(ProtocolError::VersionMismatch { .. })
        ));
        h.magic = 0;
        assert!(matches!(
            h.check_identity(KIND_REQUEST),
            Err(ProtocolError::BadMagic { found: 0 })
        ));
        h.magic = MAGIC;
        h.version = PROTOCOL_VERSION;
        h.command = 99;
        assert_eq!(h.decode_command(), Err(ProtocolError::UnknownCommand(99)));
    }

    #[test]
    fn error_reply_carries_text_losslessly() {
        let req = Header::request(
            &Command::Advance {
                window: 1,
                t: 0.0,
                dt: 1e-3,
                iteration: 0,
            },
            3,
            1,
            0,
        );
        let text = "Newton diverged after 25 iterations: ‖R‖ = 3.2e+04 (ü non-finite)";
        let mut payload = Vec::new();
        let n = encode_text(text, &mut payload);
        assert_eq!(payload.len(), text_words(n));
        let h = Header::reply_error(&req, 1, ErrorCode::SolverFailure, n, payload.len());
        assert_eq!(h.decode_status().unwrap(), Status::Error);
        assert_eq!(ErrorCode::from_u32(h.error_code), ErrorCode::SolverFailure);
        assert_eq!(h.sequence, 3);
        assert_eq!(decode_text(&payload, h.text_len as usize), text);
    }

    #[test]
    fn case_hash_is_fnv1a() {
        // Published FNV-1a 64 test vectors.
        assert_eq!(case_hash(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(case_hash(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(case_hash(b"foobar"), 0x8594_4171_f739_67e8);
    }
}
