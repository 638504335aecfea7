//! Moving [`protocol`](crate::protocol) messages between the coupler and its participants.
//!
//! Two layers:
//!
//! * a raw transport moves one header + `f64` payload per message and detects dead peers:
//!   [`CouplerTransport`] on the coupler side, [`ParticipantTransport`] on the participant
//!   side. Implementations: [`in_process`] (threads and channels, for unit tests of the
//!   coupling logic) and [`ipc`] (iceoryx2 shared memory between processes; what the product
//!   runs on);
//! * the protocol on top, independent of the transport: [`CouplerLink`] numbers the requests,
//!   checks every reply (magic, version, case hash, sequence, status) and turns error replies
//!   into [`TransportError::Remote`]; [`ParticipantServer`] is the participant's main loop
//!   (`serve(|command, input, output| …)`), which checks every request the same way, enforces
//!   Setup-first and ends on Finish.
//!
//! The coupler drives one request at a time per participant (strict ping-pong), but
//! [`CouplerLink::start`] / [`CouplerLink::finish`] allow requests to two participants to be
//! outstanding at once (a parallel coupling scheme).

pub mod in_process;
pub mod ipc;

use std::time::{Duration, Instant};

use crate::protocol::{
    Command, CommandCode, ErrorCode, Header, KIND_REPLY, KIND_REQUEST, ProtocolError, Status,
    decode_text, encode_text,
};

/// Everything that can go wrong between the coupler and a participant. Every variant that
/// concerns one participant names it.
#[derive(Debug, thiserror::Error)]
pub enum TransportError {
    /// A participant name that the transport was not set up with.
    #[error("unknown participant `{0}`")]
    UnknownParticipant(String),
    /// The participant's process has exited (reported by the launcher's exit check).
    #[error("participant `{participant}` has exited: {detail}")]
    PeerExited {
        /// Participant name.
        participant: String,
        /// What the launcher knows (exit status, signal).
        detail: String,
    },
    /// The participant's node is dead or gone (crashed, killed) although its process state is
    /// unknown to the transport.
    #[error("participant `{participant}` is dead: {detail}")]
    PeerDead {
        /// Participant name.
        participant: String,
        /// How it was detected.
        detail: String,
    },
    /// The participant did not come up (create its server) in time.
    #[error("participant `{participant}` did not connect within {waited:?}")]
    NotConnected {
        /// Participant name.
        participant: String,
        /// How long the coupler waited.
        waited: Duration,
    },
    /// The participant is alive but did not answer in time.
    #[error("participant `{participant}` did not answer `{command}` within {waited:?}")]
    Timeout {
        /// Participant name.
        participant: String,
        /// The command outstanding.
        command: &'static str,
        /// How long the coupler waited.
        waited: Duration,
    },
    /// Participant side: the coupler is gone; the participant should end.
    #[error("the coupler is gone: {0}")]
    CouplerGone(String),
    /// SIGINT or SIGTERM arrived while waiting (iceoryx2 signal handling); end the run.
    #[error("termination requested (SIGINT/SIGTERM)")]
    TerminationRequested,
    /// A request was sent while the previous one to the same participant is unanswered, or a
    /// reply was awaited where no request is outstanding.
    #[error("participant `{participant}`: {detail}")]
    Sequence {
        /// Participant name.
        participant: String,
        /// What was wrong.
        detail: &'static str,
    },
    /// A message that violates the protocol.
    #[error("participant `{participant}`: {source}")]
    Protocol {
        /// Participant name (or `coupler` on the participant side).
        participant: String,
        /// The violation.
        source: ProtocolError,
    },
    /// The participant answered with an error status.
    #[error("participant `{participant}` failed `{command}`: {} – {message}", .code.name())]
    Remote {
        /// Participant name.
        participant: String,
        /// The command that failed.
        command: &'static str,
        /// The participant's error code.
        code: ErrorCode,
        /// The participant's message.
        message: String,
    },
    /// A failure of the shared-memory middleware.
    #[error("iceoryx2 failure for `{participant}` in {operation}: {detail}")]
    Ipc {
        /// Participant name (or this side's name).
        participant: String,
        /// The operation that failed.
        operation: &'static str,
        /// The middleware's error, as it prints it.
        detail: String,
    },
    /// A run id or participant name that cannot be used.
    #[error("invalid name `{name}`: {reason}")]
    InvalidName {
        /// The name.
        name: String,
        /// Why.
        reason: &'static str,
    },
}

