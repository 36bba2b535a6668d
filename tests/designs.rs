//! Designs without copying files: `extends:` chains and
//! variant-table overrides. An override changes exactly the value it names
//! (one test per path form, the loaded model compared field by field with the
//! base's); errors name the file and line a bad value was written in, or the
//! table, line and column of a bad cell; the input hash follows the values,
//! not their layout.

mod common;
#[allow(dead_code)]
mod fuzz_support;

use std::path::{Path, PathBuf};

use paratol::model::design::{design_specs, DesignSpec};
use paratol::model::{load, Clearance, Model};

fn tolerances(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tolerances")
        .join(name)
}

fn robot(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("robots")
        .join(name)
}

/// Every field of a model but its sources, as text (the model has no `PartialEq`).
fn fields(m: &Model) -> Vec<(&'static str, String)> {
    vec![
        // The tree's name index is a HashMap (its Debug order varies): compare the rest.
        (
            "tree",
            format!(
                "{:?}",
                (
                    &m.tree.name,
                    &m.tree.links,
                    &m.tree.joints,
                    m.tree.n_q,
                    &m.tree.q_joint,
                    &m.tree.mimics
                )
            ),
        ),
        ("base", format!("{:?}", m.base)),
        ("platform", format!("{:?}", m.platform)),
        ("closures", format!("{:?}", m.closures)),
        ("roles", format!("{:?}", m.roles)),
        ("clearance", format!("{:?}", m.clearance)),
        ("joint_stiffness", format!("{:?}", m.joint_stiffness)),
        ("geometric_error", format!("{:?}", m.geometric_error)),
        ("beams", format!("{:?}", m.beams)),
        ("workspace", format!("{:?}", m.workspace)),
        ("gaps", format!("{:?}", m.gaps)),
        ("requirements", format!("{:?}", m.requirements)),
        ("seed", format!("{:?}", m.seed)),
        ("warnings", format!("{:?}", m.warnings)),
        ("length", format!("{:?}", m.length)),
        ("closure_tolerance", format!("{:?}", m.closure_tolerance)),
    ]
}

/// The fields in which two models differ.
fn differing(a: &Model, b: &Model) -> Vec<&'static str> {
    fields(a)
        .into_iter()
        .zip(fields(b))
        .filter(|(x, y)| x.1 != y.1)
        .map(|(x, _)| x.0)
        .collect()
}

/// The indices at which two per-joint (or per-link) lists differ.
fn differing_items<T: std::fmt::Debug>(a: &[T], b: &[T]) -> Vec<usize> {
    assert_eq!(a.len(), b.len());
    (0..a.len())
        .filter(|&i| format!("{:?}", a[i]) != format!("{:?}", b[i]))
        .collect()
}

fn joints_named(m: &Model, glob: impl Fn(&str) -> bool) -> Vec<usize> {
    (0..m.tree.joints.len())
        .filter(|&j| glob(&m.tree.joints[j].name))
        .collect()
}

fn csv_cell(s: &str) -> String {
    format!("\"{}\"", s.replace('"', "\"\""))
}

/// The specs of `base` plus a one-row table (design `v`) setting `header` to `cell`.
fn one_row(dir: &Path, base: &Path, header: &str, cell: &str) -> Vec<DesignSpec> {
    let table = dir.join("variants.csv");
    let text = format!("design,{}\nv,{}\n", csv_cell(header), csv_cell(cell));
    std::fs::write(&table, text).unwrap();
    let specs = design_specs(&[base.to_path_buf()], Some(&table)).unwrap();
    assert_eq!(specs.len(), 2);
    assert_eq!(specs[1].variant_row, Some(2));
    specs
}

/// The base model and the model of the one-row variant.
fn override_one(base: &Path, header: &str, cell: &str) -> (Model, Model) {
    let dir = tempfile::tempdir().unwrap();
    let specs = one_row(dir.path(), base, header, cell);
    let b = specs[0].load().unwrap();
    let v = specs[1]
        .load()
        .unwrap_or_else(|e| panic!("{header} = {cell}: {e}"));
    (b, v)
}

/// Equal to within rounding of the unit conversion (`20 um` is 20 · 1e-6).
fn close(got: &[f64], want: &[f64]) {
    let ok = got.len() == want.len()
        && got
            .iter()
            .zip(want)
            .all(|(g, w)| (g - w).abs() <= 1e-12 * w.abs());
    assert!(ok, "{got:?} vs {want:?}");
}

