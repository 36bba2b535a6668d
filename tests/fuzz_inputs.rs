//! Fuzzing the inputs: generated URDF + tolerance-file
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

/// Finding 7's input kinds at n and 4n, timed by hand (no time is asserted):
///
/// ```text
/// cargo test --release --test fuzz_inputs scaling -- --ignored --nocapture
/// ```
#[test]
#[ignore]
fn scaling_of_large_inputs() {
    use std::path::Path;
    use std::time::Instant;
    let urdf = "<robot name=\"r\"><link name=\"base\"/><link name=\"arm\"/>\
        <joint name=\"motor\" type=\"revolute\"><parent link=\"base\"/><child link=\"arm\"/>\
        <origin xyz=\"0.5 0 0\"/><axis xyz=\"0 0 1\"/>\
        <limit lower=\"-3\" upper=\"3\" effort=\"1\" velocity=\"1\"/></joint></robot>";
    let time = |what: &str, n: usize, sidecar: &str, urdf: &str| {
        let t = Instant::now();
        let r = paratol::model::load_from_str(
            sidecar,
            Path::new("s.yaml"),
            Some((urdf, Path::new("s.urdf"))),
        );
        let took = t.elapsed();
        let verdict = match &r {
            Ok(_) => "loads".to_string(),
            Err(e) => e.to_string().chars().take(90).collect(),
        };
        println!(
            "{what:<28} n = {n:>9}: {:>9.2} ms  ({verdict})",
            took.as_secs_f64() * 1e3
        );
    };
    for n in [50_000, 200_000, 800_000] {
        let q = format!("{}7{}", "0".repeat(n - 1), "q".repeat(n));
        let s = format!("joints:\n  motor: {{clearance: {{radial_translation: \"{q}\"}}}}\n");
        time("digits then letters", 2 * n, &s, urdf);
    }
    for n in [25_000, 99_999] {
        let mut s = String::from("joints:\n");
        for i in 0..n {
            s.push_str(&format!("  \"mot*{i}\": {{}}\n"));
        }
        s.push_str("  \"mot*0\": {}\n");
        time("joint keys, one repeated", n, &s, urdf);
    }
    for n in [5_000, 20_000] {
        let mut u = String::from("<robot name=\"c\">\n");
        for i in 0..n {
            u.push_str(&format!("<link name=\"l{i}\"/>\n"));
        }
        for i in 1..n {
            u.push_str(&format!(
                "<joint name=\"j{i}\" type=\"fixed\"><parent link=\"l{}\"/><child link=\"l{i}\"/>\
                 <origin xyz=\"0.01 0 0\"/></joint>\n",
                (i - 1) / 2
            ));
        }
        u.push_str("</robot>\n");
        time("links (binary tree)", n, "platform: l1\n", &u);
        let near = format!("platform: l{}x\n", n - 1);
        time("did you mean, n names", n, &near, &u);
        let long = format!("platform: {}\n", "l".repeat(1000));
        time("1000-char name, n names", n, &long, &u);
    }
    for n in [2 << 20, 8 << 20] {
        time(
            "n-byte name",
            n,
            &format!("platform: {}\n", "p".repeat(n)),
            urdf,
        );
    }
    time(
        "initial 1e200",
        1,
        "workspace: {initial: {motor: 1e200}}\n",
        urdf,
    );
    time(
        "clearance 1.7e308 m",
        1,
        "joints: {motor: {clearance: [0, 0, 0, 1.7e308, 0, 0]}}\n",
        urdf,
    );
    time(
        "young 1e300 GPa",
        1,
        "links: {base: {beam: {radius: 1 mm, young: 1e300 GPa, poisson: 0.3}}}\n",
        urdf,
    );
}
