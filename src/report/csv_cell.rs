//! Text cells of the CSV files paratol writes (batch.csv, contributors.csv), safe to open
//! in a spreadsheet: a cell that starts with `=`, `+`, `-`, `@`, a tab or a carriage
//! return would be run as a formula, so it is written with a leading `'` (the OWASP
//! advice on CSV injection; the spreadsheet shows the text as written). Only text cells
//! pass through here: numbers, `-0.5` included, are written as numbers.

/// `text` as a CSV cell: `'` prepended when its first character starts a formula.
pub fn text_cell(text: &str) -> String {
    if text.starts_with(['=', '+', '-', '@', '\t', '\r']) {
        format!("'{text}")
    } else {
        text.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formula_starts_are_escaped_and_the_rest_kept() {
        for t in [
            "=2+5",
            "@SUM(1+1)",
            "+cmd|' -c calc'!A0",
            "-x",
            "\tx",
            "\rx",
        ] {
            assert_eq!(text_cell(t), format!("'{t}"));
        }
        for t in ["five_bar", "a=b", "", "'quoted"] {
            assert_eq!(text_cell(t), t);
        }
    }
}
