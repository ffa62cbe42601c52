//! `boundary x y z`: p, f, s or m per dimension; two letters give lower/upper faces.

use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::system::domain::Bound;

/// Parse three boundary words into per-face settings.
pub fn parse(args: &[String]) -> Result<[[Bound; 2]; 3]> {
    if args.len() != 3 {
        bail!(
            "Illegal boundary command: expected 3 arguments but found {}",
            args.len()
        );
    }
    let mut b = [[Bound::Periodic; 2]; 3];
    for d in 0..3 {
        let w: Vec<char> = args[d].chars().collect();
        if w.is_empty() || w.len() > 2 {
            bail!("Illegal boundary command: {}", args[d]);
        }
        for side in 0..2 {
            let c = if w.len() == 1 { w[0] } else { w[side] };
            b[d][side] = match c {
                'p' => Bound::Periodic,
                'f' => Bound::Fixed,
                's' => Bound::Shrink,
                'm' => Bound::ShrinkMin,
                _ => bail!("Unknown boundary keyword: {c}"),
            };
        }
        if (b[d][0] == Bound::Periodic) != (b[d][1] == Bound::Periodic) {
            bail!("Both sides of boundary must be periodic");
        }
    }
    Ok(b)
}

/// The `boundary` command.
pub fn command(sim: &mut Sim, args: &[String]) -> Result<()> {
    if sim.domain.box_exist {
        bail!("Boundary command after simulation box is defined\nFor more information see https://docs.lammps.org/err0034");
    }
    sim.domain.boundary = parse(args)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    fn s(v: &[&str]) -> Vec<String> {
        v.iter().map(|x| x.to_string()).collect()
    }
    #[test]
    fn letters() {
        let b = parse(&s(&["p", "fs", "m"])).unwrap();
        assert_eq!(b[1], [Bound::Fixed, Bound::Shrink]);
        assert!(parse(&s(&["pf", "p", "p"])).is_err());
        assert!(parse(&s(&["x", "p", "p"])).is_err());
    }
}
