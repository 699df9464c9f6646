//! The ordered vector `x` of uncertain parameters of a study, and where each acts in the chain.
//!
//! Three sources feed it, in this order:
//! 1. joint clearances (fuzzy paper §3.1, Eq. 1): per joint `λ_j = [β_z, β_xy, γ, b_xy, b_z]`,
//!    the error screw `δe_j = [β_xy cos γ, β_xy sin γ, β_z, b_xy cos γ, b_xy sin γ, b_z]` acting in
//!    joint j's frame (right after its motion);
//! 2. joint errors added to joint values (actuator errors; the SOFM paper's Eq. 28 `θ = θ̄ + χ`);
//! 3. deviations of link parameters: DH parameters (the SOFM paper's Table 2) or the origin
//!    coordinates of a URDF chain's joints.
//!
//! Inputs are named by their joint's label ([`Chain::joint_label`]): `joint 2 beta_xy`,
//! `joint 3 error` on a DH chain, `joint elbow_joint error` on a URDF chain; link errors by
//! their parameter, `link a2`, `link elbow_joint.xyz.z`.
//!
//! Crisp values are constants, not parameters: `x` holds only what is uncertain.

use crate::error::{Result, input};
use crate::mechanism::chain::{Chain, Dimension, Site};
use crate::se3::Twist;
use crate::uncertainty::value::Uncertain;

/// The five clearance parameters of a joint, in the fuzzy paper's order (Eq. 2).
pub const CLEARANCE_NAMES: [&str; 5] = ["beta_z", "beta_xy", "gamma", "b_xy", "b_z"];

/// Whether each clearance parameter is an angle (β_z, β_xy, γ) or a length (b_xy, b_z).
pub const CLEARANCE_DIMENSIONS: [Dimension; 5] =
    [Dimension::Angle, Dimension::Angle, Dimension::Angle, Dimension::Length, Dimension::Length];

/// The index of γ, the direction of the radial clearance, in [`CLEARANCE_NAMES`]: the one
/// clearance parameter that is not a magnitude.
pub const GAMMA: usize = 2;

/// The axisymmetric clearance of one joint (fuzzy paper §3.1, Eq. 1), in internal units
/// (radians, the chain's length unit): the screw is
/// `δe = [β_xy cos γ, β_xy sin γ, β_z, b_xy cos γ, b_xy sin γ, b_z]` in the joint's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Clearance {
    /// Tilt of the axis (an angle, ≥ 0).
    pub beta_xy: Uncertain,
    /// Rotation about the axis (an angle, ≥ 0; 0 for a passive joint).
    pub beta_z: Uncertain,
    /// Direction of the radial clearance in the joint's xy plane (an angle of any sign).
    pub gamma: Uncertain,
    /// Radial clearance (a length, ≥ 0).
    pub b_xy: Uncertain,
    /// Axial clearance (a length, ≥ 0).
    pub b_z: Uncertain,
}

impl Clearance {
    /// No clearance: every parameter the crisp zero.
    pub const NONE: Self = Self {
        beta_xy: Uncertain::Crisp(0.0),
        beta_z: Uncertain::Crisp(0.0),
        gamma: Uncertain::Crisp(0.0),
        b_xy: Uncertain::Crisp(0.0),
        b_z: Uncertain::Crisp(0.0),
    };

    /// The five values in the order of [`CLEARANCE_NAMES`] (`[β_z, β_xy, γ, b_xy, b_z]`).
    pub fn values(&self) -> [Uncertain; 5] {
        [self.beta_z, self.beta_xy, self.gamma, self.b_xy, self.b_z]
    }

    /// The clearance from values in the order of [`CLEARANCE_NAMES`].
    pub fn from_values(v: [Uncertain; 5]) -> Self {
        Self { beta_z: v[0], beta_xy: v[1], gamma: v[2], b_xy: v[3], b_z: v[4] }
    }

    /// Checks every parameter (finite, ordered, σ > 0, possible moments) and that the
    /// magnitudes (all but γ) are not negative; `joint` (0-based) names it in errors.
    ///
    /// # Errors
    /// [`crate::Error::Input`] naming the joint and the parameter, e.g. `joint 2 b_xy`.
    pub fn check(&self, joint: usize) -> Result<()> {
        self.check_of(&format!("joint {}", joint + 1))
    }

