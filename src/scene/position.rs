//! Where an error is in the scene file: its line (and column) from the spans the TOML
//! parser gives, and the line of the key an error names inside a table.
//!
//! The typed sections know the span of each table (`toml::Spanned`), not of each key:
//! `[[objects]]` and `[[lights]]` are internally tagged enums, which serde reads through
//! a buffer that drops spans (a `Spanned` field there fails with "expected a spanned
//! value"). So only when an error is reported is the table's own text parsed again, by
//! toml's document parser, for the span of the key. Loading pays nothing for it.

use super::resolve::Resolver;
use super::spans::LineIndex;
use crate::error::{Error, Location};
use std::ops::Range;
use std::path::Path;
use toml::de::{DeTable, DeValue};

/// Line starts that may open the next table tried as the end of a table's text before
/// the rest of the file is parsed instead (a `[` line inside a multi-line string or array
/// is not a header, and the cut there does not parse).
const MAX_CUTS: usize = 16;

/// A TOML error located in `text`, its spans counted from byte `base` (the start of the
/// part that was parsed).
pub(super) fn toml_error(text: &str, path: &Path, base: usize, e: &toml::de::Error) -> Error {
    let lines = LineIndex::new(text);
    let span = e.span().map(|s| s.start + base..s.end + base);
    let (mut line, mut column) = span
        .clone()
        .map(|s| lines.line_column(s.start))
        .unwrap_or((0, 0));
    // Errors about a key inside a table carry the table's span: find the key.
    if let (Some(span), Some(key)) = (span, e.message().split('`').nth(1)) {
        if let Some(offset) = key_offset(text, span, key) {
            (line, column) = lines.line_column(offset);
        }
    }
    Error::Parse {
        location: Location {
            path: path.to_path_buf(),
            line: (line > 0).then_some(line),
            column: (column > 0).then_some(column),
        },
        message: e.message().trim().to_string(),
    }
}

/// The byte offset in `text` of `key` among the keys of the table at `table` (the span
/// of its `[header]` or of an inline `{ ... }` table), as toml's parser reads them; for a
/// header, only the keys of its own body (up to the next header) count. `None` when the
/// table has no such key or `table` is no table.
pub(super) fn key_offset(text: &str, table: Range<usize>, key: &str) -> Option<usize> {
    let own = text.get(table.clone())?;
    if own.starts_with('{') {
        let value = DeValue::parse(own).ok()?;
        let DeValue::Table(t) = value.get_ref() else {
            return None;
        };
        return find_key(t, key).map(|k| table.start + k);
    }
    if !own.starts_with('[') {
        return None;
    }
    // The table's text: from its header to the first next header line at which the text
    // parses alone.
    let rest = &text[table.start..];
    let header_len = own.len();
    let cuts = rest
        .match_indices('\n')
        .map(|(i, _)| i + 1)
        .filter(|&i| i >= header_len && rest[i..].trim_start_matches([' ', '\t']).starts_with('['))
        .take(MAX_CUTS)
        .chain(std::iter::once(rest.len()));
    for cut in cuts {
        if let Ok(doc) = DeTable::parse(&rest[..cut]) {
            let t = header_table(doc.get_ref(), header_len);
            return find_key(t, key).map(|k| table.start + k);
        }
    }
    None
}

/// The table a document that starts with a header opens: the path of keys whose spans
/// lie inside the header (`header_len` bytes), followed down from the root.
fn header_table<'a, 'i>(table: &'a DeTable<'i>, header_len: usize) -> &'a DeTable<'i> {
    for (_, value) in table.iter() {
        if value.span().start >= header_len {
            continue;
        }
        match value.get_ref() {
            DeValue::Table(t) => return header_table(t, header_len),
            DeValue::Array(a) => {
                if let Some(DeValue::Table(t)) = a.iter().last().map(|v| v.get_ref()) {
                    return header_table(t, header_len);
                }
            }
            _ => {}
        }
    }
    table
}

