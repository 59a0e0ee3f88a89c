//! `lensbench optimize LENS [--merit FILE.ron] --out OUT(.ron|.zmx|.dat)
//! [--max-iterations N] [--global N] [--substitute-glass MAKER,..] [--json]`: damped
//! least squares on a merit file (or the default merit), the optimised
//! lens written, operands before and after printed.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use anyhow::Context;
use clap::Args;
use lensbench::io::merit::{load_merit, problem_for, write_merit};
use lensbench::optics::Glass;
use lensbench::optics::optimize::{
    GlassMap, GlobalSettings, Settings, default_merit, global_search, run as run_dls, substitute_glasses,
};
use lensbench::report::optimize::{GlobalRow, OptimizeReport, glass_rows, report};

use super::{catalog, resolve_lens};

/// Arguments of `optimize`.
#[derive(Debug, Args)]
pub struct OptimizeArgs {
    /// A lens file or shipped lens id.
    pub lens: String,
    /// The merit file (RON, docs/optimisation.md "Merit files"); without it, the
    /// default merit (spots over the lens's fields and wavelengths, the
    /// focal length held, glass and air thicknesses kept).
    #[arg(long, value_name = "FILE.ron")]
    pub merit: Option<PathBuf>,
    /// Where to write the optimised lens; the extension picks the format
    /// (.ron, .zmx, .dat).
    #[arg(long, value_name = "OUT")]
    pub out: PathBuf,
    /// The most iterations (Jacobians).
    #[arg(long, default_value_t = 200)]
    pub max_iterations: usize,
    /// After optimising model glasses, put in the nearest glass of these
    /// catalogues (makers, comma separated; "all" for every one) and
    /// optimise the other variables again.
    #[arg(long, value_delimiter = ',', value_name = "MAKER")]
    pub substitute_glass: Vec<String>,
    /// A global search: this many runs, from the lens and from perturbed
    /// starts (seeded, so the same every time); the best is kept.
    #[arg(long, value_name = "N", default_value_t = 1)]
    pub global: usize,
    /// Write the merit used (the default one, or the file's) to this file.
    #[arg(long, value_name = "FILE.ron")]
    pub save_merit: Option<PathBuf>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// Runs `optimize`.
pub fn run(args: &OptimizeArgs) -> anyhow::Result<()> {
    let (label, lens) = resolve_lens(Some(&args.lens))?;
    if args.max_iterations == 0 {
        anyhow::bail!("--max-iterations must be at least 1");
    }
    if !(1..=1000).contains(&args.global) {
        anyhow::bail!("--global {}: the number of starts must be 1 to 1000", args.global);
    }
    let (merit, text, merit_path) = match &args.merit {
        Some(path) => {
            let (merit, text) = load_merit(path)?;
            (merit, text, path.clone())
        }
        None => {
            let merit = default_merit(&lens);
            let text = write_merit(&merit).context("writing the default merit")?;
            (merit, text, PathBuf::from("(default merit)"))
        }
    };
    let glass_map = GlassMap::of(catalog().glasses());
    let problem = problem_for(&lens, merit, glass_map, &text, &merit_path)?;
    if let Some(path) = &args.save_merit {
        let text = write_merit(problem.merit()).context("writing the merit")?;
        lensbench::io::atomic::write_atomically(path, text.as_bytes())
            .with_context(|| format!("writing {}", path.display()))?;
    }
    let settings = Settings {
        max_iterations: args.max_iterations,
        ..Settings::default()
    };
    let stop = AtomicBool::new(false);
    let clock = Instant::now();
    let quiet = args.json;
    let mut global = None;
    let first = if args.global > 1 {
        let g = global_search(
            &problem,
            &GlobalSettings {
                starts: args.global,
                ..GlobalSettings::default()
            },
            &settings,
            &stop,
        )?;
        if !quiet {
            for (k, m) in g.merits.iter().enumerate() {
                let m = m.map_or_else(|| "no start could be drawn".to_owned(), |m| format!("{m:.6e}"));
                eprintln!("start {k}: merit {m}");
            }
        }
        global = Some(GlobalRow {
            starts: args.global,
            best_start: g.best_start,
            merits: g.merits.clone(),
        });
        let mut best = g.best;
        best.evaluations = g.evaluations;
        best
    } else {
        run_dls(&problem, &settings, &stop, &mut |it| {
            if !quiet {
                eprintln!(
                    "iteration {:>3}: merit {:.6e} damping {:.1e}",
                    it.iteration, it.merit, it.damping
                );
            }
        })?
    };
    let candidates = substitution_candidates(&args.substitute_glass)?;
    let substitution = if candidates.is_empty() {
        None
    } else {
        substitute_glasses(&problem, &first.x, &candidates, &settings, &stop)?
    };
    let seconds = clock.elapsed().as_secs_f64();
    let (last_problem, last) = match &substitution {
        Some(s) => (&s.problem, &s.result),
        None => (&problem, &first),
    };
    let mut out = report(&problem, &first, last_problem, last);
    out.seconds = seconds;
    out.global = global;
    out.iterations = first.iterations + substitution.as_ref().map_or(0, |s| s.result.iterations);
    out.evaluations = first.evaluations + substitution.as_ref().map_or(0, |s| s.result.evaluations);
    if let Some(s) = &substitution {
        out.history.extend(&s.result.history);
        out.glass_substitutions = glass_rows(&s.changes);
        out.merit_substituted = Some(s.merit_substituted);
    }
    let (optimised, said) = last_problem
        .finish(&last.x)
        .map_err(|e| anyhow::anyhow!("the optimised design cannot be kept: {e}"))?;
    out.notes.extend(said);
    lensbench::io::save_lens(&optimised, &args.out)
        .with_context(|| format!("writing the optimised lens to {}", args.out.display()))?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        print_table(&out, &label, &args.out);
    }
    Ok(())
}

