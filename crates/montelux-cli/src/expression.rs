//! A user's integrand typed on the command line, e.g. `5*x^4` or `sin(x0)*x1`: parsed by
//! `exmex` (f64 arithmetic, + − * / ^, sin, cos, exp, ln, sqrt, abs, PI, …). Variables are
//! x, y, z (dimensions 0, 1, 2) or x0 … x9; evaluated in parallel over a batch.

use anyhow::{bail, Context, Result};
use exmex::{Express, FlatEx};
use rayon::prelude::*;

use montelux::mc::error::{McError, McResult};
use montelux::mc::integrand::Integrand;

pub struct Expression {
    source: String,
    flat: FlatEx<f64>,
    /// For each variable of the parsed expression (exmex orders them alphabetically), the
    /// dimension it reads.
    var_dims: Vec<usize>,
    dim: usize,
}

fn dimension_of(name: &str) -> Option<usize> {
    match name {
        "x" => Some(0),
        "y" => Some(1),
        "z" => Some(2),
        _ => name.strip_prefix('x').and_then(|d| d.parse::<usize>().ok()).filter(|&d| d <= 9),
    }
}

impl Expression {
    /// Parse `source`; `dim` (from --domain) if given, else the highest dimension it reads.
    pub fn parse(source: &str, dim: Option<usize>) -> Result<Expression> {
        let flat = exmex::parse::<f64>(source).map_err(|e| anyhow::anyhow!("{e}")).with_context(|| format!("cannot parse the integrand `{source}`"))?;
        let names = flat.var_names().to_vec();
        let mut var_dims = Vec::with_capacity(names.len());
        for n in &names {
            match dimension_of(n) {
                Some(d) => var_dims.push(d),
                None => bail!("unknown variable `{n}` in `{source}`: use x, y, z or x0 … x9"),
            }
        }
        let uses_xyz = names.iter().any(|n| matches!(n.as_str(), "x" | "y" | "z"));
        let uses_indexed = names.iter().any(|n| n.len() > 1);
        if uses_xyz && uses_indexed {
            bail!("`{source}` mixes x, y, z with x0 … x9: use one naming");
        }
        let needed = var_dims.iter().map(|d| d + 1).max().unwrap_or(1);
        let dim = match dim {
            Some(d) if d < needed => bail!("`{source}` reads dimension {} but the domain has only {d} axes", needed - 1),
            Some(d) => d,
            None => needed,
        };
        Ok(Expression { source: source.to_string(), flat, var_dims, dim })
    }

    pub fn dim(&self) -> usize {
        self.dim
    }

    pub fn eval_point(&self, x: &[f64]) -> McResult<f64> {
        let mut vars = [0.0; 10];
        for (slot, &d) in self.var_dims.iter().enumerate() {
            vars[slot] = x[d];
        }
        self.flat.eval(&vars[..self.var_dims.len()]).map_err(|e| McError::Callback(format!("evaluating `{}`: {e}", self.source)))
    }
}

/// The value of a constant expression such as `PI`, `2*PI` or `-PI/2` (a domain bound).
pub fn constant(source: &str) -> Result<f64> {
    if let Ok(v) = source.trim().parse::<f64>() {
        if v.is_finite() {
            return Ok(v);
        }
    }
    let flat = exmex::parse::<f64>(source).map_err(|e| anyhow::anyhow!("{e}")).with_context(|| format!("`{source}` is not a number or constant expression"))?;
    if let Some(v) = flat.var_names().first() {
        bail!("`{source}` is not a constant: it reads the variable `{v}` (constants such as PI are allowed)");
    }
    let v = flat.eval(&[]).map_err(|e| anyhow::anyhow!("cannot evaluate `{source}`: {e}"))?;
    if !v.is_finite() {
        bail!("`{source}` is {v}, not a finite number");
    }
    Ok(v)
}

/// An integrand that reports the evaluations made so far (for a progress line).
pub struct Counted<'a, F: Integrand> {
    pub inner: F,
    pub on_batch: &'a mut (dyn FnMut(u64) + Send),
    pub evaluations: u64,
}

impl<F: Integrand> Integrand for Counted<'_, F> {
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    fn outputs(&self) -> usize {
        self.inner.outputs()
    }
    fn eval_batch(&mut self, points: &[f64], out: &mut [f64]) -> McResult<()> {
        self.inner.eval_batch(points, out)?;
        self.evaluations += (points.len() / self.inner.dim().max(1)) as u64;
        (self.on_batch)(self.evaluations);
        Ok(())
    }
}

impl Integrand for Expression {
    fn dim(&self) -> usize {
        self.dim
    }
    fn eval_batch(&mut self, points: &[f64], out: &mut [f64]) -> McResult<()> {
        let dim = self.dim;
        let this = &*self;
        out.par_chunks_mut(4096).zip(points.par_chunks(4096 * dim)).try_for_each(|(o, p)| {
            for (y, x) in o.iter_mut().zip(p.chunks_exact(dim)) {
                *y = this.eval_point(x)?;
            }
            Ok(())
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variables_map_to_dimensions() {
        let e = Expression::parse("5*x^4", None).unwrap();
        assert_eq!(e.dim(), 1);
        assert!((e.eval_point(&[0.5]).unwrap() - 5.0 / 16.0).abs() < 1e-15);
        let e = Expression::parse("z*x", None).unwrap();
        assert_eq!(e.dim(), 3);
        assert_eq!(e.eval_point(&[2.0, 7.0, 3.0]).unwrap(), 6.0);
        let e = Expression::parse("x3 - x0", Some(5)).unwrap();
        assert_eq!(e.dim(), 5);
        assert_eq!(e.eval_point(&[1.0, 0.0, 0.0, 4.0, 0.0]).unwrap(), 3.0);
        assert_eq!(Expression::parse("1/2", None).unwrap().eval_point(&[0.0]).unwrap(), 0.5);
    }

    #[test]
    fn constants() {
        assert_eq!(constant("PI").unwrap(), std::f64::consts::PI);
        assert_eq!(constant("-PI/2").unwrap(), -std::f64::consts::FRAC_PI_2);
        assert_eq!(constant(" 3.5 ").unwrap(), 3.5);
        assert_eq!(constant("-1e3").unwrap(), -1000.0);
        assert!(constant("x").unwrap_err().to_string().contains("variable `x`"));
        assert!(constant("1/0").is_err() && constant("abc(").is_err());
    }

    #[test]
    fn bad_expressions_are_errors() {
        assert!(Expression::parse("5*w", None).is_err());
        assert!(Expression::parse("5*(x", None).is_err());
        assert!(Expression::parse("x*x0", None).is_err());
        assert!(Expression::parse("z", Some(2)).is_err());
    }
}
