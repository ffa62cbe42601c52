//! The force field: pair and bond styles, special_bonds, newton, energy/virial tallies.
//! OWNER: engine helper. The tally fields are shared API (thermo reads them).

/// Force field and the tallies of the most recent force evaluation.
#[derive(Default)]
pub struct Force {
    /// Pair energy (van der Waals part) of the last force evaluation.
    pub eng_vdwl: f64,
    pub eng_coul: f64,
    /// Bond energy of the last force evaluation.
    pub eng_bond: f64,
    /// Pair + bond virial (xx yy zz xy xz yz), in energy units (not divided by volume).
    pub virial: [f64; 6],
}