    /// [`Clearance::check`], naming the joint by its label ([`Chain::joint_label`]).
    ///
    /// # Errors
    /// [`crate::Error::Input`] naming the joint and the parameter, e.g. `joint elbow_joint b_xy`.
    pub fn check_of(&self, label: &str) -> Result<()> {
        for (k, v) in self.values().into_iter().enumerate() {
            Self::check_component_of(label, k, v)?;
        }
        Ok(())
    }

    /// The check of [`Clearance::check`] for parameter `k` (index into [`CLEARANCE_NAMES`]) of
    /// `joint` (0-based).
    ///
    /// # Errors
    /// [`crate::Error::Input`] naming the joint and the parameter.
    pub fn check_component(joint: usize, k: usize, v: Uncertain) -> Result<()> {
        Self::check_component_of(&format!("joint {}", joint + 1), k, v)
    }

    /// The check of [`Clearance::check_component`], naming the joint by its label
    /// ([`Chain::joint_label`], e.g. `joint elbow_joint`).
    ///
    /// # Errors
    /// [`crate::Error::Input`] naming the joint and the parameter.
    pub fn check_component_of(label: &str, k: usize, v: Uncertain) -> Result<()> {
        let name = format!("{label} {}", CLEARANCE_NAMES.get(k).copied().unwrap_or("?"));
        v.validate(&name).map_err(|e| e.at_input(&name))?;
        if k != GAMMA && (v.support().0 < 0.0 || v.nominal() < 0.0) {
            return Err(input(
                name,
                format!(
                    "{} is a magnitude and cannot be negative (support starts at {})",
                    CLEARANCE_NAMES.get(k).copied().unwrap_or("?"),
                    v.support().0
                ),
            ));
        }
        Ok(())
    }
}

/// The value of one slot of the model: an uncertain parameter of `x`, or a constant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Slot {
    /// Index into `x`.
    Param(usize),
    /// A crisp value (internal units).
    Const(f64),
}

impl Slot {
    /// The slot's value for the parameter vector `x`.
    #[inline]
    pub fn get(self, x: &[f64]) -> f64 {
        match self {
            Self::Param(i) => x[i],
            Self::Const(v) => v,
        }
    }
}

/// Where an uncertain parameter acts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Role {
    /// Clearance parameter `component` (index into [`CLEARANCE_NAMES`]) of a joint (0-based).
    Clearance {
        /// The joint.
        joint: usize,
        /// Which of the five parameters.
        component: usize,
    },
    /// An error added to a joint value.
    JointError {
        /// The joint (0-based).
        joint: usize,
    },
    /// A deviation of a link parameter (index into [`Chain::link_parameters`]).
    LinkError {
        /// The parameter.
        parameter: usize,
    },
}

/// One uncertain parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct InputParameter {
    /// Name in results: `joint 2 beta_xy`, `joint 3 error`, `link a2` (URDF chains: `joint
    /// elbow_joint beta_xy`, `link elbow_joint.xyz.z`).
    pub name: String,
    /// The value, internal units (radians, the study's length unit).
    pub value: Uncertain,
    /// Length or angle (for unit conversion on output).
    pub dimension: Dimension,
    /// Where it acts.
    pub role: Role,
}

/// The clearance of one joint: five slots in the order of [`CLEARANCE_NAMES`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointClearance {
    /// The joint (0-based).
    pub joint: usize,
    /// `[β_z, β_xy, γ, b_xy, b_z]`.
    pub slots: [Slot; 5],
}

impl JointClearance {
    /// The error screw `δe_j` (Eq. 1) for the parameter vector `x`, in the joint frame (`sin γ`,
    /// `cos γ` by [`crate::se3::sin_cos`]).
    #[inline]
    pub fn screw(&self, x: &[f64]) -> Twist {
        let v = &self.slots;
        let (bz, bxy, g, txy, tz) = (v[0].get(x), v[1].get(x), v[2].get(x), v[3].get(x), v[4].get(x));
        let (s, c) = crate::se3::sin_cos(g);
        Twist::new(bxy * c, bxy * s, bz, txy * c, txy * s, tz)
    }

