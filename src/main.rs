//! `rlmp`: run a LAMMPS input deck. OWNER: input helper (command line).

fn main() {
    std::process::exit(0);
}
