//! `rheo map`, `rheo merge` and `rheo tune`: a PIF map run (whole, or one shard) into its
//! folder's point records, shards merged, the map assembled and written, and a tuning on it.

use super::experiment::results_folder;
use super::print::verdict_line;
use super::progress::Bars;
use super::{report_parent, threads, CliError, Finished, Outcome, RunArgs, Shard, INTERRUPT};
use crate::config::map::load_map;
use crate::config::tune::load_tune;
use crate::output;
use crate::runner::Plan;
use crate::studies::map::{self, MapRecord};
use crate::studies::tune;
use std::path::{Path, PathBuf};

/// Assemble the map in `dir` from its records (every point present), write it, print it.
fn assemble(dir: &Path, record: &MapRecord) -> Outcome {
    let recs = map::complete(&record.map, output::map::read_points(dir)?).map_err(|missing| {
        CliError::Failed(anyhow::anyhow!(
            "{}: {} of {} points are missing (first: {:?}); run the missing shards or `rheo map --resume`",
            dir.display(),
            missing.len(),
            record.map.points().len(),
            &missing[..missing.len().min(8)]
        ))
    })?;
    let a = map::assemble(&record.map, &recs);
    output::map::write_assembled(dir, record, &a)?;
    let failed = a.rows.iter().filter(|r| r.status != "ok").count();
    say!("{} rows ({failed} failed); {}", a.rows.len(), a.finding);
    verdict_line(&record.map.name, &a.checks, dir);
    Ok(Finished {
        as_expected: a.checks.iter().all(|c| c.verdict.is_ok()),
    })
}

/// `rheo map FILE [--shard K/N]`.
pub fn map(args: &RunArgs, shard: Option<Shard>) -> Outcome {
    let (mut m, exps) = load_map(&args.file)?;
    m.threads = threads(args.common.threads).or(m.threads);
    let dir = match (&args.common.out, shard) {
        (Some(o), _) => o.clone(),
        (None, Some(s)) => results_folder(&m.name, m.output.folder.as_deref(), None)
            .join(format!("shard_{}_of_{}", s.k, s.n)),
        (None, None) => results_folder(&m.name, m.output.folder.as_deref(), None),
    };
    let base = crate::config::base_dir(&args.file);
    let sources = output::store::sources(
        &crate::config::map::measurements(&m.measure)
            .iter()
            .map(|(_, meas)| crate::config::resolve(&base, &meas.experiment))
            .collect::<Vec<_>>(),
    );
    let record = MapRecord {
        file: args.file.display().to_string(),
        base: std::fs::canonicalize(&base)
            .unwrap_or(base)
            .display()
            .to_string(),
        map: m.clone(),
        sources,
    };
    let store = output::map::open(&dir, &record, args.resume)?;
    let points: Vec<_> = m
        .points()
        .into_iter()
        .filter(|p| shard.is_none_or(|s| s.owns(p.index)))
        .collect();
    let bars = Bars::new(args.common.quiet);
    let ctx = bars.context(None);
    let plan = Plan {
        threads: m.threads,
        store: Some(&store),
        resume: args.resume,
        interrupt: Some(&INTERRUPT),
        ..Default::default()
    };
    let (mut ran, mut kept) = (0, 0);
    map::run(&m, &points, &exps, &plan, &ctx, |rec, was_kept| {
        if was_kept {
            kept += 1;
        } else {
            ran += 1;
            esay!(
                "map point {} done ({} rows, {} failed)",
                rec.point.index,
                rec.rows.len(),
                rec.rows.iter().filter(|r| r.status != "ok").count()
            );
        }
    })?;
    say!(
        "{ran} points run, {kept} kept from an earlier run; folder {}",
        dir.display()
    );
    if INTERRUPT.load(std::sync::atomic::Ordering::SeqCst) {
        return Ok(Finished { as_expected: false });
    }
    if shard.is_some_and(|s| s.n > 1) {
        say!("shard done: combine the shard folders with `rheo merge --out OUT SHARD...`");
        let recs = output::map::read_points(&dir)?;
        let checks = map::checks(&m, &recs);
        return Ok(Finished {
            as_expected: checks.iter().all(|c| c.verdict.is_ok()),
        });
    }
    let outcome = assemble(&dir, &record)?;
    report_parent(args.common.report, &dir)?;
    Ok(outcome)
}

