//! `bridge tune`: tune an aircraft's motion profile with the GA on the
//! training flights of the manifest, report it on the held-out ones, and
//! (with --write) commit the result to the profile.

use super::common::cabinet;
use anyhow::Context;
use bridge::config::MotionProfile;
use bridge::fdm::default_root;
use bridge::flight::{load, FlyOptions};
use bridge::tick::algorithm_name;
use bridge::tune::{
    read_manifest, resolve_script, tune, tuned_params, values, FlightSet, Objective, Score,
    TuneFlight,
};
use clap::{Args, ValueEnum};
use cueing::design::GaConfig;
use cueing::Algorithm;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// Which algorithm `bridge tune` tunes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TunedAlgorithm {
    /// ROMA: the shared onset, tilt, rotation and yaw-washout values, the
    /// acceleration bound, K_p, K_e.
    Roma,
    /// roma-accel: its own K_p, K_e and pull frequency, on the profile's
    /// shared values.
    RomaAccel,
}

/// Arguments of `bridge tune`.
#[derive(Debug, Args)]
pub struct TuneArgs {
    /// The aircraft whose profile is tuned (aircraft/NAME.toml); the
    /// manifest's flights of it are used.
    #[arg(long)]
    pub aircraft: String,

    /// Which algorithm's parameters are tuned.
    #[arg(long, value_enum, default_value = "roma")]
    pub algorithm: TunedAlgorithm,

    /// The flights manifest ([[flight]] tables of script, aircraft and set =
    /// "train" or "heldout"); scripts are relative to its folder's parent.
    #[arg(long, default_value = "scripts/flights.toml")]
    pub flights: PathBuf,

    /// Folder of motion profiles.
    #[arg(long, default_value = "aircraft")]
    pub aircraft_dir: PathBuf,

    /// Cabinet configuration (TOML). Default: the built-in cabinet.
    #[arg(long)]
    pub config: Option<PathBuf>,

    /// GA generations.
    #[arg(long, default_value_t = 12)]
    pub generations: usize,

    /// GA population.
    #[arg(long, default_value_t = 16)]
    pub population: usize,

    /// GA seed (equal seeds give equal results, whatever the thread count).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,

    /// Threads scoring candidates. Default: every core.
    #[arg(long)]
    pub threads: Option<usize>,

    /// Write the tuned values into the profile's [cueing] table.
    #[arg(long)]
    pub write: bool,
}

/// Between the per-algorithm entries of a profile's `tuned_by`.
const ENTRY_SEPARATOR: &str = " | ";

/// The `[cueing]` keys tuning owns for `algorithm`, as (table, key).
fn owned_keys(algorithm: Algorithm) -> Vec<(&'static str, &'static str)> {
    tuned_params(algorithm)
        .unwrap_or(&[])
        .iter()
        .map(|t| t.name.split_once('.').expect("dotted names"))
        .collect()
}

fn remove_keys(t: &mut toml::Table, keys: &[(&str, &str)]) {
    for (table, key) in keys {
        if let Some(toml::Value::Table(sub)) = t.get_mut(*table) {
            sub.remove(*key);
            if sub.is_empty() {
                t.remove(*table);
            }
        }
    }
}

fn record(path: &Path) -> anyhow::Result<TuneFlight> {
    let tmp = std::env::temp_dir();
    let (mut fdm, script) =
        load(&FlyOptions::new(path, &tmp)).with_context(|| format!("flying {}", path.display()))?;
    let mut samples = Vec::new();
    while let Some(x) = fdm.step()? {
        samples.push(x);
    }
    eprintln!("recorded {} ({} samples)", path.display(), samples.len());
    Ok(TuneFlight {
        name: path.display().to_string(),
        script,
        samples,
    })
}

fn line(s: &Score) -> String {
    format!(
        "cost {:.4}: perceived/still mean {:.3}, worst {:.3}, {} of {} segments above still; perceived/clwf worst {:.3}, {} segments above 0.7; onset error above clwf on {} flights; false cues {:.2} %, head bound {:.2} %, limiter {:.2} %",
        s.cost,
        s.mean_ratio,
        s.worst_ratio,
        s.segments_above_still,
        s.segments,
        s.worst_clwf_ratio,
        s.segments_above_clwf_target,
        s.onset_worse_than_clwf,
        100.0 * s.false_cue_fraction,
        100.0 * s.head_bound_fraction,
        100.0 * s.limited_fraction
    )
}

