//! OBJ text as a stream of lines for tobj: read one line at a time (from a file or from
//! memory), each bounded by [`MAX_LINE_BYTES`](super::limits::MAX_LINE_BYTES), with
//! comments after records removed, so a mesh never has to be held as text.

use super::limits::{self, Input};
use std::io::{self, BufRead, Read};
use std::path::Path;

/// Where OBJ text comes from: a file (read as a stream) or bytes in memory.
#[derive(Clone, Copy, Debug)]
pub enum Source<'a> {
    /// A file, opened as [`Input::Mesh`].
    File(&'a Path),
    /// Text already in memory.
    Bytes(&'a [u8]),
}

/// A [`BufRead`] of OBJ lines for tobj that stops (as at the end of the file) at the
/// first line or file over its limit and keeps what went wrong in `error`; it also
/// counts faces with fewer than three corners.
pub struct ObjLines<R> {
    inner: R,
    /// Limit on the whole input, in bytes.
    limit: u64,
    /// Longest line accepted, in bytes.
    max_line: u64,
    /// The current line, comments removed.
    line: Vec<u8>,
    /// How much of `line` tobj has consumed.
    pos: usize,
    /// Lines read so far.
    pub line_count: usize,
    /// Bytes read so far.
    read: u64,
    /// What stopped the stream early: the 1-based line (if any) and what is wrong.
    pub error: Option<(Option<usize>, String)>,
    /// `f` records with fewer than three corners: how many, and the line of the first.
    pub short_faces: Option<(usize, usize)>,
}

impl<'a> ObjLines<Box<dyn BufRead + 'a>> {
    /// Open a source as [`Input::Mesh`] (a file must be a regular file within the limit).
    pub fn open(source: Source<'a>) -> io::Result<Self> {
        let limit = Input::Mesh.limit()?;
        let inner: Box<dyn BufRead + 'a> = match source {
            Source::File(path) => Box::new(io::BufReader::with_capacity(
                1 << 16,
                limits::open(path, Input::Mesh)?.0,
            )),
            Source::Bytes(bytes) => Box::new(bytes),
        };
        Ok(Self {
            inner,
            limit,
            max_line: limits::MAX_LINE_BYTES.min(limit),
            line: Vec::new(),
            pos: 0,
            line_count: 0,
            read: 0,
            error: None,
            short_faces: None,
        })
    }
}

impl<R: BufRead> ObjLines<R> {
    /// Read the next line into `line`; false at the end (or at an error, kept).
    fn next_line(&mut self) -> io::Result<bool> {
        self.line.clear();
        self.pos = 0;
        if self.error.is_some() {
            return Ok(false);
        }
        let n = (&mut self.inner)
            .take(self.max_line + 1)
            .read_until(b'\n', &mut self.line)?;
        if n == 0 {
            return Ok(false);
        }
        self.line_count += 1;
        self.read += n as u64;
        let body = self.line.strip_suffix(b"\n").unwrap_or(&self.line).len() as u64;
        if body > self.max_line {
            self.error = Some((
                Some(self.line_count),
                format!(
                    "the line is longer than {} (the limit for OBJ lines)",
                    limits::size_text(self.max_line)
                ),
            ));
        } else if self.read > self.limit {
            self.error = Some((
                None,
                limits::over_limit(Input::Mesh, self.limit, None).to_string(),
            ));
        }
        if self.error.is_some() {
            self.line.clear();
            return Ok(false);
        }
        strip_comment(&mut self.line);
        if is_short_face(&self.line) {
            let (count, first) = self.short_faces.unwrap_or((0, self.line_count));
            self.short_faces = Some((count + 1, first));
        }
        Ok(true)
    }
}

impl<R: BufRead> Read for ObjLines<R> {
    fn read(&mut self, out: &mut [u8]) -> io::Result<usize> {
        let available = self.fill_buf()?;
        let n = available.len().min(out.len());
        out[..n].copy_from_slice(&available[..n]);
        self.consume(n);
        Ok(n)
    }
}

impl<R: BufRead> BufRead for ObjLines<R> {
    fn fill_buf(&mut self) -> io::Result<&[u8]> {
        if self.pos >= self.line.len() {
            self.next_line()?;
        }
        Ok(&self.line[self.pos..])
    }

    fn consume(&mut self, amount: usize) {
        self.pos = (self.pos + amount).min(self.line.len());
    }
}

/// Remove a comment that follows a record on its line (`usemtl red  # shiny`), which
/// tobj would read as part of names and file names; a `#` counts where it starts a
/// word. The line break stays.
fn strip_comment(line: &mut Vec<u8>) {
    if let Some(i) = (1..line.len()).find(|&i| line[i] == b'#' && line[i - 1].is_ascii_whitespace())
    {
        let newline = line.ends_with(b"\n");
        line.truncate(i);
        if newline {
            line.push(b'\n');
        }
    }
}

/// Whether a line is an `f` record with fewer than three corners.
fn is_short_face(line: &[u8]) -> bool {
    let mut words = line
        .split(|b| b.is_ascii_whitespace())
        .filter(|w| !w.is_empty());
    words.next() == Some(b"f") && words.count() < 3
}

/// Call `f` with each 1-based line number and line (without its break) of a source,
/// until it returns true; lines over the limit end the walk. For locating errors after
/// tobj has failed.
pub fn scan(source: Source<'_>, mut f: impl FnMut(usize, &[u8]) -> bool) {
    let Ok(mut lines) = ObjLines::open(source) else {
        return;
    };
    while let Ok(true) = lines.next_line() {
        let line = lines.line.strip_suffix(b"\n").unwrap_or(&lines.line);
        let line = line.strip_suffix(b"\r").unwrap_or(line);
        if f(lines.line_count, line) {
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_lose_their_comments_and_short_faces_are_counted() {
        let text = b"v 0 0 0 # origin\n# whole line\nf 1 2\nusemtl a#b\nf 1\n";
        let mut lines = ObjLines::open(Source::Bytes(text)).unwrap();
        let mut out = String::new();
        lines.read_to_string(&mut out).unwrap();
        assert_eq!(out, "v 0 0 0 \n# whole line\nf 1 2\nusemtl a#b\nf 1\n");
        assert_eq!(lines.short_faces, Some((2, 3)));
        assert!(lines.error.is_none());
    }

    #[test]
    fn a_line_over_the_limit_stops_the_stream() {
        let mut text = b"v 0 0 0\n".to_vec();
        text.resize(text.len() + (limits::MAX_LINE_BYTES as usize) + 10, 0);
        let mut lines = ObjLines::open(Source::Bytes(&text)).unwrap();
        let mut out = Vec::new();
        lines.read_to_end(&mut out).unwrap();
        assert_eq!(out, b"v 0 0 0\n");
        let (line, message) = lines.error.unwrap();
        assert_eq!(line, Some(2));
        assert!(message.contains("longer than 1.0 MiB"), "{message}");
    }
}
