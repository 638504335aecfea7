//! The transport between processes: iceoryx2 0.10 shared memory.
//!
//! Per participant `P` of a run there are three services, all under the run's prefix
//! `fsi_<run id>_` (see [`RunId`]), so that two runs on one machine never see each other:
//!
//! * `fsi/P/rr`: request/response, `[f64]` payloads with the protocol [`Header`] as user
//!   header on both directions. Lean, explicit QoS: one client (the coupler), one server (the
//!   participant; a second server with the same name is refused instead of silently receiving
//!   every request too), one request in flight, one response buffered, no safe overflow, no
//!   fire-and-forget. The payload segments are sized for [`IpcSettings::max_payload_len`]
//!   words and grow by powers of two if a message is larger.
//! * `fsi/P/to-participant` and `fsi/P/to-coupler`: event services. A sender notifies after
//!   each send; the receiver blocks in a `WaitSet` on the listener (no busy-spinning: on two
//!   cores a spinning process steals the core its peer needs). Notifications are sticky, so a
//!   notify that precedes the wait is not lost.
//!
//! Waits are cut into slices of [`IpcSettings::liveness_interval`]. After every slice without
//! a message the waiting side checks its peer: the coupler asks the launcher's
//! [`ExitCheck`] whether the child process has exited and looks the participant's iceoryx2
//! node up (`Node::list`: dead, or gone after it had been seen); a participant checks whether
//! its parent (the coupler, [`COUPLER_PID_ENV`]) is still its parent and whether the coupler's
//! node is alive. A killed peer is therefore reported within about one liveness interval.
//! Stale resources of a dead node are removed as soon as it is found.
//!
//! Crashed earlier runs: their segments carry their own prefix, so they cannot disturb a new
//! run; [`cleanup_stale_runs`] removes them (iceoryx2's dead-node cleanup, prefix by prefix),
//! and only those whose files are all older than its age limit (every `fsi run` calls it at
//! its start with 60 s), so that it never touches a run that is starting beside it.
//!
//! Signals: with [`IpcSettings::handle_termination_signals`] (default) iceoryx2 installs
//! SIGINT/SIGTERM handlers (a participant at its creation, before it can receive a request)
//! and a wait then returns
//! [`TransportError::TerminationRequested`], so a participant can flush its outputs and exit,
//! and the coupler can shut the run down. Without it, the signals keep their default action.
//!
//! iceoryx2 ports of `ipc::Service` are `!Send`: keep [`IpcCoupler`] and [`IpcParticipant`] on
//! the thread that created them, out of rayon closures.

use std::path::PathBuf;
use std::time::{Duration, Instant, SystemTime};

use iceoryx2::active_request::ActiveRequest;
use iceoryx2::node::NodeView;
use iceoryx2::pending_response::PendingResponse;
use iceoryx2::port::client::Client;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::server::Server;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::{event, request_response};
use iceoryx2::waitset::WaitSetRunResult;

use super::{CouplerTransport, ParticipantTransport, TransportError};
use crate::protocol::{CommandCode, Header};

/// Environment variable that carries the run id from the coupler to its participants.
pub const RUN_ID_ENV: &str = "FSI_RUN_ID";
/// Environment variable that carries the coupler's process id to its participants.
pub const COUPLER_PID_ENV: &str = "FSI_COUPLER_PID";
/// Name of the coupler's iceoryx2 node.
pub const COUPLER_NODE: &str = "coupler";
/// First part of every run prefix: `fsi_<run id>_`.
pub const PREFIX_STEM: &str = "fsi_";
/// Longest time a participant waits, after answering `Finish`, for the coupler to confirm.
pub const FINISH_LINGER: Duration = Duration::from_secs(5);
/// Where POSIX shared memory lives on Linux (iceoryx2's payload and management segments).
pub const SHM_DIR: &str = "/dev/shm";

type Rr = request_response::PortFactory<ipc::Service, [f64], Header, [f64], Header>;
type RrClient = Client<ipc::Service, [f64], Header, [f64], Header>;
type RrServer = Server<ipc::Service, [f64], Header, [f64], Header>;
type RrPending = PendingResponse<ipc::Service, [f64], Header, [f64], Header>;
type RrActive = ActiveRequest<ipc::Service, [f64], Header, [f64], Header>;

/// The launcher's answer to "has the process of participant `name` exited?": `Some(how)`
/// (exit status, signal) if it has, `None` while it runs.
pub type ExitCheck = Box<dyn FnMut(&str) -> Option<String>>;

/// Identifies one run; all its iceoryx2 resources carry the prefix `fsi_<id>_`.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct RunId(String);

impl RunId {
    /// Longest id accepted (keeps iceoryx2 file names short).
    pub const MAX_LEN: usize = 32;