    /// Derivatives of the screw with respect to the five parameters, in slot order (Eq. 1
    /// differentiated).
    pub fn screw_derivatives(&self, x: &[f64]) -> [Twist; 5] {
        let v = &self.slots;
        let (bxy, g, txy) = (v[1].get(x), v[2].get(x), v[3].get(x));
        let (s, c) = crate::se3::sin_cos(g);
        [
            Twist::new(0.0, 0.0, 1.0, 0.0, 0.0, 0.0),
            Twist::new(c, s, 0.0, 0.0, 0.0, 0.0),
            Twist::new(-bxy * s, bxy * c, 0.0, -txy * s, txy * c, 0.0),
            Twist::new(0.0, 0.0, 0.0, c, s, 0.0),
            Twist::new(0.0, 0.0, 0.0, 0.0, 0.0, 1.0),
        ]
    }

    /// The screw's non-zero second derivatives (Eq. 1 differentiated twice), as
    /// `(slot a, slot b, ∂²δe/∂λ_a∂λ_b)` in slot order (`a ≤ b`): `(β_xy, γ)`, `(γ, γ)`,
    /// `(γ, b_xy)`. The others vanish: the screw is linear in the four magnitudes.
    pub fn screw_second_derivatives(&self, x: &[f64]) -> [(usize, usize, Twist); 3] {
        let v = &self.slots;
        let (bxy, g, txy) = (v[1].get(x), v[2].get(x), v[3].get(x));
        let (s, c) = crate::se3::sin_cos(g);
        [
            (1, 2, Twist::new(-s, c, 0.0, 0.0, 0.0, 0.0)),
            (2, 2, Twist::new(-bxy * c, -bxy * s, 0.0, -txy * c, -txy * s, 0.0)),
            (2, 3, Twist::new(0.0, 0.0, 0.0, -s, c, 0.0)),
        ]
    }
}

/// A linear (in its value) displacement: `value · twist` inserted exactly as `exp(value·twist)`
/// at `site`. Joint errors and link parameter deviations are of this kind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SiteTerm {
    /// Where it acts.
    pub site: Site,
    /// Unit twist in the site's frame.
    pub twist: Twist,
    /// Its value.
    pub slot: Slot,
    /// What it is (a joint error or a link deviation), for moving it to another chain.
    pub role: Role,
}

/// The validated uncertain inputs of a serial chain.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Inputs {
    /// The uncertain parameters, in `x` order.
    pub parameters: Vec<InputParameter>,
    /// Joints with a clearance (at least one non-zero slot).
    pub clearances: Vec<JointClearance>,
    /// Joint errors and link deviations.
    pub terms: Vec<SiteTerm>,
}

impl InputParameter {
    /// Whether the parameter is a magnitude (its null-core α-cut is `[0, (1 − α) r]`): every
    /// input but a clearance's direction γ.
    pub fn is_magnitude(&self) -> bool {
        !matches!(self.role, Role::Clearance { component: GAMMA, .. })
    }
}