fn axi(c: &Option<Clearance>) -> [f64; 4] {
    match c {
        Some(Clearance::Axisymmetric {
            radial_rotation,
            axial_rotation,
            radial_translation,
            axial_translation,
        }) => [
            *radial_rotation,
            *axial_rotation,
            *radial_translation,
            *axial_translation,
        ],
        other => panic!("not axisymmetric: {other:?}"),
    }
}

#[test]
fn a_literal_key_override_changes_that_value_only() {
    let (b, v) = override_one(
        &tolerances("five_bar.yaml"),
        "joints/pass1/clearance/radial_translation",
        "10 um",
    );
    assert_eq!(differing(&b, &v), ["clearance"]);
    let pass1 = joints_named(&b, |n| n == "pass1");
    assert_eq!(differing_items(&b.clearance, &v.clearance), pass1);
    let (old, new) = (axi(&b.clearance[pass1[0]]), axi(&v.clearance[pass1[0]]));
    assert_eq!([old[0], old[1], old[3]], [new[0], new[1], new[3]]);
    close(&[old[2], new[2]], &[20e-6, 10e-6]);
    // The base's own value, respelled: nothing changes.
    let (b, v) = override_one(
        &tolerances("five_bar.yaml"),
        "joints/pass1/clearance/radial_translation",
        "20um",
    );
    assert!(differing(&b, &v).is_empty());
}

#[test]
fn a_glob_segment_changes_every_key_it_matches() {
    // `leg?_inner_*` matches the keys `leg?_inner_e?` and `leg?_inner_p?`: eight joints.
    let (b, v) = override_one(
        &tolerances("irsbot2.yaml"),
        "joints/leg?_inner_*/clearance/radial_rotation",
        "1 mrad",
    );
    assert_eq!(differing(&b, &v), ["clearance"]);
    let inner = joints_named(&b, |n| {
        n.starts_with("leg") && n[4..].starts_with("_inner_")
    });
    assert_eq!(inner.len(), 8);
    assert_eq!(differing_items(&b.clearance, &v.clearance), inner);
    for j in inner {
        let (old, new) = (axi(&b.clearance[j]), axi(&v.clearance[j]));
        close(&[old[0], new[0]], &[7.55e-4, 1e-3]);
        assert_eq!(old[1..], new[1..]);
    }
}

#[test]
fn a_pattern_key_written_literally_is_that_key() {
    let (b, v) = override_one(
        &tolerances("irsbot2.yaml"),
        "joints/leg?_inner_e?/clearance/radial_translation",
        "10 um",
    );
    assert_eq!(differing(&b, &v), ["clearance"]);
    let elbows = joints_named(&b, |n| n.contains("_inner_e"));
    assert_eq!(elbows.len(), 4);
    assert_eq!(differing_items(&b.clearance, &v.clearance), elbows);
    close(&[axi(&v.clearance[elbows[0]])[2]], &[10e-6]);
}

#[test]
fn a_nested_key_changes_that_beam_only() {
    let (b, v) = override_one(
        &tolerances("five_bar.yaml"),
        "links/distal_1/beam/radius",
        "10 mm",
    );
    assert_eq!(differing(&b, &v), ["beams"]);
    let changed = differing_items(&b.beams, &v.beams);
    assert_eq!(changed.len(), 1);
    let (old, new) = (
        b.beams[changed[0]].as_ref().unwrap(),
        v.beams[changed[0]].as_ref().unwrap(),
    );
    assert_eq!(old.section.unwrap().radius, 5e-3);
    assert_eq!(new.section.unwrap().radius, 10e-3);
    // EI grows as r⁴: the bending stiffness of a cantilever, k = 3EI/L³, by 16.
    let ratio = new.stiffness[(5, 5)] / old.stiffness[(5, 5)];
    assert!((ratio - 16.0).abs() < 1e-9, "{ratio}");
}

