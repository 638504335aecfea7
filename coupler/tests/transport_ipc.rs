//! The iceoryx2 transport between real processes.
//!
//! The participant processes are this test executable itself, re-run with the hidden test
//! `peer_process` selected and its role in the environment variable `PEER_ENV`.

use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use fsi_coupler::protocol::{Command as Cmd, ErrorCode, Header, PROTOCOL_VERSION};
use fsi_coupler::transport::ipc::{
    COUPLER_PID_ENV, ExitCheck, IpcCoupler, IpcParticipant, IpcSettings, RUN_ID_ENV, RunId,
};
use fsi_coupler::transport::{
    CouplerLink, CouplerTransport, HandlerError, ParticipantServer, ParticipantTransport,
    ReplyTimeouts, ServeEnd, TransportError,
};

const PEER_ENV: &str = "FSI_TRANSPORT_TEST_PEER";

/// A participant process: `PEER_ENV` = `name:case_hash:mode:offset`.
/// Modes: `echo` (Advance → 2·input + offset + iteration; Setup → [offset, n_points=3]),
/// `slow` (Advance sleeps 60 s), `badversion` (answers every request with another protocol
/// version), `stale` (coupler and participant in one process, one round trip, then sleeps:
/// to be killed).
#[test]
#[ignore = "helper: the participant process that the other tests spawn"]
fn peer_process() {
    let Ok(spec) = std::env::var(PEER_ENV) else {
        return;
    };
    let parts: Vec<&str> = spec.split(':').collect();
    let (name, hash, mode, offset) = (
        parts[0],
        parts[1].parse::<u64>().unwrap(),
        parts[2],
        parts[3].parse::<f64>().unwrap(),
    );
    let settings = IpcSettings::for_interface(1000, 4);
    match mode {
        "fail" => std::process::exit(2),
        "coupler" => {
            // A coupler process: one Setup to participant `name`, then wait to be killed.
            let run = RunId::from_env().unwrap().unwrap();
            let mut link = CouplerLink::new(
                IpcCoupler::new(&run, &[name], settings).unwrap(),
                hash,
                ReplyTimeouts::default(),
            );
            let mut out = Vec::new();
            link.call(name, &Cmd::Setup, &[], &mut out).unwrap();
            println!("COUPLER-READY");
            std::thread::sleep(Duration::from_secs(120));
        }
        "stale" => {
            let run = RunId::from_env().unwrap().unwrap();
            let mut coupler = IpcCoupler::new(&run, &[name], settings.clone()).unwrap();
            let mut part = IpcParticipant::new(&run, name, None, settings).unwrap();
            let h = Header::request(&Cmd::Setup, 1, hash, 2);
            coupler.send(name, &h, &[1.0, 2.0]).unwrap();
            let mut buf = Vec::new();
            let req = part.receive(&mut buf).unwrap();
            part.reply(&Header::reply_ok(&req, hash, 2), &buf).unwrap();
            coupler
                .receive(name, Duration::from_secs(5), &mut buf)
                .unwrap();
            println!("STALE-READY");
            std::thread::sleep(Duration::from_secs(120));
        }
        "badversion" => {
            let mut part = IpcParticipant::from_env(name, settings).unwrap();
            let mut buf = Vec::new();
            let req = part.receive(&mut buf).unwrap();
            let mut h = Header::reply_ok(&req, hash, 0);
            h.version = PROTOCOL_VERSION + 1;
            part.reply(&h, &[]).unwrap();
            // Stay until the coupler is gone (the reply lives in this process's memory).
            while part.receive(&mut buf).is_ok() {}
        }
        _ => {
            let part = IpcParticipant::from_env(name, settings).unwrap();
            if mode == "term-early" {
                // SIGTERM before the first wait (as when a Setup is already waiting)
                // SAFETY: raise() sends a signal to this thread; no memory is touched.
                unsafe {
                    libc::raise(libc::SIGTERM);
                }
            }
            let mut server = ParticipantServer::new(part, hash);
            let end = server.serve(|cmd, input, output| {
                match *cmd {
                    Cmd::Setup => output.extend_from_slice(&[offset, 3.0]),
                    Cmd::Advance { iteration, .. } => {
                        if mode == "slow" {
                            std::thread::sleep(Duration::from_secs(60));
                        }
                        if input.iter().any(|v| !v.is_finite()) {
                            return Err(HandlerError::solver("non-finite input"));
                        }
                        output.extend(input.iter().map(|v| 2.0 * v + offset + iteration as f64));
                    }
                    _ => {}
                }
                Ok(())
            });
            match end {
                Ok(ServeEnd::Finished) => {}
                Ok(ServeEnd::TerminationRequested) => std::process::exit(4),
                // The coupler vanished: end as a participant binary would.
                Err(TransportError::CouplerGone(_)) => std::process::exit(3),
                other => panic!("serve ended with {other:?}"),
            }
        }
    }
}

