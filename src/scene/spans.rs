//! Byte offsets to lines, in logarithmic time: one index of line starts built per scene
//! file, so locating each of a million objects costs no rescan of the text.

/// The byte offset of every line start of a text.
#[derive(Clone, Debug)]
pub struct LineIndex {
    /// Offsets of the first byte of each line; `starts[0] == 0`.
    starts: Vec<usize>,
    /// Length of the text in bytes.
    len: usize,
}

impl LineIndex {
    /// Index the line starts of `text` (one pass).
    pub fn new(text: &str) -> Self {
        let starts = std::iter::once(0)
            .chain(
                text.bytes()
                    .enumerate()
                    .filter(|&(_, b)| b == b'\n')
                    .map(|(i, _)| i + 1),
            )
            .collect();
        Self {
            starts,
            len: text.len(),
        }
    }

    /// 1-based line and column (in bytes) of a byte offset; offsets past the end count as
    /// the end.
    pub fn line_column(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.len);
        // The last line start at or before `offset`.
        let line = self.starts.partition_point(|&s| s <= offset);
        let column = offset - self.starts[line - 1] + 1;
        (line, column)
    }

    /// 1-based line of a byte offset.
    pub fn line(&self, offset: usize) -> usize {
        self.line_column(offset).0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The plain rescan the index replaces, as the reference.
    fn rescan(text: &str, offset: usize) -> (usize, usize) {
        let before = &text[..offset.min(text.len())];
        let line = before.matches('\n').count() + 1;
        let column = before
            .rfind('\n')
            .map_or(before.len(), |i| before.len() - i - 1)
            + 1;
        (line, column)
    }

    #[test]
    fn agrees_with_a_rescan_at_every_offset() {
        for text in ["", "\n", "a", "ab\ncd\n\nefg", "\n\nx\n", "[a]\nk = 1\r\nz"] {
            let index = LineIndex::new(text);
            for offset in 0..=text.len() + 2 {
                assert_eq!(
                    index.line_column(offset),
                    rescan(text, offset),
                    "{text:?} at {offset}"
                );
            }
        }
    }
}
