//! Byte offsets (what spans and miette labels hold) to LSP positions and back.
//!
//! LSP counts lines from 0 and columns in UTF-16 code units (the protocol's default
//! encoding, the only one every client speaks); a line ends at `\n`, `\r\n` or a lone `\r`,
//! as in the grammar's comments.

use lsp_types::{Position, Range};

/// Where each line of one text starts, for conversions both ways.
pub struct LineIndex<'a> {
    text: &'a str,
    /// Byte offset of the first character of each line.
    starts: Vec<usize>,
}

impl<'a> LineIndex<'a> {
    /// The index of `text`.
    pub fn new(text: &'a str) -> LineIndex<'a> {
        let bytes = text.as_bytes();
        let mut starts = vec![0];
        let mut i = 0;
        while i < bytes.len() {
            match bytes[i] {
                b'\n' => starts.push(i + 1),
                // `\r\n` is one line ending: the `\n` pushes it.
                b'\r' if bytes.get(i + 1) != Some(&b'\n') => starts.push(i + 1),
                _ => {}
            }
            i += 1;
        }
        LineIndex { text, starts }
    }

    /// The position of byte `offset` (clamped to the text, rounded down to a character).
    pub fn position(&self, offset: usize) -> Position {
        let mut offset = offset.min(self.text.len());
        while !self.text.is_char_boundary(offset) {
            offset -= 1;
        }
        let line = self.starts.partition_point(|&s| s <= offset) - 1;
        let start = self.starts[line];
        let character: usize = self.text[start..offset].chars().map(char::len_utf16).sum();
        Position::new(line as u32, character as u32)
    }

    /// The range of bytes `start..end`.
    pub fn range(&self, start: usize, end: usize) -> Range {
        Range::new(self.position(start), self.position(end.max(start)))
    }

    /// The byte offset of `position`: a line past the end is the end of the text, a column
    /// past the end of its line is the line's end, and one inside a surrogate pair is the
    /// start of its character.
    pub fn offset(&self, position: Position) -> usize {
        let Some(&start) = self.starts.get(position.line as usize) else {
            return self.text.len();
        };
        let end = self.line_end(position.line as usize);
        let mut units = 0usize;
        for (i, c) in self.text[start..end].char_indices() {
            units += c.len_utf16();
            if units > position.character as usize {
                return start + i;
            }
        }
        end
    }

    /// The byte offset where line `line`'s text ends (before its line ending).
    fn line_end(&self, line: usize) -> usize {
        let next = self
            .starts
            .get(line + 1)
            .copied()
            .unwrap_or(self.text.len());
        let body = &self.text[self.starts[line]..next];
        let trimmed = body
            .strip_suffix('\n')
            .map(|b| b.strip_suffix('\r').unwrap_or(b))
            .or_else(|| body.strip_suffix('\r'))
            .unwrap_or(body);
        self.starts[line] + trimmed.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pos(line: u32, character: u32) -> Position {
        Position::new(line, character)
    }

    #[test]
    fn lines_end_at_lf_crlf_and_lone_cr() {
        let text = "ab\ncd\r\nef\rgh";
        let index = LineIndex::new(text);
        assert_eq!(index.position(0), pos(0, 0));
        assert_eq!(index.position(2), pos(0, 2));
        assert_eq!(index.position(3), pos(1, 0));
        assert_eq!(index.position(7), pos(2, 0));
        assert_eq!(index.position(10), pos(3, 0));
        assert_eq!(index.position(12), pos(3, 2));
        assert_eq!(index.offset(pos(1, 1)), 4);
        // Past the line's end: its end, before `\r\n`.
        assert_eq!(index.offset(pos(1, 9)), 5);
        assert_eq!(index.offset(pos(2, 9)), 9);
        assert_eq!(index.offset(pos(9, 0)), text.len());
    }

    #[test]
    fn columns_count_utf16_code_units() {
        // é is 2 bytes and 1 unit; 𝄞 is 4 bytes and 2 units (a surrogate pair).
        let text = "é𝄞x\ny";
        let index = LineIndex::new(text);
        assert_eq!(index.position(2), pos(0, 1));
        assert_eq!(index.position(6), pos(0, 3));
        assert_eq!(index.position(7), pos(0, 4));
        assert_eq!(index.offset(pos(0, 3)), 6);
        // Inside the surrogate pair: the start of 𝄞.
        assert_eq!(index.offset(pos(0, 2)), 2);
        // Inside a multi-byte character: rounded down.
        assert_eq!(index.position(3), pos(0, 1));
        assert_eq!(index.range(8, 9), Range::new(pos(1, 0), pos(1, 1)));
    }

    #[test]
    fn offsets_and_positions_round_trip() {
        let text = "# ü\r\nstrategy s {\n\tselect 𝄞\r}";
        let index = LineIndex::new(text);
        // Every character start but the `\n` of a `\r\n`, which lies inside a line ending.
        let inside_crlf = |i: usize, c: char| c == '\n' && text[..i].ends_with('\r');
        for (offset, _) in text.char_indices().filter(|&(i, c)| !inside_crlf(i, c)) {
            assert_eq!(
                index.offset(index.position(offset)),
                offset,
                "offset {offset}"
            );
        }
        assert_eq!(index.position(text.len() + 5), index.position(text.len()));
    }
}