fn spawn_peer(run: &RunId, name: &str, hash: u64, mode: &str, offset: f64) -> Child {
    Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "peer_process",
            "--ignored",
            "--nocapture",
            "--test-threads=1",
        ])
        .env(PEER_ENV, format!("{name}:{hash}:{mode}:{offset}"))
        .env(RUN_ID_ENV, run.as_str())
        .env(COUPLER_PID_ENV, std::process::id().to_string())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .unwrap()
}

fn settings() -> IpcSettings {
    IpcSettings {
        connect_timeout: Duration::from_secs(30),
        ..IpcSettings::for_interface(1000, 4)
    }
}

fn exit_check(child: &Arc<Mutex<Child>>) -> ExitCheck {
    let child = Arc::clone(child);
    Box::new(move |_name: &str| {
        child
            .lock()
            .unwrap()
            .try_wait()
            .ok()
            .flatten()
            .map(|s| format!("{s}"))
    })
}

fn advance(window: u64, iteration: u64) -> Cmd {
    Cmd::Advance {
        window,
        t: window as f64 * 1e-3,
        dt: 1e-3,
        iteration,
    }
}

#[test]
fn round_trip_setup_advance_accept_finish() {
    let run = RunId::generate();
    let child = Arc::new(Mutex::new(spawn_peer(&run, "solid", 11, "echo", 0.5)));
    let mut coupler = IpcCoupler::new(&run, &["solid"], settings()).unwrap();
    coupler.set_exit_check(exit_check(&child));
    let mut link = CouplerLink::new(coupler, 11, ReplyTimeouts::default());
    let mut out = Vec::new();

    link.call("solid", &Cmd::Setup, &[], &mut out).unwrap();
    assert_eq!(out, [0.5, 3.0]);
    // Payloads from empty to larger than the segments were sized for (growth).
    for (w, n) in [0usize, 1, 517, 4000, 9000].into_iter().enumerate() {
        let input: Vec<f64> = (0..n).map(|i| (i as f64).sin() * 1e-3 + i as f64).collect();
        let h = link
            .call("solid", &advance(w as u64, 2), &input, &mut out)
            .unwrap();
        assert_eq!(h.window, w as u64);
        assert_eq!(h.iteration, 2);
        assert_eq!(out.len(), n);
        for (o, i) in out.iter().zip(&input) {
            assert_eq!(o.to_bits(), (2.0 * i + 0.5 + 2.0).to_bits());
        }
        link.call("solid", &Cmd::Accept { window: w as u64 }, &[], &mut out)
            .unwrap();
    }
    // A solver error arrives with its message and the participant keeps serving.
    let err = link
        .call("solid", &advance(9, 0), &[f64::NAN], &mut out)
        .unwrap_err();
    assert!(
        matches!(&err, TransportError::Remote { code: ErrorCode::SolverFailure, message, .. } if message == "non-finite input"),
        "{err}"
    );
    link.call("solid", &Cmd::Write { step: 1, t: 0.1 }, &[], &mut out)
        .unwrap();
    link.call("solid", &Cmd::Finish, &[], &mut out).unwrap();
    let status = child.lock().unwrap().wait().unwrap();
    assert!(status.success(), "{status}");
}