#[test]
fn a_list_index_changes_one_component() {
    let (b, v) = override_one(
        &tolerances("irsbot2.yaml"),
        "joints/leg?_outer_*/stiffness/2",
        "2 N*m/rad",
    );
    assert_eq!(differing(&b, &v), ["joint_stiffness"]);
    let outer = differing_items(&b.joint_stiffness, &v.joint_stiffness);
    assert_eq!(outer.len(), 8);
    for j in outer {
        let d = v.joint_stiffness[j].unwrap() - b.joint_stiffness[j].unwrap();
        // The diagonal is in the aligned frame: only entry (2, 2) moves, from 1 to 2.
        let moved: Vec<(usize, usize)> = (0..36)
            .map(|k| (k / 6, k % 6))
            .filter(|&(r, c)| d[(r, c)] != 0.0)
            .collect();
        assert_eq!(moved, [(2, 2)]);
        assert_eq!(d[(2, 2)], 1.0);
    }
}

#[test]
fn a_whole_list_replaces_the_bounds_and_the_samples_follow() {
    let (b, v) = override_one(
        &tolerances("five_bar.yaml"),
        "joints/pass2/geometric_error/max",
        "[2e-4 rad, 2e-4 rad, 2e-4 rad, 30 um, 30 um, 30 um]",
    );
    assert_eq!(differing(&b, &v), ["geometric_error"]);
    let pass2 = joints_named(&b, |n| n == "pass2");
    assert_eq!(
        differing_items(&b.geometric_error, &v.geometric_error),
        pass2
    );
    // Same seed, same draws u: the sample s = min + u (max − min) moves with max.
    let (old, new) = (
        b.geometric_error[pass2[0]].unwrap(),
        v.geometric_error[pass2[0]].unwrap(),
    );
    for i in 0..6 {
        let (min, max_old, max_new) = if i < 3 {
            (-1e-4, 1e-4, 2e-4)
        } else {
            (-10e-6, 10e-6, 30e-6)
        };
        let u = (old[i] - min) / (max_old - min);
        let want = min + u * (max_new - min);
        assert!(
            (new[i] - want).abs() <= 1e-12 * max_new,
            "{i}: {} vs {want}",
            new[i]
        );
    }
}

#[test]
fn a_key_absent_from_the_base_is_added() {
    let (b, v) = override_one(
        &tolerances("five_bar.yaml"),
        "joints/mot1/clearance/radial_translation",
        "5 um",
    );
    assert_eq!(differing(&b, &v), ["clearance"]);
    let mot1 = joints_named(&b, |n| n == "mot1");
    assert_eq!(differing_items(&b.clearance, &v.clearance), mot1);
    assert!(b.clearance[mot1[0]].is_none());
    close(&axi(&v.clearance[mot1[0]]), &[0.0, 0.0, 5e-6, 0.0]);
    let (b, v) = override_one(
        &tolerances("five_bar.yaml"),
        "requirements/max_energy",
        "2 mJ",
    );
    assert_eq!(differing(&b, &v), ["requirements"]);
    assert_eq!(
        (b.requirements.max_energy, v.requirements.max_energy),
        (None, Some(2e-3))
    );
}

/// Write `text` as `dir/name` and return the path.
fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::create_dir_all(p.parent().unwrap()).unwrap();
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn an_extends_chain_merges_maps_key_by_key_and_finds_the_robot_of_its_writer() {
    let dir = tempfile::tempdir().unwrap();
    let base = tolerances("five_bar.yaml");
    // mid.yaml is elsewhere: the base's `robot: ../robots/…` stays relative to the base.
    let mid = write(
        dir.path(),
        "family/mid.yaml",
        &format!(
            "extends: {}\njoints:\n  pass1:\n    clearance: {{radial_translation: 10 um}}\n",
            base.display()
        ),
    );
    let top = write(
        dir.path(),
        "top.yaml",
        "# a design of the family\nextends: family/mid.yaml\nrequirements: {max_energy: 1 J}\nactuated: [mot2, mot1]\n",
    );
    assert!(mid.is_file());
    let (b, t) = (load(&base, None).unwrap(), load(&top, None).unwrap());
    assert_eq!(
        t.sources.urdf,
        base.parent().unwrap().join("../robots/five_bar.urdf")
    );
    assert_eq!(differing(&b, &t), ["clearance", "requirements"]);
    let pass1 = joints_named(&b, |n| n == "pass1")[0];
    // The clearance map is merged: only radial_translation changes.
    close(&axi(&t.clearance[pass1]), &[1e-3, 10.0, 10e-6, 20e-6]);
    // `requirements` is merged too: the base's max_position_error stays.
    close(&[t.requirements.max_position_error.unwrap()], &[0.2e-3]);
    assert_eq!(t.requirements.max_energy, Some(1.0));
}

