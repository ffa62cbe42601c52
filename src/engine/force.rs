//! The force field: pair and bond styles, special_bonds, newton, energy/virial tallies.
//! OWNER: engine helper. The tally fields are shared API (thermo reads them).

use crate::styles::bond::Bond;
use crate::styles::pair::Pair;
use crate::system::Vec3;

/// Force field and the tallies of the most recent force evaluation.
pub struct Force {
    /// Pair energy (van der Waals part) of the last force evaluation.
    pub eng_vdwl: f64,
    /// Pair energy (Coulomb part) of the last force evaluation.
    pub eng_coul: f64,
    /// Bond energy of the last force evaluation.
    pub eng_bond: f64,
    /// Pair + bond virial (xx yy zz xy xz yz), in energy units (not divided by volume).
    pub virial: [f64; 6],
    /// The pair style (`None` for `pair_style none` or before any pair_style).
    pub pair: Option<Box<dyn Pair>>,
    /// Name of the pair style (`none` when there is none).
    pub pair_style: String,
    /// The bond style (`None` for `bond_style none` or before any bond_style).
    pub bond: Option<Box<dyn Bond>>,
    /// Name of the bond style (`none` when there is none).
    pub bond_style: String,
    /// special_bonds lj weights; index 1, 2, 3 are the 1-2, 1-3, 1-4 weights; index 0
    /// is always 1.
    pub special_lj: [f64; 4],
    /// special_bonds coul weights (same layout as `special_lj`).
    pub special_coul: [f64; 4],
    /// `special_bonds angle yes` / `dihedral yes` (not supported: always false).
    pub special_angle: bool,
    pub special_dihedral: bool,
    /// `newton` pair and bond flags (default on on).
    pub newton_pair: bool,
    pub newton_bond: bool,
    /// Largest number of special neighbours seen so far (LAMMPS's `atom->maxspecial`,
    /// starts at 1); printed by the special-list builder.
    pub maxspecial: usize,
    /// True once `extra/special/per/atom` has been added to `maxspecial` (LAMMPS adds
    /// it only once).
    pub special_extra_used: bool,
    /// Tally pair energy and virial in this force evaluation (LAMMPS's eflag/vflag):
    /// set by the run loop, true at setup and on steps whose output needs them.
    pub evflag: bool,
    /// Force evaluations so far (numbers the evaluation in progress).
    pub neval: u64,
    /// The `pair_style`/`pair_coeff` commands (words) that made the current pair
    /// style, in order: what a restart file stores for styles with restart info.
    pub pair_cmds: Vec<Vec<String>>,
    /// The `bond_style`/`bond_coeff` commands of the current bond style.
    pub bond_cmds: Vec<Vec<String>>,
    /// Pair style read from a restart file that stored no coefficients (LAMMPS's
    /// `pair_restart`): the deck must define a pair style before the run.
    pub pair_restart: Option<String>,
    /// Tally per-atom virials in this force evaluation (LAMMPS's `vflag_atom`): set by
    /// the run loop only on steps where a `compute stress/atom` was asked for
    /// ([`crate::styles::modify::Modify::vflag_atom`]); the pair and bond styles then
    /// fill [`Force::vatom_pair`] and [`Force::vatom_bond`] on a separate pass.
    pub vflag_atom: bool,
    /// Step of the last force evaluation that tallied per-atom virials (LAMMPS's
    /// `update->vflag_atom`).
    pub vatom_step: Option<i64>,
    /// Per-atom pair virial (xx yy zz xy xz yz) of owned atoms, images folded in.
    pub vatom_pair: Vec<[f64; 6]>,
    /// Per-atom bond virial (same layout).
    pub vatom_bond: Vec<[f64; 6]>,
    /// The precision of the SPH pair sweep (`-sf mixed` on the command line).
    pub precision: crate::styles::pair::sph_fused::Precision,
}

impl Default for Force {
    fn default() -> Self {
        Force {
            eng_vdwl: 0.0,
            eng_coul: 0.0,
            eng_bond: 0.0,
            virial: [0.0; 6],
            pair: None,
            pair_style: "none".into(),
            bond: None,
            bond_style: "none".into(),
            special_lj: [1.0, 0.0, 0.0, 0.0],
            special_coul: [1.0, 0.0, 0.0, 0.0],
            special_angle: false,
            special_dihedral: false,
            newton_pair: true,
            newton_bond: true,
            maxspecial: 1,
            special_extra_used: false,
            evflag: true,
            neval: 0,
            pair_cmds: Vec::new(),
            bond_cmds: Vec::new(),
            pair_restart: None,
            vflag_atom: false,
            vatom_step: None,
            vatom_pair: Vec::new(),
            vatom_bond: Vec::new(),
            precision: Default::default(),
        }
    }
}

impl Force {
    /// Zero the energy and virial tallies (start of a force evaluation).
    pub fn clear_tallies(&mut self) {
        self.eng_vdwl = 0.0;
        self.eng_coul = 0.0;
        self.eng_bond = 0.0;
        self.virial = [0.0; 6];
    }

    /// Start a force evaluation's per-atom virials: zeroed arrays for `n` atoms when
    /// [`Force::vflag_atom`] is set (nothing otherwise).
    pub fn clear_vatom(&mut self, n: usize, step: i64) {
        if !self.vflag_atom {
            return;
        }
        for v in [&mut self.vatom_pair, &mut self.vatom_bond] {
            v.clear();
            v.resize(n, [0.0; 6]);
        }
        self.vatom_step = Some(step);
    }

    /// Add `del ⊗ del * fpair` to the virial (LAMMPS's `ev_tally` convention, where the
    /// force on atom i is `del * fpair` and `del = x_i - x_j`).
    #[inline]
    pub fn virial_tally(&mut self, del: &Vec3, fpair: f64) {
        self.virial[0] += del.x * del.x * fpair;
        self.virial[1] += del.y * del.y * fpair;
        self.virial[2] += del.z * del.z * fpair;
        self.virial[3] += del.x * del.y * fpair;
        self.virial[4] += del.x * del.z * fpair;
        self.virial[5] += del.y * del.z * fpair;
    }

    /// Neighbour-list policy of special level `lvl` (1..=3): 0 = exclude the pair,
    /// 1 = keep as an ordinary pair, 2 = keep with its special level (weights apply).
    pub fn special_flag(&self, lvl: usize) -> u8 {
        let (lj, coul) = (self.special_lj[lvl], self.special_coul[lvl]);
        if lj == 0.0 && coul == 0.0 {
            0
        } else if lj == 1.0 && coul == 1.0 {
            1
        } else {
            2
        }
    }
}
