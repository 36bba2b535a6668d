//! The reports of a synthetic batch folder: every design present, best first, user text
//! escaped, pictures embedded byte for byte, nothing fetched, absent files said.

use super::*;
use crate::batch::{RequirementVerdict, TopContributor};

fn verdict(name: &str, limit: f64, value: Option<f64>) -> RequirementVerdict {
    let met = value.is_some_and(|v| {
        if name == "assemble" {
            v >= limit
        } else {
            v <= limit
        }
    });
    RequirementVerdict {
        sources: "all".into(),
        name: name.into(),
        limit,
        value,
        met,
        quantile: None,
    }
}

fn row(design: &str, status: DesignStatus, position_um: Option<f64>) -> DesignRow {
    let position = position_um.map(|v| v * 1e-6);
    DesignRow {
        design: design.into(),
        file: format!("designs/{design}.yaml"),
        variant_row: None,
        status,
        message: String::new(),
        requirements_met: position.map(|p| p <= 200e-6),
        assemble_fraction: position.map(|_| 1.0),
        max_assembly_margin: position.map(|_| 0.5),
        max_energy_j: position.map(|_| 0.0),
        max_orientation_error_ub_rad: position.map(|p| p / 0.3),
        max_position_error_ub_m: position,
        certified_fraction: position.map(|_| 1.0),
        worst_assembly_margin_at: None,
        worst_energy_at: None,
        worst_orientation_at: None,
        worst_position_at: position.map(|_| WorstPose {
            sources: "all".into(),
            at: vec![("x_m".into(), -0.025), ("y_m".into(), 0.4)],
        }),
        top_contributor: position.map(|_| TopContributor {
            group: "pass1".into(),
            figure: "position".into(),
            share: 0.625,
        }),
        requirements: vec![verdict("max_position_error", 200e-6, position)],
        worst_case: None,
        geometric_errors: Some(crate::model::GeomMode::Single),
        population: None,
        input_hash: "0123".into(),
    }
}

/// Five designs, stored out of rank order; the expected ranking is
/// `a<b>&c`, `tight`, `over`, `unproven`, `broken`.
fn batch() -> BatchReport {
    let mut broken = row("broken", DesignStatus::InputError, None);
    broken.requirements.clear();
    broken.message = "designs/broken.yaml:3:5: <script>alert('x')</script> | *not bold*".into();
    let mut unproven = row("unproven", DesignStatus::NotCertified, Some(20.0));
    unproven.certified_fraction = Some(0.5);
    let rows = vec![
        row("over", DesignStatus::RequirementsFailed, Some(250.0)),
        broken,
        row("tight", DesignStatus::Ok, Some(190.0)),
        unproven,
        row("a<b>&c", DesignStatus::Ok, Some(50.0)),
    ];
    BatchReport::new(vec!["all".into()], rows, None)
}

/// A real 7 × 5 PNG.
fn png() -> Vec<u8> {
    let image = image::RgbImage::from_fn(7, 5, |x, y| image::Rgb([x as u8 * 30, y as u8 * 50, 9]));
    let mut bytes = std::io::Cursor::new(Vec::new());
    image.write_to(&mut bytes, image::ImageFormat::Png).unwrap();
    bytes.into_inner()
}

const SVG: &str = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"4\" height=\"3\">\
                   <rect width=\"4\" height=\"3\" fill=\"#440154\"/></svg>";

/// `a<b>&c/` holds a chart (PNG), a 14-row contributors.csv and a Fig. 5 SVG; `tight/`
/// holds one panel; `over/` is empty; the others have no folder.
fn folder() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a<b>&c");
    std::fs::create_dir_all(&a).unwrap();
    std::fs::write(a.join("contributors.png"), png()).unwrap();
    // contributors.csv as the contributors step writes it, in the file's group order;
    // g13 has the largest share.
    let mut csv = String::from("sources,group,kind,position_m,position_share\n");
    for k in 0..14 {
        let share = f64::from(k) / 20.0;
        csv.push_str(&format!("all,g{k}|<i>,joint,{},{share}\n", 2e-4 * share));
    }
    std::fs::write(a.join("contributors.csv"), csv).unwrap();
    std::fs::write(a.join("a_fig5.svg"), SVG).unwrap();
    let panels = dir.path().join("tight/panels");
    std::fs::create_dir_all(&panels).unwrap();
    std::fs::write(panels.join("energy.png"), png()).unwrap();
    std::fs::create_dir_all(dir.path().join("over")).unwrap();
    dir
}

