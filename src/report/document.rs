//! The report as a list of blocks, rendered alike to Markdown and HTML.

use super::{config_lines, number, verdict, Entry, MAX_ROWS};

/// One piece of the document.
#[derive(Clone, Debug)]
pub enum Block {
    /// A heading of level 1–4.
    Heading(u8, String),
    /// A paragraph of plain text.
    Text(String),
    /// A table; `marks[k]` colours row k as passing (true) or failing (false).
    Table {
        /// Column names.
        header: Vec<String>,
        /// Cells.
        rows: Vec<Vec<String>>,
        /// Pass/fail mark per row, where the row is a verdict.
        marks: Vec<Option<bool>>,
    },
    /// The experiment's configuration as key = value pairs (folded away in HTML).
    Config(Vec<(String, String)>),
    /// A plot: its path relative to the report root, and its SVG when embedded.
    Plot {
        /// Path relative to the report root.
        path: String,
        /// The SVG document, when small enough to embed.
        svg: Option<String>,
        /// Size in bytes.
        bytes: u64,
    },
}

fn table(header: &[&str], rows: Vec<Vec<String>>, marks: Vec<Option<bool>>) -> Block {
    Block::Table {
        header: header.iter().map(|s| s.to_string()).collect(),
        rows,
        marks,
    }
}

fn opt(x: Option<f64>) -> String {
    x.map_or("—".into(), number)
}

fn pct(x: Option<f64>) -> String {
    x.map_or("—".into(), |e| format!("{:+.3}%", 100.0 * e))
}

fn entry_blocks(e: &Entry, out: &mut Vec<Block>) {
    let s = &e.summary;
    out.push(Block::Heading(3, format!("{} ({})", e.name(), e.kind())));
    out.push(Block::Text(format!(
        "Results folder: {}/ — experiment file: {} — produced by rheo {}.",
        e.folder,
        s["experiment_file"].as_str().unwrap_or("unknown"),
        s["rheo_version"].as_str().unwrap_or("unknown")
    )));
    out.push(Block::Config(config_lines(&s["config"])));
    if let Some(f) = s["finding"].as_str() {
        out.push(Block::Text(format!("Finding: {f}")));
    }
    let checks = e.checks();
    if checks.is_empty() {
        out.push(Block::Text(
            "No check against theory applies to this experiment (no analytic reference for its settings)."
                .into(),
        ));
    } else {
        out.push(Block::Heading(4, "Checks".into()));
        let marks = checks.iter().map(|c| Some(c.pass)).collect();
        let rows = checks
            .iter()
            .map(|c| {
                let [m, r, err, tol] = c.values;
                let has_error = err.is_some() || tol.is_some_and(|t| t > 0.0);
                vec![
                    c.check.clone(),
                    opt(m),
                    opt(r),
                    if has_error { pct(err) } else { "—".into() },
                    if has_error {
                        tol.map_or("—".into(), |t| format!("±{}%", number(100.0 * t)))
                    } else {
                        "—".into()
                    },
                    verdict(c.pass).into(),
                    c.note.clone(),
                ]
            })
            .collect();
        out.push(table(
            &[
                "check",
                "measured",
                "reference",
                "error",
                "tolerance",
                "result",
                "note",
            ],
            rows,
            marks,
        ));
    }
    for t in &e.tables {
        out.push(Block::Heading(4, format!("Table {}", t.file)));
        let shown: Vec<Vec<String>> = t
            .rows
            .iter()
            .take(MAX_ROWS)
            .map(|r| r.iter().map(|c| super::cell(c)).collect())
            .collect();
        let status = t.header.iter().position(|h| h == "status" || h == "check");
        let marks = t
            .rows
            .iter()
            .take(MAX_ROWS)
            .map(|r| {
                status.and_then(|k| match r.get(k).map(String::as_str) {
                    Some("ok" | "pass" | "stable") => Some(true),
                    Some("failed" | "fail" | "stopped") => Some(false),
                    _ => None,
                })
            })
            .collect();
        out.push(Block::Table {
            header: t.header.clone(),
            rows: shown,
            marks,
        });
        if t.rows.len() > MAX_ROWS {
            out.push(Block::Text(format!(
                "First {MAX_ROWS} of {} rows; the full table is {}/{}.",
                t.rows.len(),
                e.folder,
                t.file
            )));
        }
    }
    for p in &e.plots {
        out.push(Block::Plot {
            path: format!("{}/{}", e.folder, p.file),
            svg: p.svg.clone(),
            bytes: p.bytes,
        });
    }
}