impl TransportError {
    /// The participant this error concerns, if any.
    pub fn participant(&self) -> Option<&str> {
        match self {
            Self::UnknownParticipant(p) => Some(p),
            Self::PeerExited { participant, .. }
            | Self::PeerDead { participant, .. }
            | Self::NotConnected { participant, .. }
            | Self::Timeout { participant, .. }
            | Self::Sequence { participant, .. }
            | Self::Protocol { participant, .. }
            | Self::Remote { participant, .. }
            | Self::Ipc { participant, .. } => Some(participant),
            Self::CouplerGone(_) | Self::TerminationRequested | Self::InvalidName { .. } => None,
        }
    }

    /// Whether the error means that the participant process is gone (exited, killed, dead
    /// node), as opposed to a participant that is alive but refused or failed.
    pub fn is_peer_gone(&self) -> bool {
        matches!(self, Self::PeerExited { .. } | Self::PeerDead { .. })
    }
}

/// The coupler's end of a transport: send a request to a named participant, wait for its
/// reply. Raw: no protocol checks (see [`CouplerLink`]).
pub trait CouplerTransport {
    /// Sends one request (header + payload) to `participant`.
    fn send(
        &mut self,
        participant: &str,
        header: &Header,
        payload: &[f64],
    ) -> Result<(), TransportError>;

    /// Waits up to `timeout` for the reply of `participant` to the outstanding request;
    /// copies its payload into `payload` (cleared first) and returns its header. While
    /// waiting, the implementation checks that the participant is still alive and fails fast
    /// with [`TransportError::PeerExited`] / [`TransportError::PeerDead`] if it is not.
    fn receive(
        &mut self,
        participant: &str,
        timeout: Duration,
        payload: &mut Vec<f64>,
    ) -> Result<Header, TransportError>;
}

/// A participant's end of a transport: wait for the next request, reply to it.
pub trait ParticipantTransport {
    /// This participant's name.
    fn name(&self) -> &str;

    /// Blocks until the next request arrives (no timeout: a participant waits as long as the
    /// coupler lives); copies its payload into `payload` (cleared first) and returns its
    /// header. Fails with [`TransportError::CouplerGone`] when the coupler has died and with
    /// [`TransportError::TerminationRequested`] on SIGINT/SIGTERM.
    fn receive(&mut self, payload: &mut Vec<f64>) -> Result<Header, TransportError>;

    /// Answers the request last received.
    fn reply(&mut self, header: &Header, payload: &[f64]) -> Result<(), TransportError>;
}

/// How long the coupler waits for replies. These only guard against a participant that is
/// alive but hangs: a dead participant is detected by the transport's liveness checks within
/// a fraction of a second, whatever these are.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReplyTimeouts {
    /// Longest wait for the reply to `Setup` (s); covers reading the case, building particles
    /// or meshes and factorising. Default 600 s.
    pub setup: Duration,
    /// Longest wait for the reply to any other command (s); covers one coupling window of the
    /// slowest participant. Default 600 s.
    pub command: Duration,
}

impl Default for ReplyTimeouts {
    fn default() -> Self {
        Self {
            setup: Duration::from_secs(600),
            command: Duration::from_secs(600),
        }
    }
}

#[derive(Debug)]
struct Outstanding {
    participant: String,
    next_sequence: u64,
    pending: Option<(u64, CommandCode, Instant)>,
    timing: LinkTiming,
}

/// Time spent on the requests to one participant, to separate transport cost from compute.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LinkTiming {
    /// Requests answered (Ok or error).
    pub calls: u64,
    /// Wall time from sending each request to having its reply (s), summed.
    pub wall_s: f64,
    /// Time the participant reported spending in its handler (s), summed
    /// ([`Header::busy_s`]).
    pub busy_s: f64,
}

impl LinkTiming {
    /// Wall time not spent in the participant's handler: transport, wake-ups, and the
    /// participant's own overhead around the handler (s).
    pub fn overhead_s(&self) -> f64 {
        (self.wall_s - self.busy_s).max(0.0)
    }
}

/// The coupler side of the protocol over any [`CouplerTransport`]: numbered requests, checked
/// replies. All participants must run the same case: every reply must carry `case_hash`.
pub struct CouplerLink<T: CouplerTransport> {
    transport: T,
    case_hash: u64,
    timeouts: ReplyTimeouts,
    states: Vec<Outstanding>,
    waiting: LinkWaiting,
}

/// Where the coupler's own time goes on a [`CouplerLink`], over all participants \[s\]:
/// `send_s` in sending requests (for iceoryx2 mostly the notification, which wakes the
/// participant: the kernel's wake-up of a sleeping process on another virtual CPU is paid by
/// the sender), `wait_s` blocked for replies (the participants' handlers, their wake-ups and
/// the replies' transfer). The rest of a loop's wall time is the coupler's own work.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LinkWaiting {
    /// Time in [`CouplerLink::start`]'s send \[s\].
    pub send_s: f64,
    /// Time in [`CouplerLink::finish`]'s receive \[s\].
    pub wait_s: f64,
}

