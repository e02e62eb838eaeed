//! Jumping-robot muscle data (thesis ch. 4): a blocked-force grid from the simulator's mesh
//! muscle model and a water-fill volume test from thesis Table 4.1, so a fitted model can be
//! exported into the actuation TOML. Virtual bench.

use super::noise::{Noise, gaussian};
use super::{Column, Dataset, logged};
use crate::muscle::{MeshSmooth, MuscleVolume};
use rand_chacha::ChaCha8Rng;

/// Grid pressures, kPa gauge: 0 to 620 in 20-kPa steps (chosen).
pub const MESH_PRESSURE_STEP_KPA: f64 = 20.0;
/// Number of grid pressures.
pub const MESH_PRESSURES: usize = 32;
/// Grid contraction step, cm (chosen); each pressure's row ends at its free contraction.
pub const MESH_CONTRACTION_STEP_CM: f64 = 0.1;
/// Volume test contractions: 0 to 7 cm (thesis Table 4.1's range) in 0.25-cm steps (chosen).
pub const MESH_VOLUME_STEP_CM: f64 = 0.25;
/// Number of volume-test points.
pub const MESH_VOLUMES: usize = 29;

/// Virtual bench: the `mesh_blocked_force` dataset: `MeshSmooth::new(true)` forces on the
/// grid plus N(0, σ) with σ = `noise.mesh_force_fraction` × the grid's largest force.
pub fn mesh_blocked_force(noise: &Noise, rng: &mut ChaCha8Rng) -> Dataset {
    let model = MeshSmooth::new(true);
    let mut grid = Vec::new();
    for i in 0..MESH_PRESSURES {
        let g = MESH_PRESSURE_STEP_KPA * i as f64;
        let (x0, _) = model.max_contraction_cm(g);
        let x0 = if g > 0.0 { x0.max(0.0) } else { 0.0 };
        let mut k = 0;
        loop {
            let x = MESH_CONTRACTION_STEP_CM * k as f64;
            if x >= x0 {
                break;
            }
            grid.push((g, x));
            k += 1;
        }
        grid.push((g, x0));
    }
    let f_max = grid.iter().map(|&(g, x)| model.eval_kpa_cm(g, x).0).fold(0.0, f64::max);
    let sigma = noise.mesh_force_fraction * f_max;
    let force: Vec<f64> = grid
        .iter()
        .map(|&(g, x)| model.eval_kpa_cm(g, x).0 + gaussian(rng, sigma))
        .collect();
    let d = noise.logger_decimals;
    Dataset {
        file_stem: "mesh_blocked_force".to_string(),
        description: format!(
            "Virtual bench: blocked-force grid of the jumping robot's mesh muscle from pamkit's MeshSmooth model \
             (x0 held beyond its peak), pressures 0-620 kPa gauge in 20-kPa steps, contractions from 0 in 0.1-cm \
             steps up to each pressure's free contraction, plus Gaussian force noise sigma = {:.2} N ({} % of the \
             largest force).",
            sigma,
            noise.mesh_force_fraction * 100.0
        ),
        columns: vec![
            Column {
                header: "pressure_kPa".into(),
                values: grid.iter().map(|p| p.0).collect(),
            },
            Column {
                header: "contraction_cm".into(),
                values: logged(grid.iter().map(|p| p.1).collect(), 4, d),
            },
            Column {
                header: "force_N".into(),
                values: logged(force, 3, d),
            },
        ],
    }
}

/// Virtual bench: the `mesh_volume` dataset: thesis Table 4.1 volume over 0–7 cm plus
/// N(0, `noise.mesh_volume_m3`) (a water-fill test).
pub fn mesh_volume(noise: &Noise, rng: &mut ChaCha8Rng) -> Dataset {
    let table = MuscleVolume::mesh_table_4_1();
    let c_cm: Vec<f64> = (0..MESH_VOLUMES).map(|i| MESH_VOLUME_STEP_CM * i as f64).collect();
    let v_cm3: Vec<f64> = c_cm
        .iter()
        .map(|&c| (table.volume(c * 1e-2).0 + gaussian(rng, noise.mesh_volume_m3)) * 1e6)
        .collect();
    Dataset {
        file_stem: "mesh_volume".to_string(),
        description: format!(
            "Virtual bench: water-fill volume test of the mesh muscle from thesis Table 4.1 \
             (42.43 + 31.41c - 3.25c^2 + 0.13c^3 cm^3, c in cm), contractions 0-7 cm in 0.25-cm steps, plus \
             Gaussian noise sigma = {} cm^3.",
            noise.mesh_volume_m3 * 1e6
        ),
        columns: vec![
            Column {
                header: "contraction_cm".into(),
                values: c_cm,
            },
            Column {
                header: "volume_cm3".into(),
                values: logged(v_cm3, 3, noise.logger_decimals),
            },
        ],
    }
}
