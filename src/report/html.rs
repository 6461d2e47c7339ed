//! The report as one self-contained HTML page: styles and SVG plots inline, nothing fetched.

use super::document::{build, Block};
use super::Entry;

/// Escape text for HTML.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

const STYLE: &str =
    "body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}\
table{border-collapse:collapse;margin:0.5em 0 1.5em;font-size:13px;display:block;overflow-x:auto}\
th,td{border:1px solid #ccc;padding:3px 6px;text-align:left;white-space:nowrap}\
th{background:#f0f0f0}tr.pass td{background:#e8f6e8}tr.fail td{background:#fbe3e3}\
figure{margin:1em 0}figure svg{max-width:100%;height:auto}figcaption{font-size:12px;color:#555}\
details{margin:0.5em 0}";

fn table(out: &mut String, header: &[String], rows: &[Vec<String>], marks: &[Option<bool>]) {
    out.push_str("<table><thead><tr>");
    for h in header {
        out.push_str(&format!("<th>{}</th>", esc(h)));
    }
    out.push_str("</tr></thead><tbody>\n");
    for (k, r) in rows.iter().enumerate() {
        let class = match marks.get(k).copied().flatten() {
            Some(true) => " class=\"pass\"",
            Some(false) => " class=\"fail\"",
            None => "",
        };
        out.push_str(&format!("<tr{class}>"));
        for c in r {
            out.push_str(&format!("<td>{}</td>", esc(c)));
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody></table>\n");
}

/// Strip an XML declaration so the SVG can sit inside HTML.
fn inline_svg(svg: &str) -> &str {
    match svg.find("<svg") {
        Some(k) => &svg[k..],
        None => svg,
    }
}

/// Render the report of `entries` (and the folders `skipped`) as a self-contained HTML page.
pub fn render(entries: &[Entry], skipped: &[String]) -> String {
    let mut out = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>rheo validation report</title><style>{STYLE}</style></head><body>\n"
    );
    for b in build(entries, skipped) {
        match b {
            Block::Heading(level, text) => {
                out.push_str(&format!("<h{level}>{}</h{level}>\n", esc(&text)))
            }
            Block::Text(t) => out.push_str(&format!("<p>{}</p>\n", esc(&t))),
            Block::Table {
                header,
                rows,
                marks,
            } => table(&mut out, &header, &rows, &marks),
            Block::Config(kv) => {
                out.push_str("<details><summary>Configuration</summary>\n");
                let rows: Vec<Vec<String>> = kv.into_iter().map(|(k, v)| vec![k, v]).collect();
                table(&mut out, &["field".into(), "value".into()], &rows, &[]);
                out.push_str("</details>\n");
            }
            Block::Plot { path, svg, bytes } => match svg {
                Some(svg) => out.push_str(&format!(
                    "<figure>{}<figcaption>{}</figcaption></figure>\n",
                    inline_svg(&svg),
                    esc(&path)
                )),
                None => out.push_str(&format!(
                    "<p>Plot <a href=\"{0}\">{0}</a> ({1} kB, linked, not embedded).</p>\n",
                    esc(&path),
                    bytes / 1000
                )),
            },
        }
    }
    out.push_str("</body></html>\n");
    out
}
