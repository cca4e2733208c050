//! `cargo xtask reproduce`: every figure of the thesis from run specs kept as data
//! (`data/reproduce/`), with a report. Runs are cached by a hash of their resolved spec and the
//! code version, so an interrupted reproduction resumes and a rerun with nothing changed only
//! redraws. `--shard K/N` runs one slice of the runs; `--merge DIR...` assembles a report from
//! the caches of shards.
//!
//! `--plan` prints the runs each variant's figures declare and their planned work, and runs nothing.
//!
//! Usage: `cargo xtask reproduce [--quick] [--only FIGURE] [--out DIR] [--shard K/N] [--merge DIR...] [--quiet] [--plan]`

mod claims;
mod context;
mod cpu;
mod figures;
mod long;
mod manifest;
mod micelle;
mod plot;
mod reference;
mod report;
mod runs;
mod timing;
pub(crate) mod variants;

use context::Ctx;
use std::collections::BTreeMap;
use std::fmt::Write;
use std::path::PathBuf;

struct Args {
    quick: bool,
    only: Option<String>,
    out: PathBuf,
    shard: Option<(usize, usize)>,
    merge: Vec<PathBuf>,
    quiet: bool,
    plan: bool,
}

fn parse(args: &[String]) -> Result<Args, String> {
    let mut a = Args {
        quick: false,
        only: None,
        out: crate::root().join("target/reproduce"),
        shard: None,
        merge: Vec::new(),
        quiet: false,
        plan: false,
    };
    let mut it = args.iter();
    while let Some(arg) = it.next() {
        match arg.as_str() {
            "--quick" => a.quick = true,
            "--quiet" => a.quiet = true,
            "--plan" => a.plan = true,
            "--only" => {
                a.only = Some(
                    it.next()
                        .ok_or("--only needs a figure id, e.g. fig3_8")?
                        .clone(),
                )
            }
            "--out" => a.out = PathBuf::from(it.next().ok_or("--out needs a folder")?),
            "--shard" => {
                let v = it.next().ok_or("--shard needs K/N")?;
                let (k, n) = v
                    .split_once('/')
                    .ok_or(format!("--shard {v}: expected K/N, e.g. 1/4"))?;
                let (k, n): (usize, usize) = (
                    k.parse()
                        .map_err(|_| format!("--shard {v}: K is not a number"))?,
                    n.parse()
                        .map_err(|_| format!("--shard {v}: N is not a number"))?,
                );
                if n == 0 || k == 0 || k > n {
                    return Err(format!("--shard {v}: need 1 <= K <= N"));
                }
                a.shard = Some((k, n));
            }
            "--merge" => {
                let rest: Vec<&String> = it.clone().take_while(|x| !x.starts_with("--")).collect();
                for dir in &rest {
                    a.merge.push(PathBuf::from(dir));
                    it.next();
                }
                if a.merge.is_empty() {
                    return Err("--merge needs one or more shard folders".into());
                }
            }
            other => return Err(format!("reproduce: unknown argument {other}")),
        }
    }
    Ok(a)
}

