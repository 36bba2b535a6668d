//! What a design's folder holds for the report: the contributor chart and table (written
//! by the contributors step) and the Fig. 5-style maps (written with `--plots`). Every
//! file is optional; a missing or unreadable one is described, never an error, so a
//! report can always be written.

use std::collections::HashSet;
use std::path::{Component, Path, PathBuf};

/// The contributors table's name inside a design's folder.
pub const CONTRIBUTORS_CSV: &str = "contributors.csv";
/// The contributor chart's stem inside a design's folder (`.svg`, else `.png`).
pub const CONTRIBUTORS_CHART: &str = "contributors";
/// The panel pictures `analyze --plots` writes under `panels/`, in drawing order.
const PANELS: [&str; 6] = [
    "assembly_margin",
    "energy",
    "orientation_all",
    "position_all",
    "orientation_clearances",
    "position_clearances",
];

/// The pictures of the worst case over the box and of a population (`--plots`), shown
/// after the maps, relative to the design's folder.
const ROBOT_PICTURES: [&str; 7] = [
    "panels/worst_assembly_margin",
    "panels/worst_orientation",
    "panels/worst_position",
    "panels/population_assemble_fraction",
    "panels/population_t_star_q99",
    "panels/population_position_q99",
    "yield_curve",
];

/// The tables of a design folder the reports link to, when present.
const TABLES: [&str; 7] = [
    "results.csv",
    "summary.json",
    "population.csv",
    "yield_curve.csv",
    "clearances/results.csv",
    "clearances/summary.json",
    CONTRIBUTORS_CSV,
];

/// One picture: its path relative to the batch folder (`/`-separated) and its bytes.
#[derive(Debug, Clone)]
pub struct Picture {
    pub rel: String,
    pub mime: &'static str,
    /// The file's bytes (empty where the picture is linked, not embedded: the file is
    /// then opened, not read), or why it could not be opened or read.
    pub bytes: Result<Vec<u8>, String>,
}

/// `contributors.csv`: its header and rows as text, or why it could not be read.
#[derive(Debug, Clone)]
pub enum Table {
    Absent,
    Unreadable(String),
    Read {
        header: Vec<String>,
        rows: Vec<Vec<String>>,
    },
}

/// Everything the report shows of one design's folder.
#[derive(Debug, Clone)]
pub struct DesignFiles {
    /// `<design>` relative to the batch folder, when the design's name is a plain folder
    /// name and that folder exists.
    pub folder: Option<String>,
    pub chart: Option<Picture>,
    pub contributors: Table,
    /// The combined Fig. 5 figures (`*_fig5`), else the single panels.
    pub maps: Vec<Picture>,
    /// The design's tables present (paths relative to the batch folder, `/`-separated).
    pub tables: Vec<String>,
}

/// The design's folder inside `dir`: only a name that is one plain path component (no
/// `/`, `..`, root) is joined, so no design name reads outside the batch folder.
fn folder(dir: &Path, design: &str) -> Option<PathBuf> {
    let mut parts = Path::new(design).components();
    match (parts.next(), parts.next()) {
        (Some(Component::Normal(_)), None) => Some(dir.join(design)).filter(|p| p.is_dir()),
        _ => None,
    }
}

/// The regular files of a design folder (`dir/<design>/`), as paths relative to `dir`
/// (`/`-separated): the folder and its `panels/` and `clearances/` subfolders listed once
/// each, so a report of 10 000 designs costs three listings a design, not a probe of
/// every file it might hold. A link is not a file here.
fn listing(dir: &Path, design: &str) -> HashSet<String> {
    let mut found = HashSet::new();
    for sub in ["", "panels/", "clearances/"] {
        let Ok(entries) = std::fs::read_dir(dir.join(format!("{design}/{sub}"))) else {
            continue;
        };
        for e in entries.flatten() {
            if e.file_type().is_ok_and(|t| t.is_file()) {
                if let Ok(name) = e.file_name().into_string() {
                    found.insert(format!("{design}/{sub}{name}"));
                }
            }
        }
    }
    found
}

