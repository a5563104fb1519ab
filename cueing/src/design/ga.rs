//! A seeded, deterministic real-coded genetic algorithm (section 2.3.3):
//! tournament selection, blend crossover (BLX-α), Gaussian mutation with a
//! shrinking step, elitism, and the best-so-far history of Fig. 23a.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// GA settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GaConfig {
    /// Individuals per generation. Default 40.
    pub population: usize,
    /// Generations after the initial one. Default 100 (as in the dissertation).
    pub generations: usize,
    /// Probability that two parents are crossed (else the first is copied). Default 0.9.
    pub crossover_rate: f64,
    /// BLX-α spread beyond the parents' span, fraction of it. Default 0.3.
    pub blend_alpha: f64,
    /// Probability that a gene mutates. Default 0.3.
    pub mutation_rate: f64,
    /// Initial mutation standard deviation, fraction of each parameter's
    /// range; it shrinks quadratically to zero over the run. Default 0.1.
    pub mutation_scale: f64,
    /// Best individuals copied unchanged into the next generation. Default 2.
    pub elitism: usize,
    /// Tournament size for selection. Default 3.
    pub tournament: usize,
    /// Seed of the ChaCha8 generator: equal seeds give equal runs.
    pub seed: u64,
}

impl Default for GaConfig {
    fn default() -> Self {
        Self {
            population: 40,
            generations: 100,
            crossover_rate: 0.9,
            blend_alpha: 0.3,
            mutation_rate: 0.3,
            mutation_scale: 0.1,
            elitism: 2,
            tournament: 3,
            seed: 1,
        }
    }
}

/// Why the GA cannot run.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GaError {
    /// A setting is out of its range.
    #[error("GA setting {field} = {value} is out of range ({limit})")]
    Config {
        /// The setting.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range.
        limit: &'static str,
    },
    /// A bound pair is reversed or not finite.
    #[error("bounds of parameter {index}: lower bound {lo} must be below upper bound {hi}")]
    Bounds {
        /// Parameter index.
        index: usize,
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
}

/// One generation's summary, passed to the per-generation callback.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Generation {
    /// Generation number (0 = the initial population).
    pub generation: usize,
    /// Best-so-far cost.
    pub best_cost: f64,
    /// Best-so-far fitness `exp(−cost)`.
    pub best_fitness: f64,
    /// Best-so-far parameters (units of the bounds).
    pub best_x: Vec<f64>,
    /// Mean cost of this generation (finite costs only).
    pub mean_cost: f64,
}

/// The outcome of a GA run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GaResult {
    /// Best parameters found (units of the bounds).
    pub best_x: Vec<f64>,
    /// Their cost.
    pub best_cost: f64,
    /// Best-so-far per generation, from generation 0.
    pub history: Vec<Generation>,
    /// Cost evaluations made.
    pub evaluations: usize,
}

/// Minimises `cost` over the box `bounds` with the GA; `on_generation` is
/// called after every generation (for history, progress bars).
///
/// ```
/// use cueing::design::{minimise_ga, GaConfig};
/// let r = minimise_ga(|x| (x[0] - 0.3).powi(2) + (x[1] + 1.0).powi(2),
///     &[(-2.0, 2.0), (-2.0, 2.0)], &GaConfig::default(), |_| {}).unwrap();
/// assert!((r.best_x[0] - 0.3).abs() < 1e-3 && (r.best_x[1] + 1.0).abs() < 1e-3);
/// assert_eq!(r.history.len(), 101);
/// ```
pub fn minimise_ga(
    mut cost: impl FnMut(&[f64]) -> f64,
    bounds: &[(f64, f64)],
    cfg: &GaConfig,
    on_generation: impl FnMut(&Generation),
) -> Result<GaResult, GaError> {
    minimise_ga_batch(
        |xs| xs.iter().map(|x| cost(x)).collect(),
        bounds,
        cfg,
        on_generation,
    )
}