fn files_with_prefix(prefix: &str) -> Vec<String> {
    let mut found = Vec::new();
    let mut dirs = vec![
        std::path::PathBuf::from("/dev/shm"),
        std::path::PathBuf::from("/tmp/iceoryx2"),
        std::path::PathBuf::from("/tmp/iceoryx2/services"),
        std::path::PathBuf::from("/tmp/iceoryx2/nodes"),
    ];
    if let Ok(e) = std::fs::read_dir("/tmp/iceoryx2/nodes") {
        dirs.extend(e.flatten().map(|e| e.path()).filter(|p| p.is_dir()));
    }
    for d in dirs {
        if let Ok(e) = std::fs::read_dir(&d) {
            for f in e.flatten() {
                let n = f.file_name().to_string_lossy().into_owned();
                if n.starts_with(prefix) {
                    found.push(format!("{}/{n}", d.display()));
                }
            }
        }
    }
    found
}

#[test]
fn stale_resources_of_a_killed_run_are_harmless_and_cleaned() {
    // A run whose coupler and participant both die by SIGKILL after one round trip.
    let stale = RunId::generate();
    let mut crashed = spawn_peer(&stale, "fluid", 3, "stale", 0.0);
    let mut line = String::new();
    std::io::BufRead::read_line(
        &mut std::io::BufReader::new(crashed.stdout.as_mut().unwrap()),
        &mut line,
    )
    .unwrap();
    while !line.contains("STALE-READY") {
        line.clear();
        std::io::BufRead::read_line(
            &mut std::io::BufReader::new(crashed.stdout.as_mut().unwrap()),
            &mut line,
        )
        .unwrap();
    }
    crashed.kill().unwrap();
    crashed.wait().unwrap();
    let left = files_with_prefix(&stale.prefix());
    assert!(
        left.iter().any(|f| f.starts_with("/dev/shm/")),
        "a SIGKILLed run leaves shared memory behind: {left:?}"
    );
    // Too young to be told from a run that is creating its nodes right now: left alone.
    let report = fsi_coupler::transport::ipc::cleanup_stale_runs(
        &IpcSettings::default(),
        None,
        Duration::from_secs(3600),
    )
    .unwrap();
    assert!(!report.stale_runs.contains(&stale.prefix()), "{report:?}");
    assert!(report.young_runs >= 1, "{report:?}");
    assert_eq!(files_with_prefix(&stale.prefix()), left);

    // A new run with the same participant name works while the stale files are there.
    let run = RunId::generate();
    let child = Arc::new(Mutex::new(spawn_peer(&run, "fluid", 4, "echo", 1.0)));
    let mut coupler = IpcCoupler::new(&run, &["fluid"], settings()).unwrap();
    coupler.set_exit_check(exit_check(&child));
    let mut link = CouplerLink::new(coupler, 4, ReplyTimeouts::default());
    let mut out = Vec::new();
    link.call("fluid", &Cmd::Setup, &[], &mut out).unwrap();
    link.call("fluid", &advance(0, 0), &[1.0, 2.0], &mut out)
        .unwrap();
    assert_eq!(out, [3.0, 5.0]);

    // The cleanup removes every file of the dead run and leaves the live run alone. (The age
    // limit keeps it off files that concurrent tests are creating this very moment.)
    std::thread::sleep(Duration::from_millis(1100));
    let report = fsi_coupler::transport::ipc::cleanup_stale_runs(
        &IpcSettings::default(),
        None,
        Duration::from_secs(1),
    )
    .unwrap();
    assert!(report.stale_runs.contains(&stale.prefix()), "{report:?}");
    assert!(report.live_runs >= 1, "{report:?}");
    let left = files_with_prefix(&stale.prefix());
    assert!(left.is_empty(), "left after cleanup: {left:?}");
    link.call("fluid", &advance(1, 0), &[0.5], &mut out)
        .unwrap();
    assert_eq!(out, [2.0]);
    link.call("fluid", &Cmd::Finish, &[], &mut out).unwrap();
    assert!(child.lock().unwrap().wait().unwrap().success());
}

