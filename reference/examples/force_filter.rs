//! Sensitivity of the filtered drag and lift to the force filter's cut-off.
//!
//! `cargo run --release -p fsi-reference --example force_filter RUN_DIR [FACTOR …]`
//!
//! Measures the run's probes.csv as `fsi report` does, once per cut-off factor
//! f_c / f_ref (default 5, 10, 20; 0 = unfiltered), and prints one Markdown row per factor.

use anyhow::{Context, Result};
use fsi_reference::report::case_name_from_toml;
use fsi_reference::{MeasureOptions, Measured, Measurements, Quantity};

fn main() -> Result<()> {
    let mut args = std::env::args().skip(1);
    let dir = std::path::PathBuf::from(
        args.next()
            .context("usage: force_filter RUN_DIR [FACTOR …]")?,
    );
    let mut factors: Vec<f64> = args
        .map(|a| {
            a.parse()
                .with_context(|| format!("factor {a} is not a number"))
        })
        .collect::<Result<_>>()?;
    if factors.is_empty() {
        factors = vec![0.0, 5.0, 10.0, 20.0];
    }
    let case = case_name_from_toml(&dir.join("case.toml"))?.context("no case name in case.toml")?;
    let probes = std::fs::read_to_string(dir.join("probes.csv")).context("reading probes.csv")?;
    println!(
        "| f_c / f_ref | f_c [Hz] | drag mean ± amplitude [N/m] (frequency [Hz]) | lift mean ± amplitude [N/m] (frequency [Hz]) |"
    );
    println!("|---|---|---|---|");
    for f in factors {
        let mut opts = MeasureOptions::default();
        opts.force_filter.enabled = f > 0.0;
        opts.force_filter.cutoff_factor = f;
        let m = Measurements::from_probes_csv(&probes, &case, &opts)?;
        let cell = |q: Quantity| match m.get(q).and_then(|r| r.measured) {
            Some(Measured::Periodic {
                mean,
                amplitude,
                frequency_hz,
            }) => {
                format!("{mean:.2} ± {amplitude:.2} ({frequency_hz:.3})")
            }
            Some(Measured::Steady(v)) => format!("{v:.2}"),
            None => "not measured".into(),
        };
        let fc = m
            .force_filter
            .as_ref()
            .map_or("–".into(), |a| format!("{:.2}", a.cutoff_hz));
        let name = if f > 0.0 {
            format!("{f}")
        } else {
            "unfiltered".into()
        };
        println!(
            "| {name} | {fc} | {} | {} |",
            cell(Quantity::Drag),
            cell(Quantity::Lift)
        );
    }
    Ok(())
}