impl<T: CouplerTransport> CouplerLink<T> {
    /// Wraps `transport`; `case_hash` is the hash of the case the coupler runs
    /// ([`crate::protocol::case_hash`] of the resolved case text).
    pub fn new(transport: T, case_hash: u64, timeouts: ReplyTimeouts) -> Self {
        Self {
            transport,
            case_hash,
            timeouts,
            states: Vec::new(),
            waiting: LinkWaiting::default(),
        }
    }

    /// The transport underneath (e.g. to reach iceoryx2 specifics).
    pub fn transport_mut(&mut self) -> &mut T {
        &mut self.transport
    }

    /// The case hash this link checks.
    pub fn case_hash(&self) -> u64 {
        self.case_hash
    }

    fn state(&mut self, participant: &str) -> &mut Outstanding {
        let idx = match self
            .states
            .iter()
            .position(|s| s.participant == participant)
        {
            Some(i) => i,
            None => {
                self.states.push(Outstanding {
                    participant: participant.to_owned(),
                    next_sequence: 1,
                    pending: None,
                    timing: LinkTiming::default(),
                });
                self.states.len() - 1
            }
        };
        &mut self.states[idx]
    }

    /// Sends `command` with `input` to `participant` without waiting for the reply.
    pub fn start(
        &mut self,
        participant: &str,
        command: &Command,
        input: &[f64],
    ) -> Result<(), TransportError> {
        let case_hash = self.case_hash;
        let st = self.state(participant);
        if st.pending.is_some() {
            return Err(TransportError::Sequence {
                participant: participant.to_owned(),
                detail: "a request is already outstanding",
            });
        }
        let seq = st.next_sequence;
        st.next_sequence += 1;
        let header = Header::request(command, seq, case_hash, input.len());
        let sending = Instant::now();
        self.transport.send(participant, &header, input)?;
        self.waiting.send_s += sending.elapsed().as_secs_f64();
        self.state(participant).pending = Some((seq, command.code(), Instant::now()));
        Ok(())
    }

    /// The time spent on requests to `participant` so far (zero if never called).
    pub fn timing(&self, participant: &str) -> LinkTiming {
        self.states
            .iter()
            .find(|s| s.participant == participant)
            .map_or_else(LinkTiming::default, |s| s.timing)
    }

    /// The coupler's time in sending and in waiting so far, over all participants.
    pub fn waiting(&self) -> LinkWaiting {
        self.waiting
    }

    /// Waits for the reply of `participant` to the request sent by [`Self::start`], checks it
    /// and copies its payload into `output`. An error reply becomes
    /// [`TransportError::Remote`] with the participant's message.
    pub fn finish(
        &mut self,
        participant: &str,
        output: &mut Vec<f64>,
    ) -> Result<Header, TransportError> {
        let Some((seq, code, sent)) = self.state(participant).pending else {
            return Err(TransportError::Sequence {
                participant: participant.to_owned(),
                detail: "no request outstanding",
            });
        };
        let timeout = if code == CommandCode::Setup {
            self.timeouts.setup
        } else {
            self.timeouts.command
        };
        let waiting = Instant::now();
        let result = self.transport.receive(participant, timeout, output);
        self.waiting.wait_s += waiting.elapsed().as_secs_f64();
        let st = self.state(participant);
        st.pending = None;
        let header = result?;
        st.timing.calls += 1;
        st.timing.wall_s += sent.elapsed().as_secs_f64();
        if header.busy_s.is_finite() && header.busy_s > 0.0 {
            st.timing.busy_s += header.busy_s;
        }
        let protocol = |source| TransportError::Protocol {
            participant: participant.to_owned(),
            source,
        };
        header.check_identity(KIND_REPLY).map_err(protocol)?;
        if header.sequence != seq || header.command != code as u32 {
            return Err(protocol(ProtocolError::OutOfSequence {
                expected: seq,
                expected_command: code.name(),
                found: header.sequence,
                found_command: header.command,
            }));
        }
        header.check_payload_len(output.len()).map_err(protocol)?;
        match header.decode_status().map_err(protocol)? {
            Status::Ok => {
                header.check_case_hash(self.case_hash).map_err(protocol)?;
                Ok(header)
            }
            Status::Error => Err(TransportError::Remote {
                participant: participant.to_owned(),
                command: code.name(),
                code: ErrorCode::from_u32(header.error_code),
                message: decode_text(output, header.text_len as usize),
            }),
        }
    }

    /// Sends `command` with `input` to `participant` and waits for the checked reply, whose
    /// payload lands in `output`.
    pub fn call(
        &mut self,
        participant: &str,
        command: &Command,
        input: &[f64],
        output: &mut Vec<f64>,
    ) -> Result<Header, TransportError> {
        self.start(participant, command, input)?;
        self.finish(participant, output)
    }
}

