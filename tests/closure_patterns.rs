//! Closure patterns (`a`/`b` globs matched by the wildcards' text) and the
//! `closing_frames` pairing of the onshape-to-robot / placo convention.

use std::collections::BTreeSet;
use std::path::Path;

use paratol::kin::{mobility, Data};
use paratol::model::{load, load_from_str, ClosureKind, Model};
use paratol::sweep::assemble_initial;

fn root(p: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn pairs(m: &Model) -> BTreeSet<(String, String, String)> {
    m.closures
        .iter()
        .map(|c| (c.name.clone(), c.a.name.clone(), c.b.name.clone()))
        .collect()
}

#[test]
fn one_pattern_entry_gives_the_deltas_five_closures() {
    let written = load(&root("tolerances/delta3.yaml"), None).unwrap();
    let text = std::fs::read_to_string(root("tolerances/delta3.yaml")).unwrap();
    let start = text.find("closures:").unwrap();
    let end = text.find("actuated:").unwrap();
    let patterned = format!(
        "{}closures: [{{a: \"leg?_rod_?_tip\", b: \"platform_ball_??\", type: point}}]\n{}",
        &text[..start],
        &text[end..]
    );
    let m = load_from_str(&patterned, &root("tolerances/delta3.yaml"), None).unwrap();
    assert_eq!(pairs(&m), pairs(&written));
    assert!(m.closures.iter().all(|c| c.kind == ClosureKind::Point));
    for c in &m.closures {
        let w = written.closures.iter().find(|w| w.name == c.name).unwrap();
        assert_eq!((c.a.link, c.b.link), (w.a.link, w.b.link));
    }
}

/// The five-bar with its cut frames named `closing_pin_1` / `closing_pin_2`.
fn closing_five_bar(sidecar: &str) -> Result<Model, String> {
    let urdf = std::fs::read_to_string(root("robots/five_bar.urdf"))
        .unwrap()
        .replace("\"tip\"", "\"closing_pin_1\"")
        .replace("\"distal_2_end\"", "\"closing_pin_2\"");
    load_from_str(
        sidecar,
        Path::new("closing.yaml"),
        Some((&urdf, Path::new("closing.urdf"))),
    )
    .map_err(|e| e.to_string())
}

#[test]
fn closing_frames_pairs_the_placo_convention() {
    let m = closing_five_bar("closing_frames: weld\nactuated: [mot1, mot2]\n").unwrap();
    assert_eq!(m.closures.len(), 1);
    assert_eq!(m.closures[0].name, "closing_pin_1~closing_pin_2");
    assert_eq!(m.closures[0].kind, ClosureKind::Weld);
    let mut data = Data::new(&m);
    assert!(assemble_initial(&m, &mut data).converged);
    let mob = mobility(&m, &data);
    assert_eq!((mob.dof, mob.redundant_rows), (2, 3));
    // Without the key nothing is paired: the pairing is asked for, never guessed.
    assert!(closing_five_bar("actuated: [mot1, mot2]\n")
        .unwrap()
        .closures
        .is_empty());
    let e = closing_five_bar("closing_frames: hinge\n").unwrap_err();
    assert!(e.contains("hinge"), "{e}");
}

#[test]
fn pattern_mistakes_are_named() {
    let e = closing_five_bar("closures: [{a: \"nothing_*\", b: \"x_*\"}]\n").unwrap_err();
    assert!(e.contains("matches no link or joint"), "{e}");
    let e =
        closing_five_bar("closures: [{a: \"closing_*_1\", b: \"closing_pin_*\"}]\n").unwrap_err();
    assert!(
        e.contains("closing_pin_pin") && e.contains("partner"),
        "{e}"
    );
    let e = closing_five_bar("closures: [{a: \"closing_*_?\", b: \"closing_*_2\"}]\n").unwrap_err();
    assert!(e.contains("wildcards"), "{e}");
    // A named pattern entry fills its name's wildcards too.
    let m =
        closing_five_bar("closures: [{a: \"closing_*_1\", b: \"closing_*_2\", name: \"cut_*\"}]\n")
            .unwrap();
    assert_eq!(m.closures[0].name, "cut_pin");
}