/// A small base file with its robot given by absolute path, lines numbered in comments.
fn base_text(bad: &str) -> String {
    format!(
        "robot: {}\nplatform: tip\nclosures: [{{a: tip, b: distal_2_end}}]\nactuated: [mot1, mot2]\njoints:\n  pass1:\n    clearance: {{radial_translation: {bad}}}\n",
        robot("five_bar.urdf").display()
    )
}

fn err(path: &Path) -> String {
    load(path, None).unwrap_err().to_string()
}

#[test]
fn an_inherited_bad_value_names_the_base_and_a_bad_override_the_extending_file() {
    let dir = tempfile::tempdir().unwrap();
    let base = write(dir.path(), "base.yaml", &base_text("-20 um"));
    let top = write(
        dir.path(),
        "top.yaml",
        "extends: base.yaml\njoints:\n  pin: {compliant: true}\n",
    );
    let e = err(&top);
    let want = format!(
        "{}:7:37: joints.pass1.clearance.radial_translation: `-20 um` is negative",
        base.display()
    );
    assert!(e.starts_with(&want), "{e}");
    // The same value overridden with a good one: the design loads.
    let fixed = write(
        dir.path(),
        "fixed.yaml",
        "extends: base.yaml\njoints:\n  pass1:\n    clearance:\n      radial_translation: 20 um\n",
    );
    assert!(load(&fixed, None).is_ok());
    // A bad override is the extending file's, at its line; misspelt keys and names too.
    let cases = [
        (
            "joints:\n  pass1:\n    clearance: {radial_translation: 20 um, axial_rotation: 3 um}\n",
            "4:60: joints.pass1.clearance.axial_rotation: `3 um` is a length",
        ),
        (
            "joints:\n  pass1:\n    clearence: {}\n",
            "4:5: joints.pass1: unknown field `clearence`",
        ),
        (
            "joints:\n  pas1: {compliant: true}\n",
            "3:3: joints: no joint named `pas1`; did you mean",
        ),
        ("\n\nplatform: tp\n", "4:11: no link or joint named `tp`"),
    ];
    write(dir.path(), "base.yaml", &base_text("20 um"));
    for (text, at) in cases {
        let top = write(
            dir.path(),
            "top.yaml",
            &format!("extends: base.yaml\n{text}"),
        );
        let e = err(&top);
        let want = format!("{}:{at}", top.display());
        assert!(e.starts_with(&want), "{e}\nwanted {want}");
    }
    // A name written in the base and found wrong there: the base's line.
    let base = write(
        dir.path(),
        "base.yaml",
        &base_text("20 um").replace("  pass1:\n", "  pas1:\n"),
    );
    let top = write(
        dir.path(),
        "top.yaml",
        "extends: base.yaml\nplatform: tip\n",
    );
    let e = err(&top);
    assert!(
        e.starts_with(&format!(
            "{}:6:3: joints: no joint named `pas1`",
            base.display()
        )),
        "{e}"
    );
}

#[test]
fn an_extends_cycle_and_a_missing_base_name_the_files() {
    let dir = tempfile::tempdir().unwrap();
    let a = write(dir.path(), "a.yaml", "extends: b.yaml\n");
    let b = write(
        dir.path(),
        "b.yaml",
        "# b\nextends: a.yaml\nplatform: tip\n",
    );
    let e = err(&a);
    assert!(
        e.starts_with(&format!("{}:2:10: extends: a cycle:", b.display())),
        "{e}"
    );
    assert!(
        e.contains("a.yaml` extends `") && e.contains("b.yaml` extends `"),
        "{e}"
    );
    let c = write(
        dir.path(),
        "c.yaml",
        "platform: tip\nextends: nowhere.yaml\n",
    );
    let e = err(&c);
    assert!(
        e.starts_with(&format!("{}:2:10: extends: cannot read `", c.display())),
        "{e}"
    );
    assert!(e.contains("nowhere.yaml"), "{e}");
    let d = write(dir.path(), "d.yaml", "extends: [a.yaml]\n");
    assert!(
        err(&d).contains("d.yaml:1:10: extends: expected the path"),
        "{}",
        err(&d)
    );
}