/// The failure of a participant's command handler: becomes an error reply.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: {message}", .code.name())]
pub struct HandlerError {
    /// Category sent to the coupler.
    pub code: ErrorCode,
    /// Human-readable cause, sent in full.
    pub message: String,
}

impl HandlerError {
    /// A [`ErrorCode::SolverFailure`] with `message`.
    pub fn solver(message: impl Into<String>) -> Self {
        Self {
            code: ErrorCode::SolverFailure,
            message: message.into(),
        }
    }
}

/// How a participant's serve loop ended (other than by an error).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ServeEnd {
    /// The coupler sent `Finish` and it was answered.
    Finished,
    /// SIGINT/SIGTERM arrived while waiting for a command.
    TerminationRequested,
}

/// A participant's main loop over any [`ParticipantTransport`].
pub struct ParticipantServer<T: ParticipantTransport> {
    transport: T,
    case_hash: u64,
    input: Vec<f64>,
    output: Vec<f64>,
    set_up: bool,
}

impl<T: ParticipantTransport> ParticipantServer<T> {
    /// Serves over `transport`; `case_hash` is the hash of the case this participant runs.
    pub fn new(transport: T, case_hash: u64) -> Self {
        Self {
            transport,
            case_hash,
            input: Vec::new(),
            output: Vec::new(),
            set_up: false,
        }
    }

    /// Waits for commands and answers each with `handler(command, input, output)` until the
    /// coupler sends `Finish` (answered after the handler ran, then [`ServeEnd::Finished`]) or
    /// a termination signal arrives. Before the handler sees a request, the server checks
    /// magic, protocol version, case hash and payload length, and that `Setup` came first;
    /// violations are answered with an error reply without calling the handler. A handler
    /// error is answered as an error reply and serving goes on (the coupler decides). Returns
    /// an error when the coupler is gone or the transport fails.
    pub fn serve<F>(&mut self, mut handler: F) -> Result<ServeEnd, TransportError>
    where
        F: FnMut(&Command, &[f64], &mut Vec<f64>) -> Result<(), HandlerError>,
    {
        loop {
            let request = match self.transport.receive(&mut self.input) {
                Ok(h) => h,
                Err(TransportError::TerminationRequested) => {
                    return Ok(ServeEnd::TerminationRequested);
                }
                Err(e) => return Err(e),
            };
            self.output.clear();
            let mut busy_s = 0.0;
            let outcome = self.check(&request).and_then(|command| {
                if !self.set_up && !matches!(command, Command::Setup | Command::Finish) {
                    return Err(HandlerError {
                        code: ErrorCode::OutOfOrder,
                        message: format!("`{}` before `setup`", command.code().name()),
                    });
                }
                let start = Instant::now();
                let done = handler(&command, &self.input, &mut self.output);
                busy_s = start.elapsed().as_secs_f64();
                done.map(|()| command)
            });
            match outcome {
                Ok(command) => {
                    if command == Command::Setup {
                        self.set_up = true;
                    }
                    let mut h = Header::reply_ok(&request, self.case_hash, self.output.len());
                    h.busy_s = busy_s;
                    self.transport.reply(&h, &self.output)?;
                    if command == Command::Finish {
                        return Ok(ServeEnd::Finished);
                    }
                }
                Err(e) => {
                    self.output.clear();
                    let n = encode_text(&e.message, &mut self.output);
                    let mut h =
                        Header::reply_error(&request, self.case_hash, e.code, n, self.output.len());
                    h.busy_s = busy_s;
                    self.transport.reply(&h, &self.output)?;
                }
            }
        }
    }

    fn check(&self, request: &Header) -> Result<Command, HandlerError> {
        let bad = |code, e: ProtocolError| HandlerError {
            code,
            message: format!("participant `{}`: {e}", self.transport.name()),
        };
        request.check_identity(KIND_REQUEST).map_err(|e| {
            let code = match e {
                ProtocolError::VersionMismatch { .. } => ErrorCode::VersionMismatch,
                _ => ErrorCode::BadRequest,
            };
            bad(code, e)
        })?;
        request
            .check_case_hash(self.case_hash)
            .map_err(|e| bad(ErrorCode::CaseHashMismatch, e))?;
        request
            .check_payload_len(self.input.len())
            .map_err(|e| bad(ErrorCode::BadRequest, e))?;
        request
            .decode_command()
            .map_err(|e| bad(ErrorCode::BadRequest, e))
    }

    /// The transport underneath.
    pub fn transport_mut(&mut self) -> &mut T {
        &mut self.transport
    }
}
