//! `integrate`: the secondary estimator over a box B = [a₁,b₁]×…×[a_d,b_d],
//!   ⟨I⟩_N = (1/N) Σ f(x_i) / p(x_i),   Var⟨I⟩_N = σ²_prim / N,
//! with p = 1/|B| for points spread over the box, or a user density (importance sampling).
//! Plain Monte Carlo reports s/√N over the N primary estimates. Randomised QMC point sets
//! (stratified, Latin hypercube, Halton, Sobol) are not independent point by point, so their
//! error comes from R independent randomisations: ⟨I⟩ = mean of the R replicate means, with
//! standard error s_R/√R and a Student-t interval on R − 1 degrees of freedom.
//! A target error (absolute or relative) doubles the sample count until the reported
//! standard error meets it, or the maximum count is reached.

use std::time::Instant;

use super::error::{McError, McResult};
use super::estimate::Estimate;
use super::integrand::{check_domain, check_finite, Integrand};
use super::sequence::{PointSet, PointSetKind};

/// A sampling density for importance sampling: maps uniform points of [0,1)^d to points x
/// with density p(x) (with respect to volume on the domain), in batches.
pub trait Density {
    fn dim(&self) -> usize;
    /// For each row u of `u`, write the sample x into `x` and p(x) into `pdf`.
    fn sample_batch(&mut self, u: &[f64], x: &mut [f64], pdf: &mut [f64]) -> McResult<()>;
    /// p(x) for each row of `x`.
    fn pdf_batch(&mut self, x: &[f64], pdf: &mut [f64]) -> McResult<()>;
}

/// How to integrate: the point set, the sample budget, the stop rule.
#[derive(Clone, Debug)]
pub struct Options {
    pub method: PointSetKind,
    /// Number of integrand evaluations (the first round, when a target error is set);
    /// randomised QMC rounds it up to a whole number of points per replicate.
    pub n: u64,
    pub seed: u64,
    /// Independent randomisations for the randomised-QMC point sets (ignored for
    /// independent sampling, whose points are themselves independent).
    pub replicates: u64,
    pub target_abs_error: Option<f64>,
    pub target_rel_error: Option<f64>,
    /// The most evaluations a target-error run may take.
    pub max_n: u64,
    /// Points per call of the integrand.
    pub batch: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            method: PointSetKind::Independent,
            n: 100_000,
            seed: 0,
            replicates: 8,
            target_abs_error: None,
            target_rel_error: None,
            max_n: 1 << 30,
            batch: 1 << 16,
        }
    }
}

/// The result of an integration: one estimate per output component.
#[derive(Clone, Debug)]
pub struct Integral {
    /// Estimates over the independent units: points (independent sampling) or replicate
    /// means (randomised QMC). Their mean is the integral, their std error its error.
    pub estimates: Vec<Estimate>,
    /// Integrand evaluations that make up the estimate.
    pub n: u64,
    /// Integrand evaluations in all (including earlier rounds of a target-error run).
    pub evaluations: u64,
    /// Independent units behind the error bar: n for independent sampling, R for RQMC.
    pub units: u64,
    pub method: PointSetKind,
    /// Whether the target error was met (None: no target was set).
    pub converged: Option<bool>,
    pub seconds: f64,
}

impl Integral {
    pub fn outputs(&self) -> usize {
        self.estimates.len()
    }
    pub fn mean(&self, k: usize) -> f64 {
        self.estimates[k].mean()
    }
    pub fn std_error(&self, k: usize) -> f64 {
        self.estimates[k].std_error()
    }
    /// Student-t interval on (units − 1) degrees of freedom.
    pub fn ci(&self, k: usize, level: f64) -> (f64, f64) {
        self.estimates[k].ci_student(level)
    }
    /// Worst standard error over the components, absolute and relative to |mean|.
    fn worst_errors(&self) -> (f64, f64) {
        self.estimates.iter().fold((0.0f64, 0.0f64), |(a, r), e| (a.max(e.std_error()), r.max(e.relative_error())))
    }
}

/// Where samples come from and how they are weighted: f(x)·|B| for x uniform in the box,
/// f(x)/p(x) under a density.
enum Mapping<'a> {
    Box { lower: Vec<f64>, extent: Vec<f64>, volume: f64, unit: bool },
    Density(&'a mut dyn Density),
}

/// Evaluates primary estimates f(x)/p(x) for batches of unit-cube points.
struct Sampler<'f, 'd> {
    f: &'f mut dyn Integrand,
    mapping: Mapping<'d>,
    dim: usize,
    outputs: usize,
    u: Vec<f64>,
    x: Vec<f64>,
    pdf: Vec<f64>,
    values: Vec<f64>,
    evaluations: u64,
}

