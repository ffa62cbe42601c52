//! The `lmp`-style command line: `-in/-i FILE`, `-var/-v NAME VALUE...`,
//! `-log/-l FILE|none`, `-screen/-sc FILE|none`, `-echo/-e MODE`, `-nocite/-nc`,
//! `-help/-h`, `-suffix/-sf NAME` (or `hybrid NAME1 NAME2`). LAMMPS's single-dash long
//! options are rewritten to clap's `--name` form before parsing (the suffix words are
//! taken out first: LAMMPS takes the next word whatever it is).
//!
//! The suffix picks accelerator variants of styles in LAMMPS (`pair_style X` runs
//! `X/suffix` where that style exists, else `X`); rlmp's one variant is `mixed`
//! ([`suffix_effect`]): the SPH pair sweep in mixed precision.

use clap::{Arg, ArgAction, Command};

/// Parsed command-line options.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Options {
    /// Input deck; None = standard input.
    pub input: Option<String>,
    /// `-var name values...` in the order given.
    pub vars: Vec<(String, Vec<String>)>,
    /// Log file (`none` = no log).
    pub log: String,
    /// Screen output file; None = stdout; Some("none") = no screen output.
    pub screen: Option<String>,
    /// `-echo` mode.
    pub echo: Option<String>,
    pub nocite: bool,
    pub help: bool,
    /// `-suffix/-sf` words (one name, or two after `hybrid`), the last one given.
    pub suffix: Vec<String>,
}

/// A command-line error: the offending argument (LAMMPS prints
/// `ERROR: Invalid command-line argument: ARG`).
#[derive(Debug, Clone, PartialEq)]
pub struct CliError(pub String);

impl std::fmt::Display for CliError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.0.is_empty() {
            write!(f, "Invalid command-line argument")
        } else {
            write!(f, "Invalid command-line argument: {}", self.0)
        }
    }
}

/// LAMMPS option spellings and the long name used for clap.
const ALIASES: &[(&str, &str)] = &[
    ("-in", "--in"),
    ("-i", "--in"),
    ("-var", "--var"),
    ("-v", "--var"),
    ("-log", "--log"),
    ("-l", "--log"),
    ("-screen", "--screen"),
    ("-sc", "--screen"),
    ("-echo", "--echo"),
    ("-e", "--echo"),
    ("-nocite", "--nocite"),
    ("-nc", "--nocite"),
    ("-help", "--help"),
    ("-h", "--help"),
    ("-suffix", "--suffix"),
    ("-sf", "--suffix"),
];

fn command() -> Command {
    Command::new("rlmp")
        .no_binary_name(true)
        .disable_help_flag(true)
        .disable_version_flag(true)
        .arg(Arg::new("in").long("in").num_args(1).action(ArgAction::Set))
        .arg(
            Arg::new("var")
                .long("var")
                .num_args(2..)
                .action(ArgAction::Append),
        )
        .arg(
            Arg::new("log")
                .long("log")
                .num_args(1)
                .action(ArgAction::Set),
        )
        .arg(
            Arg::new("screen")
                .long("screen")
                .num_args(1)
                .action(ArgAction::Set),
        )
        .arg(
            Arg::new("echo")
                .long("echo")
                .num_args(1)
                .value_parser(["none", "screen", "log", "both"])
                .action(ArgAction::Set),
        )
        .arg(Arg::new("nocite").long("nocite").action(ArgAction::SetTrue))
        .arg(Arg::new("help").long("help").action(ArgAction::SetTrue))
}

