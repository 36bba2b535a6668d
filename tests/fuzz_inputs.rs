//! Fuzzing the inputs (issue 10, Build 7): generated URDF + tolerance-file
//! pairs through load and `check`, with a fixed seed, bounded in count so that
//! CI runs it in seconds. Each case runs under `catch_unwind`; a panic fails the
//! test with the case's index (regenerate it with `fuzz_support::case`), a case
//! that runs over a minute fails it with its input.
//!
//! Longer runs, by hand (release, about 10k cases a second on one core):
//!
//! ```text
//! PARATOL_FUZZ_CASES=100000 PARATOL_FUZZ_SEED=1 cargo test --release --test fuzz_inputs -- --nocapture
//! ```

mod fuzz_support;

use std::time::Duration;

use fuzz_support::{case, check, run};

fn env_u64(key: &str, default: u64) -> u64 {
    std::env::var(key)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// Messages that may come without a line: the input has none to give.
const NO_LINE: &[&str] = &[];

#[test]
fn fuzzed_inputs_never_panic_hang_or_lose_their_line() {
    let cases = env_u64("PARATOL_FUZZ_CASES", 3000);
    let seed = env_u64("PARATOL_FUZZ_SEED", 0x5EED);
    let s = run(seed, cases, Duration::from_secs(60));
    println!(
        "{} cases (seed {seed:#x}) in {:.2?}: {} checked, {} rejected, {} panics; slowest {:.2?} (case {}), {} over 2 s",
        s.cases,
        s.total,
        s.checked,
        s.rejected,
        s.panics.len(),
        s.slowest.0,
        s.slowest.1,
        s.over_2s
    );
    if std::env::var("PARATOL_FUZZ_VERBOSE").is_ok() {
        let mut classes: Vec<_> = s.classes.iter().collect();
        classes.sort_by_key(|(_, (n, _))| std::cmp::Reverse(*n));
        println!("{} kinds of rejection; the most frequent:", classes.len());
        for (class, (n, first)) in classes.iter().take(40) {
            println!("  ×{n} (first: case {first}): {class}");
        }
    }
    for (class, (n, first)) in &s.unlocated {
        println!("  no line ×{n} (first: case {first}): {class}");
    }
    for (i, m) in s.panics.iter().take(10) {
        let c = case(seed, *i);
        println!(
            "panic in case {i}: {m}\n--- sidecar\n{}\n--- urdf\n{}",
            c.sidecar, c.urdf
        );
    }
    assert!(s.panics.is_empty(), "{} panics", s.panics.len());
    let unexpected: Vec<&String> = s
        .unlocated
        .keys()
        .filter(|c| !NO_LINE.iter().any(|ok| c.contains(ok)))
        .collect();
    assert!(
        unexpected.is_empty(),
        "errors without a line: {unexpected:#?}"
    );
    // The generator must reach both sides: valid models and each kind of rejection.
    assert!(s.checked > cases / 20 && s.rejected > cases / 2, "{s:?}");
}

/// `PARATOL_FUZZ_SHOW=N` prints case N of the seed and what it does.
#[test]
fn show_one_case() {
    let Ok(i) = std::env::var("PARATOL_FUZZ_SHOW") else {
        return;
    };
    let seed = env_u64("PARATOL_FUZZ_SEED", 0x5EED);
    let c = case(seed, i.parse().expect("a case index"));
    let dir = tempfile::tempdir().unwrap();
    println!("--- sidecar\n{}\n--- urdf\n{}", c.sidecar, c.urdf);
    println!("{:?}", check(&c, dir.path()));
}

#[test]
fn a_case_is_reproducible_from_its_index() {
    let (a, b) = (case(7, 42), case(7, 42));
    assert_eq!((a.sidecar, a.urdf), (b.sidecar, b.urdf));
    let dir = tempfile::tempdir().unwrap();
    assert_eq!(
        check(&case(7, 42), dir.path()),
        check(&case(7, 42), dir.path())
    );
}
