//! `units` styles and their physical constants (LAMMPS's `Update::set_units`).

use crate::bail;
use crate::error::Result;

/// Physical constants of a unit style.
#[derive(Debug, Clone, PartialEq)]
pub struct Units {
    pub style: String,
    pub boltz: f64,
    pub mvv2e: f64,
    pub ftm2v: f64,
    pub nktv2p: f64,
    pub dt: f64,
    pub skin: f64,
}

impl Default for Units {
    fn default() -> Self {
        Units::new("lj").unwrap()
    }
}

impl Units {
    /// Constants of `units STYLE`; also gives the default timestep and skin.
    pub fn new(style: &str) -> Result<Units> {
        let (boltz, mvv2e, ftm2v, nktv2p, dt, skin) = match style {
            "lj" => (1.0, 1.0, 1.0, 1.0, 0.005, 0.3),
            "real" => (
                0.0019872067,
                48.88821291 * 48.88821291,
                1.0 / 48.88821291 / 48.88821291,
                68568.415,
                1.0,
                2.0,
            ),
            "metal" => (
                8.617343e-5,
                1.0364269e-4,
                1.0 / 1.0364269e-4,
                1.6021765e6,
                0.001,
                2.0,
            ),
            "si" => (1.3806504e-23, 1.0, 1.0, 1.0, 1.0e-8, 0.001),
            "cgs" => (1.3806504e-16, 1.0, 1.0, 1.0, 1.0e-8, 0.1),
            "electron" => (
                3.16681534e-6,
                1.06657236,
                0.937597966,
                2.94210108e13,
                0.001,
                2.0,
            ),
            "micro" => (1.3806504e-8, 1.0, 1.0, 1.0, 2.0, 0.1),
            "nano" => (0.013806504, 1.0, 1.0, 1.0, 0.00045, 0.1),
            _ => bail!("Unknown units style {style}"),
        };
        Ok(Units {
            style: style.to_string(),
            boltz,
            mvv2e,
            ftm2v,
            nktv2p,
            dt,
            skin,
        })
    }
}
