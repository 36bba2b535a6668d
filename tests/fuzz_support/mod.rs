//! The fuzz harness shared by `tests/fuzz_inputs.rs`: generated URDF +
//! tolerance-file pairs driven through the library's load and `check` path
//! (load, graph, initial assembly, mobility, layout), each case in-process
//! under `catch_unwind` on a worker thread, so that a panic is reported with
//! its input and a hang stops the run with its input instead of blocking it.

pub mod gen_sidecar;
pub mod gen_urdf;

use std::collections::BTreeMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use paratol::graph;
use paratol::kin::{mobility, Data};
use paratol::linear::Layout;
use paratol::model::rng::SplitMix64;
use paratol::model::{load, load_from_str};
use paratol::sweep::assemble_initial;
use paratol::Error;

/// Small draws on top of the crate's generator (no new dependency).
pub trait Rng {
    /// Uniform in 0..n (0 when n = 0).
    fn below(&mut self, n: usize) -> usize;
}

impl Rng for SplitMix64 {
    fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next_u64() % n as u64) as usize
        }
    }
}

thread_local! {
    static CLEAN: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// A damage decision: one chance in `n`, never while a clean case is generated
/// (half the cases are well-formed, so that the check path past loading is reached).
pub fn spoil(r: &mut SplitMix64, n: usize) -> bool {
    r.below(n) == 0 && !CLEAN.with(|c| c.get())
}

pub fn pick<'a, T>(r: &mut SplitMix64, items: &'a [T]) -> &'a T {
    &items[r.below(items.len())]
}

/// One generated input.
#[derive(Clone)]
pub struct Case {
    pub index: u64,
    pub sidecar: String,
    pub urdf: String,
    /// Read from files, with these bytes spliced into the tolerance file (invalid UTF-8).
    pub raw_bytes: Option<Vec<u8>>,
}

/// What one case did.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// Loaded and checked.
    Checked,
    /// Rejected; `located` when the message gives a line.
    Rejected {
        located: bool,
        message: String,
    },
    Panicked(String),
}

/// The case of index `index` under `seed`: reproducible one by one.
pub fn case(seed: u64, index: u64) -> Case {
    let mut r = SplitMix64::new(seed ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15));
    CLEAN.with(|c| c.set(r.below(2) == 0));
    let robot = gen_urdf::robot(&mut r, 12);
    let sidecar = gen_sidecar::sidecar(&mut r, &robot);
    let raw_bytes = spoil(&mut r, 40).then(|| {
        let mut b = sidecar.clone().into_bytes();
        let at = r.below(b.len() + 1);
        b.insert(at, 0xFF);
        b
    });
    Case {
        index,
        sidecar,
        urdf: robot.text,
        raw_bytes,
    }
}

fn located(e: &Error) -> bool {
    match e {
        Error::Sidecar { at, .. } => at.is_some(),
        Error::Urdf { message, .. } => message.starts_with("line "),
        _ => false,
    }
}

/// Load and check one case (the work of `paratol check`).
pub fn check(case: &Case, dir: &Path) -> Outcome {
    let loaded = match &case.raw_bytes {
        Some(bytes) => {
            let (s, u) = (dir.join("fuzz.yaml"), dir.join("fuzz.urdf"));
            if std::fs::write(&s, bytes).is_err() || std::fs::write(&u, &case.urdf).is_err() {
                return Outcome::Checked;
            }
            load(&s, Some(&u))
        }
        None => load_from_str(
            &case.sidecar,
            Path::new("fuzz.yaml"),
            Some((&case.urdf, Path::new("fuzz.urdf"))),
        ),
    };
    let model = match loaded {
        Ok(m) => m,
        Err(e) => {
            return Outcome::Rejected {
                located: located(&e),
                message: e.to_string(),
            }
        }
    };
    let _graph = graph::build(&model);
    let mut data = Data::new(&model);
    let init = assemble_initial(&model, &mut data);
    if init.converged {
        let _ = mobility(&model, &data);
    }
    let _ = Layout::new(&model);
    Outcome::Checked
}

/// Totals of a run.
#[derive(Debug, Default)]
pub struct Stats {
    pub cases: u64,
    pub checked: u64,
    pub rejected: u64,
    pub unlocated: BTreeMap<String, (u64, u64)>,
    /// Every rejection by message kind (count, first case).
    pub classes: BTreeMap<String, (u64, u64)>,
    pub panics: Vec<(u64, String)>,
    pub slowest: (Duration, u64),
    pub over_2s: u64,
    pub total: Duration,
}

/// A message with its names and numbers blanked, to count messages by kind.
pub fn message_class(m: &str) -> String {
    let m = m.split_once(": ").map_or(m, |(_, rest)| rest);
    let mut out = String::new();
    let mut in_tick = false;
    for c in m.chars().take(90) {
        match c {
            '`' => {
                in_tick = !in_tick;
                out.push('`');
            }
            _ if in_tick => {}
            c if c.is_ascii_digit() => {
                if !out.ends_with('#') {
                    out.push('#');
                }
            }
            c => out.push(c),
        }
    }
    out
}

/// Run `cases` cases from `seed` with a per-case limit of `timeout`; a case that
/// exceeds it ends the run with its index (the worker is left behind).
pub fn run(seed: u64, cases: u64, timeout: Duration) -> Stats {
    let dir = tempfile::tempdir().expect("temp dir");
    let dir_path = dir.path().to_path_buf();
    let (job_tx, job_rx) = mpsc::channel::<Case>();
    let (res_tx, res_rx) = mpsc::channel::<(Outcome, Duration)>();
    let previous_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    std::thread::spawn(move || {
        for case in job_rx {
            let t = Instant::now();
            let out =
                catch_unwind(AssertUnwindSafe(|| check(&case, &dir_path))).unwrap_or_else(|p| {
                    let msg = p
                        .downcast_ref::<String>()
                        .cloned()
                        .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                        .unwrap_or_default();
                    Outcome::Panicked(msg)
                });
            if res_tx.send((out, t.elapsed())).is_err() {
                return;
            }
        }
    });
    let mut s = Stats::default();
    let started = Instant::now();
    let mut hung = None;
    for index in 0..cases {
        let c = case(seed, index);
        if job_tx.send(c.clone()).is_err() {
            hung = Some(c);
            break;
        }
        let Ok((out, took)) = res_rx.recv_timeout(timeout) else {
            hung = Some(c);
            break;
        };
        s.cases += 1;
        if took > s.slowest.0 {
            s.slowest = (took, index);
        }
        s.over_2s += u64::from(took > Duration::from_secs(2));
        match out {
            Outcome::Checked => s.checked += 1,
            Outcome::Rejected { located, message } => {
                s.rejected += 1;
                s.classes
                    .entry(message_class(&message))
                    .or_insert((0, index))
                    .0 += 1;
                if !located {
                    let e = s
                        .unlocated
                        .entry(message_class(&message))
                        .or_insert((0, index));
                    e.0 += 1;
                }
            }
            Outcome::Panicked(m) => s.panics.push((index, m)),
        }
    }
    s.total = started.elapsed();
    std::panic::set_hook(previous_hook);
    if let Some(c) = hung {
        panic!(
            "case {} (seed {seed:#x}) ran over {timeout:?}:\n--- sidecar\n{}\n--- urdf\n{}",
            c.index, c.sidecar, c.urdf
        );
    }
    drop(dir);
    s
}