    /// A new id, unique on this machine: process id, wall-clock nanoseconds and a per-process
    /// counter, in lower-case hex.
    pub fn generate() -> Self {
        use std::sync::atomic::{AtomicU32, Ordering};
        static COUNTER: AtomicU32 = AtomicU32::new(0);
        let nanos = SystemTime::now()
            .duration_since(SystemTime::UNIX_EPOCH)
            .map(|d| d.as_nanos() as u64)
            .unwrap_or(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        Self(format!(
            "{:x}{:x}{:x}",
            std::process::id(),
            nanos & 0xffff_ffff_ffff,
            n
        ))
    }

    /// Accepts an id of 1 to [`Self::MAX_LEN`] ASCII letters or digits.
    pub fn parse(id: &str) -> Result<Self, TransportError> {
        if id.is_empty() || id.len() > Self::MAX_LEN {
            return Err(TransportError::InvalidName {
                name: id.to_owned(),
                reason: "a run id has 1 to 32 characters",
            });
        }
        if !id.bytes().all(|b| b.is_ascii_alphanumeric()) {
            return Err(TransportError::InvalidName {
                name: id.to_owned(),
                reason: "a run id has only ASCII letters and digits",
            });
        }
        Ok(Self(id.to_owned()))
    }

    /// The id given by the coupler in [`RUN_ID_ENV`], if set.
    pub fn from_env() -> Result<Option<Self>, TransportError> {
        match std::env::var(RUN_ID_ENV) {
            Ok(v) => Self::parse(&v).map(Some),
            Err(_) => Ok(None),
        }
    }

    /// The id as text.
    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// The iceoryx2 prefix of the run's resources.
    pub fn prefix(&self) -> String {
        format!("{PREFIX_STEM}{}_", self.0)
    }
}

impl std::fmt::Display for RunId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// Knobs of the iceoryx2 transport (same values on both sides).
#[derive(Debug, Clone, PartialEq)]
pub struct IpcSettings {
    /// Payload words (f64) per message the shared-memory segments are sized for; larger
    /// messages grow a segment (power-of-two steps, one remap). Size it from the interface:
    /// points × values per point (see [`IpcSettings::for_interface`]). Default 4096.
    pub max_payload_len: usize,
    /// Length of one wait slice (s): how often a blocked side checks that its peer lives, hence
    /// the delay of dead-peer detection. Default 0.2 s.
    pub liveness_interval: Duration,
    /// How long the coupler waits for a participant to create its server, and a participant
    /// for the coupler's node to appear (s). Default 120 s.
    pub connect_timeout: Duration,
    /// Let iceoryx2 catch SIGINT/SIGTERM in waits (which then return
    /// [`TransportError::TerminationRequested`]). Default true.
    pub handle_termination_signals: bool,
    /// iceoryx2 root directory for node and service files; `None`: iceoryx2's default
    /// (`/tmp/iceoryx2/`).
    pub root: Option<PathBuf>,
}

impl Default for IpcSettings {
    fn default() -> Self {
        Self {
            max_payload_len: 4096,
            liveness_interval: Duration::from_millis(200),
            connect_timeout: Duration::from_secs(120),
            handle_termination_signals: true,
            root: None,
        }
    }
}

impl IpcSettings {
    /// Default settings with segments sized for `points` interface points carrying
    /// `values_per_point` numbers each (e.g. 2D position + velocity: 4), plus slack for
    /// headers of the payload layout.
    pub fn for_interface(points: usize, values_per_point: usize) -> Self {
        Self {
            max_payload_len: (points * values_per_point + 64).max(64),
            ..Self::default()
        }
    }

