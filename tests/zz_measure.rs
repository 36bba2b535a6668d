use paratol::contributors::{contributions, top_contributor, Figure};
use paratol::problem::SourceSet;
use paratol::sweep::PoseSettings;
use std::path::Path;
use std::time::Instant;

#[test]
#[ignore]
fn measure() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tolerances/irsbot2.yaml");
    let model = paratol::model::load(&path, None).unwrap();
    let mut sets = Vec::new();
    for sources in [SourceSet::All, SourceSet::Clearances] {
        let settings = PoseSettings::new(sources);
        let t = Instant::now();
        let sweep = paratol::sweep::sweep(&model, &settings, 2, &|| {}).unwrap();
        let ts = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let c = contributions(&model, &sweep, &settings).unwrap();
        let tc = t.elapsed().as_secs_f64();
        eprintln!(
            "{}: sweep {ts:.2} s ({} socps), contributions {tc:.3} s ({} socps)",
            sources.name(),
            sweep.socps,
            c.socps
        );
        for f in &c.figures {
            eprintln!(
                "  {:?} {:?} at {:?} {:?} sum {:?} support {:?}",
                f.figure, f.value, f.at, f.outcome, f.sum, f.support
            );
        }
        for g in &c.groups {
            eprintln!(
                "  {:24} {:?}",
                g.group,
                Figure::ALL.map(|f| g.of(f).map(|c| (c.value, c.share, c.backward, c.forward)))
            );
        }
        sets.push(c);
    }
    eprintln!("top: {:?}", top_contributor(&sets, &model.requirements));
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("irsbot2_contrib");
    std::fs::create_dir_all(&dir).unwrap();
    paratol::contributors::write_csv(&dir.join("contributors.csv"), &sets).unwrap();
    paratol::report::contributors_chart::write_chart(&dir.join("contributors"), &sets).unwrap();
}
