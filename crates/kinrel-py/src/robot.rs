//! `kinrel.Robot`: a serial chain built in code (DH rows, URDF) or taken from a study; forward
//! kinematics, the geometric Jacobian and inverse kinematics in the robot's file units.

use std::path::Path;

use kinrel::analysis::scenario;
use kinrel::mechanism::JointKind;
use kinrel::mechanism::ik::{self, IkOptions, IkTarget};
use kinrel::study::{JointSpec, RobotSpec};
use kinrel::units::{AngleUnit, LengthUnit};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PySequence};
use rayon::prelude::*;

use crate::convert::{array, finite_values, vector};
use crate::{InputError, OrPy};

/// A serial robot: its chain (joints, base, tool, units) and home configuration.
///
/// Joint values, lengths and positions are in the robot's units (`length_unit`, `angle_unit`),
/// as in study files and the CLI's output.
#[pyclass(module = "kinrel", name = "Robot", frozen)]
#[derive(Debug, Clone)]
pub struct Robot {
    pub(crate) robot: scenario::Robot,
}

fn parse_unit<T: serde::de::DeserializeOwned>(s: &str, what: &str, choices: &str) -> PyResult<T> {
    serde_json::from_value(serde_json::Value::String(s.to_owned()))
        .map_err(|_| InputError::new_err(format!("unknown {what} `{s}`: use {choices}")))
}

/// One DH row from Python: a mapping with `a`, `d`, `alpha` (and optional `theta`, `kind`,
/// `limits`), or a sequence `(a, d, alpha[, theta])` of a revolute joint.
fn dh_row(i: usize, row: &Bound<'_, PyAny>) -> PyResult<JointSpec> {
    let field = |name: &str| format!("rows[{i}].{name}");
    if let Ok(d) = row.cast::<PyDict>() {
        for k in d.keys() {
            let k: String = k.extract()?;
            if !matches!(k.as_str(), "a" | "d" | "alpha" | "theta" | "kind" | "limits") {
                return Err(InputError::new_err(format!(
                    "{}: unknown key; a DH row has a, d, alpha, theta, kind, limits",
                    field(&k)
                )));
            }
        }
        let num = |name: &str, default: Option<f64>| -> PyResult<f64> {
            match d.get_item(name)? {
                Some(v) => v.extract().map_err(|_| InputError::new_err(format!("{} must be a number", field(name)))),
                None => default.ok_or_else(|| InputError::new_err(format!("{} is missing", field(name)))),
            }
        };
        let kind = match d.get_item("kind")? {
            Some(k) => parse_unit::<JointKind>(&k.extract::<String>()?, "joint kind", "revolute or prismatic")?,
            None => JointKind::Revolute,
        };
        let limits = match d.get_item("limits")? {
            Some(l) if !l.is_none() => {
                let v = vector(&l, &field("limits"), Some(2))?;
                Some([v[0], v[1]])
            }
            _ => None,
        };
        Ok(JointSpec {
            kind,
            a: num("a", None)?,
            d: num("d", None)?,
            alpha: num("alpha", None)?,
            theta: num("theta", Some(0.0))?,
            limits,
        })
    } else {
        let v = vector(row, &format!("rows[{i}]"), None)?;
        if !(3..=4).contains(&v.len()) {
            return Err(InputError::new_err(format!(
                "rows[{i}] has {} numbers: give (a, d, alpha) or (a, d, alpha, theta), or a dict",
                v.len()
            )));
        }
        Ok(JointSpec {
            kind: JointKind::Revolute,
            a: v[0],
            d: v[1],
            alpha: v[2],
            theta: v.get(3).copied().unwrap_or(0.0),
            limits: None,
        })
    }
}

fn spec(name: Option<String>, length_unit: &str, angle_unit: &str, home: Option<Vec<f64>>) -> PyResult<RobotSpec> {
    Ok(RobotSpec {
        name,
        dh: None,
        length_unit: Some(parse_unit::<LengthUnit>(length_unit, "length unit", "m or mm")?),
        angle_unit: Some(parse_unit::<AngleUnit>(angle_unit, "angle unit", "rad or deg")?),
        joints: None,
        tool: None,
        base: None,
        urdf: None,
        base_link: None,
        tip_link: None,
        home,
    })
}

impl Robot {
    fn chain(&self) -> &kinrel::mechanism::Chain {
        &self.robot.chain
    }