    fn signal_mode(&self) -> SignalHandlingMode {
        if self.handle_termination_signals {
            SignalHandlingMode::HandleTerminationRequests
        } else {
            SignalHandlingMode::Disabled
        }
    }
}

fn ipc_err(who: &str, operation: &'static str, e: impl std::fmt::Debug) -> TransportError {
    TransportError::Ipc {
        participant: who.to_owned(),
        operation,
        detail: format!("{e:?}"),
    }
}

/// The iceoryx2 configuration of one run: its prefix, optionally its root directory.
fn run_config(prefix: &str, settings: &IpcSettings) -> Result<Config, TransportError> {
    let mut cfg = Config::default();
    cfg.global.prefix =
        FileName::new(prefix.as_bytes()).map_err(|e| TransportError::InvalidName {
            name: format!("{prefix} ({e:?})"),
            reason: "not a valid iceoryx2 prefix",
        })?;
    if let Some(root) = &settings.root {
        let text = root.to_string_lossy();
        let path = Path::new(text.as_bytes()).map_err(|_| TransportError::InvalidName {
            name: text.to_string(),
            reason: "not a valid iceoryx2 root path",
        })?;
        cfg.global.set_root_path(&path);
    }
    Ok(cfg)
}

fn check_participant_name(name: &str) -> Result<(), TransportError> {
    let ok = !name.is_empty()
        && name.len() <= 32
        && name
            .bytes()
            .all(|b| b.is_ascii_alphanumeric() || b == b'-' || b == b'_');
    if !ok || name == COUPLER_NODE {
        return Err(TransportError::InvalidName {
            name: name.to_owned(),
            reason: "a participant name has 1 to 32 ASCII letters, digits, '-' or '_' and is not `coupler`",
        });
    }
    Ok(())
}

fn create_node(
    name: &str,
    cfg: &Config,
    settings: &IpcSettings,
) -> Result<Node<ipc::Service>, TransportError> {
    let node_name = NodeName::new(name).map_err(|e| ipc_err(name, "node name", e))?;
    NodeBuilder::new()
        .name(&node_name)
        .config(cfg)
        .signal_handling_mode(settings.signal_mode())
        .create::<ipc::Service>()
        .map_err(|e| ipc_err(name, "node creation", e))
}

fn service_name(participant: &str, what: &str) -> Result<ServiceName, TransportError> {
    ServiceName::new(&format!("fsi/{participant}/{what}"))
        .map_err(|e| ipc_err(participant, "service name", e))
}

/// The services of participant `name` (created by whichever side comes first, with the same
/// QoS from both sides).
fn open_services(
    node: &Node<ipc::Service>,
    name: &str,
) -> Result<
    (
        Rr,
        event::PortFactory<ipc::Service>,
        event::PortFactory<ipc::Service>,
    ),
    TransportError,
> {
    let rr = node
        .service_builder(&service_name(name, "rr")?)
        .request_response::<[f64], [f64]>()
        .request_user_header::<Header>()
        .response_user_header::<Header>()
        .max_clients(1)
        .max_servers(1)
        .max_nodes(2)
        .max_active_requests_per_client(1)
        .max_loaned_requests(1)
        .max_response_buffer_size(1)
        .max_borrowed_responses_per_pending_response(1)
        .enable_safe_overflow_for_requests(false)
        .enable_safe_overflow_for_responses(false)
        .enable_fire_and_forget_requests(false)
        .open_or_create()
        .map_err(|e| ipc_err(name, "request/response service", e))?;
    let event = |what: &str| {
        node.service_builder(&service_name(name, what)?)
            .event()
            .max_notifiers(1)
            .max_listeners(1)
            .max_nodes(2)
            .open_or_create()
            .map_err(|e| ipc_err(name, "event service", e))
    };
    Ok((rr, event("to-participant")?, event("to-coupler")?))
}

/// What one wait slice ended with.
enum Woken {
    /// An event arrived (or the slice was interrupted): look for data.
    Event,
    /// The slice passed without an event.
    Timeout,
}

/// Blocks on `listener` for at most `slice`, honouring termination requests; consumes the
/// listener's pending notifications.
fn wait_slice(
    waitset: &WaitSet<ipc::Service>,
    listener: &Listener<ipc::Service>,
    slice: Duration,
    who: &str,
) -> Result<Woken, TransportError> {
    let guard = waitset
        .attach_notification(listener)
        .map_err(|e| ipc_err(who, "waitset attach", e))?;
    let mut fired = false;
    let result = waitset
        .wait_and_process_once_with_timeout(
            |id| {
                if id.has_event_from(&guard) {
                    fired = true;
                }
                CallbackProgression::Continue
            },
            slice,
        )
        .map_err(|e| ipc_err(who, "waitset wait", e))?;
    drop(guard);
    // Consume the notifications, or the next wait would return at once.
    listener
        .try_wait(|_| {})
        .map_err(|e| ipc_err(who, "listener drain", e))?;
    match result {
        WaitSetRunResult::TerminationRequest => Err(TransportError::TerminationRequested),
        WaitSetRunResult::Interrupt => Ok(Woken::Event),
        _ if fired => Ok(Woken::Event),
        _ => Ok(Woken::Timeout),
    }
}

/// What [`Node::list`] says about the node called `name` under `cfg`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum NodeLife {
    Alive,
    /// Dead (crashed); its stale resources were removed (or their removal was tried).
    Dead,
    Absent,
}

