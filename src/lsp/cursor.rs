//! What surrounds a cursor, read from the text alone: the name under it, the dot before it,
//! the names before that dot. Lexical, so it works while the file does not parse.

/// A name in the text and its byte range.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Word<'a> {
    /// The name.
    pub text: &'a str,
    /// First byte.
    pub start: usize,
    /// One past the last byte.
    pub end: usize,
}

fn is_name_byte(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

/// The name the cursor at byte `offset` is on or just after, outside comments.
pub fn word_at(text: &str, offset: usize) -> Option<Word<'_>> {
    let bytes = text.as_bytes();
    let offset = offset.min(bytes.len());
    let start = bytes[..offset]
        .iter()
        .rposition(|&b| !is_name_byte(b))
        .map_or(0, |i| i + 1);
    let end = offset
        + bytes[offset..]
            .iter()
            .position(|&b| !is_name_byte(b))
            .unwrap_or(bytes.len() - offset);
    let word = &text[start..end];
    let is_name = word
        .bytes()
        .next()
        .is_some_and(|b| b.is_ascii_alphabetic() || b == b'_');
    (is_name && !in_comment(text, start)).then_some(Word {
        text: word,
        start,
        end,
    })
}

/// Whether byte `offset` lies in a `#` comment (the language has no strings, so every `#`
/// starts one).
pub fn in_comment(text: &str, offset: usize) -> bool {
    let line_start = text[..offset].rfind(['\n', '\r']).map_or(0, |i| i + 1);
    text[line_start..offset].contains('#')
}

/// The byte offset of the `.` right before byte `start` (spaces allowed between), if any.
pub fn dot_before(text: &str, start: usize) -> Option<usize> {
    let before = text[..start].trim_end_matches([' ', '\t']);
    before.ends_with('.').then(|| before.len() - 1)
}

/// The dotted names before the dot at `dot`: `["scene", "units"]` for `scene.units.`;
/// empty when the receiver is not a plain chain of names (a call, a parenthesis).
pub fn receiver(text: &str, dot: usize) -> Vec<&str> {
    let mut chain = Vec::new();
    let mut end = dot;
    loop {
        let before = text[..end].trim_end_matches([' ', '\t']);
        let Some(word) = word_at(text, before.len()).filter(|w| w.end == before.len()) else {
            return Vec::new();
        };
        chain.push(word.text);
        match dot_before(text, word.start) {
            Some(d) => end = d,
            None => break,
        }
    }
    chain.reverse();
    chain
}

/// The name right before byte `start` (whitespace between), if any: `perception` before a
/// module's name.
pub fn previous_word(text: &str, start: usize) -> Option<Word<'_>> {
    let before = text[..start].trim_end();
    word_at(text, before.len()).filter(|w| w.end == before.len() && w.end < start)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_name_under_and_after_the_cursor() {
        let text = "select min_by(scene.units, u -> u.area) # area";
        let w = word_at(text, 9).unwrap();
        assert_eq!((w.text, w.start, w.end), ("min_by", 7, 13));
        assert_eq!(word_at(text, 13).unwrap().text, "min_by");
        assert_eq!(word_at(text, 6).unwrap().text, "select");
        assert!(word_at(text, 44).is_none(), "in a comment");
        assert!(word_at("x 12", 3).is_none(), "a number");
    }

    #[test]
    fn reads_the_receiver_of_a_dot() {
        let text = "when scene.units.count > 0 and target . ratio and f(x).y";
        let count = text.find("count").unwrap();
        let dot = dot_before(text, count).unwrap();
        assert_eq!(receiver(text, dot), ["scene", "units"]);
        let ratio = text.find("ratio").unwrap();
        assert_eq!(receiver(text, dot_before(text, ratio).unwrap()), ["target"]);
        let y = text.rfind('y').unwrap();
        assert!(receiver(text, dot_before(text, y).unwrap()).is_empty());
        assert_eq!(dot_before(text, text.find("scene").unwrap()), None);
    }

    #[test]
    fn finds_the_word_before() {
        let text = "perception  sparse { }";
        let sparse = text.find("sparse").unwrap();
        assert_eq!(previous_word(text, sparse).unwrap().text, "perception");
        assert!(previous_word(text, 0).is_none());
    }
}
