//! `kinrel.Study`: a validated study file and the CLI's jobs on it (`analyze`, `path`, `map`,
//! `error`), each through the library function the CLI calls.

use std::path::PathBuf;

use kinrel::analysis::output::{PathReport, PoseAnalysisReport};
use kinrel::analysis::reliability::{self, Method, Overrides, Settings};
use kinrel::analysis::scenario::Target;
use kinrel::analysis::workspace::{self, Grid, Metric, Plane, Shard};
use kinrel::propagation::ModelKind;
use kinrel::reliability::context::RunContext;
use nalgebra::Vector3;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};

use crate::convert::{array, to_py_value, vector, wrap};
use crate::model::ErrorModel;
use crate::robot::Robot;
use crate::{InputError, OrPy};

/// A study: the robot, its uncertain inputs, the limit, and the poses, path and maps it asks
/// about, validated as `kinrel` validates a study file.
#[pyclass(module = "kinrel", name = "Study", frozen)]
pub struct Study {
    pub(crate) study: kinrel::study::Study,
}

/// The methods' settings from the keyword arguments, as `kinrel analyze` sets them from its
/// options: the study's `[methods]`, then each argument given (`seed` seeds Monte Carlo, the
/// fuzzy optimizer and FORM's starts alike; `e_max` is in file units).
#[allow(clippy::too_many_arguments)]
pub(crate) fn settings(
    study: &kinrel::study::Study,
    samples: Option<u64>,
    seed: Option<u64>,
    e_max: Option<f64>,
    model: Option<&str>,
    sample_fuzzy_as: Option<&str>,
    target_cov: Option<f64>,
    target_pf: Option<f64>,
) -> PyResult<Settings> {
    let overrides = Overrides {
        samples,
        target_cov,
        seed,
        e_max: e_max.map(|e| study.e_max_from_file(e)).transpose().or_py()?,
        model: model.map(model_kind).transpose()?,
        sample_fuzzy_as: sample_fuzzy_as.map(str::parse).transpose().or_py()?,
        target_pf,
    };
    study.settings.overridden(&overrides).or_py()
}

/// `"linear"` or `"exact"`.
pub(crate) fn model_kind(m: &str) -> PyResult<ModelKind> {
    match m {
        "linear" => Ok(ModelKind::Linear),
        "exact" => Ok(ModelKind::Exact),
        _ => Err(InputError::new_err(format!("unknown model `{m}`: use \"linear\" or \"exact\""))),
    }
}