/// Runs the reproduction.
pub fn run(args: &[String]) -> Result<(), String> {
    let started = std::time::Instant::now();
    let args = parse(args)?;
    let (manifest, base) =
        manifest::Manifest::load(&crate::root().join("data/reproduce/reproduce.toml"))?;
    let manifest = if args.quick {
        manifest.quick()
    } else {
        manifest
    };
    let variants = variants::Variants::load(&crate::root().join("data/reproduce/variants.toml"))?;
    let mut ctx = Ctx::new(manifest.clone(), base.clone(), args.out.clone(), args.quick);
    ctx.only = args.only.clone();
    figures::all(&mut ctx)?;
    // every variant with overrides runs the claim-bearing figures again (the one without is
    // the base spec: the main context), restricted by --only as the main context is
    let mut variant_ctxs: Vec<(usize, Ctx)> = Vec::new();
    for (k, var) in variants.variant.iter().enumerate() {
        if var.sets.is_empty() {
            continue;
        }
        let mut c = variants::context(&variants, var, &manifest, &base, &args.out, args.quick);
        c.only = args.only.clone();
        figures::all(&mut c)?;
        variant_ctxs.push((k, c));
    }
    let mut all_requests = ctx.requests.clone();
    for (_, c) in &variant_ctxs {
        all_requests.extend(c.requests.iter().cloned());
    }
    let (resolved, all_keys) = runs::resolve(&base, &all_requests)?;
    let request_keys = all_keys[..ctx.requests.len()].to_vec();
    let declared = {
        let mut d = vec![timing::Declared {
            variant: "base",
            groups: ctx.request_groups(),
            keys: &request_keys,
        }];
        let mut offset = ctx.requests.len();
        for (k, c) in &variant_ctxs {
            let n = c.requests.len();
            d.push(timing::Declared {
                variant: &variants.variant[*k].name,
                groups: c.request_groups(),
                keys: &all_keys[offset..offset + n],
            });
            offset += n;
        }
        d
    };
    let cores = rayon::current_num_threads();
    if args.plan {
        let groups = timing::groups(&declared, &resolved, None);
        println!("{}", timing::table(&groups, cores));
        println!("reproduce --plan: {} runs; nothing was run", resolved.len());
        return Ok(());
    }
    let cache = args.out.join("cache");
    std::fs::create_dir_all(&cache).map_err(|e| format!("{}: {e}", cache.display()))?;
    let mut ran = 0;
    if args.merge.is_empty() {
        let all: Vec<&runs::Resolved> = resolved.values().collect();
        let todo: Vec<&runs::Resolved> = match args.shard {
            Some((k, n)) => all
                .into_iter()
                .enumerate()
                .filter(|(i, _)| i % n == k - 1)
                .map(|(_, r)| r)
                .collect(),
            None => all,
        };
        ran = runs::run_missing(&cache, &todo, args.quiet, manifest.retry_stability_fraction)?;
        if let Some((k, n)) = args.shard {
            // the few long micelle runs go to the first shard
            if k == 1 {
                micelle::prepare(&ctx)?;
            }
            println!(
                "shard {k}/{n}: {} runs ({ran} run now, {} cached) in {:.1} s; merge with `cargo xtask reproduce --merge DIR...`",
                todo.len(),
                todo.len() - ran,
                started.elapsed().as_secs_f64()
            );
            return Ok(());
        }
    } else {
        for dir in &args.merge {
            let from = dir.join("cache");
            let entries =
                std::fs::read_dir(&from).map_err(|e| format!("{}: {e}", from.display()))?;
            for e in entries.flatten() {
                let p = e.path();
                if p.extension().is_some_and(|x| x == "json") {
                    let to = cache.join(e.file_name());
                    if p != to {
                        std::fs::copy(&p, &to).map_err(|e| format!("{}: {e}", p.display()))?;
                    }
                }
            }
        }
    }
    let mut outputs = BTreeMap::new();
    let mut missing = 0;
    let mut failed = Vec::new();
    let mut retried = Vec::new();
    for key in resolved.keys() {
        match runs::cached(&cache, key) {
            Some(o) => {
                if let Some(e) = &o.error {
                    failed.push(format!("{}: {e}", figures::sets_md(&o.sets)));
                }
                if let Some((f, first)) = &o.retried {
                    retried.push(format!(
                        "{} at stability_fraction {f}{}; first: {first}",
                        figures::sets_md(&o.sets),
                        if o.error.is_some() {
                            " (failed again)"
                        } else {
                            ""
                        }
                    ));
                }
                outputs.insert(key.clone(), o);
            }
            None => missing += 1,
        }
    }
    if missing > 0 {
        return Err(format!(
            "{missing} of {} runs are missing from {} (run the missing shards, or without --merge)",
            resolved.len(),
            cache.display()
        ));
    }
    let mut time_md = format!(
        "# Where the time went\n\nHydra runs by the variant and figure that first declared them (a run two figures share counts once), their planned work (steps × beads from each run's plan; a run that settles stops earlier) and the seconds each took, one run per core; a cached run keeps the seconds of the run that made it.\n\n{}",
        timing::table(&timing::groups(&declared, &resolved, Some(&outputs)), cores)
    );
    drop(declared);
    let mut offset = ctx.requests.len();
    for (_, c) in &mut variant_ctxs {
        let n = c.requests.len();
        c.render_with(outputs.clone(), &all_keys[offset..offset + n]);
        offset += n;
        std::fs::create_dir_all(c.figures_dir())
            .map_err(|e| format!("{}: {e}", c.figures_dir().display()))?;
        figures::all(c)?;
    }
    ctx.render_with(outputs, &request_keys);
    std::fs::create_dir_all(ctx.figures_dir())
        .map_err(|e| format!("{}: {e}", ctx.figures_dir().display()))?;
    let docs = figures::all(&mut ctx)?;
    let micelle_md = timing::micelle_table(&ctx.micelle_times.borrow());
    if !micelle_md.is_empty() {
        time_md.push_str("\nMicelle runs, one after the other, each on every core:\n\n");
        time_md.push_str(&micelle_md);
    }
    let _ = write!(
        time_md,
        "\nThis reproduction: {ran} Hydra runs run now (the rest cached), {:.1} min from start to report on {cores} cores.\n",
        started.elapsed().as_secs_f64() / 60.0
    );
    let claims = claims::evaluate(&ctx)?;
    let variants_md = {
        let mut outcomes = Vec::new();
        for (k, var) in variants.variant.iter().enumerate() {
            let c = variant_ctxs
                .iter()
                .find(|(j, _)| *j == k)
                .map_or(&ctx, |(_, c)| c);
            outcomes.push(variants::Outcome {
                variant: var,
                claims: claims::evaluate(c)?,
                ctx: c,
            });
        }
        variants::section(&args.out, &outcomes)?
    };
    report::write(
        &ctx,
        &docs,
        &claims,
        (&failed, &retried),
        &variants_md,
        &time_md,
    )?;
    println!(
        "reproduce: {} runs ({ran} run now), {} figures, claims: {}; report {} ({:.1} s)",
        resolved.len(),
        docs.iter().map(|d| d.pictures.len()).sum::<usize>(),
        report::counts(&claims),
        args.out.join("report.md").display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}
