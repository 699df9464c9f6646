//! `kinrel.ErrorModel`: a study's pose-error model at one pose as a function of its uncertain
//! inputs (file units in and out), batched in Rust with the GIL released; `kinrel.Marginal`:
//! each input's distribution as kinrel's probabilistic methods sample it.

use kinrel::analysis::reliability::Pose;
use kinrel::analysis::scenario::Scenario;
use kinrel::propagation::{PointModel, PoseErrorModel};
use kinrel::reliability::event::SampleFuzzyAs;
use kinrel::se3::Twist;
use kinrel::uncertainty::distribution::Distribution;
use kinrel::units::{Dimension, Units};
use numpy::PyArrayMethods;
use pyo3::prelude::*;
use pyo3::types::PyList;
use rayon::prelude::*;

use crate::convert::{array, float_array, unravel, vector};
use crate::{InputError, OrPy};

/// Samples per parallel task of [`ErrorModel::evaluate`].
const CHUNK: usize = 2048;

/// Rows converted and evaluated at a time within a task (a multiple of the model's lanes).
const BLOCK: usize = 64;

/// The pose-error model of a study at one pose: `δp = [δr; δt] = f(x)` for the vector `x` of
/// the study's uncertain inputs (kinrel's `PoseErrorModel`, the function every method of the
/// library evaluates). Inputs and outputs are in the study's file units: lengths in its length
/// unit, angles (joint errors, clearance angles, `δr`) in its angle unit.
#[pyclass(module = "kinrel", name = "ErrorModel", frozen)]
pub struct ErrorModel {
    scenario: Scenario,
    model: PointModel,
    units: Units,
    angle_input: Vec<bool>,
    pose: Pose,
}

impl ErrorModel {
    /// The model `model` of `scenario` at `pose`.
    pub fn new(scenario: Scenario, model: PointModel, pose: &Pose) -> Self {
        let units = scenario.chain().units;
        let angle_input = scenario.parameters().iter().map(|p| p.dimension == Dimension::Angle).collect();
        Self { scenario, model, units, angle_input, pose: pose.clone() }
    }

    fn to_internal(&self, k: usize, v: f64) -> f64 {
        if self.angle_input[k] { self.units.angle.to_rad(v) } else { v }
    }

    fn to_file(&self, k: usize, v: f64) -> f64 {
        if self.angle_input[k] { self.units.angle.from_rad(v) } else { v }
    }

    /// `δp` in file units (as `kinrel error` reports `dp`).
    fn twist_to_file(&self, dp: &Twist, out: &mut [f64]) {
        let a = self.units.angle;
        out[0] = a.from_rad(dp[0]);
        out[1] = a.from_rad(dp[1]);
        out[2] = a.from_rad(dp[2]);
        out[3] = dp[3];
        out[4] = dp[4];
        out[5] = dp[5];
    }
}

#[pymethods]
impl ErrorModel {
    /// The inputs' names, the columns of `evaluate`'s `X` (as `kinrel error` names them).
    #[getter]
    fn input_names(&self) -> Vec<String> {
        self.scenario.parameters().iter().map(|p| p.name.clone()).collect()
    }

    /// The number of inputs.
    #[getter]
    fn dim(&self) -> usize {
        self.model.dim()
    }