impl<'f, 'd> Sampler<'f, 'd> {
    fn new(f: &'f mut dyn Integrand, domain: &[(f64, f64)], density: Option<&'d mut dyn Density>) -> McResult<Self> {
        check_domain(domain)?;
        let dim = domain.len();
        if f.dim() != dim {
            return Err(McError::param("domain", format!("has {dim} axes but the integrand takes {} variables", f.dim())));
        }
        let outputs = f.outputs();
        if outputs == 0 {
            return Err(McError::param("f", "returns no values"));
        }
        let mapping = match density {
            Some(d) => {
                if d.dim() != dim {
                    return Err(McError::param("density", format!("is {}-dimensional but the domain has {dim} axes", d.dim())));
                }
                Mapping::Density(d)
            }
            None => {
                let lower: Vec<f64> = domain.iter().map(|r| r.0).collect();
                let extent: Vec<f64> = domain.iter().map(|r| r.1 - r.0).collect();
                let volume = extent.iter().product();
                let unit = domain.iter().all(|&(a, b)| a == 0.0 && b == 1.0);
                Mapping::Box { lower, extent, volume, unit }
            }
        };
        Ok(Sampler { f, mapping, dim, outputs, u: Vec::new(), x: Vec::new(), pdf: Vec::new(), values: Vec::new(), evaluations: 0 })
    }

    /// The estimates (one per output) of the primary estimates at `count` unit-cube points
    /// that `fill` writes (row-major): a function of those points alone, so a batch
    /// evaluated anywhere (another thread, another machine) gives the same bits.
    ///
    /// Box domain: the points are written (and mapped onto the box in place) straight into
    /// the integrand's own buffer when it has one (`Integrand::eval_in_place`: the numpy
    /// array a Python integrand is called with), and its values are summed where it left
    /// them, in one pass that also checks that they are finite and scales them by |B|.
    fn eval_fill(&mut self, count: usize, fill: &mut dyn FnMut(&mut [f64])) -> McResult<Vec<Estimate>> {
        let Sampler { f, mapping, dim, outputs, u, x, pdf, values, evaluations } = self;
        let (dim, k) = (*dim, *outputs);
        let mut estimates = Vec::new();
        match mapping {
            Mapping::Box { lower, extent, volume, unit } => {
                let mut to_box = |buf: &mut [f64]| {
                    fill(buf);
                    // On the unit cube the points are used as they come.
                    if !*unit {
                        for xi in buf.chunks_exact_mut(dim) {
                            for j in 0..xi.len() {
                                xi[j] = lower[j] + extent[j] * xi[j];
                            }
                        }
                    }
                };
                let volume = *volume;
                let mut take = |points: &[f64], vals: &[f64]| {
                    estimates = batch_estimates(vals, k, volume, Some((points, dim)))?;
                    Ok(())
                };
                match f.eval_in_place(count, &mut to_box, &mut take) {
                    Some(r) => r?,
                    None => {
                        u.resize(count * dim, 0.0);
                        to_box(u);
                        values.resize(count * k, 0.0);
                        f.eval_batch(u, values)?;
                        take(u, values)?;
                    }
                }
            }
            Mapping::Density(d) => {
                u.resize(count * dim, 0.0);
                fill(u);
                x.resize(u.len(), 0.0);
                pdf.resize(count, 0.0);
                d.sample_batch(u, x, pdf)?;
                check_pdf(pdf, x, dim)?;
                values.resize(count * k, 0.0);
                eval_checked(&mut **f, x, dim, values, k)?;
                divide_by_pdf(values, pdf, k);
                estimates = batch_estimates(values, k, 1.0, None)?;
            }
        }
        *evaluations += count as u64;
        Ok(estimates)
    }

    /// Primary estimates at given points x of the domain.
    fn eval_points(&mut self, points: &[f64]) -> McResult<&[f64]> {
        let Sampler { f, mapping, dim, outputs, pdf, values, evaluations, .. } = self;
        let count = points.len() / *dim;
        values.resize(count * *outputs, 0.0);
        eval_checked(&mut **f, points, *dim, values, *outputs)?;
        match mapping {
            Mapping::Box { volume, .. } => values.iter_mut().for_each(|v| *v *= *volume),
            Mapping::Density(d) => {
                pdf.resize(count, 0.0);
                d.pdf_batch(points, pdf)?;
                check_pdf(pdf, points, *dim)?;
                divide_by_pdf(values, pdf, *outputs);
            }
        }
        *evaluations += count as u64;
        Ok(values)
    }
}

/// f at `points` into `values`, refusing NaN and infinities.
fn eval_checked(f: &mut dyn Integrand, points: &[f64], dim: usize, values: &mut [f64], outputs: usize) -> McResult<()> {
    f.eval_batch(points, values)?;
    check_finite("the integrand", points, dim, values, outputs)
}

/// A density must be positive and finite wherever it samples.
fn check_pdf(pdf: &[f64], x: &[f64], dim: usize) -> McResult<()> {
    match pdf.iter().position(|p| !(p.is_finite() && *p > 0.0)) {
        None => Ok(()),
        Some(i) => Err(McError::param(
            "density",
            format!("pdf is {} at the sampled point {:?}; a density must be positive and finite where it samples", pdf[i], &x[i * dim..(i + 1) * dim]),
        )),
    }
}

