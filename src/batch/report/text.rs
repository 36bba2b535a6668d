//! Text pieces both reports share: numbers with their units, requirement verdicts, grid
//! poses, and the escaping of everything that comes from the user (design names, file
//! names, messages, CSV cells) for HTML and for Markdown.

use crate::batch::{RequirementVerdict, WorstPose};

/// `v` with 4 significant digits (`∞` spelled as such, `—` for no value).
pub fn sig(v: Option<f64>) -> String {
    let Some(v) = v else {
        return "—".into();
    };
    if v.is_nan() {
        return "nan".into();
    }
    if v.is_infinite() {
        return if v > 0.0 {
            "∞".into()
        } else {
            "−∞".into()
        };
    }
    if v == 0.0 {
        return "0".into();
    }
    let magnitude = v.abs().log10().floor();
    if !(-3.0..6.0).contains(&magnitude) {
        return format!("{v:.3e}");
    }
    let decimals = (3.0 - magnitude).max(0.0) as usize;
    format!("{v:.decimals$}")
}

/// A fraction as a percentage with one decimal (`—` for none).
pub fn percent(v: Option<f64>) -> String {
    match v {
        Some(f) if f.is_finite() => format!("{:.1} %", 100.0 * f),
        other => sig(other),
    }
}

/// How a requirement compares its value with its limit, and the unit it is shown in.
struct Kind {
    /// `true`: the value must be at least the limit; `false`: at most.
    at_least: bool,
    factor: f64,
    unit: &'static str,
}

/// The requirements `summary.json` knows (see `report::results`); None for another name.
fn kind(name: &str) -> Option<Kind> {
    let (at_least, factor, unit) = match name {
        "assemble" => (true, 100.0, "%"),
        "yield" => (true, 100.0, "%"),
        "max_position_error" => (false, 1e6, "µm"),
        "max_orientation_error" => (false, 1e6, "µrad"),
        "max_energy" => (false, 1.0, "J"),
        _ => return None,
    };
    Some(Kind {
        at_least,
        factor,
        unit,
    })
}

/// A requirement's value in its display unit, e.g. `12.34 µm`.
pub fn requirement_value(name: &str, v: Option<f64>) -> String {
    match (kind(name), v) {
        (Some(k), Some(v)) => format!("{} {}", sig(Some(v * k.factor)), k.unit),
        (_, v) => sig(v),
    }
}

/// The comparison the requirement asks for: `≤`, `≥`, or `vs` for a name this
/// version does not know.
pub fn requirement_relation(name: &str) -> &'static str {
    match kind(name) {
        Some(k) if k.at_least => "≥",
        Some(_) => "≤",
        None => "vs",
    }
}

/// A requirement's name, with the share of the robots a population's limit applies
/// to (`max_position_error, 99 % of the robots`).
pub fn requirement_name(r: &RequirementVerdict) -> String {
    match r.quantile {
        Some(q) => format!("{}, {} of the robots", r.name, percent(Some(q))),
        None => r.name.clone(),
    }
}

/// The value against its limit in display units, e.g. `250.0 µm (limit ≤ 200.0 µm)`: a
/// true statement whether the requirement is met or not.
pub fn verdict_line(r: &RequirementVerdict) -> String {
    format!(
        "{} (limit {} {})",
        requirement_value(&r.name, r.value),
        requirement_relation(&r.name),
        requirement_value(&r.name, Some(r.limit))
    )
}

/// A grid coordinate named like the results.csv columns (`x_m`, `yaw_rad`,
/// `<joint>_rad`), in mm or degrees.
fn coordinate(name: &str, v: f64) -> String {
    if let Some(base) = name.strip_suffix("_m") {
        format!("{base} = {} mm", sig(Some(v * 1e3)))
    } else if let Some(base) = name.strip_suffix("_rad") {
        format!("{base} = {}°", sig(Some(v.to_degrees())))
    } else {
        format!("{name} = {}", sig(Some(v)))
    }
}

/// `x = -25.00 mm, y = 400.0 mm (all)`; `—` for none.
pub fn pose(p: Option<&WorstPose>) -> String {
    let Some(p) = p else {
        return "—".into();
    };
    let at: Vec<String> = p.at.iter().map(|(n, v)| coordinate(n, *v)).collect();
    format!("{} ({})", at.join(", "), p.sources)
}

/// `s` safe as HTML text and as a quoted attribute value.
pub fn html(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// `s` as literal Markdown inline text (one line, never at a line's start: a table cell
/// or a heading's text): every character that means something there — emphasis, code,
/// links, HTML, entities, table cells, GitHub's strikethrough and maths — is
/// backslash-escaped, line breaks become spaces.
pub fn md(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '\\' | '`' | '*' | '_' | '[' | ']' | '<' | '>' | '|' | '&' | '#' | '~' | '$' => {
                out.push('\\');
                out.push(c);
            }
            '\n' | '\r' | '\t' => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

/// A fenced Markdown code block holding `s` verbatim: the fence is longer than any run of
/// backticks inside, so no message can close it early.
pub fn md_code_block(s: &str) -> String {
    let longest = s.split(|c| c != '`').map(str::len).max().unwrap_or(0);
    let fence = "`".repeat(longest.max(2) + 1);
    format!("{fence}text\n{}\n{fence}\n", s.trim_end())
}

/// A relative path (`/`-separated) as a URL path: every byte outside the unreserved set
/// and `/` percent-encoded.
pub fn url_path(rel: &str) -> String {
    let mut out = String::new();
    for b in rel.bytes() {
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

/// The HTML id of the `k`-th design's section: unique (the index), readable (the name's
/// ASCII letters and digits).
pub fn anchor(k: usize, design: &str) -> String {
    let name: String = design
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
        .take(40)
        .collect();
    format!("design-{k}-{name}")
}
