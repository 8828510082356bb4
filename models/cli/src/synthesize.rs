//! `linkage synthesize`: the four-bar (or, with `--mechanism six-bar`, the Watt II six-bar)
//! whose footplate follows a target path (by default one
//! real stride, the ankle relative to the hip) with the motor torque it needs, found by
//! [`linkage_synth::search::synthesize`], and the files that describe it under `--out`.
//!
//! The target is the built-in stride ([`GaitRecord::first_complete_stride`]) or a CSV file
//! `t,x,y` (`--target`), scaled about its centroid by `--scale`. The load on the footplate is
//! the stride's (the ground reaction force reversed, times `1 - body_weight_support`); a target
//! file has no measured load, so the stride's load is resampled over the file's cycle by phase
//! (heel strike at its first row), or none with `load = "none"` in `--config`. The model of
//! `--model` (default the GaitTrainer) is measured on the same target, with the same formulas,
//! as the baseline (`gait_trainer_...` in the summary).
//!
//! Exit codes: 2 for bad arguments, a bad target file or bad settings; 1 when the search finds
//! nothing or the files cannot be written. Nothing is written before the search has ended and
//! every file has been computed; each file is then replaced atomically.

mod report;
pub mod settings;

use super::{CliError, JobArgs, Written};
use linkage_sim::{Input, Model};
use linkage_synth::gait::{GaitRecord, Stride, HEEL_STRIKE_N};
use linkage_synth::{read_target, SearchConfig, SynthError, Target};
use settings::{LoadSource, Settings};
use std::io::Write;
use std::path::{Path, PathBuf};

#[derive(Debug, clap::Args)]
pub struct Args {
    /// Target path: CSV `t,x,y` (s, m), one cycle, `t` strictly increasing, at least 20 rows
    /// (default: the built-in stride, ankle relative to hip, 8.42-9.61 s).
    #[arg(long, value_name = "FILE")]
    pub target: Option<PathBuf>,
    /// Scale the target about its centroid (> 0; e.g. 0.7 for a shorter step).
    #[arg(long, value_name = "S", default_value = "1", allow_hyphen_values = true,
          value_parser = super::simulate::parse_positive)]
    pub scale: Written<f64>,
    /// Output directory (created if needed; files are replaced atomically).
    #[arg(long, value_name = "DIR", default_value = "out/synthesis")]
    pub out: PathBuf,
    /// Seed of the search: the same seed gives the same design (default 1; overrides the
    /// configuration's `seed`).
    #[arg(long, value_name = "N", allow_hyphen_values = true, value_parser = parse_seed)]
    pub seed: Option<u64>,
    /// Objective evaluations the search may spend, at least 1000 (default 200000; overrides
    /// the configuration's `budget`); a six-bar runs several independent searches of this
    /// budget each, on every core.
    #[arg(long, value_name = "N", allow_hyphen_values = true, value_parser = parse_budget)]
    pub budget: Option<usize>,
    #[command(flatten)]
    pub job: JobArgs,
    /// The mechanism to synthesize: `four-bar`, or `six-bar` (a Watt II: a drag link driving
    /// the path four-bar's crank, which gives it a varying speed; starts from the four-bar's
    /// search).
    #[arg(long, value_enum, default_value_t = Mechanism::FourBar)]
    pub mechanism: Mechanism,
    /// Name of the emitted `linkage!` model in `model.rs`, a type name in CamelCase (default:
    /// the --out folder's name in CamelCase, `out/short-step` -> `ShortStep`; else the
    /// --target file's; else `SynthesizedFourBar` or `SynthesizedSixBar`).
    #[arg(long, value_name = "NAME", value_parser = parse_name)]
    pub name: Option<String>,
}