fn divide_by_pdf(values: &mut [f64], pdf: &[f64], outputs: usize) {
    for (v, p) in values.chunks_exact_mut(outputs).zip(pdf) {
        v.iter_mut().for_each(|vk| *vk /= p);
    }
}

/// The per-component estimates of scale·values (row-major, `k` columns), a function of the
/// values alone: one pass per component (`Estimate::of_scaled`, about the component's first
/// value; again about the mean found when that first value lay more than 32 standard
/// deviations from it, where the one-pass sums would lose digits). With `check` = (the
/// points, dim), a value that is not finite is an error naming its point (the first in
/// row-major order), found by a second look only when a sum came out so. Finite values
/// whose squares overflow are summed the two-pass way, as `add_all` does.
fn batch_estimates(values: &[f64], k: usize, scale: f64, check: Option<(&[f64], usize)>) -> McResult<Vec<Estimate>> {
    let mut batch = Vec::with_capacity(k);
    for c in 0..k {
        let col = &values[c.min(values.len())..];
        let shift = col.first().map_or(0.0, |v| v * scale);
        match Estimate::of_scaled(col, k, scale, shift) {
            Some(b) => {
                let d = b.mean() - shift;
                if b.count() > 1 && d * d > 1024.0 * b.variance() {
                    batch.push(Estimate::of_scaled(col, k, scale, b.mean()).unwrap_or(b));
                } else {
                    batch.push(b);
                }
            }
            None => {
                if let Some((points, dim)) = check {
                    check_finite("the integrand", points, dim, values, k)?;
                }
                let scaled: Vec<f64> = col.iter().step_by(k).map(|v| v * scale).collect();
                batch.push(Estimate::of(&scaled));
            }
        }
    }
    Ok(batch)
}

fn validate(opts: &Options) -> McResult<()> {
    if opts.n == 0 {
        return Err(McError::param("n", "must be at least 1"));
    }
    if opts.batch == 0 {
        return Err(McError::param("batch", "must be at least 1"));
    }
    for (name, t) in [("target_abs_error", opts.target_abs_error), ("target_rel_error", opts.target_rel_error)] {
        if let Some(t) = t {
            if !(t > 0.0 && t.is_finite()) {
                return Err(McError::param(name, format!("must be positive and finite, got {t}")));
            }
        }
    }
    if opts.method.is_randomised_qmc() && opts.replicates < 2 {
        return Err(McError::param("replicates", "must be at least 2: randomised QMC takes its error bar from the spread of independent replicates"));
    }
    if opts.method.is_randomised_qmc() && opts.n < opts.replicates {
        return Err(McError::param("n", format!("{} is fewer than one point per replicate ({} replicates)", opts.n, opts.replicates)));
    }
    if opts.max_n < opts.n {
        return Err(McError::param("max_n", format!("{} is below n = {}", opts.max_n, opts.n)));
    }
    Ok(())
}

fn target_met(result: &Integral, opts: &Options) -> bool {
    let (abs, rel) = result.worst_errors();
    opts.target_abs_error.is_none_or(|t| abs <= t) && opts.target_rel_error.is_none_or(|t| rel <= t)
}

/// Integrate `f` over `domain` with the given options; `density`, if given, is the
/// importance-sampling density that points are drawn from.
///
/// The rounds of a [`Plan`], each batch evaluated here by a [`BatchEvaluator`]: the same
/// plan with its batches evaluated elsewhere (`montelux.integrate(..., client=)` runs them
/// on a Dask cluster) gives the same bits.
pub fn integrate(f: &mut dyn Integrand, domain: &[(f64, f64)], density: Option<&mut dyn Density>, opts: &Options) -> McResult<Integral> {
    validate(opts)?;
    let start = Instant::now();
    let mut evaluator = BatchEvaluator::new(f, domain, density, opts.method)?;
    let mut plan = Plan::new(domain.len(), opts)?;
    while let Some(batches) = plan.next_round()? {
        let results = batches.iter().map(|b| evaluator.eval(b)).collect::<McResult<Vec<_>>>()?;
        plan.absorb(&results)?;
    }
    let mut result = plan.into_result()?;
    result.seconds = start.elapsed().as_secs_f64();
    Ok(result)
}

/// One batch of an integration: the `count` points from index `start` of replicate
/// `replicate` of the point set `PointSet::new(method, dim, design_size, seed)`, evaluated
/// in one call of the integrand. Its estimates depend on nothing else.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Batch {
    pub design_size: u64,
    pub seed: u64,
    pub replicate: u64,
    pub start: u64,
    pub count: u64,
}

/// Evaluates batches: the per-output estimates of f(x)/p(x) at a batch's points.
pub struct BatchEvaluator<'f, 'd> {
    sampler: Sampler<'f, 'd>,
    method: PointSetKind,
    /// The point set of the last batch, kept for the next one of the same set.
    points: Option<PointSet>,
}