fn node_life(cfg: &Config, name: &str) -> Result<NodeLife, TransportError> {
    let mut life = NodeLife::Absent;
    let mut dead = Vec::new();
    Node::<ipc::Service>::list(cfg, |state| {
        match state {
            NodeState::Alive(view) => {
                if view
                    .details()
                    .as_ref()
                    .is_some_and(|d| d.name().as_str() == name)
                {
                    life = NodeLife::Alive;
                }
            }
            NodeState::Dead(view) => {
                if view
                    .details()
                    .as_ref()
                    .is_some_and(|d| d.name().as_str() == name)
                {
                    if life == NodeLife::Absent {
                        life = NodeLife::Dead;
                    }
                    dead.push(view);
                }
            }
            NodeState::Inaccessible(_) | NodeState::Undefined(_) => {}
        }
        CallbackProgression::Continue
    })
    .map_err(|e| ipc_err(name, "node list", e))?;
    for view in dead {
        // Best effort: a failure leaves files that `cleanup_stale_runs` retries later.
        let _ = view.try_remove_stale_resources();
    }
    Ok(life)
}

struct IpcPeer {
    name: String,
    rr: Rr,
    _to_participant: event::PortFactory<ipc::Service>,
    _to_coupler: event::PortFactory<ipc::Service>,
    client: RrClient,
    notifier: Notifier<ipc::Service>,
    listener: Listener<ipc::Service>,
    pending: Option<(RrPending, &'static str)>,
    connected: bool,
}

/// The coupler's end of the iceoryx2 transport: one client per participant.
pub struct IpcCoupler {
    run: RunId,
    config: Config,
    settings: IpcSettings,
    peers: Vec<IpcPeer>,
    waitset: WaitSet<ipc::Service>,
    exit_check: Option<ExitCheck>,
    // Dropped last: the node owns the resources of the ports above.
    _node: Node<ipc::Service>,
}

impl IpcCoupler {
    /// Creates the coupler's node and, for every participant, its services and ports. Does
    /// not wait for the participants (the first request does, see
    /// [`Self::wait_for_participants`]); they may be started before or after this call with
    /// `FSI_RUN_ID=<run>` in their environment.
    pub fn new(
        run: &RunId,
        participants: &[&str],
        settings: IpcSettings,
    ) -> Result<Self, TransportError> {
        let config = run_config(&run.prefix(), &settings)?;
        let node = create_node(COUPLER_NODE, &config, &settings)?;
        let mut peers = Vec::with_capacity(participants.len());
        for &name in participants {
            check_participant_name(name)?;
            if peers.iter().any(|p: &IpcPeer| p.name == name) {
                return Err(TransportError::InvalidName {
                    name: name.to_owned(),
                    reason: "participant named twice",
                });
            }
            let (rr, to_participant, to_coupler) = open_services(&node, name)?;
            let client = rr
                .client_builder()
                .initial_max_slice_len(settings.max_payload_len.max(1))
                .allocation_strategy(AllocationStrategy::PowerOfTwo)
                .create()
                .map_err(|e| ipc_err(name, "client creation", e))?;
            let notifier = to_participant
                .notifier_builder()
                .create()
                .map_err(|e| ipc_err(name, "notifier creation", e))?;
            let listener = to_coupler
                .listener_builder()
                .create()
                .map_err(|e| ipc_err(name, "listener creation", e))?;
            peers.push(IpcPeer {
                name: name.to_owned(),
                rr,
                _to_participant: to_participant,
                _to_coupler: to_coupler,
                client,
                notifier,
                listener,
                pending: None,
                connected: false,
            });
        }
        let waitset = WaitSetBuilder::new()
            .signal_handling_mode(settings.signal_mode())
            .create::<ipc::Service>()
            .map_err(|e| ipc_err(COUPLER_NODE, "waitset creation", e))?;
        Ok(Self {
            run: run.clone(),
            config,
            settings,
            peers,
            waitset,
            exit_check: None,
            _node: node,
        })
    }

    /// Installs the launcher's check whether a participant's process has exited; consulted
    /// in every wait slice.
    pub fn set_exit_check(&mut self, check: ExitCheck) {
        self.exit_check = Some(check);
    }

    /// The run this coupler serves.
    pub fn run_id(&self) -> &RunId {
        &self.run
    }

    /// Waits until every participant has created its server (up to
    /// [`IpcSettings::connect_timeout`] each), failing early if one exits or dies.
    pub fn wait_for_participants(&mut self) -> Result<(), TransportError> {
        for i in 0..self.peers.len() {
            self.ensure_connected(i)?;
        }
        Ok(())
    }

    fn index(&self, name: &str) -> Result<usize, TransportError> {
        self.peers
            .iter()
            .position(|p| p.name == name)
            .ok_or_else(|| TransportError::UnknownParticipant(name.to_owned()))
    }

