//! Structure-aware tolerance-file generator: every top-level key of the schema
//! with values of every type and size (numbers from 1e-320 to 1.7e308, NaN,
//! units of the right and wrong kind, unknown units, digits then letters,
//! lists of the wrong length, maps where lists go), names taken from the robot
//! and misspelt, patterns, closures of both forms; then keys dropped,
//! duplicated and renamed in the text.

use paratol::model::rng::SplitMix64;

use super::gen_urdf::Robot;
use super::{pick, spoil, Rng};

const LENGTH_UNITS: &[&str] = &["", " m", " mm", " um", "um", " nm", " µm"];
const ANGLE_UNITS: &[&str] = &["", " rad", " mrad", " deg", " urad", "°"];
const STIFF_UNITS: &[&str] = &["", " N/m", " N*m/rad", " kN/mm", " N"];
const PRESSURE_UNITS: &[&str] = &["", " GPa", " MPa", " Pa"];
const WRONG: &[&str] = &[" umm", " GPa", " deg", " N", " %", " m/s", " µ", " é"];

/// One of `good`, or now and then one of `bad`.
fn choose(r: &mut SplitMix64, good: &[&'static str], bad: &[&'static str]) -> &'static str {
    if spoil(r, 3) {
        pick::<&str>(r, bad)
    } else {
        pick::<&str>(r, good)
    }
}

/// A number of any size.
fn magnitude(r: &mut SplitMix64) -> String {
    if !spoil(r, 2) {
        return format!("{:.4}", r.uniform(0.0, 100.0));
    }
    match r.below(12) {
        0 => "1e300".into(),
        1 => "1.7e308".into(),
        2 => "1e200".into(),
        3 => "1e-320".into(),
        4 => "-1".into(),
        5 => "0".into(),
        6 => "1e155".into(),
        7 => "1e30".into(),
        8 => "-2.5e-3".into(),
        9 => "6283".into(),
        _ => format!("{:.4}", r.uniform(0.0, 100.0)),
    }
}

/// A scalar value meant to be of a kind with units `units`, sometimes not at all.
fn value(r: &mut SplitMix64, units: &[&str]) -> String {
    let bad = spoil(r, 5);
    match if bad { r.below(6) } else { 6 } {
        0 => ".nan".into(),
        1 => pick(r, &[".inf", "-.inf", "inf", "nan um"]).to_string(),
        2 => {
            let n = 1 + r.below(300);
            format!("\"{}{}\"", "7".repeat(n), "q".repeat(n))
        }
        3 => format!("\"{}{}\"", magnitude(r), pick(r, WRONG)),
        4 => pick(
            r,
            &["~", "true", "[]", "{}", "\"\"", "\"mm\"", "abc", "[1, 2]"],
        )
        .to_string(),
        5 => format!("\"{}\"", "9".repeat(1 + r.below(400))),
        _ => {
            let u = pick(r, units);
            let m = magnitude(r);
            if u.is_empty() {
                m
            } else {
                format!("\"{m}{u}\"")
            }
        }
    }
}

/// A list of `n` values (sometimes the wrong number).
fn list(r: &mut SplitMix64, n: usize, units: &[&[&str]]) -> String {
    let n = if spoil(r, 15) { r.below(9) } else { n };
    let items: Vec<String> = (0..n)
        .map(|i| value(r, units[i.min(units.len() - 1)]))
        .collect();
    format!("[{}]", items.join(", "))
}

fn screw(r: &mut SplitMix64) -> String {
    list(r, 6, &[ANGLE_UNITS, ANGLE_UNITS, ANGLE_UNITS, LENGTH_UNITS])
}

/// A name: the robot's, misspelt, a pattern, unknown, empty or very long.
fn name(r: &mut SplitMix64, robot: &Robot) -> String {
    let any = |r: &mut SplitMix64| {
        if robot.joints.is_empty() || r.below(2) == 0 {
            pick(r, &robot.links).clone()
        } else {
            pick(r, &robot.joints).clone()
        }
    };
    let bad = spoil(r, 3);
    let n = match if bad { r.below(6) } else { 6 } {
        0 => format!("{}x", any(r)),
        1 => pick(r, &["*", "j?", "l*", "*_missing", "?", "[a]"]).to_string(),
        2 => "nowhere".into(),
        3 => String::new(),
        4 => "n".repeat(1 + r.below(5000)),
        5 => "a b: c".into(),
        _ => any(r),
    };
    format!("\"{n}\"")
}

