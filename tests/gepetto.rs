//! All fifteen Extended-URDF robots of Gepetto/example-parallel-robots
//! (`tests/data/third_party/gepetto/<name>/robot.{urdf,yaml}`, see SOURCES.md
//! there) load with their own sidecars unchanged, and the assembled initial pose
//! gives the dof and mobility counted by hand in robots/EXPECTED.md.
//!
//! The folder is not part of the crate: without it the test says so and passes,
//! except under CI (env `CI` set), where a missing folder is a failure.

use std::path::PathBuf;

use paratol::kin::start::{assemble_from, open_closures, StartMethod};
use paratol::kin::{mobility, AssemblyOptions, Data};
use paratol::model::{load, Model};
use paratol::sweep::initial_q;

mod common;

/// The vendored Gepetto robots: see `common::third_party`.
fn folder() -> PathBuf {
    common::third_party("gepetto")
}

/// What robots/EXPECTED.md records for one robot.
struct Expected {
    name: &'static str,
    /// Degrees of freedom of the closed mechanism; None: the loops do not close.
    dof: Option<usize>,
    /// Platform (a frame of the URDF) for the mobility count, mobility, locked mobility.
    platform: &'static str,
    mobility: usize,
    locked: usize,
}

const fn e(name: &'static str, dof: usize, platform: &'static str, m: usize, l: usize) -> Expected {
    Expected {
        name,
        dof: Some(dof),
        platform,
        mobility: m,
        locked: l,
    }
}

const ROBOTS: [Expected; 13] = [
    e("5bar_linkage", 3, "effector", 2, 0),
    e("5bar_linkage_iso3d", 2, "effector_frame", 2, 0),
    e("5bar_linkage_iso6d", 2, "effector_frame", 2, 0),
    e("robot_delta", 5, "eff_frame", 2, 0),
    e("talos_like", 7, "foot_frame", 6, 0),
    e("cassie_like", 7, "foot_frame", 5, 0),
    e("digit_like", 9, "foot_frame", 6, 0),
    e("disney_like", 9, "foot_frame", 6, 1),
    e("wl16_like", 12, "foot", 6, 0),
    e("battobot_6d", 12, "foot_right", 6, 0),
    e("digit_like_2legs", 12, "foot", 6, 0),
    e("digit_like_2legs_6D", 12, "foot", 6, 0),
    e("disney_robot", 14, "right_foot", 6, 0),
];

/// Robots whose loops do not close (robots/EXPECTED.md says why).
const OPEN: [&str; 2] = ["kangaroo_like", "kangaroo_like_2legs"];

fn load_robot(dir: &std::path::Path, name: &str) -> Model {
    let sidecar = dir.join(name).join("robot.yaml");
    load(&sidecar, None).unwrap_or_else(|e| panic!("{name}: {e}"))
}

#[test]
fn every_gepetto_sidecar_loads_unchanged_and_counts_match() {
    let dir = folder();
    let mut report = Vec::new();
    for r in &ROBOTS {
        let mut model = load_robot(&dir, r.name);
        let mut data = Data::new(&model);
        let started = assemble_from(
            &model,
            &mut data,
            &initial_q(&model),
            &[],
            &AssemblyOptions::default(),
        );
        assert!(
            started.assembly.converged,
            "{}: does not assemble (residual {:e} m)",
            r.name, started.assembly.residual_m
        );
        let link = model
            .tree
            .link_index(r.platform)
            .or_else(|| {
                let j = model.tree.joint_index(r.platform)?;
                Some(model.tree.joints[j].child)
            })
            .unwrap_or_else(|| panic!("{}: no frame {}", r.name, r.platform));
        model.platform = Some(model.link_frame(link));
        let mob = mobility(&model, &data);
        let found = (Some(mob.dof), mob.mobility, mob.locked_mobility);
        let expected = (r.dof, Some(r.mobility), Some(r.locked));
        let line = format!(
            "{}: (dof, mobility, locked) {found:?}, expected {expected:?}, idle {:?}, redundant {}, {:?}",
            r.name, mob.idle_dof, mob.redundant_rows, started.method
        );
        eprintln!("{line}");
        if found != expected {
            report.push(line);
        }
    }
    assert!(report.is_empty(), "{}", report.join("\n"));
    // disney_robot's sidecar names a joint its URDF misspells: skipped, and said.
    let disney = load_robot(&dir, "disney_robot");
    assert!(
        disney
            .warnings
            .iter()
            .any(|w| w.contains("`left_spherical_free_foot`") && w.contains("sĥerical")),
        "{:?}",
        disney.warnings
    );
}

/// The kangaroos load, but no start closes their loops: the outcome says so and
/// names the open closures with their residuals.
#[test]
fn kangaroos_load_and_their_open_closures_are_named() {
    let dir = folder();
    for name in OPEN {
        let model = load_robot(&dir, name);
        let mut data = Data::new(&model);
        let started = assemble_from(
            &model,
            &mut data,
            &initial_q(&model),
            &[],
            &AssemblyOptions::default(),
        );
        assert_eq!(started.method, StartMethod::Failed, "{name}");
        assert!(!started.assembly.converged, "{name}");
        let open = open_closures(&model, &data, 1e-10);
        assert!(!open.is_empty(), "{name}");
        assert!(open[0].residual_m > 0.01, "{name}: {:?}", open[0]);
        assert!(
            model.closures.iter().any(|c| c.name == open[0].name),
            "{name}"
        );
    }
}
