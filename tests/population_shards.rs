//! `analyze --draws N --shard K/N` and `paratol merge` on the five-bar: three shards
//! merged are the unsharded run byte for byte, but for the documented timing and effort
//! fields (docs/population.md, "Shards"); merge refuses a missing shard, a changed file
//! and shards of another run, writing nothing.

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Fields that count time or work: they differ between a sharded and an unsharded run.
const EFFORT: [&str; 3] = ["elapsed_s", "margin_solves", "energy_solves"];

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// `analyze` of the five-bar's population with `extra` arguments into `out`.
fn analyze(out: &Path, extra: &[&str]) -> std::process::Output {
    let file = root().join("tolerances/five_bar.yaml");
    let mut args = vec![
        "analyze",
        file.to_str().unwrap(),
        "--draws",
        "24",
        "--error-draws",
        "3",
        "--sources",
        "both",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    common::run(root(), &args)
}

fn merge(out: &Path, shards: &[&PathBuf]) -> std::process::Output {
    let mut args = vec!["merge", "--quiet", "--out", out.to_str().unwrap()];
    args.extend(shards.iter().map(|s| s.to_str().unwrap()));
    common::run(root(), &args)
}

/// Every file under `dir`, relative path → bytes.
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    fn walk(dir: &Path, rel: &str, out: &mut BTreeMap<String, Vec<u8>>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let e = e.unwrap();
            let name = format!("{rel}{}", e.file_name().to_string_lossy());
            if e.file_type().unwrap().is_dir() {
                walk(&e.path(), &format!("{name}/"), out);
            } else {
                out.insert(name, std::fs::read(e.path()).unwrap());
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, "", &mut out);
    out
}

/// A file with its effort fields taken out: JSON keys, CSV columns.
fn without_effort(name: &str, bytes: &[u8]) -> Vec<u8> {
    if name.ends_with(".json") {
        let mut v: serde_json::Value = serde_json::from_slice(bytes).unwrap();
        for key in EFFORT {
            assert!(v.as_object_mut().unwrap().remove(key).is_some() || key != "elapsed_s");
        }
        return serde_json::to_vec(&v).unwrap();
    }
    if name == "population.csv" {
        let text = String::from_utf8(bytes.to_vec()).unwrap();
        let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
        let keep: Vec<bool> = header.iter().map(|h| !EFFORT.contains(h)).collect();
        assert_eq!(keep.iter().filter(|k| !**k).count(), 2, "{header:?}");
        let lines: Vec<String> = text
            .lines()
            .map(|l| {
                let cells: Vec<&str> = l
                    .split(',')
                    .zip(&keep)
                    .filter(|c| *c.1)
                    .map(|c| c.0)
                    .collect();
                cells.join(",")
            })
            .collect();
        return lines.join("\n").into_bytes();
    }
    bytes.to_vec()
}

#[test]
fn three_shards_merged_are_the_unsharded_run() {
    let dir = tempfile::tempdir().unwrap();
    let one = dir.path().join("one");
    let whole = analyze(&one, &[]);
    // The five-bar misses its position requirement: exit 1.
    assert_eq!(
        whole.status.code(),
        Some(1),
        "{}",
        common::text(&whole.stderr)
    );
    let shards: Vec<PathBuf> = (1..=3).map(|k| dir.path().join(format!("s{k}"))).collect();
    for (k, s) in shards.iter().enumerate() {
        let o = analyze(s, &["--shard", &format!("{}/3", k + 1)]);
        assert_eq!(o.status.code(), Some(0), "{}", common::text(&o.stderr));
    }
    // The clearance-only study is in shard 1 only.
    assert!(shards[0].join("clearances/summary.json").is_file());
    assert!(!shards[1].join("clearances").exists());
    let merged = dir.path().join("merged");
    let m = merge(&merged, &[&shards[2], &shards[0], &shards[1]]);
    assert_eq!(m.status.code(), Some(1), "{}", common::text(&m.stderr));
    let (a, b) = (files(&one), files(&merged));
    assert_eq!(
        a.keys().collect::<Vec<_>>(),
        b.keys().collect::<Vec<_>>(),
        "the same files"
    );
    assert!(a.contains_key("population.csv") && a.contains_key("yield_curve.png"));
    for (name, bytes) in &a {
        let (x, y) = (without_effort(name, bytes), without_effort(name, &b[name]));
        assert!(
            x == y,
            "{name} differs between the unsharded and the merged run"
        );
    }
    // Effort is what the shards did: every robot solved at every pose.
    let s: serde_json::Value = serde_json::from_slice(&b["summary.json"]).unwrap();
    let reachable = s["reachable"].as_u64().unwrap();
    assert_eq!(s["margin_solves"].as_u64(), Some(24 * reachable));

    // A missing shard, a changed file, a shard of another run: refused, nothing written.
    let refused = |o: std::process::Output, what: &str| {
        assert_eq!(o.status.code(), Some(2), "{}", common::text(&o.stderr));
        let e = common::text(&o.stderr);
        assert!(e.contains(what), "{what}: {e}");
    };
    let out = dir.path().join("refused");
    refused(merge(&out, &[&shards[0], &shards[2]]), "missing: 2/3");
    let other = dir.path().join("other");
    let o = analyze(&other, &["--shard", "2/3", "--seed", "8"]);
    assert_eq!(o.status.code(), Some(0), "{}", common::text(&o.stderr));
    refused(
        merge(&out, &[&shards[0], &other, &shards[2]]),
        "not shards of one population",
    );
    let file = shards[1].join("draws_shard.json");
    let mut text = std::fs::read(&file).unwrap();
    let at = text.len() / 2;
    text[at] = if text[at] == b'1' { b'2' } else { b'1' };
    std::fs::write(&file, text).unwrap();
    refused(
        merge(&out, &[&shards[0], &shards[1], &shards[2]]),
        "draws_shard.json: added, removed or changed",
    );
    assert!(!out.exists(), "nothing written on refusal");
    // --shard splits a population only.
    let five_bar = root().join("tolerances/five_bar.yaml");
    let single = common::run(
        root(),
        &[
            "analyze",
            five_bar.to_str().unwrap(),
            "--shard",
            "1/2",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    refused(single, "--shard 1/2 splits the robots of a population");
    assert!(!out.exists(), "nothing written on refusal");
}