/// Parse the arguments after the program name.
pub fn parse<I: IntoIterator<Item = String>>(args: I) -> Result<Options, CliError> {
    let all: Vec<String> = args.into_iter().collect();
    // the suffix words out first (LAMMPS takes the next word whatever it is)
    let mut raw = Vec::with_capacity(all.len());
    let mut suffix = Vec::new();
    let mut i = 0;
    while i < all.len() {
        if all[i] == "-suffix" || all[i] == "-sf" {
            let n = if all.get(i + 1).map(String::as_str) == Some("hybrid") {
                3
            } else {
                1
            };
            if i + n >= all.len() {
                return Err(CliError(String::new()));
            }
            suffix = all[i + 1..=i + n].to_vec();
            if n == 3 {
                suffix.remove(0);
            }
            i += n + 1;
        } else {
            raw.push(all[i].clone());
            i += 1;
        }
    }
    // Check option positions as LAMMPS does, so the offending word is reported whole.
    let mut i = 0;
    while i < raw.len() {
        let a = &raw[i];
        let long = match ALIASES.iter().find(|(l, _)| l == a) {
            Some((_, long)) if *long != "--suffix" => *long,
            _ => return Err(CliError(a.clone())),
        };
        i += match long {
            "--in" | "--log" | "--screen" | "--echo" => 2,
            "--var" => {
                let mut j = i + 3;
                while j < raw.len() && !raw[j].starts_with('-') {
                    j += 1;
                }
                j - i
            }
            _ => 1,
        };
        if i > raw.len() {
            return Err(CliError(a.clone()));
        }
    }
    let mut words = Vec::with_capacity(raw.len());
    for a in &raw {
        if a.starts_with("--") {
            // LAMMPS has no double-dash options.
            return Err(CliError(a.clone()));
        }
        match ALIASES.iter().find(|(l, _)| l == a) {
            Some((_, long)) => words.push(long.to_string()),
            None => words.push(a.clone()),
        }
    }
    let m = match command().try_get_matches_from(words) {
        Ok(m) => m,
        Err(e) => {
            let arg = e
                .get(clap::error::ContextKind::InvalidArg)
                .map(|v| v.to_string())
                .unwrap_or_default();
            let arg = ALIASES
                .iter()
                .find(|(_, long)| arg.starts_with(long))
                .map(|(short, _)| short.to_string())
                .unwrap_or(arg);
            let arg = arg.split_whitespace().next().unwrap_or("").to_string();
            return Err(CliError(arg));
        }
    };
    let mut o = Options {
        input: m.get_one::<String>("in").cloned(),
        log: m
            .get_one::<String>("log")
            .cloned()
            .unwrap_or_else(|| "log.lammps".into()),
        screen: m.get_one::<String>("screen").cloned(),
        echo: m.get_one::<String>("echo").cloned(),
        nocite: m.get_flag("nocite"),
        help: m.get_flag("help"),
        vars: Vec::new(),
        suffix,
    };
    if let Some(groups) = m.get_occurrences::<String>("var") {
        for g in groups {
            let v: Vec<String> = g.cloned().collect();
            if let Some((name, values)) = v.split_first() {
                o.vars.push((name.clone(), values.to_vec()));
            }
        }
    }
    if o.input.as_deref() == Some("none") {
        o.input = None;
    }
    Ok(o)
}

/// What the `-suffix` words ask of rlmp: `Ok((mixed, warnings))`, `mixed` when one of
/// them is `mixed` (the SPH pair sweep in mixed precision,
/// [`crate::styles::pair::sph_fused::Precision::Mixed`]), with a WARNING text for every
/// other suffix (LAMMPS accepts any suffix and runs the plain style where no
/// `style/suffix` exists; rlmp has no variants of that name); `Err` with LAMMPS's ERROR
/// text for the suffixes LAMMPS refuses without their package (gpu, intel, kk).
pub fn suffix_effect(suffix: &[String]) -> Result<(bool, Vec<String>), String> {
    let mut mixed = false;
    let mut warnings = Vec::new();
    for s in suffix {
        match s.as_str() {
            "mixed" => mixed = true,
            "gpu" => return Err("Using suffix gpu without GPU package installed".into()),
            "intel" => return Err("Using suffix intel without INTEL package installed".into()),
            "kk" => return Err("Using suffix kk without KOKKOS package enabled".into()),
            other => warnings.push(format!(
                "rlmp has no /{other} style variants: -suffix {other} is ignored (the plain \
                 styles run; rlmp's one suffix is mixed)"
            )),
        }
    }
    Ok((mixed, warnings))
}