/// Sends Advance to a participant that computes for a minute, SIGKILLs it after 0.3 s and
/// returns the error and how long after the kill it came.
fn kill_during_advance(with_exit_check: bool) -> (TransportError, Duration) {
    let run = RunId::generate();
    let child = Arc::new(Mutex::new(spawn_peer(&run, "fluid-sph", 21, "slow", 0.0)));
    let mut coupler = IpcCoupler::new(&run, &["fluid-sph"], settings()).unwrap();
    if with_exit_check {
        coupler.set_exit_check(exit_check(&child));
    }
    let mut link = CouplerLink::new(coupler, 21, ReplyTimeouts::default());
    let mut out = Vec::new();
    link.call("fluid-sph", &Cmd::Setup, &[], &mut out).unwrap();
    link.start("fluid-sph", &advance(5, 1), &[1.0; 100])
        .unwrap();
    let killer = {
        let child = Arc::clone(&child);
        std::thread::spawn(move || {
            std::thread::sleep(Duration::from_millis(300));
            child.lock().unwrap().kill().unwrap(); // SIGKILL
            Instant::now()
        })
    };
    let err = link.finish("fluid-sph", &mut out).unwrap_err();
    let killed_at = killer.join().unwrap();
    let delay = killed_at.elapsed();
    let _ = child.lock().unwrap().wait();
    (err, delay)
}

#[test]
fn sigkilled_peer_is_reported_by_name_within_seconds() {
    for with_exit_check in [true, false] {
        let (err, delay) = kill_during_advance(with_exit_check);
        assert!(delay < Duration::from_secs(10), "{delay:?}");
        assert!(err.is_peer_gone(), "{err}");
        assert_eq!(err.participant(), Some("fluid-sph"));
        let text = err.to_string();
        assert!(text.contains("fluid-sph"), "{text}");
        if with_exit_check {
            assert!(
                matches!(err, TransportError::PeerExited { .. }) && text.contains("signal: 9"),
                "{text}"
            );
        } else {
            assert!(matches!(err, TransportError::PeerDead { .. }), "{text}");
        }
        eprintln!(
            "dead peer (exit check {with_exit_check}) reported {delay:?} after SIGKILL: {text}"
        );
    }
}

#[test]
fn participant_ends_when_the_coupler_vanishes() {
    let run = RunId::generate();
    let mut child = spawn_peer(&run, "solid", 1, "echo", 0.0);
    {
        let mut link = CouplerLink::new(
            IpcCoupler::new(&run, &["solid"], settings()).unwrap(),
            1,
            ReplyTimeouts::default(),
        );
        let mut out = Vec::new();
        link.call("solid", &Cmd::Setup, &[], &mut out).unwrap();
    } // the coupler's node goes away here, without Finish
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "participant still running"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    // The peer's serve loop returned CouplerGone (exit code 3).
    assert_eq!(status.code(), Some(3), "{status}");
}

#[test]
fn case_hash_and_version_mismatches_are_clear_errors() {
    // Participant runs another case.
    let run = RunId::generate();
    let child = Arc::new(Mutex::new(spawn_peer(&run, "solid", 1000, "echo", 0.0)));
    let mut coupler = IpcCoupler::new(&run, &["solid"], settings()).unwrap();
    coupler.set_exit_check(exit_check(&child));
    let mut link = CouplerLink::new(coupler, 1001, ReplyTimeouts::default());
    let mut out = Vec::new();
    let err = link.call("solid", &Cmd::Setup, &[], &mut out).unwrap_err();
    let text = err.to_string();
    assert!(
        matches!(
            err,
            TransportError::Remote {
                code: ErrorCode::CaseHashMismatch,
                ..
            }
        ),
        "{text}"
    );
    assert!(
        text.contains("solid") && text.contains("case hash"),
        "{text}"
    );

    // The coupler speaks another protocol version (raw header): the participant refuses.
    let transport = link.transport_mut();
    let mut h = Header::request(&Cmd::Setup, 2, 1000, 0);
    h.version = PROTOCOL_VERSION + 7;
    transport.send("solid", &h, &[]).unwrap();
    let reply = transport
        .receive("solid", Duration::from_secs(10), &mut out)
        .unwrap();
    assert_eq!(
        ErrorCode::from_u32(reply.error_code),
        ErrorCode::VersionMismatch
    );
    let text = fsi_coupler::protocol::decode_text(&out, reply.text_len as usize);
    assert!(text.contains("protocol version"), "{text}");
    drop(link);
    let _ = child.lock().unwrap().wait();

    // The participant speaks another protocol version: the coupler refuses its reply.
    let run = RunId::generate();
    let child = Arc::new(Mutex::new(spawn_peer(&run, "fluid", 5, "badversion", 0.0)));
    let mut coupler = IpcCoupler::new(&run, &["fluid"], settings()).unwrap();
    coupler.set_exit_check(exit_check(&child));
    let mut link = CouplerLink::new(coupler, 5, ReplyTimeouts::default());
    let err = link.call("fluid", &Cmd::Setup, &[], &mut out).unwrap_err();
    let text = err.to_string();
    assert!(
        matches!(&err, TransportError::Protocol { participant, .. } if participant == "fluid"),
        "{text}"
    );
    assert!(text.contains("protocol version"), "{text}");
    drop(link);
    let _ = child.lock().unwrap().wait();
}