impl Inputs {
    /// A checked builder of the inputs of `chain` (the rules of the study parser, which uses it).
    ///
    /// # Examples
    /// ```
    /// use kinrel::mechanism::{DhBuilder, DhConvention, DhRow};
    /// use kinrel::propagation::inputs::{Clearance, Inputs};
    /// use kinrel::uncertainty::Uncertain;
    /// use kinrel::units::Units;
    ///
    /// let chain = DhBuilder::new(DhConvention::Standard, Units::default())
    ///     .revolute(DhRow { a: 0.1, ..DhRow::ZERO })
    ///     .revolute(DhRow { a: 0.1, ..DhRow::ZERO })
    ///     .build()?;
    /// let inputs = Inputs::builder(&chain)
    ///     .joint_error_all(Uncertain::normal(0.0, 1e-3)?)?
    ///     .clearance(1, Clearance { b_xy: Uncertain::triangular(0.0, 1e-5, 2e-5)?, ..Clearance::NONE })?
    ///     .build();
    /// assert_eq!(inputs.dim(), 3);
    /// // a negative radial clearance is refused, naming the joint and the parameter
    /// let bad = Clearance { b_xy: Uncertain::uniform(-2e-5, -1e-5)?, ..Clearance::NONE };
    /// let e = Inputs::builder(&chain).clearance(0, bad).unwrap_err();
    /// assert!(e.to_string().contains("joint 1 b_xy"));
    /// # Ok::<(), kinrel::Error>(())
    /// ```
    pub fn builder(chain: &Chain) -> InputsBuilder<'_> {
        let n = chain.dof();
        InputsBuilder {
            chain,
            clearances: vec![None; n],
            joint_errors: vec![None; n],
            link_errors: vec![None; chain.link_parameters.len()],
        }
    }

    /// Checks that every input acts on a joint or link parameter `chain` has.
    ///
    /// # Errors
    /// [`crate::Error::Input`] naming the first input that does not.
    pub fn check_for(&self, chain: &Chain) -> Result<()> {
        let n = chain.dof();
        let links = chain.link_parameters.len();
        let fits = |role: Role| match role {
            Role::Clearance { joint, component } => joint < n && component < 5,
            Role::JointError { joint } => joint < n,
            Role::LinkError { parameter } => parameter < links,
        };
        let bad_param = self.parameters.iter().find(|p| !fits(p.role)).map(|p| p.name.clone());
        let bad_clearance =
            self.clearances.iter().find(|c| c.joint >= n).map(|c| format!("joint {} clearance", c.joint + 1));
        let bad_term = self.terms.iter().any(|t| match t.site {
            Site::BeforeMotion(j) | Site::AfterMotion(j) => j >= n,
            Site::Tool => false,
        });
        match (bad_param, bad_clearance) {
            (Some(name), _) | (None, Some(name)) => Err(input(
                name,
                format!("the input acts on a joint or link parameter the chain `{}` does not have", chain.name),
            )),
            (None, None) if bad_term => {
                Err(input("inputs", format!("an input acts at a joint the chain `{}` does not have", chain.name)))
            }
            _ => Ok(()),
        }
    }

    /// Number of uncertain parameters.
    pub fn dim(&self) -> usize {
        self.parameters.len()
    }

    /// The nominal parameter vector (modes, means, centres), internal units.
    pub fn nominal(&self) -> Vec<f64> {
        self.parameters.iter().map(|p| p.value.nominal()).collect()
    }

    /// Adds one value to the set: a constant slot if crisp, else a new parameter.
    fn slot(&mut self, name: String, value: Uncertain, dimension: Dimension, role: Role) -> Slot {
        if let Uncertain::Crisp(v) = value {
            return Slot::Const(v);
        }
        self.parameters.push(InputParameter { name, value, dimension, role });
        Slot::Param(self.parameters.len() - 1)
    }

    /// Adds joint `joint`'s clearance, values in internal units and [`CLEARANCE_NAMES`] order,
    /// with no check of their domain (model tests use it for screws of any sign; build inputs
    /// with [`Inputs::builder`]).
    /// The joint is named by its number (`joint 2 b_xy`); [`Inputs::add_joint_clearance_unchecked`]
    /// names it by the chain's label.
    pub fn add_clearance_unchecked(&mut self, prefix: &str, joint: usize, values: [Uncertain; 5]) {
        self.add_labelled_clearance(&format!("{prefix}joint {}", joint + 1), joint, values);
    }

    /// [`Inputs::add_clearance_unchecked`] naming the joint by `chain`'s label
    /// ([`Chain::joint_label`]: `joint elbow_joint b_xy` on a URDF chain).
    ///
    /// # Panics
    /// If `joint` is not a joint of `chain`.
    pub fn add_joint_clearance_unchecked(&mut self, prefix: &str, chain: &Chain, joint: usize, values: [Uncertain; 5]) {
        self.add_labelled_clearance(&format!("{prefix}{}", chain.joint_label(joint)), joint, values);
    }

    fn add_labelled_clearance(&mut self, label: &str, joint: usize, values: [Uncertain; 5]) {
        if values.iter().all(|v| *v == Uncertain::Crisp(0.0)) {
            return;
        }
        let mut slots = [Slot::Const(0.0); 5];
        for (k, v) in values.into_iter().enumerate() {
            let name = format!("{label} {}", CLEARANCE_NAMES[k]);
            slots[k] = self.slot(name, v, CLEARANCE_DIMENSIONS[k], Role::Clearance { joint, component: k });
        }
        self.clearances.push(JointClearance { joint, slots });
    }

    /// Adds an error on joint `joint`'s value (internal units), unchecked (see
    /// [`Inputs::builder`]). A joint that others mimic ([`crate::mechanism::chain::Mimic`])
    /// drives them: the same error acts on each, times its multiplier.
    ///
    /// # Panics
    /// If `joint` is not a joint of `chain`.
    pub fn add_joint_error_unchecked(&mut self, prefix: &str, chain: &Chain, joint: usize, value: Uncertain) {
        let j = &chain.joints[joint];
        let dimension = j.kind.dimension();
        let name = format!("{prefix}{} error", chain.joint_label(joint));
        let slot = self.slot(name, value, dimension, Role::JointError { joint });
        self.terms.push(SiteTerm {
            site: Site::AfterMotion(joint),
            twist: j.unit_twist(),
            slot,
            role: Role::JointError { joint },
        });
        for m in chain.mimics.iter().filter(|m| m.master == joint) {
            self.terms.push(SiteTerm {
                site: Site::AfterMotion(m.joint),
                twist: chain.joints[m.joint].unit_twist() * m.multiplier,
                slot,
                role: Role::JointError { joint },
            });
        }
    }

    /// Adds a deviation of link parameter `parameter` (index into the chain's link parameters),
    /// unchecked (see [`Inputs::builder`]).
    ///
    /// # Panics
    /// If `parameter` is not a link parameter of `chain`.
    pub fn add_link_error_unchecked(&mut self, prefix: &str, chain: &Chain, parameter: usize, value: Uncertain) {
        let p = &chain.link_parameters[parameter];
        let slot = self.slot(format!("{prefix}link {}", p.name), value, p.dimension, Role::LinkError { parameter });
        self.terms.push(SiteTerm { site: p.site, twist: p.twist, slot, role: Role::LinkError { parameter } });
    }
}

