//! `data/reproduce/reproduce.toml`: which runs make which figure, as data.

use serde::Deserialize;
use std::path::{Path, PathBuf};

/// The whole manifest.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    pub version: u32,
    pub base: String,
    pub alphas: Vec<f64>,
    pub densities_percent: Vec<f64>,
    pub gravity_readings: Vec<String>,
    /// The grid of fig. 3.8 under the gravity readings after the first (a comparison: coarser).
    pub other_readings: Cells,
    /// A run that blows up at the automatic step is run once more at this stability fraction
    /// (0: never); the report lists such runs.
    pub retry_stability_fraction: f64,
    pub no_gravity: Vec<String>,
    pub quick: Quick,
    pub fig2_3: Fig23,
    pub fig2_5: Times,
    pub fig2_6: Fig26,
    pub fig3_2: AlphasStrains,
    pub fig3_3: Strains,
    pub fig3_4: Alphas,
    pub appendix_c: Strains,
    pub fig_a2: FigA2,
    pub fig3_9a: Sets,
    pub fig3_9b: Sets,
    pub extremes: Extremes,
    pub robustness: Robustness,
}

/// A grid of (α, density excess) cells.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Cells {
    pub alphas: Vec<f64>,
    pub densities_percent: Vec<f64>,
}

/// The robustness section: one setting changed at a time (`figures/robustness.rs`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Robustness {
    /// Overrides of the variant the section runs under (empty: the base spec).
    pub sets: Vec<String>,
    pub rings: Vec<u32>,
    /// Share of the rings that form the shoulder when the ring count changes.
    pub shoulder_share: f64,
    pub beads_per_ring: Vec<u32>,
    pub shoulder_angles_deg: Vec<f64>,
    pub drag_anisotropy: Vec<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Quick {
    pub sets: Vec<String>,
    pub alphas: Vec<f64>,
    pub densities_percent: Vec<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fig23 {
    pub strains: Vec<f64>,
    pub k_scales: Vec<f64>,
    pub k_scale_strain: f64,
    pub quick_strains: Vec<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Times {
    pub times: Vec<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fig26 {
    pub scales: Vec<f64>,
    pub sets: Vec<String>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AlphasStrains {
    pub alphas: Vec<f64>,
    pub strains: Vec<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Strains {
    pub strains: Vec<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Alphas {
    pub alphas: Vec<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FigA2 {
    pub low_energy_young_body_pa: f64,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sets {
    pub sets: Vec<String>,
    /// The α columns.
    pub alphas: Vec<f64>,
    /// The density rows; absent: the main grid's.
    #[serde(default)]
    pub densities_percent: Option<Vec<f64>>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Extremes {
    pub low_young_body_pa: f64,
    pub high_young_body_pa: f64,
    pub high_sets: Vec<String>,
    pub alphas: Vec<f64>,
    pub densities_percent: Vec<f64>,
}

/// Reads a TOML data file of the reproduction whose `version` must be 1; errors name the file
/// and the field.
pub fn load_toml<T: serde::de::DeserializeOwned>(
    path: &Path,
    version: impl Fn(&T) -> u32,
) -> Result<T, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let m: T = toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let v = version(&m);
    if v != 1 {
        return Err(format!(
            "{}: version = {v} is not supported (this build reads 1)",
            path.display()
        ));
    }
    Ok(m)
}

impl Manifest {
    /// Loads the manifest; errors name the file and the field.
    pub fn load(path: &Path) -> Result<(Self, PathBuf), String> {
        let m: Manifest = load_toml(path, |m: &Manifest| m.version)?;
        let base = path.parent().unwrap_or(Path::new(".")).join(&m.base);
        Ok((m, base))
    }

    /// The manifest reduced to the `--quick` subset.
    pub fn quick(mut self) -> Self {
        self.alphas = self.quick.alphas.clone();
        self.densities_percent = self.quick.densities_percent.clone();
        for f in [&mut self.fig3_9a, &mut self.fig3_9b] {
            f.alphas = self.alphas.clone();
            f.densities_percent = None;
        }
        self.other_readings = Cells {
            alphas: self.alphas.clone(),
            densities_percent: self.densities_percent.clone(),
        };
        self.fig2_3.strains = self.fig2_3.quick_strains.clone();
        self.fig2_3.k_scales.truncate(3);
        self.fig2_5.times.retain(|t| *t <= 300.0);
        self.extremes.alphas.truncate(2);
        self.extremes.densities_percent.truncate(2);
        let ends = |v: &mut Vec<u32>| {
            if v.len() > 2 {
                *v = vec![v[0], v[v.len() - 1]];
            }
        };
        ends(&mut self.robustness.rings);
        ends(&mut self.robustness.beads_per_ring);
        self.robustness.shoulder_angles_deg.truncate(1);
        self.robustness.drag_anisotropy.truncate(1);
        self
    }
}
