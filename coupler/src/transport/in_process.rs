//! In-process transport: participants are threads, messages go through `std::sync::mpsc`
//! channels. For unit tests of the coupling logic and of the protocol layer; the product runs
//! over [`super::ipc`].
//!
//! A participant whose thread ends (returns or panics) drops its channel ends; the coupler then
//! sees [`TransportError::PeerDead`], the in-process analogue of a crashed process.

use std::sync::mpsc::{Receiver, RecvTimeoutError, Sender, channel};
use std::time::Duration;

use super::{CouplerTransport, ParticipantTransport, TransportError};
use crate::protocol::Header;

type Message = (Header, Vec<f64>);

struct Peer {
    name: String,
    to_participant: Sender<Message>,
    from_participant: Receiver<Message>,
}

/// The coupler's end: one channel pair per participant.
#[derive(Default)]
pub struct InProcessHub {
    peers: Vec<Peer>,
}

/// A participant's end; `Send`, so it can move into the participant's thread.
pub struct InProcessParticipant {
    name: String,
    requests: Receiver<Message>,
    replies: Sender<Message>,
}

impl InProcessHub {
    /// A hub without participants.
    pub fn new() -> Self {
        Self::default()
    }

    /// Registers participant `name` and returns its end of the channels.
    pub fn add_participant(&mut self, name: &str) -> InProcessParticipant {
        let (to_participant, requests) = channel();
        let (replies, from_participant) = channel();
        self.peers.push(Peer {
            name: name.to_owned(),
            to_participant,
            from_participant,
        });
        InProcessParticipant {
            name: name.to_owned(),
            requests,
            replies,
        }
    }

    fn peer(&self, name: &str) -> Result<&Peer, TransportError> {
        self.peers
            .iter()
            .find(|p| p.name == name)
            .ok_or_else(|| TransportError::UnknownParticipant(name.to_owned()))
    }
}

fn dead(name: &str) -> TransportError {
    TransportError::PeerDead {
        participant: name.to_owned(),
        detail: "its thread has ended (channel closed)".to_owned(),
    }
}

impl CouplerTransport for InProcessHub {
    fn send(
        &mut self,
        participant: &str,
        header: &Header,
        payload: &[f64],
    ) -> Result<(), TransportError> {
        let peer = self.peer(participant)?;
        peer.to_participant
            .send((*header, payload.to_vec()))
            .map_err(|_| dead(participant))
    }

    fn receive(
        &mut self,
        participant: &str,
        timeout: Duration,
        payload: &mut Vec<f64>,
    ) -> Result<Header, TransportError> {
        let peer = self.peer(participant)?;
        match peer.from_participant.recv_timeout(timeout) {
            Ok((h, p)) => {
                payload.clear();
                payload.extend_from_slice(&p);
                Ok(h)
            }
            Err(RecvTimeoutError::Timeout) => Err(TransportError::Timeout {
                participant: participant.to_owned(),
                command: "request",
                waited: timeout,
            }),
            Err(RecvTimeoutError::Disconnected) => Err(dead(participant)),
        }
    }
}

impl ParticipantTransport for InProcessParticipant {
    fn name(&self) -> &str {
        &self.name
    }

    fn receive(&mut self, payload: &mut Vec<f64>) -> Result<Header, TransportError> {
        let (h, p) = self
            .requests
            .recv()
            .map_err(|_| TransportError::CouplerGone("the hub was dropped".to_owned()))?;
        payload.clear();
        payload.extend_from_slice(&p);
        Ok(h)
    }

