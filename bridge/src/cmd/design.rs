//! `bridge design`: GA optimisation of the platform geometry (chapter 2),
//! checked against Brent, with its curves and history.
//!
//! Degrees and millimetre-free metres at this edge only; everything inside is
//! SI (rad, m).

use anyhow::{bail, Context};
use bridge::plot::{line_chart, Series};
use clap::{Args, ValueEnum};
use cueing::design::{
    brent, minimise_ga, sweep_spread_angle, DesignInputs, DesignParam, DesignProblem, GaConfig,
    Generation, Indices, ParamBound, Percentages, SymmetryScale,
};
use cueing::kinematics::{Geometry, GeometryParams};
use serde::Serialize;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Symmetry-weight normalisation (see `cueing::design::SymmetryScale`).
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum ScaleArg {
    /// Divide Δ by max(β_max, γ_max) at 45° (default).
    Range,
    /// Divide Δ by |β_max − γ_max| at 45° (the literal eq. 2.33).
    Difference,
}

/// Arguments of `bridge design`.
#[derive(Debug, Args)]
pub struct DesignArgs {
    /// Objective: `symmetry`, `kinetic`, `gravity`, or percentages
    /// `k_b,k_T,k_V` such as `80,10,10`.
    #[arg(long, default_value = "80,10,10")]
    pub objective: String,
    /// A parameter to optimise with its bounds, `NAME=LO:HI`; repeat for
    /// several. Names: phi (degrees), u, l, h, stroke (metres).
    #[arg(
        long = "optimise",
        value_name = "NAME=LO:HI",
        default_value = "phi=21:69"
    )]
    pub optimise: Vec<String>,
    /// GA seed (equal seeds give equal runs).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// GA generations.
    #[arg(long, default_value_t = 100)]
    pub generations: usize,
    /// GA population.
    #[arg(long, default_value_t = 40)]
    pub population: usize,
    /// Spread angle of the base geometry when phi is not optimised, degrees.
    #[arg(long, default_value_t = 45.0)]
    pub phi: f64,
    /// Moving mass, kg.
    #[arg(long, default_value_t = DesignInputs::default().mass)]
    pub mass: f64,
    /// Roll inertia I_x about the pivot, kg·m².
    #[arg(long, default_value_t = DesignInputs::default().inertia_roll)]
    pub inertia_roll: f64,
    /// Pitch inertia I_y about the pivot, kg·m².
    #[arg(long, default_value_t = DesignInputs::default().inertia_pitch)]
    pub inertia_pitch: f64,
    /// Centre of mass ahead of the pivot (H_x), m.
    #[arg(long, default_value_t = DesignInputs::default().com_x)]
    pub com_x: f64,
    /// Centre of mass above the pivot (H_z), m.
    #[arg(long, default_value_t = DesignInputs::default().com_z)]
    pub com_z: f64,
    /// Slider speed limit, m/s.
    #[arg(long, default_value_t = DesignInputs::default().slider_speed)]
    pub slider_speed: f64,
    /// Grid points per slider for the maxima of T and ‖∇V‖.
    #[arg(long, default_value_t = DesignInputs::default().grid)]
    pub grid: usize,
    /// Normalisation of the symmetry weight.
    #[arg(long, value_enum, default_value = "range")]
    pub symmetry_scale: ScaleArg,
    /// Write the curves of Figs. 14, 16, 21, 22 and the GA history (Fig. 23a)
    /// as CSV and SVG into this directory.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Parses `--objective`.
fn parse_objective(text: &str) -> anyhow::Result<Percentages> {
    let p = match text.trim() {
        "symmetry" => Percentages::new(100.0, 0.0, 0.0),
        "kinetic" => Percentages::new(0.0, 100.0, 0.0),
        "gravity" => Percentages::new(0.0, 0.0, 100.0),
        other => Percentages::parse(other),
    };
    p.with_context(|| {
        format!("--objective {text:?}: expected symmetry, kinetic, gravity or k_b,k_T,k_V")
    })
}