/// Decoder written apart from the encoder (RFC 4648 by table search).
fn decode(text: &str) -> Vec<u8> {
    let alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut bits: Vec<bool> = Vec::new();
    for c in text.trim_end_matches('=').chars() {
        let v = alphabet.find(c).expect("a base64 character");
        bits.extend((0..6).rev().map(|i| (v >> i) & 1 == 1));
    }
    bits.chunks_exact(8)
        .map(|b| b.iter().fold(0u8, |acc, &x| (acc << 1) | u8::from(x)))
        .collect()
}

/// Every `data:MIME;base64,…` URI of the page, decoded.
fn data_uris(page: &str) -> Vec<(String, Vec<u8>)> {
    page.split("src=\"data:")
        .skip(1)
        .map(|rest| {
            let (mime, rest) = rest.split_once(";base64,").unwrap();
            let end = rest.find('"').unwrap();
            (mime.to_string(), decode(&rest[..end]))
        })
        .collect()
}

#[test]
fn base64_matches_the_rfc_vectors() {
    let cases = [("", ""), ("f", "Zg=="), ("fo", "Zm8="), ("foo", "Zm9v")];
    let more = [
        ("foob", "Zm9vYg=="),
        ("fooba", "Zm9vYmE="),
        ("foobar", "Zm9vYmFy"),
    ];
    for (plain, coded) in cases.iter().chain(&more) {
        assert_eq!(base64(plain.as_bytes()), *coded);
        assert_eq!(decode(coded), plain.as_bytes());
    }
    let all: Vec<u8> = (0..=255).collect();
    assert_eq!(decode(&base64(&all)), all);
}

#[test]
fn ranking_puts_the_best_first() {
    let report = batch();
    let places = ranked(&report);
    let names: Vec<&str> = places
        .iter()
        .map(|p| report.rows[p.row].design.as_str())
        .collect();
    assert_eq!(names, ["a<b>&c", "tight", "over", "unproven", "broken"]);
    // 190 µm against 200 µm leaves 5 % of the limit; 250 µm is 25 % over.
    let margins: Vec<Option<f64>> = places.iter().map(|p| p.margin).collect();
    assert!((margins[1].unwrap() - 0.05).abs() < 1e-12, "{margins:?}");
    assert!((margins[2].unwrap() + 0.25).abs() < 1e-12, "{margins:?}");
    assert_eq!(margins[4], None);
}

/// The sections of the page, in order, by their ids.
fn section_order(page: &str) -> Vec<String> {
    page.split("<section class=\"design\" id=\"")
        .skip(1)
        .map(|s| s[..s.find('"').unwrap()].to_string())
        .collect()
}

#[test]
fn html_has_every_design_ranked_and_escaped() {
    let (report, dir) = (batch(), folder());
    let page = html(&report, dir.path());
    assert!(page.starts_with("<!DOCTYPE html>\n<html lang=\"en\">"));
    let ids = section_order(&page);
    let expected = ["design-4-a-b--c", "design-2-tight", "design-0-over"];
    assert_eq!(ids[..3], expected);
    assert_eq!(ids.len(), 5);
    for name in ["a&lt;b&gt;&amp;c", "tight", "over", "unproven", "broken"] {
        assert!(
            page.matches(name).count() >= 2,
            "{name} in table and section"
        );
    }
    assert!(!page.contains("<script") && !page.contains("a<b>"));
    assert!(page.contains("&lt;script&gt;alert(&#39;x&#39;)&lt;/script&gt;"));
    assert!(page.contains("<td>g13|&lt;i&gt;</td>"), "CSV cells escaped");
    // Largest share first, SI columns in µm and %: g13 gives 65 % of 200 µm.
    let g13 = page.find("<td>g13|").unwrap();
    let g12 = page.find("<td>g12|").unwrap();
    assert!(
        g13 < g12 && !page.contains("<td>g0|"),
        "top 12 of 14 by share"
    );
    assert!(page.contains("<th>position [µm]</th><th>position share</th>"));
    assert!(page.contains("<td class=\"num\">130.0</td><td class=\"num\">65.0 %</td>"));
    // The failing verdict is marked, the met ones are not.
    assert!(page
        .contains("<span class=\"fail\">✗ max_position_error (all): 250.0 µm (limit ≤ 200.0 µm)"));
    assert!(page.contains("<span>✓ max_position_error (all): 50.00 µm (limit ≤ 200.0 µm)"));
    assert_balanced(&page);
}

