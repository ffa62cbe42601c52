//! [`Sim`]: one simulation, the composition of the state and style containers that
//! commands act on. Each part is its own small type in its own layer.

use crate::engine::force::Force;
use crate::engine::neighbor::Neighbor;
use crate::input::variable::Variables;
use crate::input::InputState;
use crate::output::Output;
use crate::styles::modify::Modify;
use crate::styles::region::Regions;
use crate::system::{Atoms, Domain, Groups, Lattice, Units, Update};

/// One LAMMPS-like simulation instance.
pub struct Sim {
    pub units: Units,
    pub update: Update,
    pub domain: Domain,
    pub atoms: Atoms,
    pub groups: Groups,
    pub lattice: Lattice,
    pub regions: Regions,
    pub force: Force,
    pub neighbor: Neighbor,
    pub modify: Modify,
    pub vars: Variables,
    pub input: InputState,
    pub output: Output,
    /// Wall time per section of the current run's loop.
    pub timer: crate::engine::timer::Timer,
    /// Time-step limits printed last and the density monitor (rlmp's own output).
    pub stability: crate::engine::stability::Monitor,
}

impl Sim {
    /// A fresh simulation writing to the given console.
    pub fn new(output: Output) -> Sim {
        Sim {
            units: Units::default(),
            update: Update::default(),
            domain: Domain::default(),
            atoms: Atoms::new(),
            groups: Groups::default(),
            lattice: Lattice::default(),
            regions: Regions::default(),
            force: Force::default(),
            neighbor: Neighbor::default(),
            modify: Modify::default(),
            vars: Variables::default(),
            input: InputState::default(),
            output,
            timer: Default::default(),
            stability: Default::default(),
        }
    }

    /// Print a line to screen and log (LAMMPS's `utils::logmesg`).
    pub fn message(&mut self, text: &str) {
        self.output.console.message(text);
    }

    /// Print `WARNING: text` to screen and log.
    pub fn warning(&mut self, text: &str) {
        self.output.console.warning(text);
    }
}
