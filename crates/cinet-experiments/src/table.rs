//! One table writer for every report: a header and rows of text cells,
//! rendered as a Markdown table or as CSV.
//!
//! For: the tables of the experiments' `.md` files and their `.csv` files.
//! Not for: formatting numbers (each caller formats its cells, since the
//! Markdown and the CSV of one result usually differ in precision and in how
//! they mark a missing value), the prose around a table, or reading tables
//! back.
//!
//! ```
//! use cinet_experiments::table::Table;
//! let mut t = Table::new(["method", "exact"]).quoted("method");
//! t.push(["cinet", "16/16"]);
//! assert_eq!(t.markdown(), "| method | exact |\n|---|---|\n| cinet | 16/16 |\n");
//! assert_eq!(t.csv(), "method,exact\n\"cinet\",16/16\n");
//! ```

/// A header and rows of cells, every row as wide as the header.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Table {
    header: Vec<String>,
    /// Per column: quote its CSV cells even when they need no quotes.
    quoted: Vec<bool>,
    rows: Vec<Vec<String>>,
}

impl Table {
    /// An empty table with these column names.
    pub fn new<S: Into<String>>(header: impl IntoIterator<Item = S>) -> Table {
        let header: Vec<String> = header.into_iter().map(Into::into).collect();
        Table { quoted: vec![false; header.len()], header, rows: vec![] }
    }

    /// The table with column `name`'s CSV cells always in double quotes (for
    /// text that often holds commas; the header cell is left as it is).
    ///
    /// # Panics
    /// If there is no column `name`.
    #[track_caller]
    pub fn quoted(mut self, name: &str) -> Table {
        let i = self.header.iter().position(|h| h == name).expect("a column of the table");
        self.quoted[i] = true;
        self
    }

    /// Appends a row.
    ///
    /// # Panics
    /// If the row is not as wide as the header.
    #[track_caller]
    pub fn push<S: Into<String>>(&mut self, row: impl IntoIterator<Item = S>) {
        let row: Vec<String> = row.into_iter().map(Into::into).collect();
        assert_eq!(row.len(), self.header.len(), "a row as wide as the header");
        self.rows.push(row);
    }

    /// The number of rows (the header not counted).
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Whether the table has no rows.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// The table in Markdown: the header, a `|---|` rule, then one line per
    /// row, each line ending in a newline. A `|` inside a cell is escaped and
    /// a line break becomes a space, so every row stays one table row.
    pub fn markdown(&self) -> String {
        let line = |cells: &[String]| {
            let cells: Vec<String> =
                cells.iter().map(|c| c.replace('|', "\\|").replace(['\r', '\n'], " ")).collect();
            format!("| {} |\n", cells.join(" | "))
        };
        let mut s = line(&self.header);
        s.push('|');
        s.push_str(&"---|".repeat(self.header.len()));
        s.push('\n');
        for r in &self.rows {
            s.push_str(&line(r));
        }
        s
    }

    /// The table as CSV: the header line, then one line per row, each ending
    /// in `\n`. A cell is double-quoted (inner quotes doubled) when its
    /// column is [`Table::quoted`] or when it holds a comma, a quote or a
    /// line break; every other cell is written as it is.
    pub fn csv(&self) -> String {
        let mut s = String::new();
        let mut line = |cells: &[String], quoted: &dyn Fn(usize) -> bool| {
            let cells: Vec<String> =
                cells.iter().enumerate().map(|(i, c)| csv_cell(c, quoted(i))).collect();
            s.push_str(&cells.join(","));
            s.push('\n');
        };
        line(&self.header, &|_| false);
        for r in &self.rows {
            line(r, &|i| self.quoted[i]);
        }
        s
    }
}

/// One CSV cell, quoted if asked to or if it must be.
fn csv_cell(c: &str, quote: bool) -> String {
    if quote || c.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", c.replace('"', "\"\""))
    } else {
        c.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn markdown_and_csv_of_the_same_rows() {
        let mut t = Table::new(["k", "method", "score"]).quoted("method");
        t.push(["3", "LDA, K = 3", "0.500"]);
        t.push(["", "a \"b\"", "—"]);
        assert_eq!(t.len(), 2);
        assert_eq!(
            t.markdown(),
            "| k | method | score |\n|---|---|---|\n| 3 | LDA, K = 3 | 0.500 |\n|  | a \"b\" | — |\n"
        );
        assert_eq!(t.csv(), "k,method,score\n3,\"LDA, K = 3\",0.500\n,\"a \"\"b\"\"\",—\n");
    }

    #[test]
    fn cells_that_would_break_a_row_are_escaped() {
        let mut t = Table::new(["a", "b"]);
        t.push(["x|y", "1,5"]);
        t.push(["two\nlines", "plain"]);
        assert_eq!(t.markdown(), "| a | b |\n|---|---|\n| x\\|y | 1,5 |\n| two lines | plain |\n");
        assert_eq!(t.csv(), "a,b\nx|y,\"1,5\"\n\"two\nlines\",plain\n");
        let empty = Table::new(["only"]);
        assert!(empty.is_empty());
        assert_eq!(empty.markdown(), "| only |\n|---|\n");
        assert_eq!(empty.csv(), "only\n");
    }

    #[test]
    #[should_panic(expected = "as wide as the header")]
    fn a_short_row_is_a_bug() {
        Table::new(["a", "b"]).push(["1"]);
    }
}
