//! Hydra networks of formats 2 and 3, from before a network carried its [`RunLabel`], read and
//! upgraded to the current layout. Those builds kept the label's values only in the resolved
//! spec the network embeds (`spec_toml`, every field written out), so the upgrade reads them
//! from there: a network file, checkpoint or recording of an older build goes on with this
//! one.

use super::{BuildReport, Criteria, Damping, Floor, Network, RunLabel, RunPlan, Spring};
use serde::Deserialize;

/// A network of formats 2 and 3.
#[derive(Debug, Clone, Deserialize)]
pub struct NetworkV3 {
    rings: u32,
    beads_per_ring: u32,
    shoulder_rings: u32,
    positions: Vec<[f64; 3]>,
    masses: Vec<f64>,
    drag: Vec<f64>,
    damping: Damping,
    anchored: Vec<bool>,
    external_force: Vec<[f64; 3]>,
    springs: Vec<Spring>,
    floor: Option<Floor>,
    plan: RunPlan,
    units: units::Units,
    report: BuildReport,
    criteria: Criteria,
    spec_toml: String,
    code_version: String,
}

/// The label's values in the embedded spec (its other fields are not read).
#[derive(Deserialize)]
struct Carried {
    name: String,
    elasticity: Elasticity,
    environment: Environment,
}

#[derive(Deserialize)]
struct Elasticity {
    strain: f64,
}

#[derive(Deserialize)]
struct Environment {
    gravity: bool,
    density_excess: f64,
}

impl NetworkV3 {
    /// The network in the current layout, labelled from its spec; the error names the spec
    /// field that is missing or malformed.
    pub fn upgrade(self) -> Result<Network, String> {
        let c: Carried = toml::from_str(&self.spec_toml).map_err(|e| {
            format!("upgrading a network of an older format: its embedded spec: {e}")
        })?;
        Ok(Network {
            rings: self.rings,
            beads_per_ring: self.beads_per_ring,
            shoulder_rings: self.shoulder_rings,
            positions: self.positions,
            masses: self.masses,
            drag: self.drag,
            damping: self.damping,
            anchored: self.anchored,
            external_force: self.external_force,
            springs: self.springs,
            floor: self.floor,
            plan: self.plan,
            units: self.units,
            report: self.report,
            criteria: self.criteria,
            label: RunLabel {
                name: c.name,
                strain: c.elasticity.strain,
                density_excess: c.environment.density_excess,
                gravity: c.environment.gravity,
            },
            spec_toml: self.spec_toml,
            code_version: self.code_version,
        })
    }
}