fn joint_spec(r: &mut SplitMix64) -> String {
    let mut parts = Vec::new();
    if r.below(2) == 0 {
        parts.push(match r.below(3) {
            0 => format!("clearance: {}", list(r, 6, &[ANGLE_UNITS, ANGLE_UNITS, ANGLE_UNITS, LENGTH_UNITS])),
            _ => format!(
                "clearance: {{radial_rotation: {}, axial_rotation: {}, radial_translation: {}, axial_translation: {}}}",
                value(r, ANGLE_UNITS), value(r, ANGLE_UNITS), value(r, LENGTH_UNITS), value(r, LENGTH_UNITS)
            ),
        });
    }
    if r.below(4) == 0 {
        parts.push(format!(
            "compliant: {}",
            choose(r, &["true", "false"], &["1", "yes"])
        ));
    }
    if r.below(3) == 0 {
        parts.push(match r.below(3) {
            0 => format!("stiffness: {}", list(r, 6, &[STIFF_UNITS])),
            1 => {
                let rows: Vec<String> = (0..6).map(|_| list(r, 6, &[STIFF_UNITS])).collect();
                format!("stiffness: [{}]", rows.join(", "))
            }
            _ => format!(
                "stiffness: {{radial_rotation: {}, axial_rotation: {}, radial_translation: {}, axial_translation: {}}}",
                value(r, STIFF_UNITS), value(r, STIFF_UNITS), value(r, STIFF_UNITS), value(r, STIFF_UNITS)
            ),
        });
    }
    if r.below(3) == 0 {
        parts.push(match r.below(3) {
            0 => format!("geometric_error: {}", screw(r)),
            1 => format!("geometric_error: {{value: {}}}", screw(r)),
            _ => format!("geometric_error: {{min: {}, max: {}}}", screw(r), screw(r)),
        });
    }
    if spoil(r, 25) {
        parts.push("clearence: 1".into());
    }
    format!("{{{}}}", parts.join(", "))
}

fn link_spec(r: &mut SplitMix64, robot: &Robot) -> String {
    match r.below(4) {
        0 => {
            let rows: Vec<String> = (0..6).map(|_| list(r, 6, &[STIFF_UNITS])).collect();
            format!("{{stiffness: [{}]}}", rows.join(", "))
        }
        _ => {
            let to = if r.below(3) == 0 {
                format!(", to: {}", name(r, robot))
            } else {
                String::new()
            };
            let length = if r.below(3) == 0 {
                format!(", length: {}", value(r, LENGTH_UNITS))
            } else {
                String::new()
            };
            format!(
                "{{beam: {{radius: {}, young: {}, poisson: {}{length}}}{to}}}",
                value(r, LENGTH_UNITS),
                value(r, PRESSURE_UNITS),
                choose(r, &["0.3", "0", "\"30 %\""], &["0.5", "-0.1"])
            )
        }
    }
}

fn grid(r: &mut SplitMix64, units: &[&str]) -> String {
    if r.below(2) == 0 {
        value(r, units)
    } else {
        format!(
            "{{from: {}, to: {}, step: {}}}",
            value(r, units),
            value(r, units),
            value(r, units)
        )
    }
}

/// A map of 1..=`max` entries named from the robot.
fn map_of(
    r: &mut SplitMix64,
    robot: &Robot,
    max: usize,
    f: &dyn Fn(&mut SplitMix64) -> String,
) -> String {
    let n = 1 + r.below(max);
    let entries: Vec<String> = (0..n)
        .map(|_| format!("{}: {}", name(r, robot), f(r)))
        .collect();
    format!("{{{}}}", entries.join(", "))
}

