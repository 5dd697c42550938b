//! Terminal tables: one style for every command's table (comfy-table, box-drawing borders,
//! numbers right-aligned). Rows are never wrapped: a wide table is as wide as its content.

use comfy_table::{CellAlignment, Table, presets};

/// A table with this header; the columns whose index is in `right` are right-aligned.
pub fn new<const N: usize>(header: [&str; N], right: impl IntoIterator<Item = usize>) -> Table {
    let mut t = Table::new();
    t.load_style(presets::UTF8_FULL_CONDENSED);
    t.set_header(header.to_vec());
    for i in right {
        if let Some(c) = t.column_mut(i) {
            c.set_cell_alignment(CellAlignment::Right);
        }
    }
    t
}