    /// Exit check, then the node list. `Ok(())` while the participant lives.
    fn check_alive(&mut self, i: usize) -> Result<(), TransportError> {
        let name = self.peers[i].name.clone();
        if let Some(check) = self.exit_check.as_mut()
            && let Some(detail) = check(&name)
        {
            // Remove what a killed process left behind.
            let _ = node_life(&self.config, &name);
            return Err(TransportError::PeerExited {
                participant: name,
                detail,
            });
        }
        match node_life(&self.config, &name)? {
            NodeLife::Alive => Ok(()),
            NodeLife::Dead => Err(TransportError::PeerDead {
                participant: name,
                detail: "its iceoryx2 node is dead (process killed or crashed)".to_owned(),
            }),
            NodeLife::Absent if self.peers[i].connected => Err(TransportError::PeerDead {
                participant: name,
                detail: "its iceoryx2 node has vanished".to_owned(),
            }),
            NodeLife::Absent => Ok(()),
        }
    }

    fn ensure_connected(&mut self, i: usize) -> Result<(), TransportError> {
        if self.peers[i].connected {
            return Ok(());
        }
        let start = Instant::now();
        loop {
            let servers = self.peers[i].rr.dynamic_config().number_of_servers();
            if servers >= 1 {
                self.peers[i].connected = true;
                return Ok(());
            }
            self.check_alive(i)?;
            let waited = start.elapsed();
            if waited >= self.settings.connect_timeout {
                return Err(TransportError::NotConnected {
                    participant: self.peers[i].name.clone(),
                    waited,
                });
            }
            let slice = self
                .settings
                .liveness_interval
                .min(self.settings.connect_timeout - waited);
            let peer = &self.peers[i];
            wait_slice(&self.waitset, &peer.listener, slice, &peer.name)?;
        }
    }
}

impl CouplerTransport for IpcCoupler {
    fn send(
        &mut self,
        participant: &str,
        header: &Header,
        payload: &[f64],
    ) -> Result<(), TransportError> {
        let i = self.index(participant)?;
        if self.peers[i].pending.is_some() {
            return Err(TransportError::Sequence {
                participant: participant.to_owned(),
                detail: "a request is already outstanding",
            });
        }
        self.ensure_connected(i)?;
        let peer = &mut self.peers[i];
        let mut request = peer
            .client
            .loan_slice_uninit(payload.len())
            .map_err(|e| ipc_err(participant, "request loan", e))?;
        *request.user_header_mut() = *header;
        let pending = request
            .write_from_slice(payload)
            .send()
            .map_err(|e| ipc_err(participant, "request send", e))?;
        peer.notifier
            .notify()
            .map_err(|e| ipc_err(participant, "notify", e))?;
        let command = CommandCode::from_u32(header.command).map_or("request", |c| c.name());
        peer.pending = Some((pending, command));
        Ok(())
    }