#[test]
fn every_command_reads_extends() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "base.yaml", &base_text("20 um"));
    write(
        dir.path(),
        "top.yaml",
        "extends: base.yaml\njoints:\n  pass2: {clearance: {radial_translation: 5 um}}\n",
    );
    let out = common::run(dir.path(), &["check", "top.yaml"]);
    assert_eq!(out.status.code(), Some(0), "{}", common::text(&out.stderr));
    write(
        dir.path(),
        "bad.yaml",
        "extends: base.yaml\njoints:\n  pass2: {clearance: {radial_translation: 5 deg}}\n",
    );
    let out = common::run(dir.path(), &["check", "bad.yaml"]);
    assert_eq!(out.status.code(), Some(2));
    let e = common::text(&out.stderr);
    assert!(
        e.contains("bad.yaml:3:43: joints.pass2.clearance.radial_translation: `5 deg` is an angle"),
        "{e}"
    );
}

#[test]
fn a_bad_cell_is_its_rows_error_named_by_table_line_and_column() {
    let dir = tempfile::tempdir().unwrap();
    let base = tolerances("five_bar.yaml");
    let table = write(
        dir.path(),
        "t.csv",
        "design,joints/pass?/clearance/radial_translation,links/distal_1/beam/young\n\
         good,10 um,\n\
         unit,10 deg,\n\
         sign,,-1 GPa\n\
         nomatch,,\n",
    );
    let specs = design_specs(std::slice::from_ref(&base), Some(&table)).unwrap();
    let names: Vec<&str> = specs.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["five_bar", "good", "unit", "sign", "nomatch"]);
    assert!(specs[1].load().is_ok());
    assert!(
        specs[4].load().is_ok(),
        "an empty cell keeps the base value"
    );
    let e = specs[2].load().unwrap_err().to_string();
    let want = format!("{}:3:6: design `unit`, column `joints/pass?/clearance/radial_translation`: joints.pass1.clearance.radial_translation: `10 deg` is an angle, expected a length", table.display());
    assert!(e.starts_with(&want), "{e}");
    let e = specs[3].load().unwrap_err().to_string();
    assert!(
        e.starts_with(&format!(
            "{}:4:7: design `sign`, column `links/distal_1/beam/young`",
            table.display()
        )),
        "{e}"
    );
    assert!(e.contains("not positive"), "{e}");
    // A pattern that matches nothing, an index past the end, a name the robot lacks.
    for (header, cell, says) in [
        (
            "joints/pss*/clearance",
            "{radial_translation: 1 um}",
            "pattern `pss*` matches no key of `joints`",
        ),
        (
            "joints/pin/stiffness/radial_rotation/0",
            "1",
            "single value",
        ),
        ("actuated/2", "pass1", "`actuated` is a list of 2 items"),
        (
            "joints/pas1/compliant",
            "true",
            "joints: no joint named `pas1`",
        ),
    ] {
        let specs = one_row(dir.path(), &base, header, cell);
        let e = specs[1].load().unwrap_err().to_string();
        let t = dir.path().join("variants.csv");
        let want = format!("{}:2:3: design `v`, column `{header}`: ", t.display());
        assert!(e.starts_with(&want) && e.contains(says), "{e}");
    }
}

