//! `lensbench tolerance LENS [--tolerances FILE.ron | --grade
//! commercial|precision|high] --criterion rms-spot|rms-wavefront|mtf:LP_MM|efl
//! [--fields-deg ...] [--monte-carlo N] [--seed S] [--json] [--keep-copies
//! DIR]`: sensitivity of every tolerance with the film refocused (and any
//! other compensators), the estimate of all together, optionally inverse
//! sensitivity and a Monte Carlo run, and the worst and median copies
//! written as lens files.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

use anyhow::{Context, bail};
use clap::Args;
use lensbench::io::tolerance::{load_tolerances, tolerances_for};
use lensbench::optics::Lens;
use lensbench::optics::optimize::Variable;
use lensbench::optics::tolerance::monte_carlo::{self, MonteCarlo};
use lensbench::optics::tolerance::{
    Criterion, Distribution, Evaluator, Grade, Tolerance, ToleranceSet, inverse, sensitivity, split_measurable,
};
use lensbench::report::tolerance::{self as report, ToleranceReport};

use super::resolve_lens;

/// The most Monte Carlo trials one run draws.
const MAX_TRIALS: usize = 1_000_000;

/// Arguments of `tolerance`.
#[derive(Debug, Args)]
pub struct ToleranceArgs {
    /// A lens file or shipped lens id.
    pub lens: String,
    /// A tolerance file (RON, docs/tolerancing.md).
    #[arg(long, value_name = "FILE.ron", conflicts_with = "grade")]
    pub tolerances: Option<PathBuf>,
    /// A shop grade's defaults: commercial, precision or high (the default
    /// without a tolerance file: commercial).
    #[arg(long)]
    pub grade: Option<String>,
    /// rms-spot, rms-wavefront, mtf:LP_MM (mean of T and S; mtf:LP_MM:t or
    /// :s for one), efl, distortion, or merit (the --merit file's
    /// operands).
    #[arg(long)]
    pub criterion: String,
    /// The merit file whose operands the merit criterion sums (its
    /// variables are not used).
    #[arg(long, value_name = "FILE.ron")]
    pub merit: Option<PathBuf>,
    /// Field angles, degrees (default: the lens's design fields, else 0,
    /// 0.7 and 1 of the film's full field).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub fields_deg: Option<Vec<f64>>,
    /// Wavelengths of the field criteria, um, each counting the same
    /// (default: the design wavelength alone, which Abbe-number tolerances
    /// cannot change; give F, d and C for a colour criterion).
    #[arg(long, value_delimiter = ',')]
    pub wavelengths_um: Option<Vec<f64>>,
    /// A compensator besides the film distance, as merit files spell
    /// variables: "Thickness(7)" (repeatable).
    #[arg(long = "compensator", value_name = "VARIABLE")]
    pub compensators: Vec<String>,
    /// Draw this many copies (Monte Carlo).
    #[arg(long, value_name = "N")]
    pub monte_carlo: Option<usize>,
    /// The Monte Carlo seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// How the copies' changes are drawn: normal (σ = limit / 2, cut at the
    /// limit), uniform or end-point.
    #[arg(long, default_value = "normal")]
    pub distribution: String,
    /// The criterion a copy must reach to count toward the yield (for efl
    /// and distortion: the largest |change|).
    #[arg(long)]
    pub threshold: Option<f64>,
    /// Inverse sensitivity: the largest limit per parameter that worsens
    /// the criterion by at most this much.
    #[arg(long)]
    pub budget: Option<f64>,
    /// Write the worst and the median Monte Carlo copies (compensated) here
    /// as lens files.
    #[arg(long, value_name = "DIR")]
    pub keep_copies: Option<PathBuf>,
    /// Print one JSON object instead of tables.
    #[arg(long)]
    pub json: bool,
}