    fn receive(
        &mut self,
        participant: &str,
        timeout: Duration,
        payload: &mut Vec<f64>,
    ) -> Result<Header, TransportError> {
        let i = self.index(participant)?;
        let Some(command) = self.peers[i].pending.as_ref().map(|p| p.1) else {
            return Err(TransportError::Sequence {
                participant: participant.to_owned(),
                detail: "no request outstanding",
            });
        };
        let start = Instant::now();
        let mut last_check = Instant::now();
        let mut check_due = false;
        loop {
            let peer = &mut self.peers[i];
            let Some((pending, _)) = peer.pending.as_ref() else {
                unreachable!("checked above");
            };
            let received = pending
                .receive()
                .map_err(|e| ipc_err(participant, "response receive", e))?;
            if let Some(response) = received {
                let header = *response.user_header();
                payload.clear();
                payload.extend_from_slice(response.payload());
                drop(response);
                peer.pending = None;
                // One request in flight: what the listener holds now belongs to this reply.
                peer.listener
                    .try_wait(|_| {})
                    .map_err(|e| ipc_err(participant, "listener drain", e))?;
                if header.command == CommandCode::Finish as u32 {
                    // Let the participant go (it lingers until it has been heard).
                    let _ = peer.notifier.notify();
                }
                return Ok(header);
            }
            let waited = start.elapsed();
            if waited >= timeout {
                peer.pending = None;
                return Err(TransportError::Timeout {
                    participant: participant.to_owned(),
                    command,
                    waited,
                });
            }
            if check_due || last_check.elapsed() >= self.settings.liveness_interval {
                last_check = Instant::now();
                check_due = false;
                if let Err(e) = self.check_alive(i) {
                    // A reply sent just before the end still counts.
                    if let Some((pending, _)) = self.peers[i].pending.as_ref()
                        && let Ok(Some(response)) = pending.receive()
                    {
                        let header = *response.user_header();
                        payload.clear();
                        payload.extend_from_slice(response.payload());
                        drop(response);
                        self.peers[i].pending = None;
                        return Ok(header);
                    }
                    self.peers[i].pending = None;
                    return Err(e);
                }
            }
            let slice = self.settings.liveness_interval.min(timeout - waited);
            let peer = &self.peers[i];
            if let Woken::Timeout = wait_slice(&self.waitset, &peer.listener, slice, &peer.name)? {
                check_due = true;
            }
        }
    }
}

/// A participant's end of the iceoryx2 transport: the server of its request/response
/// service.
pub struct IpcParticipant {
    name: String,
    config: Config,
    settings: IpcSettings,
    coupler_pid: Option<u32>,
    coupler_seen: bool,
    started: Instant,
    _rr: Rr,
    _to_participant: event::PortFactory<ipc::Service>,
    _to_coupler: event::PortFactory<ipc::Service>,
    server: RrServer,
    notifier: Notifier<ipc::Service>,
    listener: Listener<ipc::Service>,
    waitset: WaitSet<ipc::Service>,
    active: Option<RrActive>,
    _node: Node<ipc::Service>,
}

impl IpcParticipant {
    /// Creates the node `name` of run `run` and its server. `coupler_pid`: the process id of
    /// the coupler when it is this process's parent (then the participant also ends when it
    /// is re-parented, i.e. the coupler died).
    pub fn new(
        run: &RunId,
        name: &str,
        coupler_pid: Option<u32>,
        settings: IpcSettings,
    ) -> Result<Self, TransportError> {
        check_participant_name(name)?;
        let config = run_config(&run.prefix(), &settings)?;
        let node = create_node(name, &config, &settings)?;
        if settings.handle_termination_signals {
            // iceoryx2 installs its SIGINT/SIGTERM handlers at the first termination check.
            // Make that check now, before the server exists: otherwise a participant that
            // finds its Setup already waiting (a loaded machine) answers it without a wait, and
            // a SIGTERM then has the default action (no flushed outputs).
            node.wait(Duration::ZERO)
                .map_err(|_| TransportError::TerminationRequested)?;
        }
        let (rr, to_participant, to_coupler) = open_services(&node, name)?;
        let listener = to_participant
            .listener_builder()
            .create()
            .map_err(|e| ipc_err(name, "listener creation", e))?;
        let notifier = to_coupler
            .notifier_builder()
            .create()
            .map_err(|e| ipc_err(name, "notifier creation", e))?;
        // Created last: the coupler treats an existing server as "ready".
        let server = rr
            .server_builder()
            .initial_max_slice_len(settings.max_payload_len.max(1))
            .allocation_strategy(AllocationStrategy::PowerOfTwo)
            .max_loaned_responses_per_request(1)
            .create()
            .map_err(|e| {
                ipc_err(
                    name,
                    "server creation (is another participant of this name running?)",
                    e,
                )
            })?;
        // Wake a coupler that is waiting for us.
        notifier.notify().map_err(|e| ipc_err(name, "notify", e))?;
        let waitset = WaitSetBuilder::new()
            .signal_handling_mode(settings.signal_mode())
            .create::<ipc::Service>()
            .map_err(|e| ipc_err(name, "waitset creation", e))?;
        Ok(Self {
            name: name.to_owned(),
            config,
            settings,
            coupler_pid,
            coupler_seen: false,
            started: Instant::now(),
            _rr: rr,
            _to_participant: to_participant,
            _to_coupler: to_coupler,
            server,
            notifier,
            listener,
            waitset,
            active: None,
            _node: node,
        })
    }

    /// Creates the participant from the environment the coupler sets: [`RUN_ID_ENV`]
    /// (required) and [`COUPLER_PID_ENV`] (optional).
    pub fn from_env(name: &str, settings: IpcSettings) -> Result<Self, TransportError> {
        let run = RunId::from_env()?.ok_or_else(|| TransportError::InvalidName {
            name: RUN_ID_ENV.to_owned(),
            reason: "environment variable not set: the coupler passes the run id in it",
        })?;
        let pid = std::env::var(COUPLER_PID_ENV)
            .ok()
            .and_then(|v| v.parse().ok());
        Self::new(&run, name, pid, settings)
    }