/// Parses one `--optimise NAME=LO:HI` (phi in degrees, lengths in metres).
fn parse_bound(text: &str) -> anyhow::Result<ParamBound> {
    let Some((name, range)) = text.split_once('=') else {
        bail!("--optimise {text:?}: expected NAME=LO:HI, e.g. phi=21:69");
    };
    let names: Vec<&str> = DesignParam::ALL.iter().map(|p| p.name()).collect();
    let Some(param) = DesignParam::from_name(name.trim()) else {
        bail!(
            "--optimise: unknown parameter {name:?}; known: {}",
            names.join(", ")
        );
    };
    let Some((lo, hi)) = range.split_once(':') else {
        bail!("--optimise {text:?}: bounds must be LO:HI");
    };
    let num = |s: &str| {
        s.trim()
            .parse::<f64>()
            .with_context(|| format!("--optimise {name}: {s:?} is not a number"))
    };
    let (lo, hi) = (num(lo)?, num(hi)?);
    if !(lo < hi) {
        bail!("--optimise {name}: lower bound {lo} must be below upper bound {hi}");
    }
    let (lo, hi) = if param.is_angle() {
        if !(lo > 0.0 && hi < 90.0) {
            bail!("--optimise phi: bounds {lo}:{hi} must lie inside (0, 90) degrees");
        }
        (lo.to_radians(), hi.to_radians())
    } else {
        if !(lo > 0.0) {
            bail!("--optimise {name}: lower bound {lo} m must be positive");
        }
        (lo, hi)
    };
    Ok(ParamBound { param, lo, hi })
}

/// A spread angle `phi` in degrees, checked to lie in (0, 90), in rad;
/// `field` names the option in the error.
pub(super) fn check_phi(phi: f64, field: &str) -> anyhow::Result<f64> {
    if !(phi > 0.0 && phi < 90.0) {
        bail!("{field} {phi}: the spread angle must lie inside (0, 90) degrees");
    }
    Ok(phi.to_radians())
}

/// A parameter value as shown: degrees for φ, metres otherwise.
fn shown(param: DesignParam, v: f64) -> f64 {
    if param.is_angle() {
        v.to_degrees()
    } else {
        v
    }
}

#[derive(Serialize)]
struct ShownIndices {
    pitch_up_max_deg: f64,
    pitch_down_max_deg: f64,
    roll_left_max_deg: f64,
    roll_right_max_deg: f64,
    symmetry_deg: f64,
    kinetic_j: f64,
    gravity_n: f64,
}

impl From<&Indices> for ShownIndices {
    fn from(i: &Indices) -> Self {
        Self {
            pitch_up_max_deg: i.pitch_up_max.to_degrees(),
            pitch_down_max_deg: i.pitch_down_max.to_degrees(),
            roll_left_max_deg: i.roll_left_max.to_degrees(),
            roll_right_max_deg: i.roll_right_max.to_degrees(),
            symmetry_deg: i.symmetry.to_degrees(),
            kinetic_j: i.kinetic,
            gravity_n: i.gravity,
        }
    }
}

#[derive(Serialize)]
struct DesignReport {
    objective: Percentages,
    seed: u64,
    generations: usize,
    /// Optimum per parameter: phi in degrees, lengths in metres.
    optimum: Vec<(String, f64)>,
    cost: f64,
    fitness: f64,
    indices: ShownIndices,
    /// Brent's optimum on the same cost (1-D problems only), same units.
    brent: Option<f64>,
    evaluations: usize,
    seconds: f64,
    inputs: DesignInputs,
}

