//! The tabulated and analytic distributions as importance-sampling densities for
//! `integrate`: x = P⁻¹(u) by inverse CDF, weighted by 1/p(x).

use glam::DVec2;

use super::distribution::{Analytic1D, Piecewise1D, Piecewise2D};
use super::error::McResult;
use super::integrate::Density;

impl Density for Piecewise1D {
    fn dim(&self) -> usize {
        1
    }
    fn sample_batch(&mut self, u: &[f64], x: &mut [f64], pdf: &mut [f64]) -> McResult<()> {
        for ((ui, xi), pi) in u.iter().zip(x.iter_mut()).zip(pdf.iter_mut()) {
            let (v, p, _) = self.sample(*ui);
            *xi = v;
            *pi = p;
        }
        Ok(())
    }
    fn pdf_batch(&mut self, x: &[f64], pdf: &mut [f64]) -> McResult<()> {
        x.iter().zip(pdf.iter_mut()).for_each(|(xi, pi)| *pi = self.pdf(*xi));
        Ok(())
    }
}

impl Density for Piecewise2D {
    fn dim(&self) -> usize {
        2
    }
    fn sample_batch(&mut self, u: &[f64], x: &mut [f64], pdf: &mut [f64]) -> McResult<()> {
        for ((ui, xi), pi) in u.chunks_exact(2).zip(x.chunks_exact_mut(2)).zip(pdf.iter_mut()) {
            let (v, p) = self.sample(DVec2::new(ui[0], ui[1]));
            xi[0] = v.x;
            xi[1] = v.y;
            *pi = p;
        }
        Ok(())
    }
    fn pdf_batch(&mut self, x: &[f64], pdf: &mut [f64]) -> McResult<()> {
        x.chunks_exact(2).zip(pdf.iter_mut()).for_each(|(xi, pi)| *pi = self.pdf(DVec2::new(xi[0], xi[1])));
        Ok(())
    }
}

impl Density for Analytic1D {
    fn dim(&self) -> usize {
        1
    }
    fn sample_batch(&mut self, u: &[f64], x: &mut [f64], pdf: &mut [f64]) -> McResult<()> {
        for ((ui, xi), pi) in u.iter().zip(x.iter_mut()).zip(pdf.iter_mut()) {
            *xi = self.sample(*ui);
            *pi = self.pdf(*xi);
        }
        Ok(())
    }
    fn pdf_batch(&mut self, x: &[f64], pdf: &mut [f64]) -> McResult<()> {
        x.iter().zip(pdf.iter_mut()).for_each(|(xi, pi)| *pi = self.pdf(*xi));
        Ok(())
    }
}
