//! Escaping of text that came from a user or a file (channel names, units, file names, CSV
//! metadata, error messages) before it goes into HTML or Markdown.
//!
//! Every piece of such text in the report passes through [`html`] (or [`markdown_cell`]), so a
//! channel named `<script>alert(1)</script>` is shown as those characters and never run.

/// Escapes text for HTML element content and for double- or single-quoted attribute values.
///
/// `& < > " '` become entities; control characters other than tab and newline (which have no
/// business in a name and some of which HTML forbids) become U+FFFD.
///
/// ```
/// use modalkit::report::escape_html as html;
/// assert_eq!(html("<script>alert(1)</script>"), "&lt;script&gt;alert(1)&lt;/script&gt;");
/// assert_eq!(html("a & \"b\" 'c'"), "a &amp; &quot;b&quot; &#39;c&#39;");
/// ```
pub fn html(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + text.len() / 8);
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            '\t' | '\n' => out.push(c),
            c if c.is_control() => out.push('\u{FFFD}'),
            c => out.push(c),
        }
    }
    out
}

/// Escapes text for one cell of a Markdown table (or a line of Markdown prose): `& < >` as
/// entities (Markdown renderers pass raw HTML through), the characters that Markdown gives a
/// meaning (`|`, `` ` ``, `*`, `_`, `[`, `]`, `\`) backslash-escaped, line breaks turned into
/// spaces and other control characters into U+FFFD. Quotes stay as they are: outside of a tag
/// they mean nothing, and the text stays readable as plain text.
///
/// ```
/// use modalkit::report::escape_markdown_cell as markdown_cell;
/// assert_eq!(markdown_cell("a|b <i>"), "a\\|b &lt;i&gt;");
/// assert_eq!(markdown_cell("acc_1 [m/s^2]"), "acc\\_1 \\[m/s^2\\]");
/// ```
pub fn markdown_cell(text: &str) -> String {
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '|' | '`' | '*' | '_' | '[' | ']' | '\\' => {
                out.push('\\');
                out.push(c);
            }
            '\n' | '\t' | '\r' => out.push(' '),
            c if c.is_control() => out.push('\u{FFFD}'),
            c => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nothing_markup_survives_html_escaping() {
        for nasty in [
            "<script>alert(1)</script>",
            "\"><img src=x onerror=alert(1)>",
            "' onmouseover='x",
            "</style><style>",
            "&lt;already&gt;",
            "a\u{0}b\u{1b}c",
        ] {
            let e = html(nasty);
            assert!(!e.contains('<') && !e.contains('>'), "{e}");
            assert!(!e.contains('"') && !e.contains('\''), "{e}");
            assert!(!e.chars().any(|c| c.is_control()), "{e}");
        }
        assert_eq!(html("&lt;"), "&amp;lt;");
        assert_eq!(html("µm/s² 加速度"), "µm/s² 加速度");
    }

    #[test]
    fn markdown_cells_cannot_break_a_table() {
        let e = markdown_cell("x | y\nz");
        assert!(!e.contains(" | ") && !e.contains('\n'));
    }
}