/// The offset of `key`'s span among a table's keys.
fn find_key(table: &DeTable<'_>, key: &str) -> Option<usize> {
    table
        .keys()
        .find(|k| &**k.get_ref() == key)
        .map(|k| k.span().start)
}

impl Resolver<'_> {
    /// The scene file at the first line of `span`.
    pub(super) fn at(&self, span: Range<usize>) -> Location {
        Location::line(self.path, self.lines.line(span.start))
    }

    /// An error about `field` (a key path such as `objects[2].radius`), located at the
    /// line of its key inside the table at `span` (or the table's first line).
    pub(super) fn invalid(
        &self,
        span: Range<usize>,
        field: impl Into<String>,
        msg: impl Into<String>,
    ) -> Error {
        let field = field.into();
        let key = field.rsplit('.').next().unwrap_or(&field);
        let key = key.split('[').next().unwrap_or(key);
        let offset = key_offset(self.text, span.clone(), key).unwrap_or(span.start);
        Error::invalid(
            Location::line(self.path, self.lines.line(offset)),
            field,
            msg,
        )
    }

    /// An error in a file the scene refers to, naming the scene line and field that
    /// asked for the file.
    pub(super) fn asked_for_by(&self, e: Error, span: Range<usize>, field: &str) -> Error {
        let by = format!("(asked for by {}, {field})", self.at(span));
        match e {
            Error::Read { path, error } => Error::Parse {
                location: Location::file(path),
                message: format!("cannot read: {error} {by}"),
            },
            Error::Parse { location, message } => Error::Parse {
                location,
                message: format!("{message} {by}"),
            },
            Error::Invalid {
                location,
                field: f,
                message,
            } => Error::Invalid {
                location,
                field: f,
                message: format!("{message} {by}"),
            },
            e => e,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The line of `key` in the table whose header or inline table starts with `at`.
    fn line(text: &str, at: &str, key: &str) -> Option<usize> {
        let start = text.find(at).unwrap();
        let end = if at.starts_with('{') {
            start + text[start..].find('}').unwrap() + 1
        } else {
            start + text[start..].find(']').unwrap() + 1
        };
        let end = end + usize::from(text[end..].starts_with(']'));
        key_offset(text, start..end, key).map(|o| LineIndex::new(text).line(o))
    }

    #[test]
    fn keys_are_found_as_the_parser_reads_them() {
        let text = "[camera]\nfov = 1\n\n[[objects]]\ntype = \"sphere\"\n\
                    name = \"\"\"\n[x]\nradius = 3\n\"\"\"\n  \"radius\" = -1 # a comment\n\
                    [[objects.transform]]\nscale = 0\n[materials.red]\ndiffuse.x = 1\n\
                    [materials]\nblue = { ior = 2,\n  diffuse = [1, 0, 0] }\n";
        assert_eq!(line(text, "[camera]", "fov"), Some(2));
        // Not the `radius` inside the string; the quoted key.
        assert_eq!(line(text, "[[objects]]", "radius"), Some(10));
        // Keys of a sub-table's header are not the table's own.
        assert_eq!(line(text, "[[objects]]", "transform"), None);
        assert_eq!(line(text, "[[objects]]", "scale"), None);
        assert_eq!(line(text, "[materials.red]", "diffuse"), Some(14));
        assert_eq!(line(text, "{ ior", "diffuse"), Some(17));
        assert_eq!(line(text, "{ ior", "ior"), Some(16));
        assert_eq!(line(text, "[camera]", "position"), None);
    }

    #[test]
    fn a_table_in_a_file_that_fails_later_is_still_read() {
        // Every cut up to the end fails: no key, and no panic.
        let text = "[camera]\nfov = [\n[1],\n[2],\n";
        assert_eq!(line(text, "[camera]", "fov"), None);
        let text = "[camera]\nfov = 1\n[[objects]]\ntype = \"";
        assert_eq!(line(text, "[camera]", "fov"), Some(2));
    }
}