#[test]
fn two_runs_at_once_do_not_interfere() {
    let runs = [RunId::generate(), RunId::generate()];
    let offsets = [100.0, 200.0];
    let children: Vec<_> = runs
        .iter()
        .zip(offsets)
        .map(|(r, o)| Arc::new(Mutex::new(spawn_peer(r, "solid", 9, "echo", o))))
        .collect();
    let mut links: Vec<_> = runs
        .iter()
        .zip(&children)
        .map(|(r, c)| {
            let mut coupler = IpcCoupler::new(r, &["solid"], settings()).unwrap();
            coupler.set_exit_check(exit_check(c));
            CouplerLink::new(coupler, 9, ReplyTimeouts::default())
        })
        .collect();
    let mut out = Vec::new();
    for (link, o) in links.iter_mut().zip(offsets) {
        link.call("solid", &Cmd::Setup, &[], &mut out).unwrap();
        assert_eq!(out, [o, 3.0]);
    }
    for w in 0..50u64 {
        // Both requests outstanding at once, answered in reverse order.
        for link in links.iter_mut() {
            link.start("solid", &advance(w, 0), &[w as f64]).unwrap();
        }
        for (link, o) in links.iter_mut().zip(offsets).rev() {
            link.finish("solid", &mut out).unwrap();
            assert_eq!(out, [2.0 * w as f64 + o]);
        }
    }
    // A second participant of the same name in a run is refused, not silently added.
    let second = IpcParticipant::new(&runs[0], "solid", None, settings());
    assert!(second.is_err());
    for (link, c) in links.iter_mut().zip(&children) {
        link.call("solid", &Cmd::Finish, &[], &mut out).unwrap();
        assert!(c.lock().unwrap().wait().unwrap().success());
    }
}

#[test]
fn sigterm_before_the_first_wait_still_ends_a_participant_cleanly() {
    let run = RunId::generate();
    let _coupler = IpcCoupler::new(&run, &["solid"], settings()).unwrap();
    let mut child = spawn_peer(&run, "solid", 2, "term-early", 0.0);
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "participant did not end"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    // handled (serve() saw the termination request: exit 4), not killed by the signal
    assert_eq!(status.code(), Some(4), "{status}");
}

#[test]
fn sigterm_ends_a_waiting_participant_cleanly() {
    let run = RunId::generate();
    let mut child = spawn_peer(&run, "solid", 2, "echo", 0.0);
    let mut link = CouplerLink::new(
        IpcCoupler::new(&run, &["solid"], settings()).unwrap(),
        2,
        ReplyTimeouts::default(),
    );
    let mut out = Vec::new();
    link.call("solid", &Cmd::Setup, &[], &mut out).unwrap();
    let status = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "participant ignored SIGTERM"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    // serve() returned ServeEnd::TerminationRequested (exit code 4), no crash.
    assert_eq!(status.code(), Some(4), "{status}");
    // The coupler then sees the participant gone, by name.
    let err = link
        .call("solid", &advance(0, 0), &[1.0], &mut out)
        .unwrap_err();
    assert!(
        err.is_peer_gone() && err.participant() == Some("solid"),
        "{err}"
    );
}

#[test]
fn participant_failing_at_start_up_is_reported_at_once() {
    let run = RunId::generate();
    let child = Arc::new(Mutex::new(spawn_peer(&run, "solid", 1, "fail", 0.0)));
    let mut coupler = IpcCoupler::new(&run, &["solid"], settings()).unwrap();
    coupler.set_exit_check(exit_check(&child));
    let start = Instant::now();
    let err = coupler.wait_for_participants().unwrap_err();
    assert!(
        start.elapsed() < Duration::from_secs(10),
        "{:?}",
        start.elapsed()
    );
    let text = err.to_string();
    assert!(
        matches!(err, TransportError::PeerExited { .. })
            && text.contains("solid")
            && text.contains("exit status: 2"),
        "{text}"
    );
}