#[test]
fn table_level_mistakes_stop_the_batch() {
    let dir = tempfile::tempdir().unwrap();
    let base = tolerances("five_bar.yaml");
    for (text, says) in [
        ("name,x\na,1\n", "no `design` column"),
        ("Design,x\na,1\n", "is `Design` meant to be `design`?"),
        ("design,x,x\na,1,2\n", "`x` appears twice"),
        ("design,x\na,1\nb\n", "1 cells, but the header has 2"),
        ("design,x\na/b,1\n", "contains `/`"),
        ("design,x\n..,1\n", "starts with `.`"),
        ("design,x\na,1\na,2\n", "already the name of line 2"),
        (
            "design,x\nfive_bar,1\n",
            "already the name of the design file",
        ),
        ("design,x\n\"a,1\n", "not closed"),
    ] {
        let t = write(dir.path(), "t.csv", text);
        let e = design_specs(std::slice::from_ref(&base), Some(&t))
            .unwrap_err()
            .to_string();
        assert!(e.contains(says), "{text:?}: {e}");
    }
    let t = write(dir.path(), "t.csv", "design,x\na,1\n");
    let e = design_specs(&[], Some(&t)).unwrap_err().to_string();
    assert!(e.contains("no `base` column"), "{e}");
    let e = design_specs(&[base.clone(), base.clone()], None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("two designs are named `five_bar`"), "{e}");
    // A `base` column: each row names its own base, relative to the table.
    let t = write(
        dir.path(),
        "sub/t.csv",
        &format!(
            "design,base,requirements/max_energy\nx,{},1 J\ny,,\n",
            base.display()
        ),
    );
    let specs = design_specs(&[], Some(&t)).unwrap();
    assert_eq!(specs[0].file, base);
    assert_eq!(specs[0].load().unwrap().requirements.max_energy, Some(1.0));
    let e = specs[1].load().unwrap_err().to_string();
    assert!(e.contains("design `y`: the `base` cell is empty"), "{e}");
    // A bad value inherited from a row's base names the base file and its line.
    let broken = write(dir.path(), "sub/broken.yaml", &base_text("-1 um"));
    let t = write(
        dir.path(),
        "sub/t.csv",
        "design,base,requirements/max_energy\nz,broken.yaml,1 J\n",
    );
    let e = design_specs(&[], Some(&t)).unwrap()[0]
        .load()
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with(&format!("{}:7:37: joints.pass1", broken.display())),
        "{e}"
    );
    // A `robot` cell is relative to the table's folder, as a file's is to the file's.
    let urdf = std::fs::read_to_string(robot("five_bar.urdf")).unwrap();
    let copy = write(dir.path(), "sub/r/five_bar.urdf", &urdf);
    let t = write(
        dir.path(),
        "sub/t.csv",
        &format!("design,base,robot\nx,{},r/five_bar.urdf\n", base.display()),
    );
    let specs = design_specs(&[], Some(&t)).unwrap();
    assert_eq!(specs[0].load().unwrap().sources.urdf, copy);
}

#[test]
fn the_input_hash_follows_values_not_layout() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = robot("five_bar.urdf").display().to_string();
    let spec = |name: &str, text: &str| {
        let p = write(dir.path(), &format!("{name}/d.yaml"), text);
        let specs = design_specs(&[p], None).unwrap();
        specs[0].input_hash().unwrap()
    };
    let a = spec(
        "a",
        &format!("robot: {urdf}\nplatform: tip\njoints:\n  pass1: {{clearance: {{radial_translation: 20 um, axial_translation: 1e-5}}}}\n"),
    );
    let reordered = spec(
        "b",
        &format!("# the same design\njoints:\n  pass1:\n    clearance:\n      axial_translation: 0.00001   # same number\n      radial_translation: 20 um\nplatform: tip\nrobot: {urdf}\n"),
    );
    assert_eq!(a, reordered);
    assert_eq!(a.len(), 64); // SHA-256 in hex
    let changed = spec(
        "c",
        &format!("robot: {urdf}\nplatform: tip\njoints:\n  pass1: {{clearance: {{radial_translation: 21 um, axial_translation: 1e-5}}}}\n"),
    );
    assert_ne!(a, changed);
    // Split over an extends chain, the same merged document: the same hash.
    write(
        dir.path(),
        "e/base.yaml",
        &format!("robot: {urdf}\njoints:\n  pass1: {{clearance: {{radial_translation: 1 um}}}}\n"),
    );
    let split = spec(
        "e",
        "extends: base.yaml\nplatform: tip\njoints:\n  pass1: {clearance: {radial_translation: 20 um, axial_translation: 1e-5}}\n",
    );
    assert_eq!(a, split);
    // The grid's axis order is the grid's: swapping x and y is another design.
    let grid = |first: &str, second: &str| {
        format!("robot: {urdf}\nplatform: tip\nworkspace:\n  prescribe:\n    {first}: 0\n    {second}: 0.4\n")
    };
    assert_ne!(spec("g1", &grid("x", "y")), spec("g2", &grid("y", "x")));
    // A variant row: its cells count, and a URDF byte counts.
    let base = tolerances("five_bar.yaml");
    let specs = one_row(
        dir.path(),
        &base,
        "joints/pass1/clearance/radial_translation",
        "10 um",
    );
    let (h0, h1) = (
        specs[0].input_hash().unwrap(),
        specs[1].input_hash().unwrap(),
    );
    assert_ne!(h0, h1);
    assert_eq!(
        h1,
        one_row(
            dir.path(),
            &base,
            "joints/pass1/clearance/radial_translation",
            "10 um"
        )[1]
        .input_hash()
        .unwrap()
    );
    let copy = write(
        dir.path(),
        "r/five_bar.urdf",
        &std::fs::read_to_string(robot("five_bar.urdf"))
            .unwrap()
            .replace("</robot>", "<!-- x --></robot>"),
    );
    let moved = spec("m", &format!("robot: {}\nplatform: tip\njoints:\n  pass1: {{clearance: {{radial_translation: 20 um, axial_translation: 1e-5}}}}\n", copy.display()));
    assert_ne!(a, moved);
}