/// Whether `name` can name a `linkage!` model: an ASCII letter, then letters, digits or `_`.
fn is_type_name(name: &str) -> bool {
    let mut chars = name.chars();
    chars.next().is_some_and(|c| c.is_ascii_alphabetic())
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// clap value parser for `--name`.
fn parse_name(s: &str) -> Result<String, String> {
    if is_type_name(s) {
        Ok(s.to_string())
    } else {
        Err(format!(
            "`{s}` cannot name a model: a letter, then letters, digits or _ (CamelCase, e.g. ShortStep)"
        ))
    }
}

/// `text` in CamelCase: its runs of letters and digits, each with its first letter capitalised
/// (`short-step` -> `ShortStep`); `None` when that cannot name a model.
fn camel_case(text: &str) -> Option<String> {
    let name: String = text
        .split(|c: char| !c.is_ascii_alphanumeric())
        .flat_map(|word| {
            let mut chars = word.chars();
            chars
                .next()
                .map(|c| c.to_ascii_uppercase())
                .into_iter()
                .chain(chars)
        })
        .collect();
    is_type_name(&name).then_some(name)
}

impl Args {
    /// The emitted model's name: `--name`, else from the `--out` folder, else from the
    /// `--target` file, else `fallback`.
    fn model_name(&self, fallback: &str) -> String {
        let named = |s: Option<&std::ffi::OsStr>| s.and_then(|s| s.to_str()).and_then(camel_case);
        self.name
            .clone()
            .or_else(|| named(self.out.file_name()))
            .or_else(|| named(self.target.as_deref()?.file_stem()))
            .unwrap_or_else(|| fallback.to_string())
    }
}

/// What `linkage synthesize` designs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Mechanism {
    /// A crank-rocker with a footplate arm.
    FourBar,
    /// A Watt II six-bar: a drag link in front of the path four-bar.
    SixBar,
}

/// clap value parser for `--seed`.
fn parse_seed(s: &str) -> Result<u64, String> {
    s.trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a whole number from 0 to {}", u64::MAX))
}

/// clap value parser for `--budget`.
fn parse_budget(s: &str) -> Result<usize, String> {
    let n: u64 = s
        .trim()
        .parse()
        .map_err(|_| format!("`{s}` is not a whole number of evaluations"))?;
    settings::check_budget(n).map_err(|r| format!("`{s}` {r}"))
}

/// The target, its load and where the stance is, as the search and the report use them.
pub struct Problem {
    /// Where the target comes from, for the report.
    pub source: String,
    pub target: Target,
    /// Footplate load at each target sample, N.
    pub load: Vec<[f64; 2]>,
    /// Whether the foot is on the plate (the stride's vertical force at least
    /// [`HEEL_STRIKE_N`]) at each sample; `None` without a load.
    pub stance: Option<Vec<bool>>,
    /// Whether the target's origin is the hip (the built-in stride).
    pub hip_at_origin: bool,
}

/// `points` scaled by `scale` about their centroid.
pub fn scale_about_centroid(points: &[[f64; 2]], scale: f64) -> Vec<[f64; 2]> {
    let n = points.len() as f64;
    let c = points
        .iter()
        .fold([0.0, 0.0], |a, p| [a[0] + p[0] / n, a[1] + p[1] / n]);
    points
        .iter()
        .map(|p| [c[0] + scale * (p[0] - c[0]), c[1] + scale * (p[1] - c[1])])
        .collect()
}

/// The stride's load and stance at `phase` (0 at its first sample, 1 a period later), linear
/// between samples, wrapping over the period.
fn stride_at(loaded: &Stride, bare: &Stride, phase: f64) -> ([f64; 2], bool) {
    let n = loaded.t.len();
    let u = phase.rem_euclid(1.0) * loaded.period;
    // The samples are uniform: t_k = t_0 + k period / n.
    let x = (u / loaded.period * n as f64).min(n as f64);
    let (k, f) = (x.floor() as usize % n, x.fract());
    let next = (k + 1) % n;
    let lerp = |a: [f64; 2], b: [f64; 2]| [a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f];
    let vertical = -lerp(bare.load[k], bare.load[next])[1];
    (
        lerp(loaded.load[k], loaded.load[next]),
        vertical >= HEEL_STRIKE_N,
    )
}

/// How far a footplate can be from its crank's pivot, in longest links: crank, coupler and
/// footplate arm in a line (the six-bar's footplate rides on the same path four-bar, whose
/// crank pivot is a ground pivot too).
pub const REACH_IN_LINKS: f64 = 3.0;

