//! Round-trip latency of the iceoryx2 transport between two processes.
//!
//! `cargo run --release -p fsi-coupler --example transport_latency [ROUND_TRIPS [GAP_US]]`
//!
//! Starts itself again as an echo participant (Advance: the reply has as many words as the
//! request, each computed from it), then times `CouplerLink::call(Advance)` for payloads of
//! 500 to 5000 f64 — the interface sizes of the Turek–Hron plate at Δx = 0.01 … 0.0025 with
//! 2–4 values per point. The first round trips after connecting (mapping segments) are
//! excluded. Reports mean, median, 99th percentile and maximum in µs, and the overhead
//! (round trip − handler time).
//!
//! With `GAP_US` > 0 the pattern is that of a coupled run instead of a tight ping-pong: the
//! echo's handler computes for GAP_US µs (as the fluid does while the coupler waits), and the
//! coupler computes for GAP_US µs before each request (while the echo waits), so each side
//! is woken from a wait of that length.

use std::process::{Command as Process, Stdio};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use fsi_coupler::protocol::Command;
use fsi_coupler::transport::ipc::{
    COUPLER_PID_ENV, IpcCoupler, IpcParticipant, IpcSettings, RUN_ID_ENV, RunId,
};
use fsi_coupler::transport::{CouplerLink, ParticipantServer, ReplyTimeouts, ServeEnd};

const PEER_ENV: &str = "FSI_LATENCY_PEER";
const GAP_ENV: &str = "FSI_LATENCY_GAP_US";

/// Keeps the core busy for `d` (a stand-in for a participant's compute).
fn compute_for(d: Duration) {
    let t0 = Instant::now();
    while t0.elapsed() < d {
        std::hint::spin_loop();
    }
}
const SIZES: [usize; 4] = [500, 1000, 2000, 5000];

fn peer() -> Result<()> {
    let part = IpcParticipant::from_env("echo", IpcSettings::for_interface(5000, 1))?;
    let gap = Duration::from_micros(
        std::env::var(GAP_ENV)
            .ok()
            .and_then(|g| g.parse().ok())
            .unwrap_or(0),
    );
    let mut server = ParticipantServer::new(part, 1);
    let end = server.serve(|cmd, input, output| {
        if let Command::Advance { .. } = cmd {
            compute_for(gap);
            output.extend(input.iter().map(|v| v + 1.0));
        }
        Ok(())
    })?;
    if end != ServeEnd::Finished {
        bail!("peer ended with {end:?}");
    }
    Ok(())
}

fn main() -> Result<()> {
    if std::env::var_os(PEER_ENV).is_some() {
        return peer();
    }
    let round_trips: usize = match std::env::args().nth(1) {
        Some(a) => a.parse().context("ROUND_TRIPS must be a number")?,
        None => 3000,
    };
    let gap_us: u64 = match std::env::args().nth(2) {
        Some(a) => a.parse().context("GAP_US must be a number")?,
        None => 0,
    };
    let gap = Duration::from_micros(gap_us);
    let run = RunId::generate();
    let mut child = Process::new(std::env::current_exe()?)
        .env(PEER_ENV, "1")
        .env(GAP_ENV, gap_us.to_string())
        .env(RUN_ID_ENV, run.as_str())
        .env(COUPLER_PID_ENV, std::process::id().to_string())
        .stdin(Stdio::null())
        .spawn()
        .context("starting the echo participant")?;
    let coupler = IpcCoupler::new(&run, &["echo"], IpcSettings::for_interface(5000, 1))?;
    let mut link = CouplerLink::new(coupler, 1, ReplyTimeouts::default());
    let mut out = Vec::new();
    link.call("echo", &Command::Setup, &[], &mut out)?;
    println!(
        "iceoryx2 request/response + event WaitSet, {round_trips} round trips per size (after 200 warm-up), \
         {gap_us} µs of compute on each side between them"
    );
    println!(
        "{:>8} {:>10} {:>10} {:>10} {:>10} {:>12} {:>12}",
        "f64", "mean µs", "p50 µs", "p99 µs", "max µs", "handler µs", "overhead µs"
    );
    for n in SIZES {
        let input: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let mut times = Vec::with_capacity(round_trips);
        let mut busy0 = link.timing("echo");
        for k in 0..round_trips + 200 {
            let cmd = Command::Advance {
                window: k as u64,
                t: 0.0,
                dt: 1e-3,
                iteration: 0,
            };
            compute_for(gap);
            let t0 = Instant::now();
            link.call("echo", &cmd, &input, &mut out)?;
            let dt = t0.elapsed();
            if out.len() != n || out[n - 1] != input[n - 1] + 1.0 {
                bail!("wrong echo");
            }
            if k >= 200 {
                times.push(dt);
            } else {
                busy0 = link.timing("echo");
            }
        }
        times.sort();
        let us = |d: Duration| d.as_secs_f64() * 1e6;
        let mean = times.iter().map(|d| us(*d)).sum::<f64>() / times.len() as f64;
        let busy = (link.timing("echo").busy_s - busy0.busy_s) / times.len() as f64 * 1e6;
        println!(
            "{n:>8} {mean:>10.1} {:>10.1} {:>10.1} {:>10.1} {busy:>12.1} {:>12.1}",
            us(times[times.len() / 2]),
            us(times[times.len() * 99 / 100]),
            us(times[times.len() - 1]),
            mean - busy
        );
    }
    link.call("echo", &Command::Finish, &[], &mut out)?;
    let status = child.wait()?;
    if !status.success() {
        bail!("echo participant ended with {status}");
    }
    Ok(())
}
