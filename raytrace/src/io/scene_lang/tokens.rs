//! The scene language's tokenizer, and the parser's cursor over the tokens with its error
//! recording and resynchronisation.

use crate::io::Diagnostic;
use crate::math::V3;
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Tok {
    Word(String),
    Num(f64),
    /// Text that looks like a number but is not one.
    Bad,
    Open,
    Close,
    Eof,
}

#[derive(Clone, Debug)]
pub(super) struct Token {
    pub(super) tok: Tok,
    pub(super) text: String,
    pub(super) line: usize,
    pub(super) col: usize,
}

/// The keywords that start a statement.
pub(super) const STATEMENTS: [&str; 6] = ["camera", "light", "material", "object", "ambient", "background"];

pub(super) fn tokenize(src: &str, errs: &mut Vec<Diagnostic>) -> Vec<Token> {
    let mut out = Vec::new();
    for (ln, line) in src.lines().enumerate() {
        let chars: Vec<char> = line.chars().collect();
        let mut i = 0;
        while i < chars.len() {
            let c = chars[i];
            if c == '#' {
                // A comment, but a C or POV-Ray include would silently drop the file it names.
                let rest = &chars[i + 1..];
                if rest.starts_with(&['i', 'n', 'c', 'l', 'u', 'd', 'e'])
                    && rest.get(7).is_none_or(|&c| c.is_whitespace() || c == '"' || c == '<')
                {
                    errs.push(Diagnostic {
                        line: ln + 1,
                        col: i + 1,
                        message: "'#include' is not supported: a scene is one file (paste the included text \
                                  in; a comment that starts with 'include' needs a space after '#')"
                            .into(),
                    });
                }
                break;
            }
            if c.is_whitespace() {
                i += 1;
                continue;
            }
            let start = i;
            let tok = if c == '{' {
                i += 1;
                Tok::Open
            } else if c == '}' {
                i += 1;
                Tok::Close
            } else {
                while i < chars.len() && !chars[i].is_whitespace() && !matches!(chars[i], '{' | '}' | '#') {
                    i += 1;
                }
                let text: String = chars[start..i].iter().collect();
                let first = text.chars().next().unwrap_or(' ');
                if let Ok(v) = text.parse::<f64>() {
                    // Includes "nan" and "inf", refused where a number is read.
                    Tok::Num(v)
                } else if first.is_ascii_digit() || first == '-' || first == '+' || first == '.' {
                    Tok::Bad
                } else if text.chars().all(|ch| ch.is_alphanumeric() || ch == '_' || ch == '-') {
                    Tok::Word(text)
                } else {
                    errs.push(Diagnostic {
                        line: ln + 1,
                        col: start + 1,
                        message: format!("unexpected '{text}'"),
                    });
                    continue;
                }
            };
            out.push(Token { tok, text: chars[start..i].iter().collect(), line: ln + 1, col: start + 1 });
        }
    }
    // End of file: just past the last character (line 2, column 1 after "a\n").
    let line = src.matches('\n').count() + 1;
    let col = src.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    out.push(Token { tok: Tok::Eof, text: "end of file".into(), line, col });
    out
}

pub(super) struct Parser {
    pub(super) toks: Vec<Token>,
    pub(super) pos: usize,
    pub(super) errs: Vec<Diagnostic>,
    /// How many CSG blocks enclose the current position.
    pub(super) depth: usize,
}

/// A parse step failed; the error is recorded and the parser resynchronises.
pub(super) struct Failed;

pub(super) type P<T> = Result<T, Failed>;

