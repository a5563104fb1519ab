//! The GA's random steps against their documented distributions (section
//! 2.3.3, `GaConfig`'s docs): the Gaussian mutation's spread and its
//! quadratic shrink over the run, and BLX-α's children spread uniformly over
//! the parents' span widened by α on each side. Every candidate the GA
//! scores is seen through `minimise_ga_batch`'s cost callback, and the
//! populations are small enough that each child's parents are known. The
//! runs are seeded, so these tests are deterministic; the tolerances are
//! several standard errors of the sample sizes used.

use cueing::design::{minimise_ga_batch, GaConfig};

/// Every candidate scored, in order, with the GA's genes in [0, 1] (the
/// bounds are the unit box) and the cost `Σ (x − 0.5)²`.
fn run(cfg: &GaConfig, dim: usize) -> Vec<Vec<Vec<f64>>> {
    let bounds = vec![(0.0, 1.0); dim];
    let mut generations = Vec::new();
    minimise_ga_batch(
        |xs| {
            generations.push(xs.to_vec());
            xs.iter().map(|x| cost(x)).collect()
        },
        &bounds,
        cfg,
        |_| {},
    )
    .unwrap();
    generations
}

fn cost(x: &[f64]) -> f64 {
    x.iter().map(|v| (v - 0.5).powi(2)).sum()
}

/// The lower-cost member of a population of two (the first on a tie, as a
/// stable sort leaves it).
fn elite(pop: &[Vec<f64>; 2]) -> &Vec<f64> {
    if cost(&pop[1]) < cost(&pop[0]) {
        &pop[1]
    } else {
        &pop[0]
    }
}

#[test]
fn the_mutation_step_is_gaussian_and_shrinks_quadratically_over_the_run() {
    // Two individuals, one elite, a tournament so large that the parent is
    // the elite (the other is picked with probability 2^-40), no crossover,
    // every gene mutated: each child is the elite plus σ_g·N(0, 1) per gene,
    // σ_g = scale·(1 − (g − 1)/G)².
    let (dim, g_max, scale) = (64, 100, 0.05);
    let cfg = GaConfig {
        population: 2,
        generations: g_max,
        crossover_rate: 0.0,
        mutation_rate: 1.0,
        mutation_scale: scale,
        elitism: 1,
        tournament: 40,
        seed: 7,
        ..GaConfig::default()
    };
    let gens = run(&cfg, dim);
    assert_eq!(gens.len(), g_max + 1);
    let mut pop = [gens[0][0].clone(), gens[0][1].clone()];
    // Normalised steps z = Δ/σ_g, by quarter of the run.
    let mut z: [Vec<f64>; 4] = Default::default();
    for g in 1..=g_max {
        assert_eq!(gens[g].len(), 1, "one child a generation");
        let child = &gens[g][0];
        let parent = elite(&pop).clone();
        let shrink = 1.0 - (g - 1) as f64 / g_max as f64;
        let sigma = scale * shrink * shrink;
        for k in 0..dim {
            // A clamped gene says nothing about the step.
            if child[k] > 0.0 && child[k] < 1.0 {
                z[((g - 1) * 4) / g_max].push((child[k] - parent[k]) / sigma);
            }
        }
        pop = [parent, child.clone()];
    }
    for (quarter, zs) in z.iter().enumerate() {
        let n = zs.len() as f64;
        assert!(n > 1000.0, "quarter {quarter}: {n} samples");
        let mean = zs.iter().sum::<f64>() / n;
        let var = zs.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
        let within_1 = zs.iter().filter(|v| v.abs() < 1.0).count() as f64 / n;
        let within_2 = zs.iter().filter(|v| v.abs() < 2.0).count() as f64 / n;
        let kurtosis = zs.iter().map(|v| (v - mean).powi(4)).sum::<f64>() / n / (var * var);
        // N(0, 1): mean 0, variance 1, 68.3 % within 1σ, 95.4 % within 2σ,
        // kurtosis 3. Standard errors at n ≈ 1600: mean 0.025, variance
        // 0.035, fractions 0.012 and 0.005.
        assert!(mean.abs() < 0.1, "quarter {quarter}: mean {mean}");
        assert!(
            (var - 1.0).abs() < 0.15,
            "quarter {quarter}: variance {var}"
        );
        assert!(
            (within_1 - 0.683).abs() < 0.05,
            "quarter {quarter}: {within_1} within 1σ"
        );
        assert!(
            (within_2 - 0.954).abs() < 0.03,
            "quarter {quarter}: {within_2} within 2σ"
        );
        assert!(
            (kurtosis - 3.0).abs() < 0.6,
            "quarter {quarter}: kurtosis {kurtosis}"
        );
    }
}

