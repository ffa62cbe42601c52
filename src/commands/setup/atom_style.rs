//! `atom_style atomic|bond|sph|hybrid ...`: before the box exists.
//!
//! `meso` (the pre-2020 name of `sph`) is accepted, alone or inside `hybrid`, with a
//! NOTE naming the new style; LAMMPS 22 Jul 2025 itself rejects it, but old DMP decks
//! use it.

use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use crate::styles::fix::sph::alias_note;
use crate::system::AtomStyle;

/// Atom styles rlmp implements (after alias mapping).
const SUPPORTED: &[&str] = &["atomic", "bond", "sph"];

/// Other LAMMPS atom styles: recognised by name (so `hybrid` parses like LAMMPS), but
/// not supported.
const KNOWN: &[&str] = &[
    "amoeba",
    "angle",
    "body",
    "bpm/sphere",
    "charge",
    "dielectric",
    "dipole",
    "dpd",
    "edpd",
    "electron",
    "ellipsoid",
    "full",
    "line",
    "mdpd",
    "molecular",
    "oxdna",
    "peri",
    "rheo",
    "rheo/thermal",
    "sphere",
    "spin",
    "tdpd",
    "template",
    "tri",
    "wavepacket",
];

/// The name rlmp uses for an atom style word (`meso` → `sph`).
fn canonical(word: &str) -> &str {
    if word == "meso" {
        "sph"
    } else {
        word
    }
}

fn is_style(word: &str) -> bool {
    let w = canonical(word);
    SUPPORTED.contains(&w) || KNOWN.contains(&w) || w == "hybrid"
}

fn check_supported(word: &str) -> Result<()> {
    if !SUPPORTED.contains(&canonical(word)) {
        bail!("Atom style {word} is not supported by rlmp");
    }
    Ok(())
}

/// Parse the arguments of `atom_style` with LAMMPS's rules and error texts. Returns the
/// style and the old (`meso`) names that were mapped.
pub fn parse(args: &[String]) -> Result<(AtomStyle, Vec<String>)> {
    let Some(first) = args.first() else {
        bail!("Illegal atom_style command: missing argument(s)");
    };
    if !is_style(first) {
        bail!("Unrecognized atom style '{first}'");
    }
    let aliases: Vec<String> = args.iter().filter(|w| *w == "meso").cloned().collect();
    if first != "hybrid" {
        check_supported(first)?;
        if args.len() > 1 {
            bail!("Invalid atom_style command");
        }
        return Ok((
            AtomStyle::from_args(&[canonical(first).to_string()])?,
            aliases,
        ));
    }
    let mut subs: Vec<String> = Vec::new();
    for (k, w) in args[1..].iter().enumerate() {
        if w == "hybrid" {
            bail!("Atom style hybrid cannot have hybrid as an argument");
        }
        if !is_style(w) {
            if k == 0 {
                bail!("Unrecognized atom style '{w}'");
            }
            // LAMMPS passes an unknown word to the previous sub-style as an argument;
            // none of the supported styles takes one.
            bail!("Invalid atom_style command");
        }
        check_supported(w)?;
        let c = canonical(w).to_string();
        if subs.contains(&c) {
            bail!("Atom style hybrid cannot use same atom style twice");
        }
        subs.push(c);
    }
    let style = AtomStyle {
        name: "hybrid".into(),
        molecular: subs.iter().any(|s| s == "bond"),
        sph: subs.iter().any(|s| s == "sph"),
        substyles: subs,
    };
    Ok((style, aliases))
}

/// The `atom_style` command.
pub fn command(sim: &mut Sim, args: &[String]) -> Result<()> {
    if sim.domain.box_exist {
        bail!("Atom_style command after simulation box is defined\nFor more information see https://docs.lammps.org/err0034");
    }
    let (style, aliases) = parse(args)?;
    for old in aliases {
        sim.message(&alias_note("atom style", &old, "sph"));
    }
    sim.atoms.style = style;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(s: &str) -> Result<(AtomStyle, Vec<String>)> {
        let w: Vec<String> = s.split_whitespace().map(String::from).collect();
        parse(&w)
    }

    fn err(s: &str) -> String {
        p(s).err().map(|e| e.to_string()).unwrap_or_default()
    }

    #[test]
    fn plain_and_hybrid() {
        let (s, a) = p("sph").unwrap();
        assert!(s.sph && !s.molecular && a.is_empty());
        assert_eq!(s.name, "sph");
        let (s, _) = p("hybrid bond sph").unwrap();
        assert_eq!(s.substyles, vec!["bond", "sph"]);
        assert!(s.sph && s.molecular);
        let (s, _) = p("hybrid sph bond").unwrap();
        assert_eq!(s.substyles, vec!["sph", "bond"]);
        let (s, _) = p("hybrid").unwrap();
        assert!(s.substyles.is_empty() && !s.sph);
    }

    #[test]
    fn meso_alias() {
        let (s, a) = p("meso").unwrap();
        assert_eq!(s.name, "sph");
        assert_eq!(a, vec!["meso"]);
        let (s, a) = p("hybrid bond meso").unwrap();
        assert_eq!(s.substyles, vec!["bond", "sph"]);
        assert_eq!(a.len(), 1);
    }

    #[test]
    fn lammps_errors() {
        assert!(err("hybrid sph sph").contains("same atom style twice"));
        assert!(err("hybrid sph meso").contains("same atom style twice"));
        assert!(err("hybrid hybrid sph").contains("cannot have hybrid"));
        assert_eq!(err("hybrid foo"), "Unrecognized atom style 'foo'");
        assert_eq!(err("foo"), "Unrecognized atom style 'foo'");
        assert_eq!(err("hybrid sph foo"), "Invalid atom_style command");
        assert_eq!(err("sph extra"), "Invalid atom_style command");
        assert!(err("full").contains("not supported"));
        assert!(err("").contains("missing argument"));
    }
}