/// `rheo merge --out OUT SHARD...`: the shards must be of one map and hold every point
/// between them (else refused, nothing written).
pub fn merge(out: &Path, shards: &[PathBuf], report: bool) -> Outcome {
    // Merging into a shard would clear its points and leave it a whole map: its shard and
    // the merge could then no longer be told apart.
    let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if let Some(s) = shards.iter().find(|s| same(out, s)) {
        return Err(CliError::Refused(format!(
            "--out {} is one of the shards being merged ({}): merge into a folder of its own",
            out.display(),
            s.display()
        )));
    }
    let (record, recs) =
        output::map::read_shards(shards).map_err(|e| CliError::Refused(format!("{e:#}")))?;
    let recs = map::complete(&record.map, recs).map_err(|missing| {
        CliError::Refused(format!(
            "the shards hold {} of the map's {} points (missing: {:?}…); run the missing shards first",
            record.map.points().len() - missing.len(),
            record.map.points().len(),
            &missing[..missing.len().min(8)]
        ))
    })?;
    output::map::write_points(out, &record, &recs)?;
    say!("merged {} shards into {}", shards.len(), out.display());
    let outcome = assemble(out, &record)?;
    report_parent(report, out)?;
    Ok(outcome)
}

/// `rheo tune FILE [--map DIR]`.
pub fn tune(args: &RunArgs, map_dir: Option<&Path>) -> Outcome {
    if args.resume {
        // Its runs are few and each depends on the last; none is kept to resume from.
        return Err(CliError::Refused(
            "--resume: rheo tune keeps no runs to resume; run it again without --resume".into(),
        ));
    }
    let mut t = load_tune(&args.file, map_dir)?;
    t.threads = threads(args.common.threads).or(t.threads);
    let map_dir = PathBuf::from(&t.map);
    let record = output::map::read_record(&map_dir)
        .map_err(|e| CliError::Refused(format!("{}: field `map`: {e:#}", args.file.display())))?;
    let recs = map::complete(&record.map, output::map::read_points(&map_dir)?).map_err(|missing| {
        CliError::Refused(format!(
            "{}: field `map`: the map is not complete ({} points missing); finish it with `rheo map --resume` first",
            args.file.display(),
            missing.len()
        ))
    })?;
    let dir = results_folder(
        &t.name,
        t.output.folder.as_deref(),
        args.common.out.as_deref(),
    );
    output::store::refuse_input_folder(&dir)?;
    output::store::refuse_other_kind(&dir, "run.json", "an experiment's or a study's")?;
    output::store::refuse_other_kind(&dir, "map.json", "a PIF map's")?;
    std::fs::create_dir_all(&dir).map_err(|e| CliError::Failed(e.into()))?;
    let bars = Bars::new(args.common.quiet);
    let ctx = bars.context(None);
    let tuned = crate::runner::pool(t.threads)?.install(|| tune::run(&t, &record, &recs, &ctx))?;
    output::tune::write(&dir, &args.file.display().to_string(), &t, &tuned)?;
    print_tune(&t, &tuned);
    verdict_line(&t.name, &tuned.checks, &dir);
    report_parent(args.common.report, &dir)?;
    Ok(Finished {
        as_expected: tuned.checks.iter().all(|c| c.verdict.is_ok()),
    })
}

fn print_tune(t: &crate::config::tune::PifTune, o: &tune::Tuned) {
    let [(p0, v0), (p1, v1)] = t.target.pairs();
    if let Some(w) = &o.outside {
        say!("{w}");
        return;
    }
    say!(
        "| step | {} | {} | {} | error | {} | error |",
        o.axes[0].column(),
        o.axes[1].column(),
        p0.name(),
        p1.name()
    );
    say!("|---|---:|---:|---:|---:|---:|---:|");
    for s in &o.steps {
        let e = |x: Option<f64>, r: f64| {
            x.map_or("—".into(), |x| format!("{:+.2}%", 100.0 * (x / r - 1.0)))
        };
        let (a, b) = (s.values.get(p0), s.values.get(p1));
        say!(
            "| {} | {:.4e} | {:.4e} | {} | {} | {} | {} |",
            s.kind,
            s.params[0],
            s.params[1],
            a.map_or("—".into(), |m| format!("{m:.4e}")),
            e(a, v0),
            b.map_or("—".into(), |m| format!("{m:.4e}")),
            e(b, v1),
        );
    }
    say!(
        "target ({} {v0}, {} {v1}) {} within {}%",
        p0.name(),
        p1.name(),
        if tune::reached(t, &o.steps) {
            "REACHED"
        } else {
            "NOT reached"
        },
        100.0 * t.tolerance
    );
}