/// The `-help` text: options, then every command and style rlmp supports.
pub fn help_text() -> String {
    let mut s = format!(
        "\nrlmp - a Rust re-implementation of a LAMMPS subset (LAMMPS {} compatible)\n\n",
        crate::VERSION
    );
    s.push_str("Usage example: rlmp -var t 300 -echo screen -in in.alloy\n\n");
    s.push_str("List of command-line options supported by rlmp:\n\n");
    for line in [
        "-echo none/screen/log/both  : echoing of input script (-e)",
        "-help                       : print this help message (-h)",
        "-in none/filename           : read input from file or stdin (default) (-i)",
        "-log none/filename          : where to send log output (-l)",
        "-nocite                     : disable citation reminder (-nc)",
        "-screen none/filename       : where to send screen output (-sc)",
        "-suffix mixed               : SPH pair sweep in mixed precision (-sf)",
        "-var varname value          : set index style variable (-v)",
    ] {
        s.push_str(line);
        s.push('\n');
    }
    let mut section = |title: &str, names: Vec<&'static str>| {
        let mut names = names;
        names.sort();
        names.dedup();
        s.push_str(&format!("\n* {title}:\n\n"));
        let mut line = String::new();
        for n in names {
            if !line.is_empty() && line.len() + n.len() + 1 > 78 {
                s.push_str(line.trim_end());
                s.push('\n');
                line.clear();
            }
            line.push_str(&format!("{n:<15} "));
        }
        if !line.is_empty() {
            s.push_str(line.trim_end());
            s.push('\n');
        }
    };
    section("Input script commands", crate::commands::names());
    section("Fix styles", crate::styles::fix::names());
    section("Compute styles", crate::styles::compute::names());
    section("Region styles", crate::styles::region::names());
    section("Pair styles", crate::styles::pair::names());
    section("Bond styles", crate::styles::bond::names());
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(v: &[&str]) -> Result<Options, CliError> {
        parse(v.iter().map(|s| s.to_string()))
    }

    #[test]
    fn lammps_options() {
        let o = p(&[
            "-in", "a.in", "-var", "x", "1", "2", "-v", "y", "z", "-echo", "both",
        ])
        .unwrap();
        assert_eq!(o.input.as_deref(), Some("a.in"));
        assert_eq!(
            o.vars,
            vec![
                ("x".to_string(), vec!["1".to_string(), "2".to_string()]),
                ("y".to_string(), vec!["z".to_string()])
            ]
        );
        assert_eq!(o.echo.as_deref(), Some("both"));
        assert_eq!(o.log, "log.lammps");
        let o = p(&["-i", "b", "-l", "none", "-sc", "none", "-nc"]).unwrap();
        assert_eq!(o.log, "none");
        assert_eq!(o.screen.as_deref(), Some("none"));
        assert!(o.nocite);
        assert!(p(&["-h"]).unwrap().help);
        assert_eq!(p(&["-foo"]).unwrap_err(), CliError("-foo".into()));
        assert!(p(&["--in", "x"]).is_err());
        assert!(p(&["-echo", "loud"]).is_err());
        assert!(p(&["-in"]).is_err());
    }

    #[test]
    fn suffix() {
        let o = p(&["-sf", "mixed", "-in", "a.in"]).unwrap();
        assert_eq!(o.suffix, vec!["mixed".to_string()]);
        assert_eq!(o.input.as_deref(), Some("a.in"));
        let o = p(&["-in", "a.in", "-suffix", "hybrid", "omp", "mixed"]).unwrap();
        assert_eq!(o.suffix, vec!["omp".to_string(), "mixed".to_string()]);
        assert_eq!(p(&[]).unwrap().suffix, Vec::<String>::new());
        assert!(p(&["-sf"]).is_err());
        assert!(p(&["-sf", "hybrid", "omp"]).is_err());
        let s = |v: &[&str]| suffix_effect(&v.iter().map(|w| w.to_string()).collect::<Vec<_>>());
        assert_eq!(s(&["mixed"]), Ok((true, vec![])));
        let (m, w) = s(&["opt"]).unwrap();
        assert!(!m && w.len() == 1 && w[0].contains("-suffix opt is ignored"));
        assert_eq!(
            s(&["gpu"]),
            Err("Using suffix gpu without GPU package installed".into())
        );
        assert!(s(&["kk"]).is_err() && s(&["intel"]).is_err());
    }
}