#[test]
fn blend_crossover_children_spread_uniformly_over_the_widened_span() {
    // Two individuals, one elite, a tournament of one (each parent is either
    // member), crossover always, no mutation: each gene of a child of two
    // different parents is uniform on [lo − α·d, hi + α·d], d = hi − lo.
    // The span of two parents shrinks by about e⁻¹ each time they are
    // crossed, so the samples come from many short runs.
    let (dim, g_max, alpha, runs) = (32, 6, 0.3, 400);
    let mut t = Vec::new();
    let (mut same_parent, mut children) = (0, 0);
    for seed in 0..runs {
        let cfg = GaConfig {
            population: 2,
            generations: g_max,
            crossover_rate: 1.0,
            blend_alpha: alpha,
            mutation_rate: 0.0,
            elitism: 1,
            tournament: 1,
            seed,
            ..GaConfig::default()
        };
        let gens = run(&cfg, dim);
        let mut pop = [gens[0][0].clone(), gens[0][1].clone()];
        for generation in &gens[1..] {
            let child = &generation[0];
            if pop[0] == pop[1] {
                // A copy of the elite got in: every child is that copy.
                assert_eq!(child, &pop[0]);
                continue;
            }
            children += 1;
            if pop.iter().any(|p| p == child) {
                // Both parents the same member: the span is 0, the child a copy.
                same_parent += 1;
            } else {
                for k in 0..dim {
                    let (lo, hi) = (pop[0][k].min(pop[1][k]), pop[0][k].max(pop[1][k]));
                    let d = hi - lo;
                    if d > 1e-6 && child[k] > 0.0 && child[k] < 1.0 {
                        t.push((child[k] - (lo - alpha * d)) / ((1.0 + 2.0 * alpha) * d));
                    }
                }
            }
            pop = [elite(&pop).clone(), child.clone()];
        }
    }
    // A tournament of one picks either member: half the children of two
    // different members have one parent twice.
    let half = children / 2;
    assert!(
        (half - half / 5..=half + half / 5).contains(&same_parent),
        "{same_parent} of {children}"
    );
    let n = t.len() as f64;
    assert!(n > 2000.0, "{n} samples");
    // Uniform on [0, 1]: inside it, mean 1/2, variance 1/12, both ends
    // reached, each tenth holding a tenth.
    let lo = t.iter().cloned().fold(f64::INFINITY, f64::min);
    let hi = t.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    assert!(
        lo >= -1e-9 && hi <= 1.0 + 1e-9,
        "outside the widened span: {lo} .. {hi}"
    );
    assert!(
        lo < 0.01 && hi > 0.99,
        "the widened span is not filled: {lo} .. {hi}"
    );
    let mean = t.iter().sum::<f64>() / n;
    let var = t.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    assert!((mean - 0.5).abs() < 0.03, "mean {mean}");
    assert!((var - 1.0 / 12.0).abs() < 0.01, "variance {var}");
    for b in 0..10 {
        let share = t
            .iter()
            .filter(|v| ((**v * 10.0).floor() as i64).clamp(0, 9) == b)
            .count() as f64
            / n;
        assert!((share - 0.1).abs() < 0.03, "tenth {b} holds {share}");
    }
}
