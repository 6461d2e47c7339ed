//! The report as Markdown: plots are linked image files beside it.

use super::document::{build, Block};
use super::Entry;

fn esc(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

fn table(out: &mut String, header: &[String], rows: &[Vec<String>]) {
    out.push_str(&format!(
        "| {} |\n",
        header
            .iter()
            .map(|h| esc(h))
            .collect::<Vec<_>>()
            .join(" | ")
    ));
    out.push_str(&format!("|{}\n", "---|".repeat(header.len())));
    for r in rows {
        out.push_str(&format!(
            "| {} |\n",
            r.iter().map(|c| esc(c)).collect::<Vec<_>>().join(" | ")
        ));
    }
    out.push('\n');
}

/// Render the report of `entries` (and the folders `skipped`) as Markdown.
pub fn render(entries: &[Entry], skipped: &[String]) -> String {
    let mut out = String::new();
    for b in build(entries, skipped) {
        match b {
            Block::Heading(level, text) => {
                out.push_str(&format!("{} {text}\n\n", "#".repeat(level as usize)))
            }
            Block::Text(t) => out.push_str(&format!("{t}\n\n")),
            Block::Table { header, rows, .. } => table(&mut out, &header, &rows),
            Block::Config(kv) => {
                out.push_str("<details><summary>Configuration</summary>\n\n");
                let rows: Vec<Vec<String>> = kv.into_iter().map(|(k, v)| vec![k, v]).collect();
                table(&mut out, &["field".into(), "value".into()], &rows);
                out.push_str("</details>\n\n");
            }
            Block::Plot { path, svg, bytes } => match svg {
                Some(_) => out.push_str(&format!("![{path}]({path})\n\n")),
                None => out.push_str(&format!(
                    "Plot [{path}]({path}) ({} kB, linked, not embedded).\n\n",
                    bytes / 1000
                )),
            },
        }
    }
    out
}
