//! Results as reported: the one place where they are converted from internal units (radians) to
//! the file units of a robot (its angle unit).

use crate::propagation::ErrorKind;
use crate::propagation::inputs::InputParameter;
use crate::reliability::methods::{MethodResult, ZUnit};
use crate::units::{Dimension, Units};

impl MethodResult {
    /// Converts the result from internal units (radians) to the study's file units: design points
    /// per input dimension; for a rotation response, errors and their moments to the angle unit.
    pub fn to_file_units(&mut self, units: Units, response: ErrorKind, parameters: &[InputParameter]) {
        if let Some(dps) = self.design_points.as_mut() {
            for d in dps {
                for (x, p) in d.x.iter_mut().zip(parameters) {
                    *x = units.to_file(p.dimension, *x);
                }
            }
        }
        if response != ErrorKind::Rotation {
            return;
        }
        let f = units.to_file(Dimension::Angle, 1.0);
        let squared = self.z_unit == ZUnit::ResponseSquared;
        let fz = if squared { f * f } else { f };
        for v in [&mut self.e_alpha0, &mut self.upper_bound, &mut self.gap].into_iter().flatten() {
            *v *= f;
        }
        if let Some(c) = self.error_density.as_mut() {
            for (e, d) in c.iter_mut() {
                *e *= f;
                *d /= f;
            }
        }
        if let Some(m) = self.membership.as_mut() {
            for row in m {
                row[1] *= f;
                row[2] *= f;
            }
        }
        if let Some(m) = self.dp_mean.as_mut() {
            for v in m.iter_mut() {
                *v *= f;
            }
        }
        if let Some(c) = self.dp_cov.as_mut() {
            c.iter_mut().flatten().for_each(|v| *v *= f * f);
        }
        if let Some(m) = self.moments.as_mut() {
            m.mean *= fz;
            m.std *= fz;
        }
    }
}
