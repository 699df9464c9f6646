//! Units of a study: lengths in metres or millimetres as given, angles in degrees or radians in
//! files and radians inside. Conversion happens once, at validation, and once on output.

/// The length unit of a study; lengths are kept in this unit inside the library too.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum LengthUnit {
    /// Metres.
    #[cfg_attr(feature = "serde", serde(rename = "m"))]
    Metre,
    /// Millimetres.
    #[cfg_attr(feature = "serde", serde(rename = "mm"))]
    Millimetre,
}

impl LengthUnit {
    /// How many of this unit make one metre.
    pub fn per_metre(self) -> f64 {
        match self {
            Self::Metre => 1.0,
            Self::Millimetre => 1000.0,
        }
    }
    /// The unit's symbol as written in files.
    pub fn symbol(self) -> &'static str {
        match self {
            Self::Metre => "m",
            Self::Millimetre => "mm",
        }
    }
}

/// The angle unit of a study's files; angles are radians inside the library.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum AngleUnit {
    /// Degrees.
    #[cfg_attr(feature = "serde", serde(rename = "deg"))]
    Degree,
    /// Radians.
    #[cfg_attr(feature = "serde", serde(rename = "rad"))]
    Radian,
}

impl AngleUnit {
    /// Converts a value in this unit to radians.
    pub fn to_rad(self, v: f64) -> f64 {
        match self {
            Self::Degree => v.to_radians(),
            Self::Radian => v,
        }
    }
    /// Converts radians to this unit.
    pub fn from_rad(self, v: f64) -> f64 {
        match self {
            Self::Degree => v.to_degrees(),
            Self::Radian => v,
        }
    }
    /// The unit's symbol as written in files.
    pub fn symbol(self) -> &'static str {
        match self {
            Self::Degree => "deg",
            Self::Radian => "rad",
        }
    }
}

/// Whether a geometric parameter is a length or an angle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dimension {
    /// A length, in the study's length unit.
    Length,
    /// An angle, radians inside.
    Angle,
}

/// The pair of units of a study.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Units {
    /// Unit of lengths (and of prismatic joint values).
    pub length: LengthUnit,
    /// Unit of angles in files (and of revolute joint values).
    pub angle: AngleUnit,
}

impl Units {
    /// Converts `v` of `dimension` from internal units (radians) to these file units (the one
    /// conversion of results on output).
    pub fn to_file(self, dimension: Dimension, v: f64) -> f64 {
        match dimension {
            Dimension::Angle => self.angle.from_rad(v),
            Dimension::Length => v,
        }
    }

    /// Metres and radians (the default).
    pub const M_RAD: Self = Self { length: LengthUnit::Metre, angle: AngleUnit::Radian };
    /// Metres and degrees.
    pub const M_DEG: Self = Self { length: LengthUnit::Metre, angle: AngleUnit::Degree };
    /// Millimetres and degrees.
    pub const MM_DEG: Self = Self { length: LengthUnit::Millimetre, angle: AngleUnit::Degree };
    /// Millimetres and radians.
    pub const MM_RAD: Self = Self { length: LengthUnit::Millimetre, angle: AngleUnit::Radian };
}

impl Default for Units {
    fn default() -> Self {
        Self { length: LengthUnit::Metre, angle: AngleUnit::Radian }
    }
}