impl<'f, 'd> BatchEvaluator<'f, 'd> {
    pub fn new(f: &'f mut dyn Integrand, domain: &[(f64, f64)], density: Option<&'d mut dyn Density>, method: PointSetKind) -> McResult<Self> {
        Ok(BatchEvaluator { sampler: Sampler::new(f, domain, density)?, method, points: None })
    }

    /// The estimates (one per output of f) of the batch's primary estimates.
    pub fn eval(&mut self, b: &Batch) -> McResult<Vec<Estimate>> {
        if b.count == 0 {
            return Err(McError::param("batch", "a batch needs at least one point"));
        }
        let count = usize::try_from(b.count).map_err(|_| McError::param("batch", format!("{} points do not fit in memory", b.count)))?;
        let reuse = self.points.as_ref().is_some_and(|p| p.design_size() == b.design_size && p.seed() == b.seed);
        if !reuse {
            self.points = Some(PointSet::new(self.method, self.sampler.dim, b.design_size, b.seed)?);
        }
        let points = self.points.as_ref().expect("made above");
        self.sampler.eval_fill(count, &mut |u| points.fill(b.replicate, b.start, u))
    }

    /// Integrand evaluations so far.
    pub fn evaluations(&self) -> u64 {
        self.sampler.evaluations
    }
}

/// The rounds of an integration, without the integrand: which batches to evaluate, how
/// their estimates merge, when to stop. Each round's batches are fixed by the options and
/// the estimates of the rounds before; their estimates are merged in the order the round
/// lists them (per replicate for randomised QMC), so where they were evaluated does not
/// change a bit of the result.
#[derive(Clone, Debug)]
pub struct Plan {
    opts: Options,
    dim: usize,
    has_target: bool,
    /// Outputs of f, learned from the first batch's estimates.
    outputs: Option<usize>,
    evaluations: u64,
    state: PlanState,
    /// The round handed out and not yet absorbed.
    pending: Option<Vec<Batch>>,
    result: Option<Integral>,
}

#[derive(Clone, Debug)]
enum PlanState {
    /// Independent points: every primary estimate is a unit; a target error keeps drawing.
    Independent { estimates: Vec<Estimate>, done: u64, goal: u64 },
    /// Randomised QMC: R replicates, each a mean over its points; the error from their
    /// spread. `sums[r]`: the running per-component estimates of replicate r.
    Rqmc { per_replicate: u64, sums: Vec<Vec<Estimate>>, done_per_replicate: u64, round: u64, target_len: u64 },
}

impl Plan {
    /// The plan of integrating a `dim`-dimensional integrand with `opts`.
    pub fn new(dim: usize, opts: &Options) -> McResult<Plan> {
        validate(opts)?;
        if dim == 0 {
            return Err(McError::param("domain", "is empty: give at least one interval (a, b)"));
        }
        let state = if opts.method.is_randomised_qmc() {
            PlanState::Rqmc {
                // at least n points in all: n rounded up to whole replicates
                per_replicate: opts.n.div_ceil(opts.replicates),
                sums: vec![Vec::new(); opts.replicates as usize],
                done_per_replicate: 0,
                round: 0,
                target_len: 0,
            }
        } else {
            PlanState::Independent { estimates: Vec::new(), done: 0, goal: opts.n }
        };
        let has_target = opts.target_abs_error.is_some() || opts.target_rel_error.is_some();
        Ok(Plan { opts: opts.clone(), dim, has_target, outputs: None, evaluations: 0, state, pending: None, result: None })
    }

    pub fn options(&self) -> &Options {
        &self.opts
    }

    /// The batches of the next round, in merge order; None once the integration is done.
    /// Asked again before `absorb`, it gives the same round.
    pub fn next_round(&mut self) -> McResult<Option<Vec<Batch>>> {
        if self.result.is_some() {
            return Ok(None);
        }
        if let Some(p) = &self.pending {
            return Ok(Some(p.clone()));
        }
        let (opts, dim) = (&self.opts, self.dim);
        let batch = opts.batch as u64;
        let mut batches = Vec::new();
        match &mut self.state {
            PlanState::Independent { done, goal, .. } => {
                let mut at = *done;
                while at < *goal {
                    let count = (*goal - at).min(batch);
                    batches.push(Batch { design_size: opts.max_n, seed: opts.seed, replicate: 0, start: at, count });
                    at += count;
                }
            }
            PlanState::Rqmc { per_replicate, sums, done_per_replicate, round, target_len } => {
                let r = opts.replicates;
                let extensible = opts.method.is_extensible();
                // Fixed-size designs start afresh each round (a design is not extensible): a
                // new seed per round keeps rounds independent.
                let seed = if extensible { opts.seed } else { super::rng::hash_words(&[opts.seed, *round]) };
                let design_size = if extensible { (opts.max_n / r).max(*per_replicate) } else { *per_replicate };
                let points = PointSet::new(opts.method, dim, design_size, seed)?;
                *target_len = points.design_len().unwrap_or(*per_replicate);
                if !extensible {
                    sums.iter_mut().for_each(|v| v.iter_mut().for_each(|e| *e = Estimate::new()));
                    *done_per_replicate = 0;
                }
                for replicate in 0..r {
                    let mut at = *done_per_replicate;
                    while at < *target_len {
                        let count = (*target_len - at).min(batch);
                        batches.push(Batch { design_size, seed, replicate, start: at, count });
                        at += count;
                    }
                }
            }
        }
        self.pending = Some(batches.clone());
        Ok(Some(batches))
    }

