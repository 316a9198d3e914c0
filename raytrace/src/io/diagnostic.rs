//! One problem in a scene file, as both scene readers report it.

use std::fmt;
/// One problem in a scene file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    /// 1-based line.
    pub line: usize,
    /// 1-based column (in characters).
    pub col: usize,
    /// What is wrong, naming the offending text and what was expected.
    pub message: String,
}

/// The longest message shown whole; a longer one (a huge token echoed back) is cut there.
const SHOWN: usize = 240;

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let m = &self.message;
        match m.char_indices().nth(SHOWN) {
            Some((cut, _)) => write!(
                f,
                "{}:{}: error: {}... ({} more bytes)",
                self.line,
                self.col,
                &m[..cut],
                m.len() - cut
            ),
            None => write!(f, "{}:{}: error: {m}", self.line, self.col),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_messages_are_cut() {
        let d = Diagnostic { line: 3, col: 9, message: format!("found '{}'", "x".repeat(10_000)) };
        let s = d.to_string();
        assert!(
            s.len() < 300 && s.starts_with("3:9: error: found 'xxx") && s.ends_with("(9768 more bytes)"),
            "{s}"
        );
        let short = Diagnostic { line: 1, col: 1, message: "expected a number".into() };
        assert_eq!(short.to_string(), "1:1: error: expected a number");
    }
}
