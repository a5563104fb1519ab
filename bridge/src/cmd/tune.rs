//! `bridge tune`: tune an aircraft's motion profile with the GA on its
//! scripted flights, and (with --write) commit the result to the profile.

use super::common::cabinet;
use anyhow::Context;
use bridge::config::MotionProfile;
use bridge::flight::{load, FlyOptions};
use bridge::script::ScriptInfo;
use bridge::tune::{tune, values, Objective, TuneFlight};
use clap::Args;
use cueing::design::GaConfig;
use std::path::PathBuf;

/// Arguments of `bridge tune`.
#[derive(Debug, Args)]
pub struct TuneArgs {
    /// The aircraft whose profile is tuned (aircraft/NAME.toml); every
    /// script in --scripts-dir that flies it is used.
    #[arg(long)]
    pub aircraft: String,

    /// Folder of scripted flights.
    #[arg(long, default_value = "scripts")]
    pub scripts_dir: PathBuf,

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

    /// GA seed (equal seeds give equal results).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,

    /// Write the tuned values into the profile's [cueing] table.
    #[arg(long)]
    pub write: bool,
}

/// Runs `bridge tune`.
pub fn run_tune(args: TuneArgs) -> anyhow::Result<()> {
    let base = cabinet(args.config.as_deref())?;
    let profile_path = args.aircraft_dir.join(format!("{}.toml", args.aircraft));
    let profile = MotionProfile::from_file(&profile_path)?;
    // Start from the profile's fixed settings (head height, anything not
    // tuned) but from the cabinet's untuned values of the tuned ones, so a
    // re-run does not depend on the previous result.
    let mut start_profile = profile.clone();
    for key in ["onset", "roma", "limits"] {
        start_profile.cueing.remove(key);
    }
    let cab = start_profile.apply(&base, &profile_path)?;

    let mut scripts: Vec<PathBuf> = std::fs::read_dir(&args.scripts_dir)
        .with_context(|| format!("reading {}", args.scripts_dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "xml"))
        .filter(|p| ScriptInfo::read(p).is_ok_and(|s| s.aircraft == args.aircraft))
        .collect();
    scripts.sort();
    if scripts.is_empty() {
        anyhow::bail!(
            "no script in {} flies {}",
            args.scripts_dir.display(),
            args.aircraft
        );
    }
    let mut flights = Vec::new();
    for s in &scripts {
        let tmp = std::env::temp_dir();
        let (mut fdm, _) =
            load(&FlyOptions::new(s, &tmp)).with_context(|| format!("flying {}", s.display()))?;
        let mut samples = Vec::new();
        while let Some(x) = fdm.step()? {
            samples.push(x);
        }
        eprintln!("recorded {} ({} samples)", s.display(), samples.len());
        flights.push(TuneFlight {
            name: s.display().to_string(),
            samples,
        });
    }
    let ga = GaConfig {
        population: args.population,
        generations: args.generations,
        seed: args.seed,
        ..GaConfig::default()
    };
    let obj = Objective::default();
    let r = tune(&cab, &flights, &obj, &ga, |g| {
        eprintln!(
            "generation {:3}: best cost {:.4}, mean {:.4}",
            g.generation, g.best_cost, g.mean_cost
        );
    })?;
    println!(
        "start: cost {:.4} (relative onset error {:.3}, wrong-sign {:.4}, unreachable {:.4}) over {} onset segments",
        r.start.cost,
        r.start.mean_relative_onset_error,
        r.start.wrong_sign_fraction,
        r.start.unreachable_fraction,
        r.start.segments
    );
    println!(
        "tuned: cost {:.4} (relative onset error {:.3}, wrong-sign {:.4}, unreachable {:.4}); {} evaluations",
        r.tuned.cost,
        r.tuned.mean_relative_onset_error,
        r.tuned.wrong_sign_fraction,
        r.tuned.unreachable_fraction,
        r.evaluations
    );
    for (name, v) in values(&r.params) {
        println!("  {name} = {v}");
    }
    if args.write {
        let mut p = profile;
        let mut cue = toml::Table::new();
        for (name, v) in values(&r.params) {
            let (table, key) = name.split_once('.').expect("dotted names");
            cue.entry(table.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                .as_table_mut()
                .expect("a table")
                .insert(key.to_string(), toml::Value::Float(v));
        }
        for (k, v) in profile_extras(&p.cueing) {
            cue.entry(k).or_insert(v);
        }
        p.cueing = cue;
        p.tuned_by = format!(
            "bridge tune --aircraft {} --generations {} --population {} --seed {} (cost {:.4} -> {:.4})",
            args.aircraft, args.generations, args.population, args.seed, r.start.cost, r.tuned.cost
        );
        let text = format!(
            "# Motion profile of the {} on the default X-360 cabinet. The [cueing]\n\
             # table overrides the cabinet's; its onset and roma values were tuned\n\
             # by the command in tuned_by (see bridge::tune for the objective).\n{}",
            p.aircraft,
            toml::to_string_pretty(&p)?
        );
        std::fs::write(&profile_path, text)
            .with_context(|| format!("writing {}", profile_path.display()))?;
        println!("wrote {}", profile_path.display());
    }
    Ok(())
}

/// The entries of a profile's [cueing] table that tuning does not own.
fn profile_extras(t: &toml::Table) -> Vec<(String, toml::Value)> {
    t.iter()
        .filter(|(k, _)| !["onset", "roma", "limits"].contains(&k.as_str()))
        .map(|(k, v)| (k.clone(), v.clone()))
        .collect()
}