/// Broken copies of the five-bar's file (the error catalogue of docs/tolerance-file.md).
const MUTATIONS: &[(&str, &str)] = &[
    (
        "radial_rotation: 1e-3 rad, axial",
        "radial_rotaton: 1e-3 rad, axial",
    ),
    ("radial_translation: 20 um", "radial_translation: 20 umm"),
    ("radial_translation: 20 um", "radial_translation: -20 um"),
    ("radial_translation: 20 um", "radial_translation: abc"),
    ("radial_rotation: 1e-3 rad", "radial_rotation: 29 um"),
    ("  pass1:", "  pas1:"),
    ("  pass2:", "  \"pas?\":"),
    ("platform: tip", "platform: tp"),
    ("1e5 N*m/rad, axial", "0, axial"),
    ("15 um, -5 um, 0 um]", "15 um, -5 um]"),
    ("min: [-1e-4 rad,", "min: [1e-3 rad,"),
    ("type: weld", "type: hinge"),
    (
        "actuated: [mot1, mot2]",
        "actuated: [mot1, mot2, distal_2_end_fix]",
    ),
    ("step: 25 mm}", "step: 0 mm}"),
    ("x: {from", "w: {from"),
    ("poisson: 0.33", "poisson: 0.5"),
    ("seed: 7", "seed: -7"),
    ("  pin: ", "  pass1:\n    compliant: true\n  pin: "),
    (
        "links:\n",
        "links:\n  tip: {beam: {radius: 1 mm, young: 1 GPa, poisson: 0.3}}\n",
    ),
    ("  pin:", "  mot1: {compliant: true}\n  pin:"),
    ("initial: {mot1: 0 rad", "initial: {mot1: 0 m"),
    (
        "requirements: {max_position_error: 0.2 mm}",
        "requirements: {assemble: 1.5}",
    ),
    (
        "{a: tip, b: distal_2_end, type: weld}",
        "{a: tip, b: distal_2_end, axis: [0, 0, 1]}",
    ),
];

#[test]
fn an_error_reads_the_same_through_extends_as_in_the_file_itself() {
    let dir = tempfile::tempdir().unwrap();
    let urdf = robot("five_bar.urdf");
    let good = std::fs::read_to_string(tolerances("five_bar.yaml"))
        .unwrap()
        .replace("../robots/five_bar.urdf", &urdf.display().to_string());
    write(dir.path(), "empty.yaml", "# nothing\n");
    let mut same = 0;
    for (i, (from, to)) in MUTATIONS.iter().enumerate() {
        assert!(good.contains(from), "{from}");
        let bad = good.replacen(from, to, 1);
        let direct = write(dir.path(), &format!("{i}/d.yaml"), &bad);
        let want = err(&direct);
        // The values written in the extending file, over an empty base.
        let over = write(
            dir.path(),
            &format!("{i}/o.yaml"),
            &format!("{bad}extends: ../empty.yaml\n"),
        );
        let got = err(&over).replace("/o.yaml", "/d.yaml");
        // The values inherited: the same error, in the base file.
        let top = write(dir.path(), &format!("{i}/t.yaml"), "extends: d.yaml\n");
        let inherited = err(&top);
        // Compared without the column first, for a message that says which part differs.
        assert_eq!(
            no_column(&got),
            no_column(&want),
            "case {i}: written in the extending file"
        );
        assert_eq!(
            no_column(&inherited),
            no_column(&want),
            "case {i}: inherited from the base"
        );
        same += usize::from(got == want && inherited == want);
    }
    println!(
        "{same} of {} errors identical to the column",
        MUTATIONS.len()
    );
    assert_eq!(same, MUTATIONS.len());
}

/// `file:line:column: message` without its column.
fn no_column(e: &str) -> String {
    let mut parts = e.splitn(4, ':');
    let (f, l, _c, m) = (parts.next(), parts.next(), parts.next(), parts.next());
    match (f, l, m) {
        (Some(f), Some(l), Some(m)) if l.parse::<usize>().is_ok() => format!("{f}:{l}:{m}"),
        _ => e.to_string(),
    }
}