#[test]
fn hanging_participant_times_out_by_name() {
    let run = RunId::generate();
    let child = Arc::new(Mutex::new(spawn_peer(&run, "fluid", 1, "slow", 0.0)));
    let mut coupler = IpcCoupler::new(&run, &["fluid"], settings()).unwrap();
    coupler.set_exit_check(exit_check(&child));
    let timeouts = ReplyTimeouts {
        setup: Duration::from_secs(30),
        command: Duration::from_millis(800),
    };
    let mut link = CouplerLink::new(coupler, 1, timeouts);
    let mut out = Vec::new();
    link.call("fluid", &Cmd::Setup, &[], &mut out).unwrap();
    let start = Instant::now();
    let err = link
        .call("fluid", &advance(0, 0), &[1.0], &mut out)
        .unwrap_err();
    let waited = start.elapsed();
    assert!(
        matches!(&err, TransportError::Timeout { participant, command: "advance", .. } if participant == "fluid"),
        "{err}"
    );
    assert!(
        waited >= Duration::from_millis(800) && waited < Duration::from_secs(5),
        "{waited:?}"
    );
    child.lock().unwrap().kill().unwrap();
    child.lock().unwrap().wait().unwrap();
}

#[test]
fn participant_ends_when_the_coupler_is_sigkilled() {
    let run = RunId::generate();
    let mut coupler = spawn_peer(&run, "solid", 6, "coupler", 0.0);
    // This test process is the participant (not a child of that coupler: no parent check).
    let part = IpcParticipant::new(&run, "solid", None, settings()).unwrap();
    let mut server = ParticipantServer::new(part, 6);
    let mut killer = None;
    let mut killed_at = None;
    let result = server.serve(|cmd, _input, _output| {
        if *cmd == Cmd::Setup {
            let pid = coupler.id();
            killer = Some(std::thread::spawn(move || {
                std::thread::sleep(Duration::from_millis(300));
                Command::new("kill")
                    .args(["-KILL", &pid.to_string()])
                    .status()
                    .unwrap();
            }));
            killed_at = Some(Instant::now());
        }
        Ok(())
    });
    let delay = killed_at.unwrap().elapsed();
    killer.unwrap().join().unwrap();
    coupler.wait().unwrap();
    assert!(
        matches!(result, Err(TransportError::CouplerGone(_))),
        "{result:?}"
    );
    assert!(delay < Duration::from_secs(10), "{delay:?}");
    eprintln!("participant saw the coupler gone {delay:?} after Setup (kill at 0.3 s): {result:?}");
}

/// The start-up cleanup of one run leaves alone the node directory that another run's node
/// has just made. iceoryx2 creates a node's details file in two steps, the directory
/// `ROOT/nodes/<node id>/` and then the file in it; until session 27 the cleanup removed every
/// empty per-node directory it had listed, so a node caught between the two steps failed
/// with `node creation: InternalError`. (A loop of 1 567 node creations beside 113 cleanups
/// did not hit that window in 30 s on the idle machine; this test makes the state itself.)
#[test]
fn cleanup_keeps_a_node_directory_that_was_just_made() {
    let nodes = std::path::PathBuf::from("/tmp/iceoryx2/nodes");
    std::fs::create_dir_all(&nodes).unwrap();
    // Not a node id (iceoryx2's listing skips names that are not numbers).
    let fresh = nodes.join(format!("fsi-test-fresh-{}", std::process::id()));
    std::fs::create_dir(&fresh).unwrap();
    let report = fsi_coupler::transport::ipc::cleanup_stale_runs(
        &IpcSettings::default(),
        None,
        Duration::from_secs(60),
    );
    let kept = fresh.is_dir();
    let _ = std::fs::remove_dir(&fresh);
    report.unwrap();
    assert!(
        kept,
        "the cleanup removed {}, made a moment before",
        fresh.display()
    );
}
