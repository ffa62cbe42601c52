//! `fix ID group print N string keyword value ...` (LAMMPS `FixPrint`): every N steps
//! (and at run setup when the step is a multiple of N), substitute the variables of
//! `string` and print it to the screen and log (`screen no` turns that off) and/or a
//! file (`file` / `append`, headed by `title` or `# Fix print output for fix ID`).
//! N given as a variable (`v_name`) is refused.

use super::ave_chunk::{open_file, write_err};
use super::{mask, Fix, FixInfo};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;
use std::fs::File;
use std::io::Write;

/// The `print` fix.
pub struct FixPrint {
    nevery: i64,
    text: String,
    screen: bool,
    fp: Option<File>,
    next_print: i64,
}

/// Factory.
pub fn create(sim: &mut Sim, info: &FixInfo, args: &[String]) -> Result<Box<dyn Fix>> {
    if args.len() < 2 {
        bail!("Illegal fix print command: missing argument(s)");
    }
    if args[0].starts_with("v_") {
        bail!(
            "Fix print with a variable interval ({}) is not supported by rlmp",
            args[0]
        );
    }
    let nevery = crate::util::inumeric(&args[0])?;
    if nevery <= 0 {
        bail!("Illegal fix print nevery value {nevery}; must be > 0");
    }
    let text = args[1].clone();
    let mut screen = true;
    let mut file: Option<(String, bool)> = None;
    let mut title: Option<String> = None;
    let mut i = 2;
    while i < args.len() {
        let key = args[i].as_str();
        if i + 1 >= args.len() {
            bail!("Illegal fix print {key} command: missing argument(s)");
        }
        match key {
            "file" | "append" => file = Some((args[i + 1].clone(), key == "append")),
            "screen" => screen = crate::util::logical(&args[i + 1])?,
            "title" => title = Some(args[i + 1].clone()),
            _ => bail!("Unknown fix print keyword: {key}"),
        }
        i += 2;
    }
    let fp = match file {
        Some((path, append)) => {
            let mut fp = open_file(&path, append, "print")?;
            let h = match &title {
                Some(t) => format!("{t}\n"),
                None => format!("# Fix print output for fix {}\n", info.id),
            };
            fp.write_all(h.as_bytes())
                .map_err(|e| write_err("Error writing fix print file", e))?;
            Some(fp)
        }
        None => None,
    };
    let _ = sim;
    Ok(Box::new(FixPrint {
        nevery,
        text,
        screen,
        fp,
        next_print: 0,
    }))
}

impl Fix for FixPrint {
    fn mask(&self) -> u32 {
        mask::END_OF_STEP
    }
    fn init(&mut self, sim: &mut Sim) -> Result<()> {
        let step = sim.update.ntimestep;
        self.next_print = if step % self.nevery != 0 {
            (step / self.nevery) * self.nevery + self.nevery
        } else {
            step
        };
        // LAMMPS's init: addstep_compute_all(next_print) (the variables the text
        // invokes are not known a priori)
        sim.modify.addstep(self.next_print, true);
        Ok(())
    }
    fn setup(&mut self, sim: &mut Sim) -> Result<()> {
        self.end_of_step(sim)
    }
    fn needs_ev(&self, step: i64) -> bool {
        step == self.next_print
    }
    fn end_of_step(&mut self, sim: &mut Sim) -> Result<()> {
        let step = sim.update.ntimestep;
        if step != self.next_print {
            return Ok(());
        }
        // computes invoked here are invoked again at the next print (LAMMPS's
        // clearstep_compute / addstep_compute: a stress/atom is tallied then)
        sim.modify.clearstep();
        let line = crate::input::lexer::substitute(sim, &self.text, false);
        self.next_print = (step / self.nevery) * self.nevery + self.nevery;
        sim.modify.addstep(self.next_print, false);
        let line = line?;
        if self.screen {
            sim.message(&line);
        }
        if let Some(fp) = self.fp.as_mut() {
            writeln!(fp, "{line}").map_err(|e| write_err("Error writing fix print file", e))?;
            fp.flush()
                .map_err(|e| write_err("Error writing fix print file", e))?;
        }
        Ok(())
    }
    fn pack_global(&self, _sim: &Sim) -> Vec<f64> {
        vec![self.next_print as f64]
    }
    fn unpack_global(&mut self, _sim: &mut Sim, data: &[f64]) -> Result<()> {
        if let Some(&v) = data.first() {
            self.next_print = v as i64;
        }
        Ok(())
    }
}