/// Generated tolerance files (the fuzz harness's, half of them broken) read
/// directly and as the base of a one-line `extends:` file: the same model, or
/// the same error in the same file and line.
#[test]
fn generated_files_read_the_same_through_extends() {
    let dir = tempfile::tempdir().unwrap();
    let (d, u, t) = (
        dir.path().join("d.yaml"),
        dir.path().join("r.urdf"),
        dir.path().join("t.yaml"),
    );
    std::fs::write(&t, "extends: d.yaml\n").unwrap();
    let (mut loaded, mut rejected, mut same_column) = (0, 0, 0);
    for i in 0..400 {
        let case = fuzz_support::case(0xDE5, i);
        match &case.raw_bytes {
            Some(b) => std::fs::write(&d, b).unwrap(),
            None => std::fs::write(&d, &case.sidecar).unwrap(),
        }
        std::fs::write(&u, &case.urdf).unwrap();
        match (load(&d, Some(&u)), load(&t, Some(&u))) {
            (Ok(a), Ok(b)) => {
                assert_eq!(differing(&a, &b), Vec::<&str>::new(), "case {i}");
                loaded += 1;
            }
            (Err(a), Err(b)) => {
                let (a, b) = (a.to_string(), b.to_string());
                assert_eq!(no_column(&a), no_column(&b), "case {i}:\n{}", case.sidecar);
                rejected += 1;
                same_column += usize::from(a == b);
            }
            (a, b) => panic!("case {i}: {:?} vs {:?}\n{}", a.err(), b.err(), case.sidecar),
        }
    }
    println!("{loaded} loaded alike, {rejected} rejected alike ({same_column} to the column)");
    assert!(loaded > 40 && rejected > 100, "{loaded} {rejected}");
    assert_eq!(same_column, rejected);
}

/// A table's base chain is read once for all its rows (`SharedInputs`): each row's input
/// text and model are those it gets reading the files itself, rows do not leak their
/// overrides into each other, and a base that cannot be read is each row's own error.
#[test]
fn rows_sharing_one_read_of_their_base_are_the_rows_read_alone() {
    use paratol::model::design::SharedInputs;
    let dir = tempfile::tempdir().unwrap();
    let five_bar = Path::new(env!("CARGO_MANIFEST_DIR")).join("tolerances/five_bar.yaml");
    let base = dir.path().join("tight.yaml");
    let text = format!(
        "extends: {}\nworkspace: {{prescribe: {{x: 0 mm, y: 400 mm}}}}\n",
        five_bar.display()
    );
    std::fs::write(&base, text).unwrap();
    let table = dir.path().join("rows.csv");
    let header = "design,base,joints/pass1/clearance/radial_translation\n";
    let rows = "a,tight.yaml,5 um\nb,tight.yaml,\nc,tight.yaml,9 um\nd,missing.yaml,9 um\n";
    std::fs::write(&table, format!("{header}{rows}")).unwrap();
    let alone = design_specs(&[], Some(&table)).unwrap();
    let mut shared_specs = alone.clone();
    let mut shared = SharedInputs::default();
    for spec in &mut shared_specs {
        spec.share_base(&mut shared);
    }
    let radial = |m: &Model| axi(&m.clearance[joints_named(m, |n| n == "pass1")[0]])[2];
    for (own, with) in alone.iter().zip(&shared_specs).take(3) {
        assert_eq!(
            own.input_text().unwrap(),
            with.input_text_in(&mut shared).unwrap()
        );
        let (m1, m2) = (own.load().unwrap(), with.load().unwrap());
        assert_eq!(radial(&m1), radial(&m2), "{}", own.name);
    }
    // Row b keeps the base's 20 um: rows a and c, read before it, changed only copies.
    let b = shared_specs[1].load().unwrap();
    close(&[radial(&b)], &[20e-6]);
    close(&[radial(&shared_specs[2].load().unwrap())], &[9e-6]);
    let (e1, e2) = (
        alone[3].load().unwrap_err(),
        shared_specs[3].load().unwrap_err(),
    );
    assert_eq!(e1.to_string(), e2.to_string());
    assert!(e2.to_string().contains("missing.yaml"), "{e2}");
}