    fn check_coupler(&mut self) -> Result<(), TransportError> {
        if let Some(pid) = self.coupler_pid {
            let parent = std::os::unix::process::parent_id();
            if parent != pid {
                return Err(TransportError::CouplerGone(format!(
                    "parent process is now {parent}, the coupler was {pid}"
                )));
            }
        }
        match node_life(&self.config, COUPLER_NODE)? {
            NodeLife::Alive => {
                self.coupler_seen = true;
                Ok(())
            }
            NodeLife::Dead => Err(TransportError::CouplerGone(
                "its iceoryx2 node is dead (killed or crashed)".to_owned(),
            )),
            NodeLife::Absent if self.coupler_seen => Err(TransportError::CouplerGone(
                "its iceoryx2 node has vanished".to_owned(),
            )),
            NodeLife::Absent if self.started.elapsed() > self.settings.connect_timeout => {
                Err(TransportError::CouplerGone(format!(
                    "no coupler node appeared within {:?}",
                    self.settings.connect_timeout
                )))
            }
            NodeLife::Absent => Ok(()),
        }
    }
}

impl IpcParticipant {
    /// After answering `Finish`, waits (at most [`FINISH_LINGER`]) until the coupler confirms
    /// that it has read the answer or is gone: the reply lives in this process's shared
    /// memory, which disappears when the process exits.
    fn linger_after_finish(&mut self) {
        let start = Instant::now();
        while start.elapsed() < FINISH_LINGER {
            match wait_slice(
                &self.waitset,
                &self.listener,
                self.settings.liveness_interval,
                &self.name,
            ) {
                Ok(Woken::Event) | Err(_) => return,
                Ok(Woken::Timeout) => {
                    if self.check_coupler().is_err() {
                        return;
                    }
                }
            }
        }
    }
}

impl ParticipantTransport for IpcParticipant {
    fn name(&self) -> &str {
        &self.name
    }

    fn receive(&mut self, payload: &mut Vec<f64>) -> Result<Header, TransportError> {
        // An unanswered request is dropped (the client then sees the stream end).
        self.active = None;
        let mut last_check = Instant::now();
        let mut check_due = false;
        loop {
            let received = self
                .server
                .receive()
                .map_err(|e| ipc_err(&self.name, "request receive", e))?;
            if let Some(request) = received {
                let header = *request.user_header();
                payload.clear();
                payload.extend_from_slice(request.payload());
                self.active = Some(request);
                self.coupler_seen = true;
                // One request in flight: what the listener holds now belongs to this request.
                self.listener
                    .try_wait(|_| {})
                    .map_err(|e| ipc_err(&self.name, "listener drain", e))?;
                return Ok(header);
            }
            if check_due || last_check.elapsed() >= self.settings.liveness_interval {
                last_check = Instant::now();
                check_due = false;
                self.check_coupler()?;
            }
            if let Woken::Timeout = wait_slice(
                &self.waitset,
                &self.listener,
                self.settings.liveness_interval,
                &self.name,
            )? {
                check_due = true;
            }
        }
    }

    fn reply(&mut self, header: &Header, payload: &[f64]) -> Result<(), TransportError> {
        let Some(request) = self.active.take() else {
            return Err(TransportError::Sequence {
                participant: self.name.clone(),
                detail: "reply without a request",
            });
        };
        let mut response = request
            .loan_slice_uninit(payload.len())
            .map_err(|e| ipc_err(&self.name, "response loan", e))?;
        *response.user_header_mut() = *header;
        response
            .write_from_slice(payload)
            .send()
            .map_err(|e| ipc_err(&self.name, "response send", e))?;
        drop(request);
        self.notifier
            .notify()
            .map_err(|e| ipc_err(&self.name, "notify", e))?;
        if header.command == CommandCode::Finish as u32 {
            self.linger_after_finish();
        }
        Ok(())
    }
}

/// What [`cleanup_stale_runs`] did.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct CleanupReport {
    /// Run prefixes found with no live node (crashed or finished runs).
    pub stale_runs: Vec<String>,
    /// Dead nodes whose resources iceoryx2 removed.
    pub dead_nodes_removed: usize,
    /// Dead nodes whose removal failed.
    pub dead_nodes_failed: usize,
    /// Left-over files removed afterwards (e.g. the 16-byte `global_mgmt` file that iceoryx2
    /// never removes).
    pub files_removed: usize,
    /// Run prefixes skipped because a node of theirs is alive (a concurrent run).
    pub live_runs: usize,
    /// Run prefixes skipped because a file of theirs is younger than the age limit (a run
    /// starting now, or one that ended moments ago).
    pub young_runs: usize,
}

fn prefix_of(file_name: &str) -> Option<&str> {
    let rest = file_name.strip_prefix(PREFIX_STEM)?;
    let end = rest.find('_')?;
    let id = &rest[..end];
    (!id.is_empty() && id.len() <= RunId::MAX_LEN && id.bytes().all(|b| b.is_ascii_alphanumeric()))
        .then(|| &file_name[..PREFIX_STEM.len() + end + 1])
}

/// The directories where iceoryx2 keeps files of a run (shared memory, root, its `nodes/`
/// and `services/` sub-directories and the per-node directories below `nodes/`).
fn resource_dirs(settings: &IpcSettings) -> Vec<PathBuf> {
    let root = match &settings.root {
        Some(r) => r.clone(),
        None => {
            let cfg = Config::default();
            PathBuf::from(cfg.global.root_path().as_str())
        }
    };
    let mut dirs = vec![PathBuf::from(SHM_DIR), root.clone(), root.join("services")];
    let nodes = root.join("nodes");
    if let Ok(entries) = std::fs::read_dir(&nodes) {
        dirs.extend(
            entries
                .flatten()
                .filter(|e| e.file_type().is_ok_and(|t| t.is_dir()))
                .map(|e| e.path()),
        );
    }
    dirs.push(nodes);
    dirs
}