/// One top-level entry, as a line (or a block) of YAML.
fn entry(r: &mut SplitMix64, robot: &Robot) -> String {
    let names = |r: &mut SplitMix64, max: usize| {
        (0..1 + r.below(max))
            .map(|_| name(r, robot))
            .collect::<Vec<_>>()
            .join(", ")
    };
    match r.below(16) {
        0 => format!("base: {}", name(r, robot)),
        1 | 2 => format!("platform: {}", name(r, robot)),
        3 | 4 => {
            let n = 1 + r.below(3);
            let items: Vec<String> = (0..n)
                .map(|_| {
                    let mut s = format!("{{a: {}, b: {}", name(r, robot), name(r, robot));
                    if r.below(2) == 0 {
                        s.push_str(&format!(
                            ", type: {}",
                            choose(r, &["weld", "point", "6d", "3D"], &["hinge", "1"])
                        ));
                    }
                    if r.below(4) == 0 {
                        s.push_str(&format!(
                            ", offset_a: {{xyz: {}, rpy: {}}}",
                            list(r, 3, &[LENGTH_UNITS]),
                            list(r, 3, &[ANGLE_UNITS])
                        ));
                    }
                    if r.below(4) == 0 {
                        s.push_str(&format!(", name: {}", pick(r, &["c1", "c1", "c2"])));
                    }
                    s + "}"
                })
                .collect();
            format!(
                "closures:\n{}",
                items
                    .iter()
                    .map(|i| format!("  - {i}\n"))
                    .collect::<String>()
            )
        }
        5 => {
            let n = 1 + r.below(3);
            let pairs: Vec<String> = (0..n)
                .map(|_| format!("[{}, {}]", name(r, robot), name(r, robot)))
                .collect();
            let k = if spoil(r, 4) { r.below(4) } else { n };
            let types: Vec<&str> = (0..k)
                .map(|_| choose(r, &["'6d'", "'3d'", "'6D'"], &["'x'"]))
                .collect();
            format!(
                "closed_loop: [{}]\ntype: [{}]",
                pairs.join(", "),
                types.join(", ")
            )
        }
        6 | 7 => format!(
            "{}: [{}]",
            pick(r, &["actuated", "name_mot", "actuated"]),
            names(r, 3)
        ),
        8 | 9 => format!("joints: {}", map_of(r, robot, 4, &joint_spec)),
        10 => format!("links: {}", map_of(r, robot, 2, &|r| link_spec(r, robot))),
        11 => format!(
            "geometric_errors: {{seed: {}}}",
            choose(r, &["7", "18446744073709551615"], &["-1", "1e30", "x"])
        ),
        12 | 13 => workspace(r, robot),
        14 => format!(
            "branch_and_bound: {{orientation_gap: {}, position_gap: {}}}",
            value(r, ANGLE_UNITS),
            value(r, LENGTH_UNITS)
        ),
        _ => format!(
            "requirements: {{assemble: {}, max_position_error: {}, max_energy: {}}}",
            choose(r, &["everywhere", "0.9", "\"90 %\""], &["1.5", "0"]),
            value(r, LENGTH_UNITS),
            value(r, &[" J", " kJ", ""])
        ),
    }
}

fn workspace(r: &mut SplitMix64, robot: &Robot) -> String {
    let mut parts = Vec::new();
    if r.below(2) == 0 {
        let coords: Vec<String> = (0..1 + r.below(3))
            .map(|_| {
                let c = choose(r, &["x", "y", "z", "roll", "yaw"], &["w"]);
                let u = if ["roll", "yaw"].contains(&c) {
                    ANGLE_UNITS
                } else {
                    LENGTH_UNITS
                };
                format!("{c}: {}", grid(r, u))
            })
            .collect();
        parts.push(format!("prescribe: {{{}}}", coords.join(", ")));
    }
    if r.below(3) == 0 {
        parts.push(format!(
            "actuators: {}",
            map_of(r, robot, 2, &|r| grid(r, ANGLE_UNITS))
        ));
    }
    if r.below(2) == 0 {
        let units: Vec<&str> = ANGLE_UNITS.iter().chain(LENGTH_UNITS).copied().collect();
        parts.push(format!(
            "initial: {}",
            map_of(r, robot, 3, &|r| value(r, &units))
        ));
    }
    format!("workspace: {{{}}}", parts.join(", "))
}

/// A tolerance file for `robot`.
pub fn sidecar(r: &mut SplitMix64, robot: &Robot) -> String {
    let n = r.below(8);
    let mut lines: Vec<String> = (0..n).map(|_| entry(r, robot)).collect();
    // A key given twice is a mistake to make now and then, not in every file.
    if !spoil(r, 3) {
        let mut seen = std::collections::HashSet::new();
        lines.retain(|l| seen.insert(l.split(':').next().unwrap_or_default().to_string()));
    }
    if spoil(r, 10) {
        lines.push(format!("platfrom: {}", name(r, robot)));
    }
    mutate(r, lines.join("\n") + "\n")
}

/// Keys dropped, duplicated or renamed, documents added, the text cut.
fn mutate(r: &mut SplitMix64, text: String) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let n = if spoil(r, 1) { r.below(3) } else { 0 };
    for _ in 0..n {
        if lines.is_empty() {
            break;
        }
        let k = r.below(lines.len());
        match r.below(8) {
            0 => {
                lines.remove(k);
            }
            1 => {
                let l = lines[k].clone();
                lines.push(l);
            }
            2 => lines[k] = lines[k].replacen(':', "_x:", 1),
            3 => lines.insert(k, "---".into()),
            4 => lines[k] = format!("  {}", lines[k]),
            5 => lines[k].push_str(" # comment: x"),
            6 => {
                let cut = r.below(lines[k].len() + 1);
                let cut = (0..=cut)
                    .rev()
                    .find(|&c| lines[k].is_char_boundary(c))
                    .unwrap_or(0);
                lines[k].truncate(cut);
            }
            _ => lines[k] = lines[k].replace(", ", ",\n    "),
        }
    }
    lines.join("\n") + "\n"
}