#[test]
fn html_embeds_the_pictures_byte_for_byte_and_fetches_nothing() {
    let (report, dir) = (batch(), folder());
    let page = html(&report, dir.path());
    let uris = data_uris(&page);
    let mimes: Vec<&str> = uris.iter().map(|(m, _)| m.as_str()).collect();
    assert_eq!(mimes, ["image/png", "image/svg+xml", "image/png"]);
    assert_eq!(uris[0].1, png());
    assert_eq!(uris[1].1, SVG.as_bytes());
    let decoded = image::load_from_memory(&uris[2].1).unwrap();
    assert_eq!((decoded.width(), decoded.height()), (7, 5));
    for text in [page.as_str(), &markdown(&report, dir.path())] {
        assert!(!text.contains("http://") && !text.contains("https://"));
        for attr in ["src=\"", "href=\""] {
            for rest in text.split(attr).skip(1) {
                let target = &rest[..rest.find('"').unwrap()];
                let relative = !target.contains(':') && !target.starts_with('/');
                assert!(target.starts_with("data:") || relative, "{attr}{target}");
            }
        }
    }
    assert!(page.contains("… 2 more rows in a&lt;b&gt;&amp;c/contributors.csv."));
    assert!(page.contains("No contributor chart in over/."));
    assert!(page.contains("No contributors.csv in tight/."));
    assert!(page.contains("No maps in over/"));
    assert!(page.contains("No folder unproven/ in the batch folder."));
    let link = "<a href=\"a%3Cb%3E%26c/contributors.csv\">a&lt;b&gt;&amp;c/contributors.csv</a>";
    assert!(
        page.contains(&format!("<p>tables: {link}</p>")),
        "tables linked"
    );
    assert!(
        !page.contains("No folder broken/"),
        "an input error shows its message only"
    );
}

#[test]
fn markdown_has_every_design_ranked_and_escaped() {
    let (report, dir) = (batch(), folder());
    let text = markdown(&report, dir.path());
    let lines: Vec<&str> = text.lines().filter(|l| l.starts_with("| ")).collect();
    // The ranking table's rows in rank order, each with 13 cells (no `|` of a name or a
    // message leaks into the table's structure).
    let cells = |l: &str| l.replace("\\|", "").matches('|').count() - 1;
    let ranking: Vec<&&str> = lines.iter().filter(|l| cells(l) == 13).collect();
    assert_eq!(ranking.len(), 6, "header and five designs");
    // Every analysed row says which robots its figures are of (here one seeded draw).
    assert!(ranking[1].contains("| single draw |"), "{}", ranking[1]);
    for (k, name) in ["a\\<b\\>\\&c", "tight", "over", "unproven", "broken"]
        .iter()
        .enumerate()
    {
        assert!(ranking[k + 1].starts_with(&format!("| {} | {name} |", k + 1)));
    }
    assert!(
        text.contains("| all | g13\\|\\<i\\> | joint | 130.0 | 65.0 % |"),
        "{text}"
    );
    assert!(text.contains("**✗ max\\_position\\_error (all): 250.0 µm (limit ≤ 200.0 µm)**"));
    assert!(
        text.contains("```text\ndesigns/broken.yaml:3:5: <script>"),
        "verbatim block"
    );
    assert!(text.contains("![contributor chart of a\\<b\\>\\&c](a%3Cb%3E%26c/contributors.png)"));
    assert!(text.contains("![maps a\\<b\\>\\&c/a\\_fig5.svg](a%3Cb%3E%26c/a_fig5.svg)"));
    assert!(text.contains("](tight/panels/energy.png)"));
    assert!(text.contains("tables: [a\\<b\\>\\&c/contributors.csv](a%3Cb%3E%26c/contributors.csv)"));
}