    /// "exact" or "linear".
    #[getter]
    fn kind(&self) -> &'static str {
        match self.model.kind() {
            kinrel::propagation::ModelKind::Exact => "exact",
            kinrel::propagation::ModelKind::Linear => "linear",
        }
    }

    /// The inputs' nominal values (file units): the mean of a normal, the mode of a
    /// triangular, … (`kinrel error`'s `inputs[].nominal`).
    #[getter]
    fn nominal<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v: Vec<f64> =
            self.scenario.parameters().iter().enumerate().map(|(k, p)| self.to_file(k, p.value.nominal())).collect();
        let n = v.len();
        array(py, v, &[n])
    }

    /// The configuration of the pose (file units); None for a parallel manipulator.
    #[getter]
    fn q<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.pose
            .q
            .as_ref()
            .map(|q| {
                let v = self.scenario.chain().q_to_file(q);
                let n = v.len();
                array(py, v, &[n])
            })
            .transpose()
    }

    /// The nominal end-effector (platform) position, length unit.
    #[getter]
    fn position<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let p = self.pose.position;
        array(py, vec![p.x, p.y, p.z], &[3])
    }

    /// The length unit of the model's inputs and outputs.
    #[getter]
    fn length_unit(&self) -> &'static str {
        self.units.length.symbol()
    }

    /// The angle unit of the model's inputs and outputs.
    #[getter]
    fn angle_unit(&self) -> &'static str {
        self.units.angle.symbol()
    }

    /// The linear map `∂δp/∂x` at the nominal inputs: 6 × n, rows `[δr; δt]`, file units
    /// (the linear model's adjoint columns, fuzzy paper Eqs. 6–9; the exact model's
    /// derivative, equal to them at the nominal inputs).
    fn linear_map<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let params = self.scenario.parameters();
        let x: Vec<f64> = params.iter().map(|p| p.value.nominal()).collect();
        let scales: Vec<f64> = params.iter().map(|p| p.value.scale()).collect();
        let j = self.model.input_jacobian(&x, &scales);
        let n = j.ncols();
        let mut out = vec![0.0; 6 * n];
        for c in 0..n {
            // d(file row)/d(file column) = row factor / column factor
            let col_factor = self.to_file(c, 1.0);
            let mut col = [0.0; 6];
            self.twist_to_file(&j.column(c).into_owned(), &mut col);
            for r in 0..6 {
                out[r * n + c] = col[r] / col_factor;
            }
        }
        array(py, out, &[6, n])
    }

    /// The pose errors of a batch of inputs: `X` (n × dim, float64, file units, one sample a
    /// row in the order of `input_names`) → n × 6 pose errors `[δr; δt]` (file units).
    ///
    /// The whole batch runs in Rust, in parallel, with the GIL released. A wrong shape, a dtype
    /// other than float64, or a NaN or infinity in `X` raises (InputError, TypeError).
    #[allow(non_snake_case)]
    fn evaluate<'py>(&self, py: Python<'py>, X: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (arr, shape) = float_array(X, "X")?;
        let dim = self.model.dim();
        if shape.len() != 2 || shape[1] != dim {
            let hint = if shape.len() == 1 && shape[0] == dim { " (one sample: X.reshape(1, -1))" } else { "" };
            return Err(InputError::new_err(format!(
                "X must have shape (n, {dim}) — one sample a row, columns {:?} — got {shape:?}{hint}",
                self.input_names()
            )));
        }
        let n = shape[0];
        let a = arr.cast::<numpy::PyArray2<f64>>()?;
        let ro = a.readonly();
        let owned;
        let xs: &[f64] = if let Ok(s) = ro.as_slice() {
            s
        } else {
            owned = ro.as_array().iter().copied().collect::<Vec<f64>>();
            &owned
        };
        let out = py.detach(|| -> Result<Vec<f64>, usize> {
            let mut out = vec![0.0; n * 6];
            // Each task converts its rows to internal units, checking them (the first bad value
            // of the batch is reported), then evaluates them in one batch.
            let bad = out
                .par_chunks_mut(CHUNK * 6)
                .enumerate()
                .filter_map(|(c, o)| {
                    let m = o.len() / 6;
                    let rows = &xs[c * CHUNK * dim..(c * CHUNK + m) * dim];
                    if let Some(i) = rows.iter().position(|v| !v.is_finite()) {
                        return Some(c * CHUNK * dim + i);
                    }
                    // blocks of BLOCK rows: the converted inputs and the twists stay in cache
                    let mut x = vec![0.0; BLOCK * dim];
                    let mut dp = [Twist::zeros(); BLOCK];
                    for (b0, o) in o.chunks_mut(BLOCK * 6).enumerate() {
                        let b = o.len() / 6;
                        if dim == 0 {
                            dp[..b].fill(self.model.pose_error(&[]));
                        } else {
                            let block = &rows[b0 * BLOCK * dim..(b0 * BLOCK + b) * dim];
                            for (xr, r) in x.chunks_exact_mut(dim).zip(block.chunks_exact(dim)) {
                                for ((v, &r), &angle) in xr.iter_mut().zip(r).zip(&self.angle_input) {
                                    *v = if angle { self.units.angle.to_rad(r) } else { r };
                                }
                            }
                            self.model.pose_error_batch(&x[..b * dim], &mut dp[..b]);
                        }
                        for (t, row) in dp[..b].iter().zip(o.chunks_exact_mut(6)) {
                            self.twist_to_file(t, row);
                        }
                    }
                    None
                })
                .min();
            match bad {
                Some(i) => Err(i),
                None => Ok(out),
            }
        });
        match out {
            Ok(v) => array(py, v, &[n, 6]),
            Err(i) => {
                let idx = unravel(i, &[n, dim]);
                Err(InputError::new_err(format!(
                    "X[{}, {}] (input `{}`) is {}: every input must be a finite number",
                    idx[0],
                    idx[1],
                    self.scenario.parameters()[idx[1]].name,
                    xs[i]
                )))
            }
        }
    }

    /// The pose error of one input vector `x` (dim numbers, file units) → 6 numbers.
    fn pose_error<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let v = vector(x, "x", Some(self.model.dim()))?;
        let xi: Vec<f64> = v.iter().enumerate().map(|(k, &v)| self.to_internal(k, v)).collect();
        let mut out = vec![0.0; 6];
        self.twist_to_file(&self.model.pose_error(&xi), &mut out);
        array(py, out, &[6])
    }

    /// Each input's distribution as kinrel's probabilistic methods sample it (a fuzzy input as
    /// its triangular/trapezoidal distribution, or uniform on its support with
    /// `sample_fuzzy_as="uniform"`), file units: a list of `Marginal`, in the order of
    /// `input_names`.
    #[pyo3(signature = (sample_fuzzy_as = "triangular"))]
    fn distributions<'py>(&self, py: Python<'py>, sample_fuzzy_as: &str) -> PyResult<Bound<'py, PyList>> {
        let fa: SampleFuzzyAs = sample_fuzzy_as.parse().or_py()?;
        let marginals = self.scenario.marginals(fa).or_py()?;
        let out = PyList::empty(py);
        for (k, (d, p)) in marginals.iter().zip(self.scenario.parameters()).enumerate() {
            out.append(Marginal {
                name: p.name.clone(),
                dist: d.clone(),
                angle: self.angle_input[k].then_some(self.units.angle),
            })?;
        }
        Ok(out)
    }

    fn __repr__(&self) -> String {
        format!("ErrorModel(kind={:?}, inputs={})", self.kind(), self.model.dim())
    }
}

