//! `atom_modify map array|hash|yes | sort Nfreq binsize | id yes|no`.

use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::util::{inumeric, numeric};

/// The `atom_modify` command.
pub fn command(sim: &mut Sim, args: &[String]) -> Result<()> {
    if args.is_empty() {
        bail!("Illegal atom_modify command: missing argument(s)");
    }
    let mut i = 0;
    while i < args.len() {
        let kw = args[i].as_str();
        match kw {
            "map" => {
                if i + 1 >= args.len() {
                    bail!("Illegal atom_modify map command: missing argument(s)");
                }
                if sim.domain.box_exist {
                    bail!("Atom_modify map command after simulation box is defined\nFor more information see https://docs.lammps.org/err0034");
                }
                match args[i + 1].as_str() {
                    "array" | "hash" | "yes" => sim.atoms.map_style = Some(args[i + 1].clone()),
                    o => bail!("Illegal atom_modify map command argument {o}"),
                }
                i += 2;
            }
            "sort" => {
                if i + 2 >= args.len() {
                    bail!("Illegal atom_modify sort command: missing argument(s)");
                }
                let n = inumeric(&args[i + 1])?;
                let b = numeric(&args[i + 2])?;
                if n < 0 || b < 0.0 {
                    bail!(
                        "Illegal atom_modify sort command: sort frequency or binsize must be >= 0"
                    );
                }
                sim.atoms.sortfreq = n;
                sim.atoms.userbinsize = b;
                i += 3;
            }
            "id" => {
                if i + 1 >= args.len() {
                    bail!("Illegal atom_modify id command: missing argument(s)");
                }
                if sim.domain.box_exist {
                    bail!("Atom_modify id command after simulation box is defined");
                }
                if !crate::util::logical(&args[i + 1])? {
                    bail!("Atom_modify id no is not supported by rlmp");
                }
                i += 2;
            }
            "first" => bail!("Atom_modify keyword first is not supported by rlmp"),
            _ => bail!("Illegal atom_modify command: unknown keyword {kw}"),
        }
    }
    Ok(())
}