/// The glasses of the named catalogues ("all": every one).
fn substitution_candidates(makers: &[String]) -> anyhow::Result<Vec<Glass>> {
    if makers.is_empty() {
        return Ok(Vec::new());
    }
    let all = catalog().glasses();
    if makers.iter().any(|m| m.eq_ignore_ascii_case("all")) {
        return Ok(all.to_vec());
    }
    let known = catalog().makers();
    for m in makers {
        if !known.iter().any(|k| k.eq_ignore_ascii_case(m)) {
            anyhow::bail!(
                "--substitute-glass: no catalogue {m:?} (there are {})",
                known.join(", ")
            );
        }
    }
    Ok(all
        .iter()
        .filter(|g| makers.iter().any(|m| m.eq_ignore_ascii_case(&g.maker)))
        .cloned()
        .collect())
}

/// The output must not be the lens or the merit file read.
fn print_table(r: &OptimizeReport, label: &str, out: &Path) {
    println!("{} ({label})", r.lens);
    for note in &r.notes {
        println!("  note: {note}");
    }
    println!(
        "merit {:.6e} -> {:.6e} in {} iterations, {} evaluations, {:.3} s ({})",
        r.merit_start, r.merit_final, r.iterations, r.evaluations, r.seconds, r.stop
    );
    if r.rays_clipped_start + r.rays_clipped_final > 0 {
        println!(
            "rays stopped by fixed apertures: {} at the start, {} at the end",
            r.rays_clipped_start, r.rays_clipped_final
        );
    }
    println!();
    println!(
        "{:<58} {:>8} {:>12} {:>8} {:>14} {:>14} {:>7}",
        "operand", "kind", "target", "weight", "start", "final", "share"
    );
    for o in &r.operands {
        let share = o.share.map_or_else(|| "—".to_owned(), |s| format!("{:.1}%", 100.0 * s));
        println!(
            "{:<58} {:>8} {:>12.6} {:>8.3} {:>14.8} {:>14.8} {:>7}",
            o.quantity, o.kind, o.target, o.weight, o.start, o.final_value, share
        );
    }
    println!();
    println!("{:<24} {:>16} {:>16}", "variable", "start", "final");
    let show = |v: Option<f64>| v.map_or_else(|| "flat".to_owned(), |x| format!("{x:.8}"));
    for v in &r.variables {
        println!("{:<24} {:>16} {:>16}", v.variable, show(v.start), show(v.final_value));
    }
    for g in &r.glass_substitutions {
        println!(
            "surface {}: model {:.5}/{:.2} -> {} ({:.5}/{:.2})",
            g.surface, g.model_nd, g.model_vd, g.glass, g.glass_nd, g.glass_vd
        );
    }
    if let Some(m) = r.merit_substituted {
        println!("merit with the catalogue glasses before re-optimising: {m:.6e}");
    }
    println!("wrote {}", out.display());
}