    /// Take the round's results, one per batch in the order `next_round` gave them (each
    /// the estimates per output of f), and decide what comes next.
    pub fn absorb(&mut self, results: &[Vec<Estimate>]) -> McResult<()> {
        let Some(batches) = self.pending.take() else {
            return Err(McError::param("results", "no round is waiting for results (call next_round first)"));
        };
        if results.len() != batches.len() {
            let (got, want) = (results.len(), batches.len());
            self.pending = Some(batches);
            return Err(McError::param("results", format!("{got} batch results for a round of {want} batches")));
        }
        let outputs = match self.outputs {
            Some(k) => k,
            None => results.first().map_or(0, Vec::len),
        };
        let misfit = batches.iter().zip(results).find(|(b, e)| outputs == 0 || e.len() != outputs || e.iter().any(|e| e.count() != b.count));
        if let Some((b, e)) = misfit {
            let reason = format!("gave a batch {} estimates of {} points, expected {outputs} of {}", e.len(), e.first().map_or(0, Estimate::count), b.count);
            self.pending = Some(batches);
            return Err(McError::param("f", reason));
        }
        self.outputs = Some(outputs);
        self.evaluations += batches.iter().map(|b| b.count).sum::<u64>();
        let (opts, has_target, evaluations) = (&self.opts, self.has_target, self.evaluations);
        match &mut self.state {
            PlanState::Independent { estimates, done, goal } => {
                estimates.resize(outputs, Estimate::new());
                for e in results {
                    estimates.iter_mut().zip(e).for_each(|(a, b)| a.merge(b));
                }
                *done = *goal;
                let mut result = Integral {
                    estimates: estimates.clone(),
                    n: *done,
                    evaluations,
                    units: *done,
                    method: PointSetKind::Independent,
                    converged: None,
                    seconds: 0.0,
                };
                if !has_target {
                    self.result = Some(result);
                    return Ok(());
                }
                let met = target_met(&result, opts);
                if met || *done >= opts.max_n {
                    result.converged = Some(met);
                    self.result = Some(result);
                    return Ok(());
                }
                // Aim for the count the current variance says is needed (with 10% margin),
                // at least doubling the count we have and never past the maximum.
                *goal = next_goal(&result, opts, *done).min(opts.max_n);
            }
            PlanState::Rqmc { per_replicate, sums, done_per_replicate, round, target_len } => {
                let r = opts.replicates;
                let extensible = opts.method.is_extensible();
                sums.iter_mut().for_each(|v| v.resize(outputs, Estimate::new()));
                for (b, e) in batches.iter().zip(results) {
                    sums[b.replicate as usize].iter_mut().zip(e).for_each(|(a, b)| a.merge(b));
                }
                *done_per_replicate = *target_len;
                let estimates: Vec<Estimate> = (0..outputs)
                    .map(|c| {
                        let mut e = Estimate::new();
                        sums.iter().for_each(|rep| e.add(rep[c].mean()));
                        e
                    })
                    .collect();
                let mut result = Integral { estimates, n: *done_per_replicate * r, evaluations, units: r, method: opts.method, converged: None, seconds: 0.0 };
                if !has_target {
                    self.result = Some(result);
                    return Ok(());
                }
                let met = target_met(&result, opts);
                let next = (*per_replicate * 2).min(opts.max_n / r);
                // Extending a sequence re-uses its points; a fixed design starts afresh each round.
                let within_budget = if extensible { next * r <= opts.max_n } else { evaluations + next * r <= opts.max_n };
                if met || next <= *per_replicate || !within_budget {
                    result.converged = Some(met);
                    self.result = Some(result);
                    return Ok(());
                }
                *per_replicate = next;
                *round += 1;
            }
        }
        Ok(())
    }

    /// Whether the integration is done (`result` is ready).
    pub fn is_done(&self) -> bool {
        self.result.is_some()
    }

    /// The integral, once `next_round` has said None (`seconds` is left 0).
    pub fn result(&self) -> Option<&Integral> {
        self.result.as_ref()
    }

    pub fn into_result(self) -> McResult<Integral> {
        self.result.ok_or_else(|| McError::param("plan", "the integration is not finished: evaluate the rounds of next_round first"))
    }
}

/// The count at which the error target would be met if the variance stays as estimated.
fn next_goal(result: &Integral, opts: &Options, done: u64) -> u64 {
    let (abs, rel) = result.worst_errors();
    let mut ratio: f64 = 2.0;
    if let Some(t) = opts.target_abs_error {
        ratio = ratio.max((abs / t).powi(2) * 1.1);
    }
    if let Some(t) = opts.target_rel_error {
        ratio = ratio.max((rel / t).powi(2) * 1.1);
    }
    let ratio = if ratio.is_finite() { ratio.min(64.0) } else { 2.0 };
    ((done as f64) * ratio).ceil() as u64
}