    /// A configuration from Python (file units) in internal units, checked.
    pub(crate) fn q(&self, q: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
        let chain = self.chain();
        let v = vector(q, "q", None)?;
        chain.q_from_file(&v).or_py()
    }
}

#[pymethods]
impl Robot {
    /// A robot from Denavit–Hartenberg rows.
    ///
    /// Each row is a dict ``{"a", "d", "alpha", "theta"=0, "kind"="revolute"|"prismatic",
    /// "limits"=[lo, hi]}`` or a tuple ``(a, d, alpha[, theta])`` of a revolute joint, lengths in
    /// `length_unit` ("m" or "mm"), angles in `angle_unit` ("rad" or "deg"); `convention` is
    /// "standard" (distal) or "modified" (proximal, Craig). Validated as a study's `[robot]`.
    #[staticmethod]
    #[pyo3(signature = (rows, convention = "standard", length_unit = "m", angle_unit = "rad", name = None, home = None))]
    fn dh(
        rows: &Bound<'_, PyAny>,
        convention: &str,
        length_unit: &str,
        angle_unit: &str,
        name: Option<String>,
        home: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let seq = rows.cast::<PySequence>().map_err(|_| InputError::new_err("rows must be a list of DH rows"))?;
        let mut joints = Vec::new();
        for (i, r) in seq.try_iter()?.enumerate() {
            joints.push(dh_row(i, &r?)?);
        }
        let home = home.map(|h| vector(h, "home", None)).transpose()?;
        let mut s = spec(name, length_unit, angle_unit, home)?;
        s.dh = Some(parse_unit(convention, "DH convention", "standard or modified")?);
        s.joints = Some(joints);
        let robot = kinrel::study::validate_robot(&s, Path::new(".")).or_py()?;
        Ok(Self { robot })
    }

    /// A robot from a URDF file: the chain from `base_link` to `tip_link` (lengths in metres
    /// unless `length_unit` says otherwise; angles in `angle_unit`).
    #[staticmethod]
    #[pyo3(signature = (path, base_link, tip_link, length_unit = "m", angle_unit = "rad", name = None, home = None))]
    fn from_urdf(
        path: std::path::PathBuf,
        base_link: String,
        tip_link: String,
        length_unit: &str,
        angle_unit: &str,
        name: Option<String>,
        home: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let home = home.map(|h| vector(h, "home", None)).transpose()?;
        let mut s = spec(name, length_unit, angle_unit, home)?;
        s.urdf = Some(path.to_string_lossy().into_owned());
        s.base_link = Some(base_link);
        s.tip_link = Some(tip_link);
        let robot = kinrel::study::validate_robot(&s, Path::new(".")).or_py()?;
        Ok(Self { robot })
    }

    /// The robot's name.
    #[getter]
    fn name(&self) -> String {
        self.chain().name.clone()
    }

    /// Number of independent joints (degrees of freedom): the length of a configuration. A
    /// URDF joint that mimics another has no value of its own and is not counted.
    #[getter]
    fn dof(&self) -> usize {
        self.chain().independent_dof()
    }