/// Refuses a target with a point that no design within the bounds reaches: farther than
/// [`REACH_IN_LINKS`] longest links from every point of the footprint, where both ground
/// pivots lie. The message names the sample by its time, the distance and what to change.
fn check_reach(
    target: &Target,
    search: &SearchConfig,
    scale: &Written<f64>,
) -> Result<(), CliError> {
    let reach = REACH_IN_LINKS * search.max_link;
    let [lo, hi] = search.footprint;
    let outside = |p: &[f64; 2]| {
        let dx = (lo[0] - p[0]).max(p[0] - hi[0]).max(0.0);
        let dy = (lo[1] - p[1]).max(p[1] - hi[1]).max(0.0);
        dx.hypot(dy)
    };
    let (k, far) = target
        .points
        .iter()
        .map(outside)
        .enumerate()
        .fold(
            (0, 0.0),
            |best, (k, d)| if d > best.1 { (k, d) } else { best },
        );
    if far <= reach {
        return Ok(());
    }
    let p = target.points[k];
    Err(CliError::Usage(format!(
        "the target (--scale {scale}) is out of reach: its point at t = {:.3} s, ({:.3}, {:.3}) m, is {far:.3} m from the footprint (x {} to {} m, y {} to {} m), and a footplate is at most {REACH_IN_LINKS} x max_link_m = {reach:.3} m from its crank pivot; scale the target down, or raise max_link_m or widen the footprint in --config",
        target.t[k],
        p[0],
        p[1],
        lo[0],
        hi[0],
        lo[1],
        hi[1],
    )))
}

impl Problem {
    /// The problem of `args` and `settings`.
    ///
    /// # Errors
    /// A usage error naming `--target` and the file's line for a bad target file.
    pub fn new(
        args: &Args,
        settings: &Settings,
        note: &mut dyn FnMut(&str),
    ) -> Result<Problem, CliError> {
        let record = GaitRecord::builtin();
        let failed =
            |e: linkage_synth::GaitError| CliError::Failed(format!("the built-in stride: {e}"));
        let loaded = record
            .first_complete_stride(settings.body_weight_support)
            .map_err(failed)?;
        // The stance is where the foot presses the plate, whatever the harness carries.
        let bare = record.first_complete_stride(0.0).map_err(failed)?;
        let (source, mut target, load, stance) = match &args.target {
            None => {
                let stance = bare.load.iter().map(|f| -f[1] >= HEEL_STRIKE_N).collect();
                (
                    "the built-in stride (ankle relative to hip, 8.42-9.61 s)".to_string(),
                    Target::from(&loaded),
                    loaded.load.clone(),
                    stance,
                )
            }
            Some(path) => {
                let text = std::fs::read_to_string(path).map_err(|e| {
                    CliError::Usage(format!("--target {}: cannot read it: {e}", path.display()))
                })?;
                let target = read_target(&text)
                    .map_err(|e| CliError::Usage(format!("--target {}: {e}", path.display())))?;
                let period = target.period();
                let t0 = target.t[0];
                let (load, stance): (Vec<_>, Vec<_>) = target
                    .t
                    .iter()
                    .map(|&t| stride_at(&loaded, &bare, (t - t0) / period))
                    .unzip();
                if settings.load == LoadSource::Stride {
                    note("a target file has no measured load: using the built-in stride's, resampled over the file's cycle (heel strike at its first row); `load = \"none\"` in --config for none");
                }
                (path.display().to_string(), target, load, stance)
            }
        };
        if args.scale.get() != 1.0 {
            target.points = scale_about_centroid(&target.points, args.scale.get());
        }
        check_reach(&target, &settings.search, &args.scale)?;
        let (load, stance) = match settings.load {
            LoadSource::Stride => (load, Some(stance)),
            LoadSource::None => (vec![[0.0; 2]; target.t.len()], None),
        };
        Ok(Problem {
            source,
            target,
            load,
            stance,
            hip_at_origin: args.target.is_none(),
        })
    }
}