/// The secondary estimator on given points x_i of the domain (the lecture's worked example):
/// (1/N) Σ f(x_i)/p(x_i) with p the density's pdf, or 1/|B| without one.
pub fn integrate_points(f: &mut dyn Integrand, domain: &[(f64, f64)], density: Option<&mut dyn Density>, points: &[f64]) -> McResult<Integral> {
    let start = Instant::now();
    let mut s = Sampler::new(f, domain, density)?;
    let dim = s.dim;
    if points.is_empty() || !points.len().is_multiple_of(dim) {
        return Err(McError::param("points", format!("need a non-empty array of shape (n, {dim}), got {} values", points.len())));
    }
    if let Some(i) = points.iter().position(|v| !v.is_finite()) {
        return Err(McError::param("points", format!("value {} at index {i} is not finite", points[i])));
    }
    let k = s.outputs;
    let values = s.eval_points(points)?;
    let estimates = batch_estimates(values, k, 1.0, None)?;
    let n = (points.len() / dim) as u64;
    Ok(Integral { estimates, n, evaluations: n, units: n, method: PointSetKind::Independent, converged: None, seconds: start.elapsed().as_secs_f64() })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mc::distribution::Analytic1D;
    use crate::mc::integrand::FnIntegrand;

    fn f5x4() -> FnIntegrand<impl FnMut(&[f64]) -> f64> {
        FnIntegrand::new(1, |x: &[f64]| 5.0 * x[0].powi(4))
    }

    #[test]
    fn lecture_running_estimates() {
        let samples = [0.86, 0.41, 0.02, 0.38];
        let expect = [2.74, 1.44, 0.96, 0.75];
        for k in 1..=4 {
            let r = integrate_points(&mut f5x4(), &[(0.0, 1.0)], None, &samples[..k]).unwrap();
            assert!((r.mean(0) - expect[k - 1]).abs() < 0.005, "k={k}: {}", r.mean(0));
        }
    }

    #[test]
    fn unbiased_with_error_sigma_over_root_n_for_every_point_set() {
        for method in [PointSetKind::Independent, PointSetKind::Stratified, PointSetKind::LatinHypercube, PointSetKind::Halton, PointSetKind::Sobol] {
            let mut means = Estimate::new();
            let mut reported = Estimate::new();
            for seed in 0..400 {
                let opts = Options { method, n: 1024, seed, ..Options::default() };
                let r = integrate(&mut f5x4(), &[(0.0, 1.0)], None, &opts).unwrap();
                means.add(r.mean(0));
                reported.add(r.std_error(0).powi(2));
            }
            assert!((means.mean() - 1.0).abs() < 4.0 * means.std_error(), "{method:?}: {}", means.mean());
            let ratio = reported.mean().sqrt() / means.std_dev();
            assert!((ratio - 1.0).abs() < 0.15, "{method:?}: reported/actual {ratio}");
        }
    }

    #[test]
    fn importance_sampling_with_p_proportional_to_f_is_exact() {
        let mut p = Analytic1D::power(4.0).unwrap();
        let opts = Options { n: 10_000, ..Options::default() };
        let r = integrate(&mut f5x4(), &[(0.0, 1.0)], Some(&mut p), &opts).unwrap();
        assert!((r.mean(0) - 1.0).abs() < 1e-13);
        assert!(r.std_error(0) < 1e-14);
    }

    #[test]
    fn target_errors_are_met_and_reported() {
        for method in [PointSetKind::Independent, PointSetKind::Sobol, PointSetKind::Stratified] {
            let opts = Options { method, n: 1000, target_rel_error: Some(1e-3), ..Options::default() };
            let r = integrate(&mut f5x4(), &[(0.0, 1.0)], None, &opts).unwrap();
            assert_eq!(r.converged, Some(true), "{method:?}");
            assert!(r.estimates[0].relative_error() <= 1e-3);
            assert!((r.mean(0) - 1.0).abs() < 4.0 * r.std_error(0));
        }
        let opts = Options { n: 100, target_abs_error: Some(1e-9), max_n: 10_000, ..Options::default() };
        let r = integrate(&mut f5x4(), &[(0.0, 1.0)], None, &opts).unwrap();
        assert_eq!(r.converged, Some(false));
        assert!(r.evaluations <= 10_000);
        let opts = Options { method: PointSetKind::Stratified, n: 128, target_abs_error: Some(1e-12), max_n: 20_000, ..Options::default() };
        let r = integrate(&mut f5x4(), &[(0.0, 1.0)], None, &opts).unwrap();
        assert_eq!(r.converged, Some(false));
        assert!(r.evaluations <= 20_000, "{}", r.evaluations);
    }

    #[test]
    fn deterministic_whatever_the_batch_size() {
        for method in [PointSetKind::Independent, PointSetKind::Sobol] {
            let a = integrate(&mut f5x4(), &[(0.0, 1.0)], None, &Options { method, n: 50_000, seed: 3, ..Options::default() }).unwrap();
            let b = integrate(&mut f5x4(), &[(0.0, 1.0)], None, &Options { method, n: 50_000, seed: 3, batch: 999, ..Options::default() }).unwrap();
            assert!((a.mean(0) - b.mean(0)).abs() <= 1e-14 * a.mean(0).abs(), "{method:?}");
        }
    }

    /// An integrand with its own points buffer, as the Python one has (the numpy array).
    struct InPlace {
        buf: Vec<f64>,
        vals: Vec<f64>,
        calls: usize,
    }
    fn g(x: &[f64]) -> f64 {
        if x[0] > 2.9 && x[1] > 1.0 {
            f64::NAN
        } else {
            x[0] * x[1].sin()
        }
    }
    impl Integrand for InPlace {
        fn dim(&self) -> usize {
            2
        }
        fn eval_batch(&mut self, _: &[f64], _: &mut [f64]) -> McResult<()> {
            unreachable!("the engine must use eval_in_place")
        }
        fn eval_in_place(&mut self, count: usize, fill: &mut dyn FnMut(&mut [f64]), take: &mut crate::mc::integrand::TakeBatch<'_>) -> Option<McResult<()>> {
            self.calls += 1;
            self.buf.resize(count * 2, f64::NAN);
            fill(&mut self.buf);
            self.vals = self.buf.chunks_exact(2).map(g).collect();
            Some(take(&self.buf, &self.vals))
        }
    }

    #[test]
    fn points_written_into_the_integrands_buffer_give_the_same_estimate() {
        let d = [(1.0, 3.0), (-1.0, 0.5)];
        for method in [PointSetKind::Independent, PointSetKind::Sobol, PointSetKind::Stratified] {
            let opts = Options { method, n: 20_000, seed: 7, batch: 3000, ..Options::default() };
            let mut own = InPlace { buf: Vec::new(), vals: Vec::new(), calls: 0 };
            let a = integrate(&mut own, &d, None, &opts).unwrap();
            let b = integrate(&mut FnIntegrand::new(2, g), &d, None, &opts).unwrap();
            assert!(own.calls >= 7, "{method:?}: {} calls", own.calls);
            assert_eq!(a.estimates, b.estimates, "{method:?}");
            assert_eq!((a.n, a.evaluations, a.units), (b.n, b.evaluations, b.units));
        }
        // A NaN is refused, naming the point it came from.
        let d = [(2.0, 3.0), (0.0, 2.0)];
        let mut own = InPlace { buf: Vec::new(), vals: Vec::new(), calls: 0 };
        match integrate(&mut own, &d, None, &Options { n: 10_000, ..Options::default() }) {
            Err(McError::NonFinite { point, value, .. }) => assert!(value.is_nan() && point[0] > 2.9 && point[1] > 1.0, "{point:?}"),
            other => panic!("expected NonFinite, got {other:?}"),
        }
    }

    #[test]
    fn one_pass_accumulation_matches_two_pass_add_all() {
        // Values far from zero with a small spread, in batches: the shifted one-pass sums
        // agree with Estimate::of of all of them to rounding.
        let f = |x: &[f64]| 1e8 + x[0];
        let opts = Options { n: 100_000, batch: 4096, ..Options::default() };
        let r = integrate(&mut FnIntegrand::new(1, f), &[(0.0, 1.0)], None, &opts).unwrap();
        let points = PointSet::new(PointSetKind::Independent, 1, opts.max_n, 0).unwrap();
        let mut u = vec![0.0; 100_000];
        points.fill(0, 0, &mut u);
        let exact = Estimate::of(&u.iter().map(|&x| f(&[x])).collect::<Vec<_>>());
        assert!((r.mean(0) - exact.mean()).abs() <= 2.0 * f64::EPSILON * 1e8);
        assert!((r.estimates[0].m2() / exact.m2() - 1.0).abs() < 1e-6, "{} vs {}", r.estimates[0].m2(), exact.m2());
    }

    /// The estimates' bits, for comparisons that a -0.0 or a last ulp would fail.
    fn bits(es: &[Estimate]) -> Vec<(u64, u64, u64)> {
        es.iter().map(|e| (e.count(), e.mean().to_bits(), e.m2().to_bits())).collect()
    }

    #[test]
    fn a_plan_evaluated_elsewhere_in_any_order_gives_the_same_bits() {
        // What integrate(..., client=) does: each batch by an evaluator of its own (here the
        // last batch first), its estimates sent as (count, mean, M2), merged by the plan in
        // its order, rounds decided by the plan, including target-error rounds.
        let d = [(1.0, 3.0), (-1.0, 0.5)];
        let f = |x: &[f64]| x[0] * x[1].sin() + 2.0;
        let cases = [
            (PointSetKind::Independent, Some(2e-3)),
            (PointSetKind::Sobol, Some(1e-7)),
            (PointSetKind::Stratified, Some(1e-5)),
            (PointSetKind::Halton, None),
            (PointSetKind::LatinHypercube, None),
            (PointSetKind::SobolLms, None),
        ];
        for (method, target) in cases {
            let opts = Options { method, n: 5000, seed: 9, batch: 700, target_rel_error: target, max_n: 1 << 19, ..Options::default() };
            let whole = integrate(&mut FnIntegrand::new(2, f), &d, None, &opts).unwrap();
            let mut plan = Plan::new(2, &opts).unwrap();
            let mut rounds = 0;
            while let Some(batches) = plan.next_round().unwrap() {
                let mut results = vec![Vec::new(); batches.len()];
                for (i, b) in batches.iter().enumerate().rev() {
                    let mut g = FnIntegrand::new(2, f);
                    let mut ev = BatchEvaluator::new(&mut g, &d, None, method).unwrap();
                    results[i] = ev.eval(b).unwrap().iter().map(|e| Estimate::from_parts(e.count(), e.mean(), e.m2())).collect();
                }
                plan.absorb(&results).unwrap();
                rounds += 1;
            }
            let split = plan.into_result().unwrap();
            assert_eq!(bits(&split.estimates), bits(&whole.estimates), "{method:?}");
            assert_eq!((split.n, split.evaluations, split.units, split.converged), (whole.n, whole.evaluations, whole.units, whole.converged), "{method:?}");
            assert!(target.is_none() || rounds > 1, "{method:?}: {rounds} round(s)");
        }
    }

    #[test]
    fn a_plan_refuses_results_that_do_not_fit_its_round() {
        let opts = Options { n: 1000, batch: 300, ..Options::default() };
        let mut plan = Plan::new(1, &opts).unwrap();
        assert!(plan.absorb(&[]).is_err(), "no round handed out yet");
        let round = plan.next_round().unwrap().unwrap();
        assert_eq!(round.iter().map(|b| (b.start, b.count)).collect::<Vec<_>>(), [(0, 300), (300, 300), (600, 300), (900, 100)]);
        assert_eq!(plan.next_round().unwrap().unwrap(), round, "asked again, the same round");
        let one = vec![Estimate::of(&[1.0; 300])];
        assert!(plan.absorb(&[one.clone(), one.clone()]).is_err());
        assert!(plan.absorb(&[one.clone(), one.clone(), one.clone(), one.clone()]).is_err(), "the last batch has 100 points");
        let last = vec![Estimate::of(&[1.0; 100])];
        plan.absorb(&[one.clone(), one.clone(), one, last]).unwrap();
        assert!(plan.next_round().unwrap().is_none());
        assert_eq!(plan.into_result().unwrap().mean(0), 1.0);
    }

    #[test]
    fn a_batch_whose_first_value_is_far_out_is_summed_again_about_its_mean() {
        let mut rng = crate::mc::rng::Pcg32::new(1, 2);
        let mut values: Vec<f64> = (0..10_000).map(|_| 1e3 + rng.next_f64()).collect();
        values[0] = 1e9;
        let e = batch_estimates(&values, 1, 1.0, None).unwrap();
        let exact = Estimate::of(&values);
        assert!((e[0].mean() / exact.mean() - 1.0).abs() < 1e-14);
        assert!((e[0].m2() / exact.m2() - 1.0).abs() < 1e-12, "{} vs {}", e[0].m2(), exact.m2());
    }

    #[test]
    fn bad_input_is_an_error_naming_the_parameter() {
        let name = |r: McResult<Integral>| match r {
            Err(McError::InvalidParameter { name, .. }) => name,
            other => panic!("expected an invalid parameter, got {other:?}"),
        };
        let d = [(0.0, 1.0)];
        assert_eq!(name(integrate(&mut f5x4(), &d, None, &Options { n: 0, ..Options::default() })), "n");
        assert_eq!(name(integrate(&mut f5x4(), &[], None, &Options::default())), "domain");
        assert_eq!(name(integrate(&mut f5x4(), &[(1.0, 0.0)], None, &Options::default())), "domain");
        assert_eq!(name(integrate(&mut f5x4(), &[(0.0, 1.0); 2], None, &Options::default())), "domain");
        assert_eq!(name(integrate(&mut f5x4(), &d, None, &Options { method: PointSetKind::Sobol, replicates: 1, ..Options::default() })), "replicates");
        assert_eq!(name(integrate(&mut f5x4(), &d, None, &Options { target_rel_error: Some(-1.0), ..Options::default() })), "target_rel_error");
        let mut nan = FnIntegrand::new(1, |x: &[f64]| if x[0] > 0.5 { f64::NAN } else { 1.0 });
        assert!(matches!(integrate(&mut nan, &d, None, &Options::default()), Err(McError::NonFinite { .. })));
        assert_eq!(name(integrate_points(&mut f5x4(), &d, None, &[])), "points");
    }
}
