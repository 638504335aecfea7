//! `cargo run --release -p fluid-sph --example bench_fluid [-- DX... [--threads T...] [--seconds S] [--warmup STEPS] [--passes | --passes-wall]]`:
//! one JSON line per size and thread count (see `fluid_sph::bench`).

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut opts = fluid_sph::bench::BenchOptions::default();
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut dx = Vec::new();
    let mut threads = Vec::new();
    let mut i = 0;
    while i < args.len() {
        match args[i].as_str() {
            "--threads" => {
                i += 1;
                threads.push(args.get(i).ok_or("--threads needs a value")?.parse()?);
            }
            "--passes" => opts.pass_timing = Some(fluid_sph::solver::PassClock::ThreadCpu),
            "--passes-wall" => opts.pass_timing = Some(fluid_sph::solver::PassClock::Wall),
            "--seconds" => {
                i += 1;
                opts.seconds = args.get(i).ok_or("--seconds needs a value")?.parse()?;
            }
            "--warmup" => {
                i += 1;
                opts.warmup = args.get(i).ok_or("--warmup needs a value")?.parse()?;
            }
            a => dx.push(a.parse()?),
        }
        i += 1;
    }
    if !dx.is_empty() {
        opts.dx = dx;
    }
    if !threads.is_empty() {
        opts.threads = threads;
    }
    fluid_sph::bench::bench(&opts, |r| {
        println!("{}", serde_json::to_string(r).unwrap_or_default());
    })?;
    Ok(())
}