    fn reply(&mut self, header: &Header, payload: &[f64]) -> Result<(), TransportError> {
        self.replies
            .send((*header, payload.to_vec()))
            .map_err(|_| TransportError::CouplerGone("the hub was dropped".to_owned()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::protocol::{Command, ErrorCode};
    use crate::transport::{CouplerLink, HandlerError, ParticipantServer, ReplyTimeouts, ServeEnd};

    fn spawn_echo(
        hub: &mut InProcessHub,
        name: &str,
        case_hash: u64,
    ) -> std::thread::JoinHandle<Result<ServeEnd, TransportError>> {
        let end = hub.add_participant(name);
        std::thread::spawn(move || {
            let mut server = ParticipantServer::new(end, case_hash);
            server.serve(|cmd, input, output| {
                match cmd {
                    Command::Advance { iteration, .. } => {
                        if input.iter().any(|v| !v.is_finite()) {
                            return Err(HandlerError::solver("non-finite interface input"));
                        }
                        output.extend(input.iter().map(|v| 2.0 * v + *iteration as f64));
                    }
                    Command::Setup => output.extend_from_slice(&[1.0, 2.0, 3.0]),
                    Command::Write { .. } => {
                        std::thread::sleep(std::time::Duration::from_millis(20))
                    }
                    _ => {}
                }
                Ok(())
            })
        })
    }

    #[test]
    fn round_trip_and_error_replies() {
        let mut hub = InProcessHub::new();
        let worker = spawn_echo(&mut hub, "echo", 42);
        let mut link = CouplerLink::new(hub, 42, ReplyTimeouts::default());
        let mut out = Vec::new();

        // Advance before Setup is refused.
        let adv = Command::Advance {
            window: 0,
            t: 0.0,
            dt: 1e-3,
            iteration: 1,
        };
        let err = link.call("echo", &adv, &[1.0], &mut out).unwrap_err();
        assert!(
            matches!(
                err,
                TransportError::Remote {
                    code: ErrorCode::OutOfOrder,
                    ..
                }
            ),
            "{err}"
        );

        link.call("echo", &Command::Setup, &[], &mut out).unwrap();
        assert_eq!(out, [1.0, 2.0, 3.0]);
        link.call("echo", &adv, &[1.0, -0.5], &mut out).unwrap();
        assert_eq!(out, [3.0, 0.0]);

        let err = link.call("echo", &adv, &[f64::NAN], &mut out).unwrap_err();
        match &err {
            TransportError::Remote {
                participant,
                command,
                code,
                message,
            } => {
                assert_eq!(participant, "echo");
                assert_eq!(*command, "advance");
                assert_eq!(*code, ErrorCode::SolverFailure);
                assert_eq!(message, "non-finite interface input");
            }
            e => panic!("unexpected {e}"),
        }
        // The participant reports its handler time: 20 ms of Write out of the wall time.
        let before = link.timing("echo");
        link.call("echo", &Command::Write { step: 1, t: 0.0 }, &[], &mut out)
            .unwrap();
        let after = link.timing("echo");
        assert_eq!(after.calls, before.calls + 1);
        assert!(after.busy_s - before.busy_s >= 0.02, "{after:?}");
        assert!(after.wall_s - before.wall_s >= after.busy_s - before.busy_s);
        link.call("echo", &Command::Finish, &[], &mut out).unwrap();
        assert_eq!(worker.join().unwrap().unwrap(), ServeEnd::Finished);
        assert_eq!(link.timing("echo").calls, 6);

        // The participant's thread has ended: the next request reports it dead, by name.
        let err = link
            .call("echo", &Command::Finish, &[], &mut out)
            .unwrap_err();
        assert!(err.is_peer_gone(), "{err}");
        assert_eq!(err.participant(), Some("echo"));
    }

    #[test]
    fn case_hash_mismatch_is_a_clear_error() {
        let mut hub = InProcessHub::new();
        let worker = spawn_echo(&mut hub, "solid", 7);
        let mut link = CouplerLink::new(hub, 8, ReplyTimeouts::default());
        let mut out = Vec::new();
        let err = link
            .call("solid", &Command::Setup, &[], &mut out)
            .unwrap_err();
        assert!(
            matches!(
                err,
                TransportError::Remote {
                    code: ErrorCode::CaseHashMismatch,
                    ..
                }
            ),
            "{err}"
        );
        let text = err.to_string();
        assert!(
            text.contains("solid") && text.contains("case hash"),
            "{text}"
        );
        link.call("solid", &Command::Finish, &[], &mut out)
            .unwrap_err();
        drop(link);
        // The server refused the Finish as well (hash mismatch), then saw the hub vanish.
        assert!(matches!(
            worker.join().unwrap(),
            Err(TransportError::CouplerGone(_))
        ));
    }
}
