//! Design variants as data: changes of a URDF's inertials applied to the parsed model in memory
//! (the file on disk is never touched), e.g. the authors' robots whose trunk centre of mass sits
//! 100 mm forward.
//!
//! A change names a link and either edits that link's own `<inertial>` (its centre of mass moved
//! or set, its mass or rotational inertia set) or rigidly adds a payload to it. Changes apply in
//! order, each to the result of the ones before (two shifts of one link add up). Every number is
//! checked here ([`ModelChange::check`]); whether the link exists is checked when the model is
//! built.

use serde::{Deserialize, Serialize};

use super::urdf::{check_inertia_tensor, MAX_MASS, MAX_MOMENT, MAX_OFFSET};

/// One change of the model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelChange {
    /// The link whose inertial changes, or that carries the payload.
    pub link: String,
    /// Moves the link's centre of mass by this vector of the link's frame, m (its inertia about
    /// the centre of mass is kept).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub com_shift: Option<[f64; 3]>,
    /// Puts the link's centre of mass at this point of the link's frame, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub com: Option<[f64; 3]>,
    /// Sets the link's mass, kg (its inertia tensor is kept unless `inertia` is given too).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass: Option<f64>,
    /// Sets the link's rotational inertia about its centre of mass, in the axes of its
    /// `<inertial><origin rpy>` (the link's own axes when that has none, as in the A1's URDF).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia: Option<Inertia>,
    /// Fixes a payload to the link (alone in its change: not with the fields above).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub payload: Option<Payload>,
}

/// A rotational inertia about a centre of mass, kg m^2, as a URDF `<inertia>` writes it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Inertia {
    /// Moment about x.
    pub ixx: f64,
    /// Moment about y.
    pub iyy: f64,
    /// Moment about z.
    pub izz: f64,
    /// Product xy.
    pub ixy: f64,
    /// Product xz.
    pub ixz: f64,
    /// Product yz.
    pub iyz: f64,
}

impl Inertia {
    /// The symmetric 3x3 matrix.
    pub fn matrix(&self) -> [[f64; 3]; 3] {
        [[self.ixx, self.ixy, self.ixz], [self.ixy, self.iyy, self.iyz], [self.ixz, self.iyz, self.izz]]
    }

    /// Every entry finite and at most [`MAX_MOMENT`], and a tensor some mass distribution of
    /// `mass` has (positive definite, principal moments within the triangle inequality, or all
    /// zero: a point mass).
    fn check(&self, mass: f64) -> Result<(), String> {
        let entries = [self.ixx, self.iyy, self.izz, self.ixy, self.ixz, self.iyz];
        if entries.iter().any(|v| !v.is_finite()) {
            return Err(format!("every entry must be a finite number, got {entries:?}"));
        }
        if entries.iter().any(|v| v.abs() > MAX_MOMENT) {
            return Err(format!("an entry is beyond {MAX_MOMENT} kg m^2, not a robot's link"));
        }
        check_inertia_tensor(&self.matrix(), mass)
    }
}

/// A rigid payload fixed to a link.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Payload {
    /// Its mass, kg (positive).
    pub mass: f64,
    /// Its centre of mass in the link's frame, m.
    pub position: [f64; 3],
    /// Its rotational inertia about its centre of mass in the link's axes (default: none, a
    /// point mass).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub inertia: Option<Inertia>,
}

/// A vector of metres: finite and at most [`MAX_OFFSET`] in each component.
fn check_offset(v: [f64; 3]) -> Result<(), String> {
    if v.iter().any(|x| !x.is_finite()) {
        return Err(format!("must be three finite numbers of metres, got {v:?}"));
    }
    if v.iter().any(|x| x.abs() > MAX_OFFSET) {
        return Err(format!("{v:?}: an offset beyond {MAX_OFFSET} m is not a robot's"));
    }
    Ok(())
}

/// A mass: finite, at most [`MAX_MASS`], and positive or (when `zero_allowed`) zero.
fn check_mass(mass: f64, zero_allowed: bool) -> Result<(), String> {
    let sign_ok = if zero_allowed { mass >= 0.0 } else { mass > 0.0 };
    if !(mass.is_finite() && sign_ok) {
        let what = if zero_allowed { "non-negative" } else { "positive" };
        return Err(format!("must be a {what} number of kg, got {mass}"));
    }
    if mass > MAX_MASS {
        return Err(format!("{mass:e} kg is beyond {MAX_MASS:e} kg, not a robot's link"));
    }
    Ok(())
}

impl ModelChange {
    /// Checks the change's own numbers and that it says one thing; `Err((field, reason))` with
    /// the field below the change, e.g. `payload.mass`.
    pub fn check(&self) -> Result<(), (String, String)> {
        fn at(field: &'static str) -> impl Fn(String) -> (String, String) {
            move |reason| (field.to_string(), reason)
        }
        let edits_link =
            self.com_shift.is_some() || self.com.is_some() || self.mass.is_some() || self.inertia.is_some();
        if self.com_shift.is_some() && self.com.is_some() {
            return Err(at("com")(
                "give either `com` (where it is) or `com_shift` (how far it moves), not both".into(),
            ));
        }
        if let Some(v) = self.com_shift {
            check_offset(v).map_err(at("com_shift"))?;
        }
        if let Some(v) = self.com {
            check_offset(v).map_err(at("com"))?;
        }
        if let Some(m) = self.mass {
            check_mass(m, true).map_err(at("mass"))?;
        }
        if let Some(inertia) = &self.inertia {
            // Against the new mass when it is set; against the link's own one when the model is built.
            inertia.check(self.mass.unwrap_or(1.0)).map_err(at("inertia"))?;
        }
        match &self.payload {
            Some(_) if edits_link => Err(at("payload")(
                "a payload is a change of its own: move com_shift, com, mass and inertia into another change".into(),
            )),
            Some(p) => {
                check_mass(p.mass, false).map_err(at("payload.mass"))?;
                check_offset(p.position).map_err(at("payload.position"))?;
                match &p.inertia {
                    Some(inertia) => inertia.check(p.mass).map_err(at("payload.inertia")),
                    None => Ok(()),
                }
            }
            None if !edits_link => {
                Err(at("link")("the change changes nothing: give com_shift, com, mass, inertia or payload".into()))
            }
            None => Ok(()),
        }
    }

    /// The field a failure of the changed link's inertial is blamed on: the one that set the
    /// tensor or the mass.
    pub(crate) fn inertial_field(&self) -> &'static str {
        if self.inertia.is_some() {
            "inertia"
        } else if self.mass.is_some() {
            "mass"
        } else {
            "link"
        }
    }
}