/// Names from a string (`"mcs,form"`) or a list of strings, repeats dropped.
fn names<T>(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vec<T>>
where
    T: std::str::FromStr<Err = kinrel::Error> + PartialEq,
{
    let items: Vec<String> = if let Ok(s) = obj.cast::<PyString>() {
        s.to_cow()?.split(',').map(|x| x.trim().to_owned()).collect()
    } else {
        obj.extract().map_err(|_| InputError::new_err(format!("{what} must be a string or a list of strings")))?
    };
    let mut out = Vec::new();
    for item in items {
        let m: T = item.trim().parse().or_py()?;
        if !out.contains(&m) {
            out.push(m);
        }
    }
    Ok(out)
}

/// The target of `position=` (with `orientation=`, a closed chain's commanded platform roll,
/// pitch, yaw) or `q=` (file units).
pub(crate) fn target(
    study: &kinrel::study::Study,
    position: Option<&Bound<'_, PyAny>>,
    q: Option<&Bound<'_, PyAny>>,
    orientation: Option<&Bound<'_, PyAny>>,
) -> PyResult<Target> {
    if let Some(o) = orientation {
        let Some(p) = position else {
            return Err(InputError::new_err("orientation= goes with position=[x, y, z]"));
        };
        let o = vector(o, "orientation", Some(3))?;
        let p = vector(p, "position", Some(3))?;
        let angle = study.scenario.chain().units.angle;
        let rpy = [o[0], o[1], o[2]].map(|v| angle.to_rad(v));
        return Ok(Target::at(Vector3::new(p[0], p[1], p[2]), Some(rpy)));
    }
    match (position, q) {
        (Some(p), None) => {
            let p = vector(p, "position", Some(3))?;
            Ok(Target::Position(Vector3::new(p[0], p[1], p[2])))
        }
        (None, Some(q)) => {
            let q = vector(q, "q", None)?;
            Ok(Target::Configuration(study.scenario.chain().q_from_file(&q).or_py()?))
        }
        _ => Err(InputError::new_err("give exactly one of position=[x, y, z] or q=[…] (file units)")),
    }
}

impl Study {
    fn name(&self) -> String {
        self.study.path.display().to_string()
    }
}

#[pymethods]
impl Study {
    /// Reads, parses and validates a study (or robot) file, as `kinrel` does.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        Ok(Self { study: kinrel::study::Study::load(&path).or_py()? })
    }

    /// Parses and validates a study from its TOML text; `path` names it in results and
    /// resolves relative file names (`include`, `urdf`) from its folder.
    #[staticmethod]
    #[pyo3(signature = (text, path = None))]
    fn from_toml(text: &str, path: Option<PathBuf>) -> PyResult<Self> {
        let path = path.unwrap_or_else(|| PathBuf::from("<string>"));
        let study = kinrel::study::Study::from_toml(text, &path).or_py()?;
        Ok(Self { study })
    }

    /// The study's file.
    #[getter]
    fn file(&self) -> PathBuf {
        self.study.path.clone()
    }

    /// The robot (of a parallel manipulator: one limb).
    #[getter]
    fn robot(&self) -> Robot {
        Robot { robot: self.study.scenario.robot().clone() }
    }

    /// The names of the uncertain inputs, in the order of the error model's columns.
    #[getter]
    fn input_names(&self) -> Vec<String> {
        self.study.scenario.parameters().iter().map(|p| p.name.clone()).collect()
    }

    /// The methods run when none are named: the study's `[methods]`, or the defaults for its
    /// inputs.
    #[getter]
    fn methods(&self) -> Vec<&'static str> {
        self.study.methods_or_default().into_iter().map(Method::name).collect()
    }

    /// The study's named poses: a list of `(name, {"position": …} | {"q": …})`, file units.
    #[getter]
    fn analyses<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let out = PyList::empty(py);
        let chain = self.study.scenario.chain();
        for a in &self.study.analyses {
            let d = PyDict::new(py);
            match &a.target {
                Target::Position(p) => d.set_item("position", vec![p.x, p.y, p.z])?,
                Target::Configuration(q) => d.set_item("q", chain.q_to_file(q))?,
                Target::Pose { position: p, rpy } => {
                    d.set_item("position", vec![p.x, p.y, p.z])?;
                    d.set_item("orientation", rpy.map(|v| chain.units.angle.from_rad(v)).to_vec())?;
                }
            }
            out.append((a.name.clone(), d))?;
        }
        Ok(out)
    }

    /// Reliability at one pose by every requested method, as `kinrel analyze --json`.
    ///
    /// Give `position=[x, y, z]` (and, for a closed chain that commands platform angles,
    /// `orientation=[roll, pitch, yaw]`) or `q=[…]` (file units). `methods` is a list of names (or
    /// "mcs,form"); the default is the study's. `samples`, `seed`, `e_max` (file units),
    /// `model` ("linear" | "exact"), `sample_fuzzy_as`, `target_cov` and `target_pf` override
    /// the study's `[methods]` as the CLI's options do. Returns an `AnalysisResult`; its
    /// `to_dict()` is the CLI's JSON document. The GIL is released while it runs.
    #[pyo3(signature = (position = None, q = None, methods = None, samples = None, seed = None, e_max = None,
                        model = None, sample_fuzzy_as = None, target_cov = None, target_pf = None,
                        orientation = None))]
    #[allow(clippy::too_many_arguments)]
    fn analyze<'py>(
        &self,
        py: Python<'py>,
        position: Option<&Bound<'py, PyAny>>,
        q: Option<&Bound<'py, PyAny>>,
        methods: Option<&Bound<'py, PyAny>>,
        samples: Option<u64>,
        seed: Option<u64>,
        e_max: Option<f64>,
        model: Option<&str>,
        sample_fuzzy_as: Option<&str>,
        target_cov: Option<f64>,
        target_pf: Option<f64>,
        orientation: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let study = &self.study;
        let methods = match methods {
            Some(m) => names::<Method>(m, "methods")?,
            None => study.methods_or_default(),
        };
        let s = settings(study, samples, seed, e_max, model, sample_fuzzy_as, target_cov, target_pf)?;
        let at = target(study, position, q, orientation)?;
        let r = py.detach(|| reliability::analyze(&study.scenario, &at, &methods, &s, &RunContext::new())).or_py()?;
        let report = PoseAnalysisReport::new(&self.name(), &study.scenario, &r, s.sample_fuzzy_as);
        wrap(py, "AnalysisResult", to_py_value(py, &report)?)
    }

    /// Reliability along the study's `[path]` by the probabilistic methods, as
    /// `kinrel path --json` (the same options as `analyze`). Returns a `PathResult`.
    #[pyo3(signature = (methods = None, samples = None, seed = None, e_max = None, model = None,
                        sample_fuzzy_as = None, target_cov = None, target_pf = None))]
    #[allow(clippy::too_many_arguments)]
    fn path<'py>(
        &self,
        py: Python<'py>,
        methods: Option<&Bound<'py, PyAny>>,
        samples: Option<u64>,
        seed: Option<u64>,
        e_max: Option<f64>,
        model: Option<&str>,
        sample_fuzzy_as: Option<&str>,
        target_cov: Option<f64>,
        target_pf: Option<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let study = &self.study;
        let methods = match methods {
            Some(m) => names::<Method>(m, "methods")?,
            None => study.methods_or_default().into_iter().filter(|m| *m != Method::Fuzzy).collect(),
        };
        if methods.contains(&Method::Fuzzy) {
            return Err(InputError::new_err(
                "a path runs probabilistic methods; run the fuzzy method at a pose with Study.analyze",
            ));
        }
        let s = settings(study, samples, seed, e_max, model, sample_fuzzy_as, target_cov, target_pf)?;
        let path = study
            .tool_path
            .as_ref()
            .ok_or_else(|| kinrel::Error::Invalid {
                field: "path".into(),
                message: "the study has no [path]: add one with `points = [[x, y, z], …]` or a `curve`".into(),
            })
            .or_py()?;
        let r =
            py.detach(|| reliability::analyze_path(&study.scenario, path, &methods, &s, &RunContext::new())).or_py()?;
        let report = PathReport::new(&self.name(), &study.scenario, path, &methods, &r);
        wrap(py, "PathResult", to_py_value(py, &report)?)
    }

    /// A metric over a workspace grid, as `kinrel map`: `metric` is one name or a list
    /// ("error", "dexterity", "pf", "alpha_f", "e_at_pf"), `plane` "xy" | "xz" | "yz" | "xyz",
    /// `range` `[lo, hi]` or one pair per axis, `step` the node spacing, `offset` the fixed
    /// coordinate (file units); the method options as for `analyze`.
    ///
    /// Returns a `MapResult`: `axes` (one node array per spanned axis), `values` (one array
    /// per column, shape `(n_y, n_x)` for a plane — the last axis first — NaN where the node
    /// is out of reach). The nodes are evaluated in parallel with the GIL released.
    #[pyo3(signature = (metric, plane, range, step, offset = 0.0, force = false, samples = None, seed = None,
                        e_max = None, model = None, sample_fuzzy_as = None, target_cov = None, target_pf = None))]
    #[allow(clippy::too_many_arguments)]
    fn map<'py>(
        &self,
        py: Python<'py>,
        metric: &Bound<'py, PyAny>,
        plane: &str,
        range: Vec<f64>,
        step: f64,
        offset: f64,
        force: bool,
        samples: Option<u64>,
        seed: Option<u64>,
        e_max: Option<f64>,
        model: Option<&str>,
        sample_fuzzy_as: Option<&str>,
        target_cov: Option<f64>,
        target_pf: Option<f64>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let study = &self.study;
        let metrics = names::<Metric>(metric, "metric")?;
        let plane_v: Plane = plane.parse().or_py()?;
        let grid = Grid::new(plane_v, offset, &range, step, force).or_py()?;
        let s = settings(study, samples, seed, e_max, model, sample_fuzzy_as, target_cov, target_pf)?;
        let values = py
            .detach(|| {
                workspace::evaluate(
                    &grid,
                    Shard::WHOLE,
                    |k, p| workspace::metrics_at(&study.scenario, k, p, &metrics, &s),
                    &|_, _| {},
                )
            })
            .or_py()?;
        // C order of the reversed node counts is the grid's order (first axis fastest).
        let shape: Vec<usize> = grid.nodes.iter().rev().map(Vec::len).collect();
        let columns: Vec<&'static str> = metrics.iter().flat_map(|m| m.columns().iter().copied()).collect();
        let out = PyDict::new(py);
        let axes = PyDict::new(py);
        for (name, nodes) in plane_v.axis_names().into_iter().zip(&grid.nodes) {
            axes.set_item(name, array(py, nodes.clone(), &[nodes.len()])?)?;
        }
        let vals = PyDict::new(py);
        for (c, col) in columns.iter().enumerate() {
            let mut cells = vec![f64::NAN; grid.len()];
            for v in &values {
                cells[v.k] = v.values[c];
            }
            vals.set_item(col, array(py, cells, &shape)?)?;
        }
        out.set_item("plane", plane)?;
        out.set_item("offset", offset)?;
        out.set_item("axes", axes)?;
        out.set_item("values", vals)?;
        out.set_item("reachable", values.len())?;
        out.set_item("nodes", grid.len())?;
        out.set_item("length_unit", study.scenario.chain().units.length.symbol())?;
        wrap(py, "MapResult", out.into_any())
    }

    /// The pose-error model at one pose, for other tools' algorithms: `position=` (with
    /// `orientation=` for a closed chain commanding platform angles) or `q=` (file units); the exact perturbed kinematics (`exact=True`, the default) or the linear
    /// adjoint model. Returns an `ErrorModel`.
    #[pyo3(signature = (position = None, q = None, exact = true, orientation = None))]
    fn error_model(
        &self,
        position: Option<&Bound<'_, PyAny>>,
        q: Option<&Bound<'_, PyAny>>,
        exact: bool,
        orientation: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<ErrorModel> {
        let study = &self.study;
        let at = target(study, position, q, orientation)?;
        let pose = reliability::resolve(&study.scenario, &at).or_py()?;
        let kind = if exact { ModelKind::Exact } else { ModelKind::Linear };
        let model = reliability::model_at(&study.scenario, &pose, kind).or_py()?;
        Ok(ErrorModel::new(study.scenario.clone(), model, &pose))
    }

    /// Everything the study asks for, written to the folder `out_dir` (default
    /// `out/<file stem>/`) exactly as `kinrel run` writes it: `results.json`, the maps' CSV
    /// files, figures, `index.md`, the study echoed. Runs the CLI's own command (its summary is
    /// printed on the process's standard output); a folder kinrel did not make is refused
    /// unless `force`. Returns the folder. Needs a study loaded from a file (`Study.load`).
    #[pyo3(signature = (out_dir = None, force = false))]
    fn run(&self, py: Python<'_>, out_dir: Option<PathBuf>, force: bool) -> PyResult<PathBuf> {
        let file = &self.study.path;
        if !file.is_file() {
            return Err(InputError::new_err(format!(
                "Study.run runs the study's file, and `{}` is not a file: load the study with Study.load(path)",
                file.display()
            )));
        }
        let target = out_dir.clone().unwrap_or_else(|| {
            let stem = file.file_stem().map_or_else(|| "study".into(), |s| s.to_string_lossy().into_owned());
            PathBuf::from("out").join(stem)
        });
        let mut args: Vec<std::ffi::OsString> = vec!["kinrel".into(), "run".into(), file.into(), "-o".into()];
        args.push(target.clone().into());
        if force {
            args.push("--force".into());
        }
        py.detach(|| kinrel_cli::run(args)).map_err(|e| {
            let msg = format!("{e:#}");
            match e.downcast_ref::<kinrel::Error>() {
                Some(k) => {
                    let py_err = crate::to_py(k);
                    Python::attach(|py| PyErr::from_type(py_err.get_type(py), msg))
                }
                None => crate::KinrelError::new_err(msg),
            }
        })?;
        Ok(target)
    }

    fn __repr__(&self) -> String {
        format!("Study({:?})", self.name())
    }
}