/// Why `name` is no link parameter of `chain`, and the names it has: the DH parameters, or for a
/// URDF chain its joints' origin coordinates (the joints on the path, or the six coordinates of
/// a joint when the joint is right and the coordinate is not).
pub fn unknown_link_parameter(chain: &Chain, name: &str) -> String {
    let params = &chain.link_parameters;
    if params.is_empty() {
        return "the robot has no link parameters to deviate: link errors are deviations of DH parameters or of \
                a URDF robot's joint origins; give the robot by DH rows or by a URDF file"
            .to_owned();
    }
    // A URDF chain's parameters are `<joint>.xyz.x` … `<joint>.rpy.yaw`.
    let urdf: Vec<&str> = params.iter().filter_map(|p| p.name.strip_suffix(".xyz.x")).collect();
    if urdf.is_empty() {
        let names: Vec<&str> = params.iter().map(|p| p.name.as_str()).collect();
        return format!("the robot has no DH parameter `{name}`; it has {names:?}");
    }
    let coords = "xyz.x, xyz.y, xyz.z, rpy.roll, rpy.pitch, rpy.yaw";
    if let Some(joint) = urdf.iter().find(|j| name.strip_prefix(**j).is_some_and(|r| r.starts_with('.'))) {
        let rest = &name[joint.len() + 1..];
        return format!("joint `{joint}` has no origin coordinate `{rest}`: write `{joint}.C` with C one of {coords}");
    }
    format!(
        "`{name}` names no joint origin of the chain: write `JOINT.C` with JOINT a joint on the path from the base to \
         the tip link, one of {urdf:?}, and C one of {coords}"
    )
}

/// A joint of a chain named by its 0-based index or by its name (`joint 2`, or the URDF joint's
/// name).
pub trait JointId {
    /// The joint's 0-based index in `chain`.
    ///
    /// # Errors
    /// [`crate::Error::Input`] when the chain has no such joint.
    fn index_in(self, chain: &Chain) -> Result<usize>;
}

impl JointId for usize {
    fn index_in(self, chain: &Chain) -> Result<usize> {
        let n = chain.dof();
        if self < n {
            Ok(self)
        } else {
            Err(input(
                format!("joint index {self}"),
                format!("the chain has {n} joints, indexed 0 to {}", n.saturating_sub(1)),
            ))
        }
    }
}

impl JointId for &str {
    fn index_in(self, chain: &Chain) -> Result<usize> {
        chain.joints.iter().position(|j| j.name == self).ok_or_else(|| {
            let names: Vec<&str> = chain.joints.iter().map(|j| j.name.as_str()).collect();
            input(format!("joint `{self}`"), format!("the chain has no joint of that name; it has {names:?}"))
        })
    }
}

/// The checked builder of [`Inputs`] (see [`Inputs::builder`]): values in internal units
/// (radians, the chain's length unit); each call checks its value and returns the builder.
/// Whatever the order of the calls, the parameter vector `x` holds the clearances (by joint),
/// then the joint errors (by joint), then the link errors (in the chain's parameter order).
#[derive(Debug, Clone)]
pub struct InputsBuilder<'a> {
    chain: &'a Chain,
    clearances: Vec<Option<Clearance>>,
    joint_errors: Vec<Option<Uncertain>>,
    link_errors: Vec<Option<Uncertain>>,
}