/// Removes what crashed (or merely finished) earlier runs left in shared memory and in the
/// iceoryx2 root: for every run prefix `fsi_<id>_` found there, other than `keep`'s, whose
/// files are all older than `min_age` and whose nodes are all dead or gone, iceoryx2's own
/// dead-node cleanup runs under that prefix, and then the prefix's files are deleted (what
/// iceoryx2 leaves on purpose, like the `global_mgmt` file, or after a failed cleanup). Runs
/// with a live node are left alone, and so are runs with a file younger than `min_age`: a run
/// that is creating its nodes at this moment has neither a live node nor old files, and
/// listing or cleaning its half-made nodes (or removing a node directory it has just made)
/// makes its node creation fail (most likely what stopped one coupled test run in session 27
/// with `iceoryx2 failure for coupler in node creation: InternalError`, ten coupled runs
/// starting together beside a long run). So this is safe while
/// other runs start or go on. A new run works without this call (its prefix differs); the call
/// only keeps `/dev/shm` from filling up, and a run that crashed less than `min_age` ago is
/// cleaned by a later call.
pub fn cleanup_stale_runs(
    settings: &IpcSettings,
    keep: Option<&RunId>,
    min_age: Duration,
) -> Result<CleanupReport, TransportError> {
    let keep = keep.map(RunId::prefix);
    let dirs = resource_dirs(settings);
    let now = SystemTime::now();
    let age = |m: std::io::Result<std::fs::Metadata>| {
        // A file whose time cannot be read counts as new (it is left alone).
        m.and_then(|m| m.modified()).map_or(Duration::ZERO, |t| {
            now.duration_since(t).unwrap_or_default()
        })
    };
    // Every prefix with the age of its newest file.
    let mut prefixes: Vec<(String, Duration)> = Vec::new();
    for dir in &dirs {
        let Ok(entries) = std::fs::read_dir(dir) else {
            continue;
        };
        for entry in entries.flatten() {
            let name = entry.file_name();
            let Some(p) = name.to_str().and_then(prefix_of) else {
                continue;
            };
            if Some(p) == keep.as_deref() {
                continue;
            }
            let a = age(entry.metadata());
            match prefixes.iter_mut().find(|(q, _)| q == p) {
                Some((_, newest)) => *newest = (*newest).min(a),
                None => prefixes.push((p.to_owned(), a)),
            }
        }
    }
    let mut report = CleanupReport::default();
    for (prefix, newest) in prefixes {
        if newest < min_age {
            report.young_runs += 1;
            continue;
        }
        let cfg = run_config(&prefix, settings)?;
        let mut alive = 0usize;
        let mut dead = Vec::new();
        Node::<ipc::Service>::list(&cfg, |state| {
            match state {
                NodeState::Alive(_) => alive += 1,
                NodeState::Dead(view) => dead.push(view),
                NodeState::Inaccessible(_) | NodeState::Undefined(_) => {}
            }
            CallbackProgression::Continue
        })
        .map_err(|e| ipc_err(&prefix, "node list", e))?;
        if alive > 0 {
            report.live_runs += 1;
            continue;
        }
        for view in dead {
            match view.try_remove_stale_resources() {
                Ok(()) => report.dead_nodes_removed += 1,
                Err(_) => report.dead_nodes_failed += 1,
            }
        }
        for dir in &dirs {
            let Ok(entries) = std::fs::read_dir(dir) else {
                continue;
            };
            for entry in entries.flatten() {
                let is_ours = entry
                    .file_name()
                    .to_str()
                    .is_some_and(|n| n.starts_with(prefix.as_str()));
                let old_enough = age(entry.metadata()) >= min_age;
                let is_file = entry.file_type().is_ok_and(|t| !t.is_dir());
                if is_ours && old_enough && is_file && std::fs::remove_file(entry.path()).is_ok() {
                    report.files_removed += 1;
                }
            }
        }
        report.stale_runs.push(prefix);
    }
    // Per-node directories emptied by the cleanup; not one that a starting run has just made
    // and not yet filled (its time is its last change).
    for dir in dirs
        .iter()
        .filter(|d| d.parent().is_some_and(|p| p.ends_with("nodes")))
    {
        if age(std::fs::metadata(dir)) >= min_age {
            let _ = std::fs::remove_dir(dir);
        }
    }
    Ok(report)
}
