//! The parameter table both nodes serve through `param_server` (issue 19): values,
//! descriptors (description from the node's `SPECS`, ranges and constraints from a table
//! beside it, read-only unless the node says otherwise) and `set` with the node's own
//! validation. A parameter that cannot change while running is refused with the reason and
//! the way to change it; one that can is checked by the node's `validate` on the whole
//! updated table (so cross-checks such as `pao.error <= pao.warn` hold) and then applied.
use std::collections::BTreeMap;
use std::sync::Mutex;

use ros2_client::ParameterValue;

use super::param_server::{type_of, Descriptor, FloatingPointRange, IntegerRange, ParamHandler};
use crate::ros::params::ParamSpec;

/// The range and constraint text of one parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constraint {
    pub name: &'static str,
    /// Inclusive floating-point range.
    pub float: Option<(f64, f64)>,
    /// Inclusive integer range.
    pub int: Option<(i64, i64)>,
    /// What the range cannot say (`> 0`, a choice of strings, a cross-check).
    pub text: &'static str,
}

pub const fn float(name: &'static str, lo: f64, hi: f64, text: &'static str) -> Constraint {
    Constraint {
        name,
        float: Some((lo, hi)),
        int: None,
        text,
    }
}
pub const fn int(name: &'static str, lo: i64, hi: i64, text: &'static str) -> Constraint {
    Constraint {
        name,
        float: None,
        int: Some((lo, hi)),
        text,
    }
}
pub const fn text(name: &'static str, text: &'static str) -> Constraint {
    Constraint {
        name,
        float: None,
        int: None,
        text,
    }
}

/// Applies a validated change: gets the whole updated table and the changes.
pub type Apply = Box<
    dyn Fn(&BTreeMap<String, ParameterValue>, &[(String, ParameterValue)]) -> Result<(), String>
        + Send
        + Sync,
>;

/// A node's table.
pub struct Table {
    pub specs: &'static [ParamSpec],
    pub constraints: &'static [Constraint],
    /// Names that may change while running.
    pub runtime: Vec<&'static str>,
    /// Why a read-only name is (`None`: the generic reason).
    pub read_only_reason: fn(&str) -> Option<&'static str>,
    values: Mutex<BTreeMap<String, ParameterValue>>,
    apply: Apply,
}

impl Table {
    pub fn new(
        specs: &'static [ParamSpec],
        constraints: &'static [Constraint],
        runtime: Vec<&'static str>,
        read_only_reason: fn(&str) -> Option<&'static str>,
        values: Vec<(&'static str, ParameterValue)>,
        apply: Apply,
    ) -> Table {
        Table {
            specs,
            constraints,
            runtime,
            read_only_reason,
            values: Mutex::new(
                values
                    .into_iter()
                    .map(|(k, v)| (k.to_string(), v))
                    .collect(),
            ),
            apply,
        }
    }

    fn refusal(&self, name: &str) -> String {
        let why = (self.read_only_reason)(name).unwrap_or(
            "it is fixed at start-up (the node's DDS entities and step core were built from it)",
        );
        format!(
            "parameter {name} is read-only: {why}; restart the node with --ros-args -p {name}:=VALUE"
        )
    }
}

/// A value of the declared type (an integer is accepted for a double, as the YAML files).
fn coerce(
    name: &str,
    declared: &ParameterValue,
    v: ParameterValue,
) -> Result<ParameterValue, String> {
    use ParameterValue as V;
    match (declared, v) {
        (V::Double(_), V::Integer(i)) => Ok(V::Double(i as f64)),
        (d, v) if type_of(d) == type_of(&v) => Ok(v),
        (d, v) => Err(format!(
            "parameter {name} is of type {}, not {}",
            type_label(type_of(d)),
            type_label(type_of(&v))
        )),
    }
}

fn type_label(t: u8) -> &'static str {
    [
        "not set",
        "bool",
        "integer",
        "double",
        "string",
        "byte array",
        "bool array",
        "integer array",
        "double array",
        "string array",
    ]
    .get(t as usize)
    .copied()
    .unwrap_or("unknown")
}

