//! Python bindings of sailcycler (module `sailcycler._sailcycler`; the package `sailcycler`
//! wraps it with numpy arrays and a pygmo problem).
//!
//! Every error of the library becomes a Python `ValueError` carrying its message (the field,
//! the value and the allowed range); nothing here panics on bad input.

use nalgebra::{SVector, Vector6};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use sailcycler::chain::hessian::ChainHessian;
use sailcycler::config::WarmStart;
use sailcycler::leg::hessian::{LegHessian, LegIndex};
use sailcycler::leg::{mismatch, LegInput, LegJacobian, LegShape};
use sailcycler::propagate::Tolerances;
use sailcycler::{Executor, SolveOptions};

/// A library error as a Python `ValueError`.
fn py_err(e: sailcycler::Error) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// Refuse a vector whose length is not `n`, naming it.
fn check_len(name: &str, v: &[f64], n: usize) -> PyResult<()> {
    if v.len() != n {
        return Err(PyValueError::new_err(format!(
            "{name} has {} values: allowed exactly {n}",
            v.len()
        )));
    }
    if let Some(bad) = v.iter().find(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "{name} contains {bad}: allowed finite numbers"
        )));
    }
    Ok(())
}

/// A minimum-β problem (`sailcycler::Problem`) and its NLP: bounds, objective, constraints,
/// sparse Jacobian and the Hessian of Σ λ_r g_r, in the chain's non-dimensional variables.
#[pyclass(module = "sailcycler._sailcycler")]
struct Problem {
    inner: sailcycler::Problem,
    hessian: Option<ChainHessian>,
}

#[pymethods]
impl Problem {
    /// The problem of a TOML text.
    #[staticmethod]
    fn from_toml_text(text: &str) -> PyResult<Self> {
        Ok(Self {
            inner: sailcycler::Problem::from_toml(text).map_err(py_err)?,
            hessian: None,
        })
    }

    /// Solve by the seeded multi-start in this process; returns the JSON text of
    /// `{"report": solution.json, "best": index, "trials": [...]}`.
    #[pyo3(signature = (trials=None, seed=None, warm_start=None))]
    fn solve_json(
        &self,
        py: Python<'_>,
        trials: Option<usize>,
        seed: Option<u64>,
        warm_start: Option<String>,
    ) -> PyResult<String> {
        let warm_start = warm_start
            .map(|w| w.parse::<WarmStart>())
            .transpose()
            .map_err(py_err)?;
        let opts = SolveOptions {
            trials,
            seed,
            warm_start,
            executor: Executor::Threads,
            ..SolveOptions::default()
        };
        let solution = py
            .allow_threads(|| self.inner.solve(&opts))
            .map_err(py_err)?;
        let trials: Vec<serde_json::Value> = solution
            .multi_start
            .trials
            .iter()
            .map(|t| {
                serde_json::json!({
                    "trial": t.trial, "status": t.status, "stop": t.stop.name(),
                    "converged": t.converged, "beta": t.beta, "iterations": t.iterations,
                    "rounds": t.rounds, "wall_time_s": t.wall_time_s,
                    "max_violation": t.validation.as_ref().map(|v| v.max_violation),
                    "feasible": t.is_feasible(),
                })
            })
            .collect();
        let out = serde_json::json!({
            "report": solution.report, "best": solution.best, "trials": trials,
        });
        Ok(out.to_string())
    }

    /// Number of variables.
    #[getter]
    fn n(&self) -> usize {
        self.inner.chain().layout().len()
    }

    /// Number of constraints.
    #[getter]
    fn m(&self) -> usize {
        self.inner.chain().rows().len()
    }

    /// `(lower, upper)` bounds of the variables.
    fn x_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        self.inner.chain().variable_bounds()
    }

    /// `(lower, upper)` bounds of the constraints (equal for equalities; ±inf when absent).
    fn g_bounds(&self) -> (Vec<f64>, Vec<f64>) {
        self.inner.chain().constraint_bounds()
    }

    /// The objective (β, or with separate sails their objective) — linear in `x`.
    fn objective(&self, x: Vec<f64>) -> PyResult<f64> {
        check_len("x", &x, self.n())?;
        Ok(self.inner.chain().objective(&x))
    }

    /// The objective's gradient (dense).
    fn gradient(&self) -> Vec<f64> {
        let mut g = vec![0.0; self.n()];
        for (slot, c) in self.inner.chain().objective_terms() {
            g[slot] += c;
        }
        g
    }

    /// The constraint values at `x`.
    fn constraints(&self, py: Python<'_>, x: Vec<f64>) -> PyResult<Vec<f64>> {
        check_len("x", &x, self.n())?;
        let chain = self.inner.chain();
        py.allow_threads(|| chain.constraints(&x, &chain.tol))
            .map_err(py_err)
    }

    /// `(rows, cols)` of the Jacobian's structural non-zeros.
    fn jacobian_structure(&self) -> (Vec<usize>, Vec<usize>) {
        self.inner.chain().jacobian_structure().into_iter().unzip()
    }

    /// The Jacobian's values at `x`, in the order of `jacobian_structure` (analytic).
    fn jacobian(&self, py: Python<'_>, x: Vec<f64>) -> PyResult<Vec<f64>> {
        check_len("x", &x, self.n())?;
        let chain = self.inner.chain();
        py.allow_threads(|| {
            let mut vals = vec![0.0; chain.jacobian_structure().len()];
            chain.jacobian_values(&x, &mut vals, &mut Vec::new())?;
            Ok(vals)
        })
        .map_err(py_err)
    }

    /// `(rows, cols)` of the lower triangle of the Hessian of the Lagrangian.
    fn hessian_structure(&mut self) -> (Vec<usize>, Vec<usize>) {
        self.chain_hessian().structure().iter().copied().unzip()
    }

    /// The entries of `Σ_r λ_r ∇²g_r(x)` (the objective is linear) in the order of
    /// `hessian_structure` (exact second-order sensitivities).
    fn hessian_lagrangian(&mut self, x: Vec<f64>, weights: Vec<f64>) -> PyResult<Vec<f64>> {
        check_len("x", &x, self.n())?;
        check_len("weights", &weights, self.m())?;
        self.chain_hessian().values(&x, &weights).map_err(py_err)
    }
}