/// Runs `bridge tune`.
pub fn run_tune(args: TuneArgs) -> anyhow::Result<()> {
    let algorithm = match args.algorithm {
        TunedAlgorithm::Roma => Algorithm::Roma,
        TunedAlgorithm::RomaAccel => Algorithm::RomaAccel,
    };
    let base = cabinet(args.config.as_deref())?;
    let profile_path = args.aircraft_dir.join(format!("{}.toml", args.aircraft));
    let profile = MotionProfile::from_file(&profile_path)?;
    // Start from the profile's fixed settings (head height, anything not
    // tuned) and the cabinet's untuned values of the tuned ones, so a re-run
    // does not depend on the previous result.
    // The profile's acceleration bound stays: it is the head-onset bound
    // (ℓ·α) riders have, and the search may only tighten it.
    let mut start_profile = profile.clone();
    let owned: Vec<_> = owned_keys(algorithm)
        .into_iter()
        .filter(|(table, _)| *table != "limits")
        .collect();
    remove_keys(&mut start_profile.cueing, &owned);
    let cab = start_profile.apply(&base, &profile_path)?;
    let mut start = cab.cueing;
    start.algorithm = algorithm;

    let entries = read_manifest(&args.flights)?;
    let repo = args
        .flights
        .parent()
        .and_then(Path::parent)
        .unwrap_or(Path::new(""));
    let root = default_root();
    let (mut train, mut heldout) = (Vec::new(), Vec::new());
    for e in entries.iter().filter(|e| e.aircraft == args.aircraft) {
        let f = record(&resolve_script(&e.script, repo, &root))?;
        match e.set {
            FlightSet::Train => train.push(f),
            FlightSet::Heldout => heldout.push(f),
        }
    }
    if train.is_empty() {
        anyhow::bail!(
            "{} lists no training flight of {}",
            args.flights.display(),
            args.aircraft
        );
    }
    let ga = GaConfig {
        population: args.population,
        generations: args.generations,
        seed: args.seed,
        ..GaConfig::default()
    };
    let obj = Objective::default();
    let total = (args.population * (args.generations + 1)) as u64;
    let bar = if std::io::stderr().is_terminal() {
        let b = ProgressBar::new(total);
        b.set_style(
            ProgressStyle::with_template(
                "{spinner} {msg} [{bar:40}] {pos}/{len} candidates ({eta} left)",
            )
            .expect("static template"),
        );
        b
    } else {
        ProgressBar::hidden()
    };
    let threads = args.threads.unwrap_or(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("starting the scoring threads")?;
    let r = pool.install(|| {
        tune(
            &cab,
            &start,
            &train,
            &heldout,
            &obj,
            &ga,
            &|| bar.inc(1),
            |g| {
                bar.set_message(format!("gen {} best {:.4}", g.generation, g.best_cost));
                if bar.is_hidden() {
                    eprintln!(
                        "generation {:3}: best cost {:.4}, mean {:.4}",
                        g.generation, g.best_cost, g.mean_cost
                    );
                }
            },
        )
    })?;
    bar.finish_and_clear();
    let name = algorithm_name(algorithm);
    println!(
        "{name} on {} training and {} held-out flights of {}",
        train.len(),
        heldout.len(),
        args.aircraft
    );
    println!("start   train:    {}", line(&r.start_train));
    println!("start   held-out: {}", line(&r.start_heldout));
    println!("tuned   train:    {}", line(&r.train));
    println!("tuned   held-out: {}", line(&r.heldout));
    if !r.improved {
        println!("the search found nothing better on the training set: the start is kept");
    }
    println!("{} evaluations", r.evaluations);
    let tuned = tuned_params(algorithm).expect("a tuned algorithm");
    for (name, v) in values(&r.params, tuned) {
        println!("  {name} = {v}");
    }
    if args.write {
        let mut p = profile;
        for (name, v) in values(&r.params, tuned) {
            let (table, key) = name.split_once('.').expect("dotted names");
            p.cueing
                .entry(table.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                .as_table_mut()
                .with_context(|| format!("[cueing.{table}] in {}", profile_path.display()))?
                .insert(key.to_string(), toml::Value::Float(v));
        }
        let this = format!(
            "{name}: bridge tune --aircraft {} --algorithm {name} --generations {} --population {} --seed {} \
             (train cost {:.4} -> {:.4}, held-out {:.4} -> {:.4}, perceived/still train {:.3} -> {:.3}, held-out {:.3} -> {:.3})",
            args.aircraft,
            args.generations,
            args.population,
            args.seed,
            r.start_train.cost,
            r.train.cost,
            r.start_heldout.cost,
            r.heldout.cost,
            r.start_train.mean_ratio,
            r.train.mean_ratio,
            r.start_heldout.mean_ratio,
            r.heldout.mean_ratio,
        );
        // One entry per algorithm; tuning roma redoes the shared values, so
        // it replaces every other entry (roma-accel's must be re-tuned on them).
        let mut entries: Vec<String> = if algorithm == Algorithm::Roma {
            Vec::new()
        } else {
            p.tuned_by
                .split(ENTRY_SEPARATOR)
                .filter(|e| e.starts_with("roma:"))
                .map(str::to_string)
                .collect()
        };
        entries.push(this);
        p.tuned_by = entries.join(ENTRY_SEPARATOR);
        let text = format!(
            "# Motion profile of the {} on the default X-360 cabinet. The [cueing]\n\
             # table overrides the cabinet's; its values were tuned by the commands\n\
             # in tuned_by (train = the training flights of scripts/flights.toml,\n\
             # held-out = the others; see bridge::tune for the objective).\n{}",
            p.aircraft,
            toml::to_string_pretty(&p)?
        );
        std::fs::write(&profile_path, text)
            .with_context(|| format!("writing {}", profile_path.display()))?;
        println!("wrote {}", profile_path.display());
    }
    Ok(())
}
