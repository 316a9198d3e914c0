//! Scene text as both readers take it: UTF-8 (an invalid byte is reported where it is), without
//! a byte-order mark, with `\n`, `\r\n` and a lone `\r` all ending a line.

use std::borrow::Cow;

use super::Diagnostic;

/// The file's bytes as text.
///
/// # Errors
/// The line and column of the first byte that is not UTF-8, naming it.
pub fn decode(bytes: &[u8]) -> Result<String, Diagnostic> {
    match std::str::from_utf8(bytes) {
        Ok(s) => Ok(s.to_owned()),
        Err(e) => {
            let good = &bytes[..e.valid_up_to()];
            // Valid up to here, so this is text; lines as `normalize` counts them.
            let before = normalize(std::str::from_utf8(good).unwrap_or(""));
            let line = before.matches('\n').count() + 1;
            let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
            Err(Diagnostic {
                line,
                col,
                message: format!(
                    "byte 0x{:02x} is not UTF-8 text (scene files are UTF-8; re-save it as UTF-8)",
                    bytes[e.valid_up_to()]
                ),
            })
        }
    }
}

/// The text without a leading byte-order mark and with every line ending as `\n` (old Mac files
/// end lines with a lone `\r`).
pub fn normalize(src: &str) -> Cow<'_, str> {
    let src = src.strip_prefix('\u{feff}').unwrap_or(src);
    if src.contains('\r') {
        Cow::Owned(src.replace("\r\n", "\n").replace('\r', "\n"))
    } else {
        Cow::Borrowed(src)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn marks_line_ends_and_bad_bytes() {
        let cases: [(&str, &str); 4] = [
            ("\u{feff}camera {", "camera {"),
            ("a\r\nb\r\n", "a\nb\n"),
            ("a\rb\rc", "a\nb\nc"),
            ("plain\n", "plain\n"),
        ];
        for (src, want) in cases {
            assert_eq!(normalize(src), want, "{src:?}");
        }
        let e = decode(b"line one\n# caf\xe9\n").unwrap_err();
        assert_eq!((e.line, e.col), (2, 6));
        assert!(e.message.contains("0xe9"), "{}", e.message);
        let e = decode(b"a\rb\r\xff").unwrap_err();
        assert_eq!((e.line, e.col), (3, 1), "lone CRs count as line ends");
        assert_eq!(decode("ok é".as_bytes()).unwrap(), "ok é");
    }
}