/// [`minimise_ga`] with each generation's candidates scored in one call:
/// `cost_batch` gets the candidates (units of the bounds) and returns their
/// costs in the same order, so a caller can score them in parallel. The
/// generator draws every candidate of a generation before any is scored and
/// never depends on how they were scored, so the run equals
/// [`minimise_ga`]'s whatever order or threads the costs are computed in.
///
/// ```
/// use cueing::design::{minimise_ga, minimise_ga_batch, GaConfig};
/// let f = |x: &[f64]| (x[0] - 0.3).powi(2) + x[1].abs();
/// let b = [(-2.0, 2.0), (-2.0, 2.0)];
/// let cfg = GaConfig { generations: 10, ..GaConfig::default() };
/// let one = minimise_ga(f, &b, &cfg, |_| {}).unwrap();
/// let batch = minimise_ga_batch(|xs| xs.iter().map(|x| f(x)).collect(), &b, &cfg, |_| {}).unwrap();
/// assert_eq!(one, batch);
/// ```
pub fn minimise_ga_batch(
    mut cost_batch: impl FnMut(&[Vec<f64>]) -> Vec<f64>,
    bounds: &[(f64, f64)],
    cfg: &GaConfig,
    mut on_generation: impl FnMut(&Generation),
) -> Result<GaResult, GaError> {
    check(cfg, bounds)?;
    let dim = bounds.len();
    let n = cfg.population;
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let to_x = |z: &[f64]| -> Vec<f64> {
        z.iter()
            .zip(bounds)
            .map(|(&t, &(lo, hi))| lo + t * (hi - lo))
            .collect()
    };
    let score = |c: f64| if c.is_nan() { f64::INFINITY } else { c };
    let mut evaluations = 0;
    // Genes live in [0, 1] per parameter.
    let mut evaluate = |genes: Vec<Vec<f64>>| -> Vec<(Vec<f64>, f64)> {
        let xs: Vec<Vec<f64>> = genes.iter().map(|z| to_x(z)).collect();
        let costs = cost_batch(&xs);
        assert_eq!(
            costs.len(),
            xs.len(),
            "cost_batch returns one cost per candidate"
        );
        evaluations += xs.len();
        genes
            .into_iter()
            .zip(costs)
            .map(|(z, c)| (z, score(c)))
            .collect()
    };
    let genes: Vec<Vec<f64>> = (0..n)
        .map(|_| (0..dim).map(|_| rng.gen::<f64>()).collect())
        .collect();
    let mut pop = evaluate(genes);
    let mut history = Vec::with_capacity(cfg.generations + 1);
    let mut best = best_of(&pop).clone();
    let mut report = |g: usize, pop: &[(Vec<f64>, f64)], best: &(Vec<f64>, f64)| {
        let finite: Vec<f64> = pop.iter().map(|p| p.1).filter(|c| c.is_finite()).collect();
        let mean = if finite.is_empty() {
            f64::INFINITY
        } else {
            finite.iter().sum::<f64>() / finite.len() as f64
        };
        let gen = Generation {
            generation: g,
            best_cost: best.1,
            best_fitness: (-best.1).exp(),
            best_x: to_x(&best.0),
            mean_cost: mean,
        };
        on_generation(&gen);
        history.push(gen);
    };
    report(0, &pop, &best);
    for g in 1..=cfg.generations {
        pop.sort_by(|a, b| a.1.total_cmp(&b.1));
        let shrink = 1.0 - (g - 1) as f64 / cfg.generations as f64;
        let sigma = cfg.mutation_scale * shrink * shrink;
        let mut next: Vec<(Vec<f64>, f64)> = pop[..cfg.elitism.min(n)].to_vec();
        let mut children = Vec::with_capacity(n - next.len());
        while next.len() + children.len() < n {
            let a = tournament(&pop, cfg.tournament, &mut rng);
            let b = tournament(&pop, cfg.tournament, &mut rng);
            let mut child = pop[a].0.clone();
            if rng.gen::<f64>() < cfg.crossover_rate {
                for (k, gene) in child.iter_mut().enumerate() {
                    let (p, q) = (pop[a].0[k], pop[b].0[k]);
                    let (lo, hi) = (p.min(q), p.max(q));
                    let span = hi - lo;
                    let t = rng.gen::<f64>();
                    *gene = lo - cfg.blend_alpha * span + t * (1.0 + 2.0 * cfg.blend_alpha) * span;
                }
            }
            for gene in child.iter_mut() {
                if rng.gen::<f64>() < cfg.mutation_rate {
                    *gene += sigma * gaussian(&mut rng);
                }
                *gene = gene.clamp(0.0, 1.0);
            }
            children.push(child);
        }
        next.extend(evaluate(children));
        pop = next;
        let gen_best = best_of(&pop);
        if gen_best.1 < best.1 {
            best = gen_best.clone();
        }
        report(g, &pop, &best);
    }
    Ok(GaResult {
        best_x: to_x(&best.0),
        best_cost: best.1,
        history,
        evaluations,
    })
}

fn check(cfg: &GaConfig, bounds: &[(f64, f64)]) -> Result<(), GaError> {
    let bad = |field, value: f64, limit| {
        Err(GaError::Config {
            field,
            value,
            limit,
        })
    };
    if cfg.population < 2 {
        return bad("population", cfg.population as f64, ">= 2");
    }
    if cfg.elitism >= cfg.population {
        return bad("elitism", cfg.elitism as f64, "< population");
    }
    if cfg.tournament < 1 {
        return bad("tournament", cfg.tournament as f64, ">= 1");
    }
    for (field, v) in [
        ("crossover_rate", cfg.crossover_rate),
        ("mutation_rate", cfg.mutation_rate),
    ] {
        if !(0.0..=1.0).contains(&v) {
            return bad(field, v, "[0, 1]");
        }
    }
    if !(cfg.mutation_scale >= 0.0 && cfg.blend_alpha >= 0.0) {
        return bad("mutation_scale/blend_alpha", cfg.mutation_scale, ">= 0");
    }
    if bounds.is_empty() {
        return bad("bounds", 0.0, "at least one parameter");
    }
    for (index, &(lo, hi)) in bounds.iter().enumerate() {
        if !(lo.is_finite() && hi.is_finite() && lo < hi) {
            return Err(GaError::Bounds { index, lo, hi });
        }
    }
    Ok(())
}

fn best_of(pop: &[(Vec<f64>, f64)]) -> &(Vec<f64>, f64) {
    pop.iter()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("non-empty population")
}

fn tournament(pop: &[(Vec<f64>, f64)], k: usize, rng: &mut ChaCha8Rng) -> usize {
    let mut best = rng.gen_range(0..pop.len());
    for _ in 1..k {
        let c = rng.gen_range(0..pop.len());
        if pop[c].1 < pop[best].1 {
            best = c;
        }
    }
    best
}

/// A standard normal sample (Box–Muller).
fn gaussian(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = 1.0 - rng.gen::<f64>(); // (0, 1]
    let u2: f64 = rng.gen::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}
