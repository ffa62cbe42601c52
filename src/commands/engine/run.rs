//! `run N [upto] [start S] [stop S] [pre yes|no] [post yes|no] [every M cmd ...]`.

use crate::bail;
use crate::engine::run::{run, RunOptions};
use crate::error::Result;
use crate::sim::Sim;
use crate::util::{inumeric, logical};

/// Parse the `run` arguments against the current step.
pub fn parse(ntimestep: i64, args: &[String]) -> Result<RunOptions> {
    if args.is_empty() {
        bail!("Illegal run command");
    }
    let mut o = RunOptions {
        nsteps: inumeric(&args[0])?,
        pre: true,
        post: true,
        ..Default::default()
    };
    let mut upto = false;
    let mut i = 1;
    while i < args.len() {
        let kw = args[i].as_str();
        let need = |n: usize| -> Result<()> {
            if i + n >= args.len() {
                bail!("Illegal run {kw} command: missing argument");
            }
            Ok(())
        };
        match kw {
            "upto" => {
                upto = true;
                i += 1;
            }
            "start" => {
                need(1)?;
                o.start = Some(inumeric(&args[i + 1])?);
                i += 2;
            }
            "stop" => {
                need(1)?;
                o.stop = Some(inumeric(&args[i + 1])?);
                i += 2;
            }
            "pre" => {
                need(1)?;
                o.pre = logical(&args[i + 1])?;
                i += 2;
            }
            "post" => {
                need(1)?;
                o.post = logical(&args[i + 1])?;
                i += 2;
            }
            "every" => {
                need(1)?;
                o.every = inumeric(&args[i + 1])?;
                if o.every <= 0 {
                    bail!("Invalid run every argument: {}", o.every);
                }
                o.commands = args[i + 2..]
                    .iter()
                    .filter(|c| c.as_str() != "NULL")
                    .cloned()
                    .collect();
                i = args.len();
            }
            other => bail!("Unknown run keyword: {other}"),
        }
    }
    if upto {
        o.nsteps -= ntimestep;
        if o.nsteps < 0 || o.nsteps > i32::MAX as i64 {
            bail!("Invalid run command upto value: {}", args[0]);
        }
    }
    if o.nsteps < 0 || o.nsteps > i32::MAX as i64 {
        bail!("Invalid run command N value: {}", args[0]);
    }
    if let Some(s) = o.start {
        if s > ntimestep {
            bail!("Run command start value {s} is after start of run at step {ntimestep}");
        }
    }
    if ntimestep.checked_add(o.nsteps).is_none() {
        bail!("Too many timesteps");
    }
    if let Some(s) = o.stop {
        if s < ntimestep + o.nsteps {
            bail!(
                "Run command stop value {s} is before end of run at step {}",
                ntimestep + o.nsteps
            );
        }
    }
    Ok(o)
}

/// The `run` command.
pub fn command(sim: &mut Sim, args: &[String]) -> Result<()> {
    if !sim.domain.box_exist {
        bail!("Run command before simulation box is defined");
    }
    let o = parse(sim.update.ntimestep, args)?;
    run(sim, &o)
}

#[cfg(test)]
mod tests {
    use super::*;
    fn s(v: &[&str]) -> Vec<String> {
        v.iter().map(|x| x.to_string()).collect()
    }
    #[test]
    fn run_args() {
        let o = parse(100, &s(&["300", "upto", "start", "0", "stop", "1000"])).unwrap();
        assert_eq!(o.nsteps, 200);
        assert_eq!((o.start, o.stop), (Some(0), Some(1000)));
        let o = parse(0, &s(&["10", "every", "3", "print hi", "NULL"])).unwrap();
        assert_eq!(o.every, 3);
        assert_eq!(o.commands, vec!["print hi".to_string()]);
        assert!(parse(0, &s(&["10", "stop", "5"])).is_err());
        assert!(parse(10, &s(&["5", "upto"])).is_err());
        assert!(parse(0, &s(&["10", "foo"])).is_err());
        assert!(parse(0, &s(&["10", "pre", "no", "post", "no"])).is_ok());
    }
}
