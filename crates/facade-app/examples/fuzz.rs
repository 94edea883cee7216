//! The long fuzz run: `cargo run --release -p facade-app --example fuzz -- [--minutes M]
//! [--seed S]` (default 10 minutes, seed 1). Prints the outcomes as a table and every panic;
//! exits 1 when any case panicked.

#![expect(
    clippy::print_stdout,
    reason = "a command whose output is its summary table"
)]

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let value = |flag: &str, default: f64| -> f64 {
        args.iter()
            .position(|a| a == flag)
            .and_then(|i| args.get(i + 1))
            .map_or(default, |v| {
                v.parse().unwrap_or_else(|_| {
                    eprintln!("{flag} takes a number, got {v:?}");
                    std::process::exit(2)
                })
            })
    };
    let minutes = value("--minutes", 10.0).clamp(0.0, 24.0 * 60.0);
    let seed = value("--seed", 1.0) as u64;
    eprintln!("fuzzing for {minutes} minutes from seed {seed} ...");
    let report = facade_app::fuzz::run(
        seed,
        usize::MAX,
        std::time::Duration::from_secs_f64(minutes * 60.0),
    );
    println!("{}", report.table());
    for p in &report.panics {
        println!("panic: {p}");
    }
    if report.panic_count() > 0 {
        std::process::exit(1);
    }
}
