//! The short, fixed-seed fuzz run (its own test binary: the harness silences the panic hook
//! while it runs, which must not hide other tests' messages).

#[test]
fn a_fixed_seed_fuzz_run_has_no_panic_and_reaches_every_outcome() {
    let report = facade_app::fuzz::run(7, 400, std::time::Duration::from_secs(300));
    eprintln!("{}", report.table());
    assert_eq!(report.panic_count(), 0, "panics: {:#?}", report.panics);
    assert_eq!(report.cases, 400, "the run finished its cases");
    for class in [
        "document accepted",
        "document refused",
        "photo refused",
        "photo built",
    ] {
        assert!(
            report.outcomes.get(class).copied().unwrap_or(0) > 0,
            "no case was {class}: {:?}",
            report.outcomes
        );
    }
}