impl ParamHandler for Table {
    fn names(&self) -> Vec<String> {
        self.values
            .lock()
            .map(|v| v.keys().cloned().collect())
            .unwrap_or_default()
    }

    fn get(&self, name: &str) -> Option<ParameterValue> {
        self.values.lock().ok()?.get(name).cloned()
    }

    fn describe(&self, name: &str) -> Option<Descriptor> {
        let value = self.get(name)?;
        let spec = self.specs.iter().find(|s| s.name == name);
        let c = self.constraints.iter().find(|c| c.name == name);
        let runtime = self.runtime.contains(&name);
        let mut constraints = c.map_or(String::new(), |c| c.text.to_string());
        if runtime {
            let add = "settable at run time";
            constraints = if constraints.is_empty() {
                add.into()
            } else {
                format!("{constraints}; {add}")
            };
        }
        Some(Descriptor {
            name: name.to_string(),
            r#type: type_of(&value),
            description: spec.map_or(String::new(), |s| s.description.to_string()),
            additional_constraints: constraints,
            read_only: !runtime,
            dynamic_typing: false,
            floating_point_range: c
                .and_then(|c| c.float)
                .map(|(from_value, to_value)| FloatingPointRange {
                    from_value,
                    to_value,
                    step: 0.0,
                })
                .into_iter()
                .collect(),
            integer_range: c
                .and_then(|c| c.int)
                .map(|(from_value, to_value)| IntegerRange {
                    from_value,
                    to_value,
                    step: 0,
                })
                .into_iter()
                .collect(),
        })
    }

    fn set_all(&self, changes: &[(String, ParameterValue)]) -> Result<(), String> {
        let mut values = self
            .values
            .lock()
            .map_err(|_| "parameter table lock poisoned")?;
        let mut next = values.clone();
        let mut coerced = Vec::with_capacity(changes.len());
        for (name, v) in changes {
            let Some(current) = values.get(name) else {
                return Err(format!("parameter {name} is not declared by this node"));
            };
            let v = coerce(name, current, v.clone())?;
            if &v == current {
                // Setting the current value is always fine (ros2 param load of a dump).
                continue;
            }
            if !self.runtime.contains(&name.as_str()) {
                return Err(self.refusal(name));
            }
            next.insert(name.clone(), v.clone());
            coerced.push((name.clone(), v));
        }
        if coerced.is_empty() {
            return Ok(());
        }
        (self.apply)(&next, &coerced)?;
        *values = next;
        Ok(())
    }
}

/// Checks a constraint table against the node's validation: both ends of every range are
/// accepted, and a value just outside is refused. Used by the nodes' tests.
pub fn check_ranges(
    constraints: &[Constraint],
    defaults: &BTreeMap<String, ParameterValue>,
    validate: impl Fn(&BTreeMap<String, ParameterValue>) -> Result<(), String>,
) -> Result<(), String> {
    use ParameterValue as V;
    let with = |name: &str, v: ParameterValue| {
        let mut m = defaults.clone();
        m.insert(name.to_string(), v);
        validate(&m)
    };
    for c in constraints {
        if !defaults.contains_key(c.name) {
            return Err(format!("constraint for undeclared {}", c.name));
        }
        if let Some((lo, hi)) = c.float {
            for x in [lo, hi] {
                with(c.name, V::Double(x))
                    .map_err(|e| format!("{}: {x} in range but refused: {e}", c.name))?;
            }
            let step = |x: f64| (x.abs() * 1e-6).max(1e-9);
            for x in [lo - step(lo), hi + step(hi)] {
                if with(c.name, V::Double(x)).is_ok() {
                    return Err(format!("{}: {x} outside [{lo}, {hi}] but accepted", c.name));
                }
            }
        }
        if let Some((lo, hi)) = c.int {
            for x in [lo, hi] {
                with(c.name, V::Integer(x))
                    .map_err(|e| format!("{}: {x} in range but refused: {e}", c.name))?;
            }
            for x in [lo - 1, hi + 1] {
                if with(c.name, V::Integer(x)).is_ok() {
                    return Err(format!("{}: {x} outside [{lo}, {hi}] but accepted", c.name));
                }
            }
        }
    }
    Ok(())
}
