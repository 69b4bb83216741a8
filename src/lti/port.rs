//! Named, unit-carrying model inputs and outputs.
use serde::{Deserialize, Serialize};

use super::error::{LtiError, Result};

/// One input or output of a model: a name (unique on its side) and an SI unit string.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Port {
    pub name: String,
    pub unit: String,
}

impl Port {
    pub fn new(name: impl Into<String>, unit: impl Into<String>) -> Self {
        Port {
            name: name.into(),
            unit: unit.into(),
        }
    }
}

/// Checks that every name is non-empty and unique; `side` is used in the message.
/// O(n) with a hash set (the pairwise scan took 58 s for a 100000-input model, issue 17).
pub fn check_unique(side: &str, ports: &[Port]) -> Result<()> {
    let mut seen = std::collections::HashSet::with_capacity(ports.len());
    for (i, p) in ports.iter().enumerate() {
        if p.name.trim().is_empty() {
            return Err(LtiError::PortName {
                side: side.into(),
                reason: format!("entry {i} has an empty name"),
            });
        }
        if !seen.insert(p.name.as_str()) {
            return Err(LtiError::PortName {
                side: side.into(),
                reason: format!("'{}' appears more than once", p.name),
            });
        }
    }
    Ok(())
}

/// Index of the port called `name`, or an error listing the names there are.
pub fn find(side: &str, ports: &[Port], name: &str) -> Result<usize> {
    ports
        .iter()
        .position(|p| p.name == name)
        .ok_or_else(|| LtiError::UnknownPort {
            side: side.into(),
            name: name.into(),
            available: names(ports).join(", "),
        })
}

pub fn names(ports: &[Port]) -> Vec<String> {
    ports.iter().map(|p| p.name.clone()).collect()
}

/// Ports named `prefix0..prefixN-1` with a common unit, for generated models.
pub fn numbered(prefix: &str, n: usize, unit: &str) -> Vec<Port> {
    (0..n)
        .map(|i| Port::new(format!("{prefix}{i}"), unit))
        .collect()
}
