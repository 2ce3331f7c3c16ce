//! `invctl sweep`: one scenario over the cross product of values of its numeric
//! fields, on all cores, with `sweep.csv`, `sweep.json`, `sweep.md` and figures.

use anyhow::{Context, Result};
use clap::Args;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use invariance_report::sweep::{
    draw_sweep_figures, sweep_markdown, write_sweep_csv, write_sweep_json,
};
use invariance_sim::scenario::check::short;
use invariance_sim::sweep::{Axis, Sweep, MAX_THREADS_PER_CORE};
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

/// The options of `invctl sweep`.
#[derive(Args)]
pub struct SweepArgs {
    /// The scenario file (TOML); its `[sweep]` table, if any, gives axes too.
    scenario: PathBuf,
    /// An axis `KEY=V1,V2,...`: a key path into the file (`sampling_interval`,
    /// `gamma`, `law.cbf_qp.lambda`, `law[3].lambda`, `law.*.lambda`,
    /// `constraint[0].offset`, `plant.mass[0]`) and its values; repeat for the
    /// cross product.
    #[arg(long = "set", value_name = "KEY=V1,V2,...")]
    sets: Vec<String>,
    /// Output directory, created if missing; existing files are overwritten.
    #[arg(long, short)]
    out: PathBuf,
    /// Worker threads (default: one per core); never more than runs, nor more
    /// than twice the cores.
    #[arg(long, short)]
    jobs: Option<usize>,
    /// Run only these laws of the file (comma separated; default all).
    #[arg(long, value_delimiter = ',')]
    laws: Vec<String>,
    /// Skip the figures.
    #[arg(long)]
    no_figures: bool,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

// The help of `--jobs` says "twice the cores".
const _: () = assert!(MAX_THREADS_PER_CORE == 2);

/// Runs the sweep and writes its files.
pub fn run(args: &SweepArgs) -> Result<()> {
    let wall = Instant::now();
    if args.jobs == Some(0) {
        anyhow::bail!("--jobs must be at least 1");
    }
    let axes = args
        .sets
        .iter()
        .map(|s| Axis::parse(s))
        .collect::<Result<Vec<_>, _>>()?;
    let sweep = Sweep::from_path(&args.scenario, &axes)?.with_laws(&args.laws)?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create the output directory {}", args.out.display()))?;
    let runs = sweep.runs().len();

    // On stderr, drawn only when it is a terminal (indicatif hides it otherwise).
    let bar = if args.quiet {
        ProgressBar::hidden()
    } else {
        ProgressBar::with_draw_target(Some(sweep.total_samples()), ProgressDrawTarget::stderr())
    };
    bar.set_style(
        ProgressStyle::with_template("{msg} [{bar:40}] {percent:>3}% {elapsed}/{eta}")
            .map(|s| s.progress_chars("=> "))
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_message(format!("{runs} runs"));
    let start = Instant::now();
    let rows = sweep.run(args.jobs, &|done| bar.inc(done))?;
    let simulate = start.elapsed().as_secs_f64();
    bar.finish_and_clear();

    let csv = args.out.join("sweep.csv");
    write_sweep_csv(&csv, &rows)?;
    let json = args.out.join("sweep.json");
    write_sweep_json(&json, &rows)?;
    let sets: Vec<String> = sweep
        .axes()
        .iter()
        .map(|a| {
            let values: Vec<String> = a.values.iter().map(|&v| short(v)).collect();
            format!("--set {}={}", a.key, values.join(","))
        })
        .collect();
    let title = format!(
        "Sweep of {} ({})",
        args.scenario.display(),
        if sets.is_empty() {
            "no axes".to_string()
        } else {
            sets.join(" ")
        }
    );
    let markdown = sweep_markdown(&title, &rows)?;
    let md = args.out.join("sweep.md");
    std::fs::write(&md, &markdown).with_context(|| format!("cannot write {}", md.display()))?;
    let mut written = vec![csv, json, md];
    if !args.no_figures {
        written.extend(draw_sweep_figures(&args.out, &rows)?);
    }

    let failed: Vec<_> = rows
        .iter()
        .filter_map(|r| r.outcome.as_ref().err())
        .collect();
    let cpu: f64 = rows.iter().map(|r| r.run_time_s).sum();
    let mut stdout = std::io::stdout().lock();
    let _ = writeln!(
        stdout,
        "{} runs ({} failed) on {} threads: simulation {simulate:.3} s wall clock \
         ({cpu:.3} s summed over the runs), total {:.3} s",
        rows.len(),
        failed.len(),
        sweep.threads(args.jobs),
        wall.elapsed().as_secs_f64()
    );
    let _ = writeln!(
        stdout,
        "wrote {} files into {}",
        written.len(),
        args.out.display()
    );
    drop(stdout);
    let mut stderr = std::io::stderr().lock();
    for e in failed.iter().take(5) {
        let _ = writeln!(stderr, "failed: {e}");
    }
    if failed.len() > 5 {
        let _ = writeln!(stderr, "... and {} more (see sweep.csv)", failed.len() - 5);
    }
    Ok(())
}