/// Runs `bridge design`.
pub fn run_design(args: DesignArgs) -> anyhow::Result<()> {
    let pct = parse_objective(&args.objective)?;
    let bounds = args
        .optimise
        .iter()
        .map(|s| parse_bound(s))
        .collect::<anyhow::Result<Vec<_>>>()?;
    if args.generations == 0 {
        bail!("--generations must be at least 1");
    }
    let base = GeometryParams::table1_at(check_phi(args.phi, "--phi")?);
    let inputs = DesignInputs {
        mass: args.mass,
        inertia_roll: args.inertia_roll,
        inertia_pitch: args.inertia_pitch,
        com_x: args.com_x,
        com_z: args.com_z,
        slider_speed: args.slider_speed,
        grid: args.grid,
        ..DesignInputs::default()
    };
    for (field, v) in [
        ("--mass", inputs.mass),
        ("--inertia-roll", inputs.inertia_roll),
        ("--inertia-pitch", inputs.inertia_pitch),
        ("--slider-speed", inputs.slider_speed),
    ] {
        if !(v > 0.0 && v.is_finite()) {
            bail!("{field} {v}: must be positive");
        }
    }
    if inputs.grid < 2 {
        bail!("--grid {}: must be at least 2", inputs.grid);
    }
    let scale = match args.symmetry_scale {
        ScaleArg::Range => SymmetryScale::RangeAt45,
        ScaleArg::Difference => SymmetryScale::DifferenceAt45,
    };
    let problem = DesignProblem::new(base, bounds, inputs, pct)?.with_symmetry_scale(scale)?;
    let cfg = GaConfig {
        seed: args.seed,
        generations: args.generations,
        population: args.population,
        ..GaConfig::default()
    };

    let bar = if std::io::stderr().is_terminal() {
        let b = indicatif::ProgressBar::new(cfg.generations as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "GA {bar:40} {pos}/{len} generations, best cost {msg} ({elapsed})",
            )
            .expect("valid template"),
        );
        Some(b)
    } else {
        None
    };
    let started = Instant::now();
    let result = minimise_ga(
        |x| problem.cost(x),
        &problem.bounds(),
        &cfg,
        |g: &Generation| {
            if let Some(b) = &bar {
                b.set_position(g.generation as u64);
                b.set_message(format!("{:.6}", g.best_cost));
            }
        },
    )?;
    let seconds = started.elapsed().as_secs_f64();
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    let best_geometry = problem.geometry_at(&result.best_x)?;
    let indices = Indices::compute(&best_geometry, problem.inputs());
    let brent_x = (problem.params().len() == 1).then(|| {
        let b = problem.params()[0];
        let m = brent(|x| problem.cost(&[x]), b.lo, b.hi, 1e-9);
        shown(b.param, m.x)
    });
    let optimum: Vec<(String, f64)> = problem
        .params()
        .iter()
        .zip(&result.best_x)
        .map(|(b, &v)| (b.param.name().to_string(), shown(b.param, v)))
        .collect();
    let report = DesignReport {
        objective: pct,
        seed: args.seed,
        generations: args.generations,
        optimum,
        cost: result.best_cost,
        fitness: (-result.best_cost).exp(),
        indices: ShownIndices::from(&indices),
        brent: brent_x,
        evaluations: result.evaluations,
        seconds,
        inputs,
    };

    if let Some(dir) = &args.out {
        write_figures(
            dir,
            &best_geometry,
            problem.inputs(),
            &result.history,
            &problem,
        )?;
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!(
            "objective k_b,k_T,k_V = {},{},{} %; seed {}; {} generations × {} ({} evaluations, {:.3} s)",
            pct.symmetry,
            pct.kinetic,
            pct.gravity,
            args.seed,
            args.generations,
            args.population,
            result.evaluations,
            seconds
        );
        for (name, v) in &report.optimum {
            let unit = if name == "phi" { "°" } else { " m" };
            println!("  optimum {name} = {v:.4}{unit}");
        }
        if let Some(b) = brent_x {
            let unit = if problem.params()[0].param.is_angle() {
                "°"
            } else {
                " m"
            };
            println!(
                "  Brent on the same cost: {b:.4}{unit} (GA − Brent = {:.5})",
                report.optimum[0].1 - b
            );
        }
        let i = &report.indices;
        println!("  cost {:.6}, fitness {:.6}", report.cost, report.fitness);
        println!(
            "  β_max {:.3}° nose up, {:.3}° nose down; γ_max {:.3}° / {:.3}°; Δ {:.4}°",
            i.pitch_up_max_deg,
            i.pitch_down_max_deg,
            i.roll_left_max_deg,
            i.roll_right_max_deg,
            i.symmetry_deg
        );
        println!("  T_max {:.3} J; ‖∇V‖∞ {:.3} N", i.kinetic_j, i.gravity_n);
        if let Some(dir) = &args.out {
            println!("  curves written to {}", dir.display());
        }
    }
    Ok(())
}