impl Parser {
    pub(super) fn peek(&self) -> &Token {
        &self.toks[self.pos]
    }
    pub(super) fn next(&mut self) -> Token {
        let t = self.toks[self.pos].clone();
        if self.pos + 1 < self.toks.len() {
            self.pos += 1;
        }
        t
    }
    pub(super) fn error_at(&mut self, t: &Token, message: String) -> Failed {
        self.errs.push(Diagnostic { line: t.line, col: t.col, message });
        Failed
    }
    pub(super) fn found(t: &Token) -> String {
        if t.tok == Tok::Eof { "end of file".into() } else { format!("'{}'", t.text) }
    }
    pub(super) fn expect_open(&mut self, what: &str) -> P<()> {
        let t = self.next();
        if t.tok == Tok::Open {
            Ok(())
        } else {
            Err(self.error_at(&t, format!("expected '{{' after {what}, found {}", Self::found(&t))))
        }
    }
    /// A finite number. Anything else but a bad number is left unread, so that a missing number
    /// does not take the `}` or the keyword after it and the block still ends where it ends.
    pub(super) fn number(&mut self, what: &str) -> P<f64> {
        let t = self.peek().clone();
        match t.tok {
            Tok::Num(v) if v.is_finite() => {
                self.next();
                Ok(v)
            }
            Tok::Num(_) => {
                self.next();
                Err(self.error_at(&t, format!("expected a finite number for {what}, found '{}'", t.text)))
            }
            Tok::Bad => {
                self.next();
                Err(self.error_at(&t, format!("expected a number for {what}, found '{}'", t.text)))
            }
            _ => Err(self.error_at(&t, format!("expected a number for {what}, found {}", Self::found(&t)))),
        }
    }
    /// A number that must be > 0 (`what` for a missing number, `noun` for a wrong one).
    pub(super) fn positive(&mut self, what: &str, noun: &str) -> P<f64> {
        let at = self.peek().clone();
        let v = self.number(what)?;
        if v <= 0.0 {
            return Err(self.error_at(&at, format!("expected {noun} > 0, found '{}'", at.text)));
        }
        Ok(v)
    }
    pub(super) fn vec3(&mut self, what: &str) -> P<V3<f64>> {
        Ok(V3::new(self.number(what)?, self.number(what)?, self.number(what)?))
    }
    pub(super) fn word(&mut self, what: &str) -> P<(String, Token)> {
        let t = self.next();
        match &t.tok {
            Tok::Word(w) => Ok((w.clone(), t.clone())),
            _ => Err(self.error_at(&t, format!("expected {what}, found {}", Self::found(&t)))),
        }
    }
    /// Skips to just past the `}` closing the current block (depth counts from inside it).
    pub(super) fn skip_block(&mut self) {
        let mut depth = 1;
        loop {
            match self.next().tok {
                Tok::Open => depth += 1,
                Tok::Close => {
                    depth -= 1;
                    if depth == 0 {
                        return;
                    }
                }
                Tok::Eof => return,
                _ => {}
            }
        }
    }
    /// Parses `key values...` pairs until `}`; `f` handles one key and returns false for an
    /// unknown one. Every bad field is reported and the block is read to its end; the result is
    /// then `Err`, so that the caller does not go on to report what the bad field left missing.
    pub(super) fn fields(
        &mut self,
        block: &str,
        mut f: impl FnMut(&mut Parser, &str, &Token) -> P<bool>,
    ) -> P<()> {
        let before = self.errs.len();
        loop {
            let t = self.peek().clone();
            match &t.tok {
                Tok::Close => {
                    self.next();
                    return if self.errs.len() > before { Err(Failed) } else { Ok(()) };
                }
                Tok::Eof => {
                    return Err(
                        self.error_at(&t, format!("expected '}}' to close {block}, found end of file"))
                    );
                }
                Tok::Word(w) => {
                    self.next();
                    match f(self, w, &t) {
                        Ok(true) => {}
                        Ok(false) => {
                            self.error_at(&t, format!("unknown keyword '{w}' in {block}"));
                            // Skip the values of the unknown key.
                            while matches!(self.peek().tok, Tok::Num(_) | Tok::Bad) {
                                self.next();
                            }
                        }
                        Err(Failed) => {
                            while matches!(self.peek().tok, Tok::Num(_) | Tok::Bad) {
                                self.next();
                            }
                        }
                    }
                }
                _ => {
                    self.next();
                    self.error_at(&t, format!("expected a keyword in {block}, found {}", Self::found(&t)));
                }
            }
        }
    }
}
