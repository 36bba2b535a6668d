//! Variant tables: a CSV file with one row per design, a `design` column (its
//! name), an optional `base` column (the tolerance file it changes, relative to
//! the table's folder) and one column per overridden value, headed by the
//! value's path (see `var_path`). Read as RFC 4180 CSV (quoted cells may hold
//! commas, doubled quotes and line breaks), keeping each cell's line and column.

use std::path::{Path, PathBuf};

use super::text_input::{read_text, Input};
use crate::error::{nearest, quoted, Error, Location, Result};

/// Largest variant table (bytes): a design of experiments of 100 000 rows.
pub const MAX_TABLE_BYTES: u64 = 16 << 20;

/// A cell: its text (trimmed) and where it starts in the table.
#[derive(Debug, Clone)]
pub struct Cell {
    pub text: String,
    pub at: Location,
}

/// One row: its cells, one per header.
#[derive(Debug, Clone)]
pub struct Row {
    pub cells: Vec<Cell>,
}

impl Row {
    /// The row's line in the table (1-based; the header is line 1).
    pub fn line(&self) -> usize {
        self.cells.first().map_or(0, |c| c.at.line)
    }
}

/// A variant table as read: headers and rows, cells positioned.
#[derive(Debug, Clone)]
pub struct Table {
    pub path: PathBuf,
    pub headers: Vec<Cell>,
    pub rows: Vec<Row>,
}

impl Table {
    /// The column of `name`, if the header has it.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.headers.iter().position(|h| h.text == name)
    }

    fn err(&self, at: Location, message: impl Into<String>) -> Error {
        Error::Sidecar {
            path: self.path.clone(),
            at: Some(at),
            message: message.into(),
        }
    }
}

/// Read a table: every row as wide as the header, the header's names unique
/// and non-empty, a `design` column.
pub fn read_table(path: &Path) -> Result<Table> {
    let text = read_text(path, Input::Table)?;
    let mut records = parse_csv(&text).map_err(|(at, m)| Error::Sidecar {
        path: path.to_path_buf(),
        at: Some(at),
        message: m,
    })?;
    let start = Location { line: 1, column: 1 };
    if records.is_empty() {
        return Err(Error::Sidecar {
            path: path.to_path_buf(),
            at: Some(start),
            message: "empty variant table: expected a header line with a `design` column".into(),
        });
    }
    let headers = records.remove(0);
    if records.is_empty() {
        return Err(Error::Sidecar {
            path: path.to_path_buf(),
            at: Some(start),
            message: "the variant table has a header but no rows: expected one row per design"
                .into(),
        });
    }
    let table = Table {
        path: path.to_path_buf(),
        headers,
        rows: records.into_iter().map(|cells| Row { cells }).collect(),
    };
    check_shape(&table)?;
    Ok(table)
}

fn check_shape(t: &Table) -> Result<()> {
    for (i, h) in t.headers.iter().enumerate() {
        if h.text.is_empty() {
            return Err(t.err(h.at, format!("column {} has an empty header", i + 1)));
        }
        if let Some(first) = t.headers[..i].iter().find(|o| o.text == h.text) {
            return Err(t.err(
                h.at,
                format!(
                    "column {} appears twice (line {}, column {})",
                    quoted(&h.text),
                    first.at.line,
                    first.at.column
                ),
            ));
        }
    }
    if t.column("design").is_none() {
        let names = t.headers.iter().map(|h| h.text.as_str());
        let hint = nearest("design", names)
            .map(|h| format!("; is `{h}` meant to be `design`? (headers are exact, lower case)"))
            .unwrap_or_default();
        return Err(t.err(
            t.headers[0].at,
            format!("no `design` column: the header must name one (the designs' names){hint}"),
        ));
    }
    for row in &t.rows {
        if row.cells.len() != t.headers.len() {
            return Err(t.err(
                row.cells[0].at,
                format!(
                    "{} cells, but the header has {} columns",
                    row.cells.len(),
                    t.headers.len()
                ),
            ));
        }
    }
    Ok(())
}

/// Records of a CSV text, each cell with its position; blank lines skipped. Lines may
/// end in LF, CR LF or CR alone (old spreadsheet exports): all read as one line end.
fn parse_csv(text: &str) -> std::result::Result<Vec<Vec<Cell>>, (Location, String)> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let text = text.replace("\r\n", "\n").replace('\r', "\n");
    let text = text.as_str();
    let mut r = Reader {
        chars: text.chars().peekable(),
        at: Location { line: 1, column: 1 },
    };
    let mut records = Vec::new();
    let mut record: Vec<Cell> = Vec::new();
    loop {
        // Spaces before a cell are not part of it (nor of a quoted one).
        while r.chars.peek().is_some_and(|c| *c == ' ' || *c == '\t') {
            r.next();
        }
        let at = r.at;
        let quoted_cell = r.chars.peek() == Some(&'"');
        let mut cell = if quoted_cell {
            r.quoted()?
        } else {
            String::new()
        };
        while let Some(&c) = r.chars.peek().filter(|c| !matches!(c, ',' | '\n')) {
            if quoted_cell && !c.is_whitespace() {
                let m = format!("`{c}` after a closing quote; expected `,` or the end of the line");
                return Err((r.at, m));
            }
            r.next();
            cell.push(c);
        }
        record.push(Cell {
            text: cell.trim().to_string(),
            at,
        });
        match r.next() {
            Some(',') => {}
            end => {
                let blank = record.len() == 1 && record[0].text.is_empty() && !quoted_cell;
                if !blank {
                    records.push(std::mem::take(&mut record));
                }
                record.clear();
                if end.is_none() {
                    return Ok(records);
                }
            }
        }
    }
}

/// The characters of a CSV text with the position of the next one.
struct Reader<'a> {
    chars: std::iter::Peekable<std::str::Chars<'a>>,
    at: Location,
}

impl Reader<'_> {
    fn next(&mut self) -> Option<char> {
        let c = self.chars.next()?;
        if c == '\n' {
            self.at = Location {
                line: self.at.line + 1,
                column: 1,
            };
        } else {
            self.at.column += 1;
        }
        Some(c)
    }

    /// A quoted cell, from its opening quote to its closing one: `""` is a quote.
    fn quoted(&mut self) -> std::result::Result<String, (Location, String)> {
        let start = self.at;
        self.next();
        let mut cell = String::new();
        loop {
            match self.next() {
                None => return Err((start, "a quoted cell is not closed (missing `\"`)".into())),
                Some('"') if self.chars.peek() == Some(&'"') => {
                    self.next();
                    cell.push('"');
                }
                Some('"') => return Ok(cell),
                Some(c) => cell.push(c),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_are_split_unquoted_and_positioned() {
        let text = "design,\"a/b\"\r\n\nx, \"[1 um, \"\"q\"\"]\"\n\"multi\nline\",2\n";
        let r = parse_csv(text).unwrap();
        assert_eq!(r.len(), 3);
        assert_eq!(r[0][1].text, "a/b");
        assert_eq!(r[1][1].text, "[1 um, \"q\"]");
        assert_eq!((r[1][1].at.line, r[1][1].at.column), (3, 4));
        assert_eq!(r[2][0].text, "multi\nline");
        assert_eq!((r[2][1].at.line, r[2][1].at.column), (5, 7));
        assert!(parse_csv("a,\"b\n").is_err());
        assert!(parse_csv("a,\"b\"c\n").is_err());
    }
}
