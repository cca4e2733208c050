//! Micelle systems of formats 1 and 2, from before a system carried its sampling and its
//! thermostat and friction modes, and of format 4, from before its sampling carried the
//! checkpoint cadence, read and upgraded to the current layout. Those builds kept the missing
//! values only in the resolved spec the system embeds (`spec_toml`, every field written out),
//! so the upgrade reads them from there: a checkpoint, system file or recording of an older
//! build goes on with this one, bit for bit.

use super::{
    CutoffShift, FrictionReference, MicellePlan, MicelleSampling, MicelleSystem, PairTerms,
    ThermostatMode,
};
use serde::Deserialize;

/// The run plan of formats 1 and 2.
#[derive(Debug, Clone, Deserialize)]
pub struct PlanV2 {
    dt: f64,
    friction: f64,
    skin: f64,
    equilibration_steps: u64,
    warmup_steps: u64,
    warmup_force_cap: f64,
    warmup_friction: f64,
    shear_steps: u64,
    wall_thickness: f64,
    top_wall_velocity: f64,
    layer_thickness: f64,
    layers: usize,
}

/// A micelle system of formats 1 and 2.
#[derive(Debug, Clone, Deserialize)]
pub struct SystemV2 {
    box_lengths: [f64; 3],
    types: Vec<u8>,
    x: Vec<[f64; 3]>,
    v: Vec<[f64; 3]>,
    mass: f64,
    kt: f64,
    like: PairTerms,
    cross: PairTerms,
    shift: CutoffShift,
    table: Option<(f64, f64, u64, u64)>,
    seed: u64,
    plan: PlanV2,
    spec_toml: String,
}

/// The values the upgrade takes from the embedded spec (its other fields are not read).
#[derive(Deserialize)]
struct Carried {
    output: Output,
    analysis: Analysis,
    shear: Shear,
}

#[derive(Deserialize)]
struct Output {
    observables_every: u64,
    state_every: u64,
    scene_every: u64,
    // specs of builds before checkpoints have none: no checkpoints unless asked
    #[serde(default)]
    checkpoint_every: u64,
}

#[derive(Deserialize)]
struct Analysis {
    profile_every: u64,
    // specs of builds before the stress sampling have none: no stress samples
    #[serde(default)]
    stress_every: u64,
    bond_cutoff: f64,
    discard_steps: u64,
}

#[derive(Deserialize)]
struct Shear {
    thermostat: ThermostatMode,
    thermostat_every: u64,
    friction_reference: FrictionReference,
}

impl SystemV2 {
    /// The system in the current layout, with the values its spec carries; the error names
    /// the spec field that is missing or malformed.
    pub fn upgrade(self) -> Result<MicelleSystem, String> {
        let c: Carried = toml::from_str(&self.spec_toml).map_err(|e| {
            format!("upgrading a system of an older format: its embedded spec: {e}")
        })?;
        let p = self.plan;
        Ok(MicelleSystem {
            box_lengths: self.box_lengths,
            types: self.types,
            x: self.x,
            v: self.v,
            mass: self.mass,
            kt: self.kt,
            like: self.like,
            cross: self.cross,
            shift: self.shift,
            table: self.table,
            seed: self.seed,
            plan: MicellePlan {
                dt: p.dt,
                friction: p.friction,
                skin: p.skin,
                equilibration_steps: p.equilibration_steps,
                warmup_steps: p.warmup_steps,
                warmup_force_cap: p.warmup_force_cap,
                warmup_friction: p.warmup_friction,
                shear_steps: p.shear_steps,
                wall_thickness: p.wall_thickness,
                top_wall_velocity: p.top_wall_velocity,
                layer_thickness: p.layer_thickness,
                layers: p.layers,
                thermostat: c.shear.thermostat,
                thermostat_every: c.shear.thermostat_every,
                friction_reference: c.shear.friction_reference,
            },
            sampling: MicelleSampling {
                observables_every: c.output.observables_every,
                state_every: c.output.state_every,
                scene_every: c.output.scene_every,
                profile_every: c.analysis.profile_every,
                stress_every: c.analysis.stress_every,
                bond_cutoff: c.analysis.bond_cutoff,
                discard_steps: c.analysis.discard_steps,
                checkpoint_every: c.output.checkpoint_every,
            },
            spec_toml: self.spec_toml,
        })
    }
}

/// The sampling of format 4: no checkpoint cadence.
#[derive(Debug, Clone, Deserialize)]
pub struct SamplingV4 {
    observables_every: u64,
    state_every: u64,
    scene_every: u64,
    profile_every: u64,
    stress_every: u64,
    bond_cutoff: f64,
    discard_steps: u64,
}

/// A micelle system of format 4.
#[derive(Debug, Clone, Deserialize)]
pub struct SystemV4 {
    box_lengths: [f64; 3],
    types: Vec<u8>,
    x: Vec<[f64; 3]>,
    v: Vec<[f64; 3]>,
    mass: f64,
    kt: f64,
    like: PairTerms,
    cross: PairTerms,
    shift: CutoffShift,
    table: Option<(f64, f64, u64, u64)>,
    seed: u64,
    plan: MicellePlan,
    sampling: SamplingV4,
    spec_toml: String,
}

/// The embedded spec's checkpoint cadence, the one value format 4 lacks.
#[derive(Deserialize)]
struct CarriedOutput {
    output: Output,
}

impl SystemV4 {
    /// The system in the current layout, the checkpoint cadence from its embedded spec.
    pub fn upgrade(self) -> Result<MicelleSystem, String> {
        let c: CarriedOutput = toml::from_str(&self.spec_toml)
            .map_err(|e| format!("upgrading a system of format 4: its embedded spec: {e}"))?;
        let s = self.sampling;
        Ok(MicelleSystem {
            box_lengths: self.box_lengths,
            types: self.types,
            x: self.x,
            v: self.v,
            mass: self.mass,
            kt: self.kt,
            like: self.like,
            cross: self.cross,
            shift: self.shift,
            table: self.table,
            seed: self.seed,
            plan: self.plan,
            sampling: MicelleSampling {
                observables_every: s.observables_every,
                state_every: s.state_every,
                scene_every: s.scene_every,
                profile_every: s.profile_every,
                stress_every: s.stress_every,
                bond_cutoff: s.bond_cutoff,
                discard_steps: s.discard_steps,
                checkpoint_every: c.output.checkpoint_every,
            },
            spec_toml: self.spec_toml,
        })
    }
}
