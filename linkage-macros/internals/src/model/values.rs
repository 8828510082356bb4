//! Numbers of a description: units, conversion to SI, range checks and runtime parameters.

use super::{Errors, Param, Value};
use crate::parse::{Item, Num};

/// Conversion factors to SI from the units a file declares.
pub struct Units {
    /// Metres per length unit, and its name.
    pub length: f64,
    pub length_name: &'static str,
    angle: f64,
    mass: f64,
    inertia: f64,
}

impl Units {
    /// The units set by the `units(...)` statements (SI where none is given).
    pub fn from_items(items: &[Item], errors: &mut Errors) -> Units {
        let mut units = Units {
            length: 1.0,
            length_name: "m",
            angle: 1.0,
            mass: 1.0,
            inertia: 1.0,
        };
        for item in items {
            let Item::Units(list) = item else { continue };
            for u in list {
                let factor = match (u.quantity.to_string().as_str(), u.unit.to_string().as_str()) {
                    ("length", "m") => Some((&mut units.length, 1.0)),
                    ("length", "cm") => Some((&mut units.length, 1e-2)),
                    ("length", "mm") => Some((&mut units.length, 1e-3)),
                    ("angle", "rad") => Some((&mut units.angle, 1.0)),
                    ("angle", "deg") => Some((&mut units.angle, std::f64::consts::PI / 180.0)),
                    ("mass", "kg") => Some((&mut units.mass, 1.0)),
                    ("mass", "g") => Some((&mut units.mass, 1e-3)),
                    ("inertia", "kgm2") => Some((&mut units.inertia, 1.0)),
                    ("inertia", "kgmm2") => Some((&mut units.inertia, 1e-6)),
                    ("inertia", "gcm2") => Some((&mut units.inertia, 1e-7)),
                    ("length" | "angle" | "mass" | "inertia", _) => {
                        errors.push(
                            u.unit.span(),
                            format!(
                                "unknown unit `{}` for {}: expected {}",
                                u.unit,
                                u.quantity,
                                match u.quantity.to_string().as_str() {
                                    "length" => "m, cm or mm",
                                    "angle" => "rad or deg",
                                    "mass" => "kg or g",
                                    _ => "kgm2, kgmm2 or gcm2",
                                }
                            ),
                        );
                        None
                    }
                    _ => {
                        errors.push(
                            u.quantity.span(),
                            format!(
                                "unknown quantity `{}`: expected length, angle, mass or inertia",
                                u.quantity
                            ),
                        );
                        None
                    }
                };
                if let Some((slot, f)) = factor {
                    *slot = f;
                }
                if u.quantity == "length" {
                    units.length_name = match u.unit.to_string().as_str() {
                        "cm" => "cm",
                        "mm" => "mm",
                        _ => "m",
                    };
                }
            }
        }
        units
    }
}

/// The physical quantity a number measures, which picks its unit.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    Length,
    Angle,
    Mass,
    Inertia,
    /// Already in SI (gravity).
    Si,
}

/// What a number must be.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Range {
    Any,
    Positive,
    NonNegative,
}

/// Converts numbers to SI and registers runtime parameters, checking ranges.
pub struct Values {
    pub units: Units,
    pub params: Vec<Param>,
}

impl Values {
    pub fn new(units: Units) -> Values {
        Values {
            units,
            params: Vec::new(),
        }
    }

    /// `num` in SI units; an error (recorded, not returned) if it is out of `range`, where
    /// `what` names it ("a crank length").
    pub fn value(
        &mut self,
        num: &Num,
        quantity: Quantity,
        what: &str,
        range: Range,
        errors: &mut Errors,
    ) -> Value {
        let factor = match quantity {
            Quantity::Length => self.units.length,
            Quantity::Angle => self.units.angle,
            Quantity::Mass => self.units.mass,
            Quantity::Inertia => self.units.inertia,
            Quantity::Si => 1.0,
        };
        let ok = match range {
            Range::Any => true,
            Range::Positive => num.value > 0.0,
            Range::NonNegative => num.value >= 0.0,
        };
        let need = match range {
            Range::Positive => "positive",
            Range::NonNegative => "non-negative",
            Range::Any => "finite",
        };
        if !num.value.is_finite() {
            errors.push_spanned(
                &num.tokens,
                format!(
                    "{what} must be finite, found `{}` (too large for f64)",
                    num.text
                ),
            );
        } else if !ok {
            errors.push_spanned(
                &num.tokens,
                format!("{what} must be {need}, found `{}`", num.text),
            );
        }
        let si = num.value * factor;
        match &num.param {
            None => Value::Const(si),
            Some(name) => {
                if let Some(first) = self.params.iter().find(|p| p.name == *name) {
                    errors.push(name.span(), format!("duplicate parameter name `{name}`"));
                    errors.push(first.name.span(), format!("`{name}` is first defined here"));
                }
                self.params.push(Param {
                    name: name.clone(),
                    default: si,
                });
                Value::Param(self.params.len() - 1)
            }
        }
    }
}