/// Runs `tolerance`.
pub fn run(args: &ToleranceArgs) -> anyhow::Result<()> {
    let (label, lens) = resolve_lens(Some(&args.lens))?;
    let criterion = match (args.criterion.as_str(), &args.merit) {
        ("merit", Some(path)) => Criterion::Merit(lensbench::io::merit::load_merit(path)?.0.operands),
        ("merit", None) => bail!("--criterion merit sums a merit file's operands: give --merit FILE.ron"),
        (_, Some(_)) => bail!("--merit is the merit criterion's file: give --criterion merit"),
        (text, None) => Criterion::parse(text).map_err(|e| anyhow::anyhow!("--criterion: {e}"))?,
    };
    let distribution = Distribution::parse(&args.distribution)
        .with_context(|| format!("--distribution {}: normal, uniform or end-point", args.distribution))?;
    if let Some(n) = args.monte_carlo
        && !(1..=MAX_TRIALS).contains(&n)
    {
        bail!("--monte-carlo {n}: the number of trials must be 1 to {MAX_TRIALS}");
    }
    if args.keep_copies.is_some() && args.monte_carlo.is_none() {
        bail!("--keep-copies keeps Monte Carlo copies: give --monte-carlo N too");
    }
    for (name, v) in [("--threshold", args.threshold), ("--budget", args.budget)] {
        if let Some(v) = v
            && !v.is_finite()
        {
            bail!("{name} {v}: not a finite number");
        }
    }
    if let Some(b) = args.budget
        && b <= 0.0
    {
        bail!("--budget {b}: the budget is a worsening above 0");
    }
    let (set, tolerances) = tolerance_set(args, &lens)?;
    let (measurable, left_out) = split_measurable(&lens, &tolerances, &criterion);
    if measurable.is_empty() {
        bail!("{label}: the tolerance set gives this lens no tolerance that can be measured");
    }
    let compensators = parse_compensators(&args.compensators)?;
    let mut evaluator = Evaluator::new(
        &lens,
        criterion,
        args.fields_deg.clone(),
        args.wavelengths_um.clone(),
        &compensators,
    )
    .with_context(|| format!("tolerancing {label}"))?;
    let nominal = evaluator
        .nominal(&lens)
        .with_context(|| format!("tolerancing {label}"))?;
    let wl = set.test_wavelength_um;
    let grade = set.grade.map(Grade::name);
    let mut out = report::head(&lens.name, &evaluator, &nominal, grade, wl, &left_out);
    let clock = Instant::now();
    let s = sensitivity(&evaluator, &nominal, &measurable, wl, distribution);
    out.sensitivity_seconds = clock.elapsed().as_secs_f64();
    out.sensitivity = report::sensitivity_rows(&s);
    out.rss = report::rss_row(&s, distribution.name());
    if let Some(budget) = args.budget {
        out.budget = Some(budget);
        out.inverse = Some(report::inverse_rows(&inverse(
            &evaluator,
            &nominal,
            &measurable,
            budget,
            wl,
        )));
    }
    if let Some(trials) = args.monte_carlo {
        let settings = monte_carlo::Settings {
            trials,
            seed: args.seed,
            distribution,
            threshold: args.threshold,
        };
        let clock = Instant::now();
        let quiet = args.json;
        let step = (trials / 20).max(1);
        let mc = monte_carlo::run(
            &evaluator,
            &nominal,
            &measurable,
            &settings,
            wl,
            &|done| {
                if !quiet && (done % step == 0 || done == trials) {
                    eprintln!("monte carlo: {done}/{trials}");
                }
            },
            &AtomicBool::new(false),
        );
        out.monte_carlo = Some(report::monte_carlo_row(&mc, clock.elapsed().as_secs_f64()));
        if let Some(dir) = &args.keep_copies {
            let written = keep_copies(dir, &evaluator, &nominal.lens, &measurable, &mc, wl)?;
            for path in written {
                if !quiet {
                    eprintln!("wrote {}", path.display());
                }
            }
        }
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        print_tables(&out);
    }
    Ok(())
}

/// The set (the file's, the grade's, or commercial) and its tolerances.
fn tolerance_set(args: &ToleranceArgs, lens: &Lens) -> anyhow::Result<(ToleranceSet, Vec<Tolerance>)> {
    if let Some(path) = &args.tolerances {
        let (set, text) = load_tolerances(path)?;
        let t = tolerances_for(&set, lens, &text, path)?;
        return Ok((set, t));
    }
    let grade = match &args.grade {
        Some(g) => Grade::parse(g).with_context(|| format!("--grade {g}: commercial, precision or high"))?,
        None => Grade::Commercial,
    };
    let set = ToleranceSet::of_grade(grade);
    let t = set.expand(lens)?;
    Ok((set, t))
}

fn parse_compensators(texts: &[String]) -> anyhow::Result<Vec<Variable>> {
    texts
        .iter()
        .map(|t| {
            ron::from_str::<Variable>(t)
                .map_err(|e| anyhow::anyhow!("--compensator {t}: not a variable as merit files spell them ({e})"))
        })
        .collect()
}

/// Writes the worst and the median copies of `mc`, compensated, to `dir`.
fn keep_copies(
    dir: &Path,
    evaluator: &Evaluator,
    nominal: &Lens,
    tolerances: &[Tolerance],
    mc: &MonteCarlo,
    test_wavelength_um: f64,
) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut written = Vec::new();
    for (what, trial) in [("worst", mc.worst), ("median", mc.median)] {
        let Some(k) = trial else { continue };
        let evaluated = monte_carlo::trial(evaluator, nominal, tolerances, &mc.settings, test_wavelength_um, k)
            .map_err(|e| anyhow::anyhow!("copy {k} cannot be measured again: {e}"))?;
        let deltas = monte_carlo::draw(tolerances, mc.settings.seed, k, mc.settings.distribution);
        let mut copy = evaluated.lens;
        copy.name = format!(
            "{} (as-built copy {k}, seed {}, {what})",
            nominal.name, mc.settings.seed
        );
        copy.notes = copy_notes(&nominal.notes, tolerances, &deltas, evaluator, evaluated.value);
        let path = dir.join(format!("{what}-copy-{k}.ron"));
        lensbench::io::save_lens(&copy, &path).with_context(|| format!("writing {}", path.display()))?;
        written.push(path);
    }
    Ok(written)
}

