//! A document built from blocks, rendered as Markdown, and as HTML by pulldown-cmark
//! from that same Markdown (so emphasis, code and links in table cells render alike).

use std::fmt::Write as _;

/// Markdown blocks.
#[derive(Default)]
pub struct Doc {
    md: String,
}

fn cell(t: &str) -> String {
    t.replace('|', "\\|").replace('\n', " ")
}

impl Doc {
    /// A heading of `level` (1 = title).
    pub fn h(&mut self, level: usize, t: &str) {
        let _ = writeln!(self.md, "{} {t}\n", "#".repeat(level));
    }
    /// A paragraph.
    pub fn p(&mut self, t: &str) {
        let _ = writeln!(self.md, "{t}\n");
    }
    /// A table with a header row.
    pub fn table(&mut self, head: &[&str], rows: Vec<Vec<String>>) {
        let _ = writeln!(self.md, "| {} |", head.iter().map(|h| cell(h)).collect::<Vec<_>>().join(" | "));
        let _ = writeln!(self.md, "|{}", " --- |".repeat(head.len()));
        for r in rows {
            let _ = writeln!(self.md, "| {} |", r.iter().map(|c| cell(c)).collect::<Vec<_>>().join(" | "));
        }
        self.md.push('\n');
    }
    /// An image with its caption.
    pub fn img(&mut self, file: &str, caption: &str) {
        let _ = writeln!(self.md, "![{caption}]({file})\n");
    }
    /// A bulleted list.
    pub fn list(&mut self, items: Vec<String>) {
        for i in items {
            let _ = writeln!(self.md, "- {i}");
        }
        self.md.push('\n');
    }
    pub fn markdown(&self) -> String {
        self.md.clone()
    }
    /// A standalone HTML page.
    pub fn html(&self, title: &str) -> String {
        let mut opts = pulldown_cmark::Options::empty();
        opts.insert(pulldown_cmark::Options::ENABLE_TABLES);
        let parser = pulldown_cmark::Parser::new_ext(&self.md, opts);
        let mut body = String::new();
        pulldown_cmark::html::push_html(&mut body, parser);
        let title_esc = title.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;");
        format!(
            "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{title_esc}</title>\n<style>body{{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;line-height:1.4}}table{{border-collapse:collapse;margin:1em 0}}td,th{{border:1px solid #bbb;padding:3px 8px;text-align:left}}th{{background:#eee}}img{{max-width:100%;border:1px solid #ddd;margin:0.5em 0}}code{{background:#f4f4f4}}</style></head><body>\n{body}</body></html>\n"
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn html_renders_emphasis_code_and_links_in_table_cells() {
        let mut d = Doc::default();
        d.h(1, "T & t");
        d.table(&["a", "b"], vec![vec!["**no**".into(), "`x|y` [r](r.md)".into()]]);
        d.img("f.png", "cap");
        let h = d.html("T & t");
        assert!(h.contains("<title>T &amp; t</title>"), "{h}");
        assert!(h.contains("<td><strong>no</strong></td>"), "{h}");
        assert!(h.contains("<code>x|y</code>") && h.contains("<a href=\"r.md\">r</a>"), "{h}");
        assert!(h.contains("<img src=\"f.png\" alt=\"cap\""), "{h}");
        assert!(!h.contains("**"), "{h}");
        assert!(d.markdown().contains("| **no** | `x\\|y` [r](r.md) |"));
    }
}