fn write_csv(path: &Path, header: &str, rows: &[Vec<f64>]) -> anyhow::Result<()> {
    let mut s = String::from(header);
    s.push('\n');
    for r in rows {
        let line: Vec<String> = r.iter().map(|v| format!("{v}")).collect();
        s.push_str(&line.join(","));
        s.push('\n');
    }
    std::fs::write(path, s).with_context(|| format!("writing {}", path.display()))
}

fn write_figures(
    dir: &Path,
    geometry: &Geometry,
    inputs: &DesignInputs,
    history: &[Generation],
    problem: &DesignProblem,
) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let phis: Vec<f64> = (0..=96)
        .map(|k| (21.0 + 0.5 * k as f64).to_radians())
        .collect();
    let sweep = sweep_spread_angle(geometry, inputs, phis);
    let d = |x: f64| x.to_degrees();
    let col = |f: &dyn Fn(&Indices) -> f64| -> Vec<(f64, f64)> {
        sweep.iter().map(|(p, i)| (d(*p), f(i))).collect()
    };
    let rows = |cols: &[&dyn Fn(&Indices) -> f64]| -> Vec<Vec<f64>> {
        sweep
            .iter()
            .map(|(p, i)| {
                std::iter::once(d(*p))
                    .chain(cols.iter().map(|c| c(i)))
                    .collect()
            })
            .collect()
    };
    let up = |i: &Indices| d(i.pitch_up_max);
    let down = |i: &Indices| d(i.pitch_down_max);
    let roll = |i: &Indices| d(i.roll_left_max);
    let sym = |i: &Indices| d(i.symmetry);
    let kin = |i: &Indices| i.kinetic;
    let grav = |i: &Indices| i.gravity;
    let x_label = "spread angle φ (deg)";

    write_csv(
        &dir.join("fig14_max_angles.csv"),
        "phi_deg,pitch_up_max_deg,pitch_down_max_deg,roll_max_deg",
        &rows(&[&up, &down, &roll]),
    )?;
    line_chart(
        dir.join("fig14_max_angles.svg"),
        "Fig. 14: maximum pitch and roll vs spread angle",
        x_label,
        "angle (deg)",
        &[
            Series::new("β_max, nose up (p_min)", col(&up)),
            Series::new("pitch, nose down (p_max)", col(&down)),
            Series::new("γ_max", col(&roll)),
        ],
    )?;
    write_csv(
        &dir.join("fig16_symmetry.csv"),
        "phi_deg,beta_max_deg,gamma_max_deg,delta_deg",
        &rows(&[&up, &roll, &sym]),
    )?;
    line_chart(
        dir.join("fig16_symmetry.svg"),
        "Fig. 16: workspace symmetry (β_max = γ_max at the crossing)",
        x_label,
        "angle (deg)",
        &[
            Series::new("β_max", col(&up)),
            Series::new("γ_max", col(&roll)),
            Series::new("Δ = |β_max − γ_max|", col(&sym)),
        ],
    )?;
    write_csv(
        &dir.join("fig21_kinetic.csv"),
        "phi_deg,t_max_j",
        &rows(&[&kin]),
    )?;
    line_chart(
        dir.join("fig21_kinetic.svg"),
        "Fig. 21: kinetic-energy index ‖T‖∞",
        x_label,
        "T_max (J)",
        &[Series::new("T_max", col(&kin))],
    )?;
    write_csv(
        &dir.join("fig22_gravity.csv"),
        "phi_deg,grad_v_inf_n",
        &rows(&[&grav]),
    )?;
    line_chart(
        dir.join("fig22_gravity.svg"),
        "Fig. 22: gravity index ‖∇V‖∞",
        x_label,
        "‖∇V‖∞ (N)",
        &[Series::new("‖∇V‖∞", col(&grav))],
    )?;
    // Fig. 23a: best-so-far per generation.
    let names: Vec<String> = problem
        .params()
        .iter()
        .map(|b| {
            if b.param.is_angle() {
                format!("best_{}_deg", b.param.name())
            } else {
                format!("best_{}_m", b.param.name())
            }
        })
        .collect();
    let header = format!(
        "generation,best_cost,best_fitness,mean_cost,{}",
        names.join(",")
    );
    let hist_rows: Vec<Vec<f64>> = history
        .iter()
        .map(|g| {
            let mut r = vec![
                g.generation as f64,
                g.best_cost,
                g.best_fitness,
                g.mean_cost,
            ];
            r.extend(
                problem
                    .params()
                    .iter()
                    .zip(&g.best_x)
                    .map(|(b, &v)| shown(b.param, v)),
            );
            r
        })
        .collect();
    write_csv(&dir.join("fig23a_ga_history.csv"), &header, &hist_rows)?;
    line_chart(
        dir.join("fig23a_ga_history.svg"),
        "Fig. 23a: GA best-so-far fitness",
        "generation (1)",
        "best fitness exp(−cost) (1)",
        &[Series::new(
            "best-so-far fitness",
            history
                .iter()
                .map(|g| (g.generation as f64, g.best_fitness))
                .collect(),
        )],
    )?;
    if problem.params()[0].param.is_angle() {
        line_chart(
            dir.join("fig23a_ga_best_phi.svg"),
            "GA best-so-far spread angle",
            "generation (1)",
            "best φ (deg)",
            &[Series::new(
                "best φ",
                history
                    .iter()
                    .map(|g| (g.generation as f64, g.best_x[0].to_degrees()))
                    .collect(),
            )],
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn objectives_parse() {
        assert_eq!(parse_objective("symmetry").unwrap().symmetry, 100.0);
        assert_eq!(parse_objective("10,80,10").unwrap().kinetic, 80.0);
        let e = parse_objective("80;10").unwrap_err();
        assert!(format!("{e:#}").contains("--objective"));
    }

    #[test]
    fn bounds_parse_and_reject() {
        let b = parse_bound("phi=21:69").unwrap();
        assert!((b.lo - 21f64.to_radians()).abs() < 1e-15);
        let e = format!("{:#}", parse_bound("phi=50:40").unwrap_err());
        assert!(
            e.contains("phi") && e.contains("50") && e.contains("40"),
            "{e}"
        );
        let e = format!("{:#}", parse_bound("width=1:2").unwrap_err());
        assert!(
            e.contains("width") && e.contains("phi, u, l, h, stroke"),
            "{e}"
        );
        let e = format!("{:#}", parse_bound("phi=10:95").unwrap_err());
        assert!(e.contains("(0, 90)"), "{e}");
        assert!(parse_bound("u=0.15:0.19").is_ok());
    }

    #[test]
    fn phi_outside_is_an_error() {
        let e = format!("{:#}", check_phi(95.0, "--phi").unwrap_err());
        assert!(e.contains("--phi") && e.contains("(0, 90)"));
        assert!(check_phi(45.0, "--phi").is_ok());
    }
}
