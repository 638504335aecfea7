//! Replays a run's `probes.csv` through the steady-stop test of `[run.steady]` and prints
//! where it would have stopped and how the settled values (time average over the trailing
//! `span`, as `summary.json` reports them) at the stop compare with those at the end of the
//! run. A run with the steady stop writes exactly the first rows of the run without it, so
//! this measures the effect of a criterion on a finished run.
//!
//! `cargo run --release -p fsi-reference --example steady_replay -- PROBES.csv
//! QUANTITY[,QUANTITY…] REL_TOL SPAN_S AFTER_S`

use fsi_reference::{Probes, SteadyCriterion, SteadyMonitor, settled};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [path, names, rel_tol, span, after] = args.as_slice() else {
        return Err("usage: steady_replay PROBES.csv Q[,Q…] REL_TOL SPAN_S AFTER_S".into());
    };
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    let probes = Probes::parse(&text)?;
    let names: Vec<String> = names.split(',').map(str::to_owned).collect();
    let criterion = SteadyCriterion {
        rel_tol: rel_tol.parse()?,
        span: span.parse()?,
        after: after.parse()?,
    };
    let series: Vec<_> = names
        .iter()
        .map(|n| probes.series(n).ok_or(format!("{path}: no column {n}")))
        .collect::<Result<_, _>>()?;
    let mut monitor = SteadyMonitor::new(names.clone(), criterion);
    let ts = &series[0];
    let mut stop = None;
    for i in 0..ts.len() {
        let t = ts.t[i];
        if t <= 0.0 {
            continue;
        }
        let values: Vec<f64> = series.iter().map(|s| s.y[i]).collect();
        if let Some(v) = monitor.push(t, &values) {
            stop = Some(v);
            break;
        }
    }
    let t_end = ts.t[ts.len() - 1];
    let Some(v) = stop else {
        println!("{path}: never settled by t = {t_end} s with {criterion:?}");
        return Ok(());
    };
    println!(
        "{path}: settled at t = {} s of {t_end} s ({:.1} % of the simulated time saved)",
        v.t,
        100.0 * (1.0 - v.t / t_end)
    );
    for (n, s) in names.iter().zip(&series) {
        let at_stop = settled(&s.window(0.0, v.t), criterion.span)?.value;
        let at_end = settled(s, criterion.span)?.value;
        println!(
            "  {n}: {at_stop:.6e} at the stop, {at_end:.6e} at the end ({:+.3} %)",
            100.0 * (at_stop - at_end) / at_end.abs()
        );
    }
    Ok(())
}