impl InputsBuilder<'_> {
    /// Sets the clearance of one joint (replacing an earlier one).
    ///
    /// # Errors
    /// An unknown joint, or a parameter out of its domain ([`Clearance::check`]).
    pub fn clearance(mut self, joint: impl JointId, clearance: Clearance) -> Result<Self> {
        let j = joint.index_in(self.chain)?;
        clearance.check_of(&self.chain.joint_label(j))?;
        self.clearances[j] = Some(clearance);
        Ok(self)
    }

    /// Sets the same clearance on every joint.
    ///
    /// # Errors
    /// A parameter out of its domain ([`Clearance::check`]).
    pub fn clearance_all(mut self, clearance: Clearance) -> Result<Self> {
        for j in 0..self.chain.dof() {
            self = self.clearance(j, clearance)?;
        }
        Ok(self)
    }

    /// Removes the clearance of one joint.
    ///
    /// # Errors
    /// An unknown joint.
    pub fn no_clearance(mut self, joint: impl JointId) -> Result<Self> {
        let j = joint.index_in(self.chain)?;
        self.clearances[j] = None;
        Ok(self)
    }

    /// Sets the error added to one joint's value (an angle for a revolute joint, a length for a
    /// prismatic one; the SOFM paper's `θ = θ̄ + χ`).
    ///
    /// # Errors
    /// An unknown joint, a joint that mimics another (its master's error drives it), or a value
    /// out of its domain.
    pub fn joint_error(mut self, joint: impl JointId, value: Uncertain) -> Result<Self> {
        let j = joint.index_in(self.chain)?;
        if let Some(m) = self.chain.mimic_of(j) {
            let master = &self.chain.joints[m.master].name;
            return Err(input(
                format!("{} error", self.chain.joint_label(j)),
                format!(
                    "the joint mimics joint `{master}` and has no actuator of its own: `{master}`'s error drives it \
                     (times the multiplier {}); give the error on `{master}`",
                    m.multiplier
                ),
            ));
        }
        let name = format!("{} error", self.chain.joint_label(j));
        self.joint_errors[j] = Some(value.validate(&name).map_err(|e| e.at_input(&name))?);
        Ok(self)
    }

    /// Sets the same error on every independent joint's value (a joint that mimics another
    /// follows its master's error).
    ///
    /// # Errors
    /// A value out of its domain.
    pub fn joint_error_all(mut self, value: Uncertain) -> Result<Self> {
        for j in self.chain.independent_joints() {
            self = self.joint_error(j, value)?;
        }
        Ok(self)
    }

    /// Sets the deviation of the link parameter `name` (a length or an angle as the parameter
    /// is): a DH parameter (`a2`, `d4`, `alpha1`, `theta3`, …) or a URDF joint's origin
    /// coordinate (`elbow_joint.xyz.z`, `elbow_joint.rpy.roll`, …).
    ///
    /// # Errors
    /// A chain without link parameters, an unknown name, or a value out of its domain.
    pub fn link_error(mut self, name: &str, value: Uncertain) -> Result<Self> {
        let params = &self.chain.link_parameters;
        let label = format!("link {name}");
        let Some(k) = params.iter().position(|p| p.name == name) else {
            return Err(input(label, unknown_link_parameter(self.chain, name)));
        };
        self.link_errors[k] = Some(value.validate(&label).map_err(|e| e.at_input(&label))?);
        Ok(self)
    }

    /// The inputs.
    pub fn build(self) -> Inputs {
        let mut inputs = Inputs::default();
        for (j, c) in self.clearances.iter().enumerate() {
            if let Some(c) = c {
                inputs.add_joint_clearance_unchecked("", self.chain, j, c.values());
            }
        }
        for (j, v) in self.joint_errors.iter().enumerate() {
            if let Some(v) = v {
                inputs.add_joint_error_unchecked("", self.chain, j, *v);
            }
        }
        for (k, v) in self.link_errors.iter().enumerate() {
            if let Some(v) = v {
                inputs.add_link_error_unchecked("", self.chain, k, *v);
            }
        }
        inputs
    }
}