/// Reads the settings, searches, writes every file under `--out` and prints the summary;
/// `model_name` is the `--model` argument as typed.
pub fn run(
    model: &dyn Model,
    model_name: &str,
    args: &Args,
    out: &mut dyn Write,
) -> Result<(), CliError> {
    let mut settings = match &args.job.config {
        Some(path) => Settings::from_file(path).map_err(CliError::Usage)?,
        None => Settings::default(),
    };
    if let Some(seed) = args.seed {
        settings.search.seed = seed;
    }
    if let Some(budget) = args.budget {
        settings.search.budget = budget;
    }
    if args.job.print_config {
        out.write_all(settings.to_toml().as_bytes())?;
        return Ok(());
    }
    if model.input() == Input::Prismatic {
        return Err(CliError::Usage(format!(
            "--model {model_name}: the baseline turns a crank at constant speed; {} is driven by a linear input",
            model.name()
        )));
    }
    check_out_dir(&args.out)?;
    let quiet = args.job.quiet;
    let mut note = |line: &str| {
        if !quiet {
            eprintln!("synthesize: {line}");
        }
    };
    let problem = Problem::new(args, &settings, &mut note)?;
    let searched = |e: SynthError| match e {
        // The settings are checked before, with their keys; this is a backstop.
        SynthError::Config { .. } => CliError::Usage(format!("the search's settings: {e}")),
        e => CliError::Failed(format!("the search: {e}")),
    };
    let (target, load, mass, search) = (
        &problem.target,
        &problem.load,
        &settings.mass,
        &settings.search,
    );
    let baseline = report::Baseline::measure(model, &problem)
        .map_err(|e| CliError::Failed(format!("{} on the target: {e}", model.name())))?;
    let files = match args.mechanism {
        Mechanism::FourBar => {
            let result = linkage_synth::synthesize(target, load, mass, search, &mut note)
                .map_err(searched)?;
            let name = args.model_name(report::model_name::<linkage_synth::FourBarDesign>());
            report::files(
                &problem,
                &settings,
                &result,
                &baseline,
                args.scale.get(),
                &name,
            )
        }
        Mechanism::SixBar => {
            let result = linkage_synth::synthesize_six_bar(target, load, mass, search, &mut note)
                .map_err(searched)?;
            let name = args.model_name(report::model_name::<linkage_synth::SixBarDesign>());
            report::files(
                &problem,
                &settings,
                &result,
                &baseline,
                args.scale.get(),
                &name,
            )
        }
    }
    .map_err(|e| CliError::Failed(e.to_string()))?;
    std::fs::create_dir_all(&args.out).map_err(|e| {
        CliError::Failed(format!("cannot create --out {}: {e}", args.out.display()))
    })?;
    for (name, bytes) in &files.files {
        linkage_study::report::write_atomic(&args.out.join(name), bytes)
            .map_err(|e| CliError::Failed(e.to_string()))?;
    }
    out.write_all(files.summary.to_terminal().as_bytes())?;
    writeln!(
        out,
        "{} files written to {}: {}",
        files.files.len(),
        args.out.display(),
        files
            .files
            .iter()
            .map(|f| f.0)
            .collect::<Vec<_>>()
            .join(", ")
    )?;
    Ok(())
}

/// Refuses an `--out` that exists and is not a directory, before the search.
fn check_out_dir(dir: &Path) -> Result<(), CliError> {
    match std::fs::metadata(dir) {
        Ok(m) if !m.is_dir() => Err(CliError::Usage(format!(
            "--out {}: exists and is not a directory",
            dir.display()
        ))),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    /// The emitted model's name for `linkage synthesize ARGS`.
    fn name(args: &[&str]) -> String {
        let cli = crate::Cli::parse_from(["linkage", "synthesize"].iter().chain(args));
        match cli.command {
            crate::Command::Synthesize(a) => a.model_name("SynthesizedFourBar"),
            _ => unreachable!(),
        }
    }

    #[test]
    fn the_model_is_named_by_name_else_the_folder_else_the_target() {
        assert_eq!(name(&["--name", "Stride2"]), "Stride2");
        assert_eq!(name(&["--out", "out/short-step"]), "ShortStep");
        assert_eq!(name(&["--out", "runs/a_b.c"]), "ABC");
        assert_eq!(name(&[]), "Synthesis", "the default out/synthesis");
        assert_eq!(
            name(&["--out", "out/2", "--target", "my-path.csv"]),
            "MyPath"
        );
        assert_eq!(
            name(&["--out", "/", "--target", "9.csv"]),
            "SynthesizedFourBar"
        );
        for bad in ["2x", "a-b", "", "Ünï"] {
            let e = crate::Cli::try_parse_from(["linkage", "synthesize", "--name", bad]);
            let e = e.unwrap_err().to_string();
            assert!(e.contains(&format!("`{bad}` cannot name a model")), "{e}");
        }
    }
}