fn convergence_blocks(entries: &[&Entry], out: &mut Vec<Block>) {
    out.push(Block::Text(
        "Fitted order p of error ≈ C·N^(−p) over each ladder (N: particles per side, or R/L0), with the 95% interval (Student t, n − 2 degrees of freedom)."
            .into(),
    ));
    let mut rows = Vec::new();
    for e in entries {
        let metric = e.summary["config"]["metric"].as_str().unwrap_or("default");
        let case = e.summary["config"]["case"].as_str().unwrap_or("?");
        for o in e.summary["orders"].as_array().into_iter().flatten() {
            let (label, fit) = (&o[0], &o[1]);
            let f = |k: &str| fit[k].as_f64();
            rows.push(vec![
                e.name().to_string(),
                format!("{case} ({metric})"),
                label.as_str().unwrap_or("?").to_string(),
                opt(f("order")),
                opt(f("ci95")),
                opt(f("r_squared")),
                opt(f("points")),
            ]);
        }
    }
    out.push(table(
        &[
            "study",
            "case (error)",
            "series",
            "order",
            "± 95%",
            "R²",
            "points",
        ],
        rows,
        Vec::new(),
    ));
}

fn stability_blocks(entries: &[&Entry], out: &mut Vec<Block>) {
    let mut rows = Vec::new();
    let mut marks = Vec::new();
    for e in entries {
        for c in e.summary["cases"].as_array().into_iter().flatten() {
            let stable = c["stable"].as_bool().unwrap_or(false);
            marks.push(Some(stable || c["diagnostic"].is_string()));
            let f = |k: &str| c[k].as_f64();
            rows.push(vec![
                c["name"].as_str().unwrap_or("?").to_string(),
                if stable {
                    "ran stably"
                } else {
                    "stopped with diagnostic"
                }
                .into(),
                opt(f("steps")),
                opt(f("t_end")),
                opt(f("max_step_displacement_over_h")),
                format!(
                    "{} ({})",
                    opt(f("dt_over_smallest_limit")),
                    c["binding_limit"].as_str().unwrap_or("?")
                ),
                c["diagnostic"].as_str().unwrap_or("").to_string(),
            ]);
        }
    }
    out.push(table(
        &[
            "case",
            "outcome",
            "steps",
            "t reached",
            "max step displacement / h",
            "first dt / smallest limit",
            "diagnostic",
        ],
        rows,
        marks,
    ));
}

/// The whole report.
pub fn build(entries: &[Entry]) -> Vec<Block> {
    let mut out = vec![
        Block::Heading(1, "rheo validation report".into()),
        Block::Text(format!(
            "Generated by rheo {} from {} results folders under this directory. Each experiment below names the file and the rheo version that produced it; rerun those files to reproduce it.",
            crate::provenance::describe(),
            entries.len()
        )),
        Block::Heading(2, "Checks against theory".into()),
    ];
    let mut rows = Vec::new();
    let mut marks = Vec::new();
    for e in entries {
        let c = e.checks();
        let failed = c.iter().filter(|c| !c.pass).count();
        marks.push((!c.is_empty()).then_some(failed == 0));
        rows.push(vec![
            e.name().to_string(),
            e.kind().to_string(),
            c.len().to_string(),
            failed.to_string(),
            if c.is_empty() {
                "no reference".into()
            } else {
                verdict(failed == 0).to_string()
            },
        ]);
    }
    out.push(table(
        &["experiment", "protocol", "checks", "failed", "verdict"],
        rows,
        marks,
    ));
    let of = |k: &str| entries.iter().filter(|e| e.kind() == k).collect::<Vec<_>>();
    let experiments: Vec<&Entry> = entries
        .iter()
        .filter(|e| !matches!(e.kind(), "convergence" | "stability"))
        .collect();
    out.push(Block::Heading(2, "Experiments".into()));
    for e in &experiments {
        entry_blocks(e, &mut out);
    }
    let conv = of("convergence");
    if !conv.is_empty() {
        out.push(Block::Heading(2, "Convergence".into()));
        convergence_blocks(&conv, &mut out);
        for e in &conv {
            entry_blocks(e, &mut out);
        }
    }
    let stab = of("stability");
    if !stab.is_empty() {
        out.push(Block::Heading(2, "Stability".into()));
        stability_blocks(&stab, &mut out);
        for e in &stab {
            entry_blocks(e, &mut out);
        }
    }
    out.push(Block::Heading(2, "Run cost".into()));
    let rows = entries
        .iter()
        .map(|e| {
            let c = &e.summary["cost"];
            let f = |k: &str| opt(c[k].as_f64());
            vec![
                e.name().to_string(),
                e.kind().to_string(),
                f("runs"),
                f("failed"),
                f("particles"),
                f("steps"),
                f("particle_steps"),
                f("wall_s"),
                f("us_per_particle_step"),
            ]
        })
        .collect();
    out.push(table(
        &[
            "experiment",
            "protocol",
            "runs",
            "failed",
            "particles (largest)",
            "steps",
            "particle-steps",
            "wall s (sum of runs)",
            "µs per particle-step",
        ],
        rows,
        Vec::new(),
    ));
    out
}
