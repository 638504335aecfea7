//! `fsi`: run, check and report Turek–Hron FSI cases (being assembled).
fn main() {
    eprintln!("fsi: not assembled yet");
    std::process::exit(2);
}