impl Problem {
    fn chain_hessian(&mut self) -> &mut ChainHessian {
        let (chain, tol) = (self.inner.chain(), self.inner.config().integrator.tol);
        self.hessian
            .get_or_insert_with(|| ChainHessian::new(chain, tol))
    }
}

/// One ZOH_α leg in non-dimensional units (1 AU, μ = 1): boundary states `x0`, `x1`
/// (position, velocity), grid times `t_0 … t_n`, per segment `(cone, clock)` [rad] and the
/// lightness number β. Its inputs are ordered `w = (x0, x1, t_0 … t_n, (a_i, c_i)_i, β)`.
#[pyclass(module = "sailcycler._sailcycler")]
struct Leg {
    shape: LegShape,
    x0: Vector6<f64>,
    x1: Vector6<f64>,
    times: Vec<f64>,
    controls: Vec<[f64; 2]>,
    beta: f64,
    tol: Tolerances,
}

#[pymethods]
impl Leg {
    #[new]
    #[pyo3(signature = (x0, x1, times, controls, beta, cut=0.5, tol=1e-12))]
    fn new(
        x0: Vec<f64>,
        x1: Vec<f64>,
        times: Vec<f64>,
        controls: Vec<(f64, f64)>,
        beta: f64,
        cut: f64,
        tol: f64,
    ) -> PyResult<Self> {
        check_len("x0", &x0, 6)?;
        check_len("x1", &x1, 6)?;
        check_len("times", &times, controls.len() + 1)?;
        if !(beta.is_finite() && beta >= 0.0) {
            return Err(PyValueError::new_err(format!(
                "beta = {beta}: allowed a finite number >= 0"
            )));
        }
        if !(tol.is_finite() && tol > 0.0 && tol < 1e-3) {
            return Err(PyValueError::new_err(format!(
                "tol = {tol}: allowed 0 < tol < 1e-3"
            )));
        }
        let shape = LegShape::new(controls.len(), cut).map_err(py_err)?;
        Ok(Self {
            shape,
            x0: Vector6::from_column_slice(&x0),
            x1: Vector6::from_column_slice(&x1),
            times,
            controls: controls.into_iter().map(|(a, c)| [a, c]).collect(),
            beta,
            tol: Tolerances::new(tol),
        })
    }

    /// Number of leg inputs `w`.
    #[getter]
    fn n_inputs(&self) -> usize {
        LegIndex::new(self.shape.n_seg).len()
    }

    /// The mismatch `mc = x_bck − x_fwd` (6 values).
    fn mismatch(&self, py: Python<'_>) -> PyResult<Vec<f64>> {
        py.allow_threads(|| mismatch(&self.shape, &self.input(), &self.tol))
            .map(|m| m.iter().copied().collect())
            .map_err(py_err)
    }

    /// `∂mc/∂w`, 6 rows of `n_inputs` values (analytic).
    fn jacobian(&self, py: Python<'_>) -> PyResult<Vec<Vec<f64>>> {
        py.allow_threads(|| {
            let mut j = LegJacobian::default();
            j.evaluate(&self.shape, &self.input(), &self.tol)?;
            let n = self.shape.n_seg;
            let ix = LegIndex::new(n);
            let mut rows = vec![vec![0.0; ix.len()]; 6];
            for (r, row) in rows.iter_mut().enumerate() {
                for d in 0..6 {
                    row[ix.x0(d)] = j.d_x0[(r, d)];
                    row[ix.x1(d)] = j.d_x1[(r, d)];
                }
                for (i, dt) in j.d_times.iter().enumerate() {
                    row[ix.time(i)] = dt[r];
                }
                for (i, dc) in j.d_controls.iter().enumerate() {
                    row[ix.cone(i)] = dc[(r, 0)];
                    row[ix.clock(i)] = dc[(r, 1)];
                }
                row[ix.beta()] = j.d_beta[r];
            }
            Ok(rows)
        })
        .map_err(py_err)
    }

    /// `∇²_w (λᵀ mc)` for the 6 weights `λ`: `n_inputs` rows of `n_inputs` values (exact
    /// second-order sensitivities).
    fn hessian_lagrangian(&self, py: Python<'_>, weights: Vec<f64>) -> PyResult<Vec<Vec<f64>>> {
        check_len("weights", &weights, 6)?;
        let lambda: SVector<f64, 6> = Vector6::from_column_slice(&weights);
        py.allow_threads(|| {
            let mut h = LegHessian::default();
            h.evaluate(&self.shape, &self.input(), &lambda, &self.tol)?;
            let p = h.hessian.nrows();
            Ok((0..p)
                .map(|a| (0..p).map(|b| h.hessian[(a, b)]).collect())
                .collect())
        })
        .map_err(py_err)
    }
}

impl Leg {
    fn input(&self) -> LegInput<'_, f64> {
        LegInput {
            x0: self.x0,
            x1: self.x1,
            times: &self.times,
            controls: &self.controls,
            beta: self.beta,
        }
    }
}

/// The compiled core of the `sailcycler` package.
#[pymodule]
fn _sailcycler(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Problem>()?;
    m.add_class::<Leg>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