/// `stem.svg` when present (vector: sharp on screen and paper), else `stem.png`; its
/// bytes read when `embed`.
fn picture(dir: &Path, files: &HashSet<String>, rel_stem: &str, embed: bool) -> Option<Picture> {
    [("svg", "image/svg+xml"), ("png", "image/png")]
        .into_iter()
        .find_map(|(ext, mime)| {
            let rel = format!("{rel_stem}.{ext}");
            if !files.contains(&rel) {
                return None;
            }
            let path = dir.join(&rel);
            let bytes = match embed {
                true => std::fs::read(&path),
                false => std::fs::File::open(&path).map(|_| Vec::new()),
            };
            Some(Picture {
                bytes: bytes.map_err(|e| e.to_string()),
                rel,
                mime,
            })
        })
}

fn table(path: &Path, present: bool) -> Table {
    if !present {
        return Table::Absent;
    }
    let read = || -> Result<Table, csv::Error> {
        let mut reader = csv::Reader::from_path(path)?;
        let header = reader.headers()?.iter().map(String::from).collect();
        let mut rows = Vec::new();
        for record in reader.records() {
            rows.push(record?.iter().map(String::from).collect());
        }
        Ok(Table::Read { header, rows })
    };
    read().unwrap_or_else(|e| Table::Unreadable(e.to_string()))
}

/// The stems (relative to `dir`) of the combined figures in `dir/<name>/`, sorted.
fn figures(files: &HashSet<String>, name: &str) -> Vec<String> {
    let top = format!("{name}/");
    let mut stems: Vec<String> = files
        .iter()
        .filter_map(|f| {
            let own = f.strip_prefix(&top).filter(|f| !f.contains('/'))?;
            let stem = own
                .strip_suffix(".svg")
                .or_else(|| own.strip_suffix(".png"))?;
            stem.ends_with("_fig5").then(|| format!("{name}/{stem}"))
        })
        .collect();
    stems.sort();
    stems.dedup();
    stems
}

/// Read what `dir/<design>/` holds for the report (the pictures' bytes when `embed`).
pub fn design_files(dir: &Path, design: &str, embed: bool) -> DesignFiles {
    let Some(path) = folder(dir, design) else {
        return DesignFiles {
            folder: None,
            chart: None,
            contributors: Table::Absent,
            maps: Vec::new(),
            tables: Vec::new(),
        };
    };
    let files = listing(dir, design);
    let mut maps: Vec<Picture> = figures(&files, design)
        .iter()
        .filter_map(|stem| picture(dir, &files, stem, embed))
        .collect();
    if maps.is_empty() {
        maps = PANELS
            .iter()
            .filter_map(|p| picture(dir, &files, &format!("{design}/panels/{p}"), embed))
            .collect();
    }
    maps.extend(
        ROBOT_PICTURES
            .iter()
            .filter_map(|p| picture(dir, &files, &format!("{design}/{p}"), embed)),
    );
    let contributors = format!("{design}/{CONTRIBUTORS_CSV}");
    DesignFiles {
        folder: Some(design.to_string()),
        chart: picture(
            dir,
            &files,
            &format!("{design}/{CONTRIBUTORS_CHART}"),
            embed,
        ),
        contributors: table(&path.join(CONTRIBUTORS_CSV), files.contains(&contributors)),
        maps,
        tables: TABLES
            .iter()
            .map(|t| format!("{design}/{t}"))
            .filter(|t| files.contains(t))
            .collect(),
    }
}

/// Standard base64 (RFC 4648 §4, with padding) of `bytes`, for `data:` URIs.
pub fn base64(bytes: &[u8]) -> String {
    use base64::Engine;
    base64::engine::general_purpose::STANDARD.encode(bytes)
}