fn copy_notes(
    nominal_notes: &str,
    tolerances: &[Tolerance],
    deltas: &[f64],
    evaluator: &Evaluator,
    value: f64,
) -> String {
    let mut notes = format!(
        "An as-built copy drawn by `lensbench tolerance`: {} = {value:.6} {} after compensation.\nChanges from the nominal:\n",
        evaluator.criterion.label(),
        evaluator.criterion.unit()
    );
    for (t, d) in tolerances.iter().zip(deltas) {
        notes.push_str(&format!("  {} {d:+.6e}\n", t.parameter.label()));
    }
    if !nominal_notes.is_empty() {
        notes.push_str("\nThe nominal's notes:\n");
        notes.push_str(nominal_notes);
    }
    notes
}

fn fmt(v: Option<f64>) -> String {
    v.map_or_else(|| "—".to_owned(), |v| format!("{v:+.4e}"))
}

fn print_tables(r: &ToleranceReport) {
    let fields: Vec<String> = r.fields_deg.iter().map(|f| format!("{f:.2}")).collect();
    let waves: Vec<String> = r.wavelengths_um.iter().map(|w| format!("{w:.4}")).collect();
    println!(
        "{}: criterion {} ({}) at {} deg, {} um; compensators {}",
        r.lens,
        r.criterion,
        if r.unit.is_empty() { "no unit" } else { r.unit },
        fields.join(", "),
        waves.join(", "),
        r.compensators.join(", ")
    );
    println!(
        "tolerances: {}; fringes at {} um",
        r.grade
            .map_or_else(|| "from the file".to_owned(), |g| format!("{g} grade")),
        r.test_wavelength_um
    );
    let comp: Vec<String> = r.nominal.compensators.iter().map(|c| format!("{c:.4}")).collect();
    println!("nominal: {:.6} (compensators {})", r.nominal.value, comp.join(", "));
    for l in &r.left_out {
        println!("left out: {} ±{}: {}", l.parameter, l.limit, l.reason);
    }
    println!(
        "\n{:<24} {:>10} {:>12} {:>12} {:>12} {:>12}",
        "parameter", "limit ±", "minus Δ", "plus Δ", "film at -", "film at +"
    );
    for row in &r.sensitivity {
        let film = |c: &[f64]| c.first().map_or_else(|| "—".to_owned(), |v| format!("{v:.4}"));
        println!(
            "{:<24} {:>10.3e} {:>12} {:>12} {:>12} {:>12}",
            row.parameter,
            row.limit,
            fmt(row.minus_change),
            fmt(row.plus_change),
            film(&row.minus_compensators),
            film(&row.plus_compensators)
        );
        for f in [&row.minus_failure, &row.plus_failure].into_iter().flatten() {
            println!("  cannot be measured: {f}");
        }
    }
    println!(
        "\nRSS change {}; estimated ({}) mean {}, standard deviation {}  [{:.1} s]",
        fmt(r.rss.change),
        r.rss.distribution,
        fmt(r.rss.estimated_mean),
        fmt(r.rss.estimated_standard_deviation),
        r.sensitivity_seconds
    );
    if !r.rss.left_out.is_empty() {
        println!(
            "  (left out of both, a copy at their limit cannot be measured: {})",
            r.rss.left_out.join(", ")
        );
    }
    if let Some(rows) = &r.inverse {
        println!("\ninverse sensitivity: budget {}", fmt(r.budget));
        for row in rows {
            let largest = row.largest.map_or_else(
                || format!("— ({})", row.reason.as_deref().unwrap_or("")),
                |v| format!("{v:.4e}{}", if row.capped { " (cap)" } else { "" }),
            );
            println!("{:<24} given ±{:.3e}  largest ±{largest}", row.parameter, row.limit);
        }
    }
    if let Some(mc) = &r.monte_carlo {
        println!(
            "\nMonte Carlo: {} of {} trials measured (seed {}, {}) in {:.1} s, {} evaluations per trial",
            mc.measured,
            mc.trials,
            mc.seed,
            mc.distribution,
            mc.seconds,
            mc.evaluations_per_trial
                .map_or_else(|| "—".to_owned(), |e| format!("{e:.1}"))
        );
        println!(
            "mean {}  standard deviation {}  50 % {}  90 % {}  98 % {}",
            fmt(mc.mean),
            fmt(mc.standard_deviation),
            fmt(mc.level_50),
            fmt(mc.level_90),
            fmt(mc.level_98)
        );
        match (mc.yield_fraction, mc.yield_reason) {
            (Some(y), _) => println!("yield {:.1} % (threshold {})", 100.0 * y, fmt(mc.threshold)),
            (None, Some(why)) => println!("yield —: {why}"),
            _ => {}
        }
        for (k, why) in &mc.failures {
            println!("trial {k} cannot be measured: {why}");
        }
    }
}