#[test]
fn pictures_past_the_embedded_designs_are_linked() {
    let dir = folder();
    let mut report = batch();
    // 25 better designs push `a<b>&c` to place 26.
    for k in 0..EMBEDDED_DESIGNS {
        report
            .rows
            .push(row(&format!("best{k:02}"), DesignStatus::Ok, Some(1.0)));
    }
    let page = html(&report, dir.path());
    assert_eq!(data_uris(&page).len(), 0);
    assert!(page.contains("<a href=\"a%3Cb%3E%26c/contributors.png\">"));
}

#[test]
fn a_design_name_never_reads_outside_the_folder() {
    let dir = folder();
    let inside = dir.path().join("tight");
    std::fs::write(dir.path().join("contributors.csv"), "group\nleak\n").unwrap();
    for name in ["..", ".", "../over", "/tmp", "panels/..", ""] {
        let files = files::design_files(&inside, name, true);
        assert!(files.folder.is_none(), "{name}");
        assert!(matches!(files.contributors, files::Table::Absent), "{name}");
    }
    assert!(files::design_files(&inside, "panels", true)
        .folder
        .is_some());
}

/// Every element the page opens is closed in order (void elements aside): a truncated
/// or misnested page fails.
fn assert_balanced(page: &str) {
    const VOID: [&str; 4] = ["meta", "br", "img", "!DOCTYPE"];
    let mut stack: Vec<String> = Vec::new();
    for tag in page.split('<').skip(1) {
        let tag = &tag[..tag.find('>').expect("a closed tag")];
        let name: String = tag
            .trim_start_matches('/')
            .chars()
            .take_while(|c| !c.is_whitespace())
            .collect();
        if VOID.contains(&name.as_str()) {
            continue;
        }
        if tag.starts_with('/') {
            assert_eq!(
                stack.pop().as_deref(),
                Some(name.as_str()),
                "closing {name}"
            );
        } else {
            stack.push(name);
        }
    }
    assert!(stack.is_empty(), "unclosed: {stack:?}");
}

#[test]
fn contributors_rank_on_the_top_contributors_figure() {
    let header: Vec<String> = [
        "group",
        "orientation_rad",
        "orientation_share",
        "position_m",
    ]
    .iter()
    .chain(&["position_share"])
    .map(|s| s.to_string())
    .collect();
    let row = |g: &str, o: f64, p: f64| {
        vec![
            g.into(),
            "1e-6".into(),
            o.to_string(),
            "2e-6".into(),
            p.to_string(),
        ]
    };
    let rows = vec![row("a", 0.7, 0.1), row("b", 0.2, 0.6), row("c", 0.1, 0.3)];
    let groups = |figure| -> Vec<String> {
        contrib::shown(&header, &rows, figure)
            .rows
            .iter()
            .map(|r| r[0].1.clone())
            .collect()
    };
    assert_eq!(groups(Some("position")), ["b", "c", "a"]);
    assert_eq!(groups(Some("orientation")), ["a", "b", "c"]);
    // Without a top contributor: each row's largest share.
    assert_eq!(groups(None), ["a", "b", "c"]);
    let shown = contrib::shown(&header, &rows, Some("position"));
    assert_eq!(shown.header[1], "orientation [µrad]");
    assert_eq!(shown.rows[0][1], ("num", "1.000".to_string()));
    assert_eq!(shown.rows[0][4], ("num", "60.0 %".to_string()));
    let (report, dir) = (batch(), folder());
    let line = "Change first: pass1 (62.5 % of the worst-case position error).";
    assert!(html(&report, dir.path()).contains(&format!("<strong>{line}</strong>")));
    assert!(markdown(&report, dir.path()).contains(&format!("**{line}**")));
}