    /// The joints' names, base to tip, the joints that mimic others included.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.chain().joints.iter().map(|j| j.name.clone()).collect()
    }

    /// The length unit ("m" or "mm").
    #[getter]
    fn length_unit(&self) -> &'static str {
        self.chain().units.length.symbol()
    }

    /// The angle unit ("rad" or "deg").
    #[getter]
    fn angle_unit(&self) -> &'static str {
        self.chain().units.angle.symbol()
    }

    /// The home configuration (file units), where inverse kinematics starts for a position.
    #[getter]
    fn home<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let h = self.chain().q_to_file(&self.robot.home);
        let n = h.len();
        array(py, h, &[n])
    }

    /// Forward kinematics: the 4×4 homogeneous end-effector pose at `q` (file units), position
    /// in the length unit.
    fn fk<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let q = self.q(q)?;
        let t = self.chain().pose(&q).to_homogeneous();
        array(py, (0..16).map(|k| t[(k / 4, k % 4)]).collect(), &[4, 4])
    }

    /// Forward kinematics of many configurations: `Q` (n × dof, file units) → n × 4 × 4 poses,
    /// computed in parallel with the GIL released.
    fn fk_many<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let (values, shape) = finite_values(q, "Q")?;
        let dof = self.dof();
        if shape.len() != 2 || shape[1] != dof {
            return Err(InputError::new_err(format!(
                "Q must have shape (n, {dof}) (one configuration per row), got {shape:?}"
            )));
        }
        let n = shape[0];
        let chain = self.chain();
        let independent = chain.independent_joints();
        let out = py.detach(|| {
            let mut out = vec![0.0; n * 16];
            out.par_chunks_mut(16).zip(values.par_chunks(dof.max(1))).for_each(|(o, row)| {
                let qi: Vec<f64> = independent.iter().zip(row).map(|(&i, &v)| chain.value_from_file(i, v)).collect();
                let t = chain.pose(&chain.expand(&qi)).to_homogeneous();
                for (k, x) in o.iter_mut().enumerate() {
                    *x = t[(k / 4, k % 4)];
                }
            });
            out
        });
        array(py, out, &[n, 4, 4])
    }

    /// The geometric Jacobian at `q` (file units): 6 × dof, rows `[ω; v]` in the base frame at
    /// the end effector, per radian (revolute) or per length unit (prismatic) of each
    /// independent joint (a mimic joint's column is added to its master's times the multiplier).
    fn jacobian<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let q = self.q(q)?;
        let j = self.chain().jacobian(&q);
        let n = j.ncols();
        array(py, (0..6 * n).map(|k| j[(k / n, k % n)]).collect(), &[6, n])
    }

    /// Inverse kinematics: every distinct solution within the joint limits, as `kinrel ik`
    /// reports them (dicts with `q`, `residual`, `rotation_residual`, `converged`; file units).
    ///
    /// `orientation` is roll, pitch, yaw in the angle unit or a 3×3 rotation matrix; `starts`
    /// and `seed` set the multi-start search; the solutions are sorted by their distance to
    /// `from_q` when given.
    #[pyo3(signature = (position, orientation = None, starts = None, seed = None, from_q = None))]
    fn ik<'py>(
        &self,
        py: Python<'py>,
        position: &Bound<'py, PyAny>,
        orientation: Option<&Bound<'py, PyAny>>,
        starts: Option<usize>,
        seed: Option<u64>,
        from_q: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyList>> {
        let chain = self.chain();
        let p = vector(position, "position", Some(3))?;
        let mut target = IkTarget::at([p[0], p[1], p[2]]);
        if let Some(o) = orientation {
            let (v, shape) = finite_values(o, "orientation")?;
            let rot = match shape.as_slice() {
                [3] => {
                    let a = chain.units.angle;
                    kinrel::se3::rpy(a.to_rad(v[0]), a.to_rad(v[1]), a.to_rad(v[2]))
                }
                [3, 3] => {
                    ik::orientation_from_matrix([[v[0], v[1], v[2]], [v[3], v[4], v[5]], [v[6], v[7], v[8]]]).or_py()?
                }
                _ => {
                    return Err(InputError::new_err(format!(
                        "orientation takes roll, pitch, yaw ({}) or a 3×3 rotation matrix, got shape {shape:?}",
                        chain.units.angle.symbol()
                    )));
                }
            };
            target = target.with_orientation(rot);
        }
        let from = from_q.map(|f| self.q(f)).transpose()?;
        let defaults = IkOptions::default();
        let opts = IkOptions {
            starts: starts.unwrap_or(defaults.starts),
            seed: seed.unwrap_or(defaults.seed),
            from,
            ..defaults
        };
        if opts.starts == 0 {
            return Err(InputError::new_err("starts must be at least 1"));
        }
        let solutions = py.detach(|| ik::solve(chain, &target, &opts)).or_py()?;
        let out = PyList::empty(py);
        for s in &solutions {
            let d = PyDict::new(py);
            d.set_item("q", chain.q_to_file(&s.q))?;
            d.set_item("residual", s.residual)?;
            d.set_item("rotation_residual", s.rotation_residual.map(|r| chain.units.angle.from_rad(r)))?;
            d.set_item("converged", s.converged)?;
            out.append(d)?;
        }
        Ok(out)
    }

    fn __repr__(&self) -> String {
        format!(
            "Robot(name={:?}, dof={}, length_unit={:?}, angle_unit={:?})",
            self.chain().name,
            self.dof(),
            self.length_unit(),
            self.angle_unit()
        )
    }
}