/// One input's distribution (file units), for feeding other tools the same marginals.
#[pyclass(module = "kinrel", name = "Marginal", frozen)]
pub struct Marginal {
    name: String,
    dist: Distribution,
    /// The angle unit of an angle input (None for a length).
    angle: Option<kinrel::units::AngleUnit>,
}

impl Marginal {
    fn to_file(&self, v: f64) -> f64 {
        self.angle.map_or(v, |a| a.from_rad(v))
    }
    fn to_internal(&self, v: f64) -> f64 {
        self.angle.map_or(v, |a| a.to_rad(v))
    }
    /// d(internal)/d(file): the density's factor.
    fn jac(&self) -> f64 {
        self.angle.map_or(1.0, |a| a.to_rad(1.0))
    }

    fn map<'py>(x: &Bound<'py, PyAny>, f: impl Fn(f64) -> f64) -> PyResult<Bound<'py, PyAny>> {
        let py = x.py();
        let (arr, shape) = float_array(x, "x")?;
        let a = arr.cast::<numpy::PyArrayDyn<f64>>()?;
        let v: Vec<f64> = a.readonly().as_array().iter().map(|&v| f(v)).collect();
        if shape.is_empty() {
            return Ok(v[0].into_pyobject(py)?.into_any());
        }
        array(py, v, &shape)
    }
}

#[pymethods]
impl Marginal {
    /// The input's name.
    #[getter]
    fn name(&self) -> String {
        self.name.clone()
    }

    /// The family: "normal", "uniform", "triangular", "trapezoidal", "truncated-normal",
    /// "johnson", … (kinrel's `Distribution::name`).
    #[getter]
    fn family(&self) -> &'static str {
        self.dist.name()
    }

    /// Mean, file units.
    #[getter]
    fn mean(&self) -> f64 {
        self.to_file(self.dist.mean())
    }

    /// Standard deviation, file units.
    #[getter]
    fn std(&self) -> f64 {
        self.to_file(self.dist.std())
    }

    /// The support `(lo, hi)`, file units (infinite for a normal).
    #[getter]
    fn support(&self) -> (f64, f64) {
        let (lo, hi) = self.dist.support();
        (self.to_file(lo), self.to_file(hi))
    }

    /// The quantile function (inverse cdf) at probabilities `p` (a number or an array; NaN
    /// outside [0, 1], as numpy's and scipy's quantiles give).
    fn ppf<'py>(&self, p: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        Self::map(p, |u| if (0.0..=1.0).contains(&u) { self.to_file(self.dist.quantile(u)) } else { f64::NAN })
    }

    /// The cumulative distribution function at `x` (file units).
    fn cdf<'py>(&self, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        Self::map(x, |v| self.dist.cdf(self.to_internal(v)))
    }

    /// The density at `x` (file units, per file unit).
    fn pdf<'py>(&self, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let j = self.jac();
        Self::map(x, |v| self.dist.pdf(self.to_internal(v)) * j)
    }

    /// `n` pseudo-random samples (file units) from stream `stream` of `seed` (kinrel's
    /// xoshiro streams, `random::Stream`): the same seed gives the same samples.
    #[pyo3(signature = (n, seed = 0, stream = 0))]
    fn sample<'py>(&self, py: Python<'py>, n: usize, seed: u64, stream: u64) -> PyResult<Bound<'py, PyAny>> {
        let mut rng = kinrel::random::Stream::new(seed, stream);
        let mut v = vec![0.0; n];
        self.dist.sample_into(&mut rng, &mut v);
        for x in &mut v {
            *x = self.to_file(*x);
        }
        array(py, v, &[n])
    }

    fn __repr__(&self) -> String {
        format!("Marginal({:?}, {}, mean={}, std={})", self.name, self.dist.name(), self.mean(), self.std())
    }
}
