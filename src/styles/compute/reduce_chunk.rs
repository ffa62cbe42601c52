//! `compute ID group reduce/chunk chunkID mode input1 input2 ...` (LAMMPS
//! `ComputeReduceChunk`): reduce per-atom values (`c_ID`, `c_ID[i]`, `f_ID`, `f_ID[i]`,
//! `v_name`) over the atoms of each chunk of a `chunk/atom` compute, with mode `sum`,
//! `min` or `max`. One input gives a global vector of Nchunk values, several a global
//! array of Nchunk rows. A chunk with no atoms holds the mode's initial value (0, 1e20
//! or -1e20), as in LAMMPS.

use super::chunk_atom::with_chunk;
use super::refs::Ref;
use super::{Compute, ComputeInfo};
use crate::bail;
use crate::error::Result;
use crate::sim::Sim;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Mode {
    Sum,
    Min,
    Max,
}

/// The `reduce/chunk` compute.
pub struct ComputeReduceChunk {
    groupbit: u32,
    idchunk: String,
    mode: Mode,
    inputs: Vec<Ref>,
    nchunk: usize,
    /// Per chunk, one value per input.
    values: Vec<f64>,
    /// (step, setup count, atom count) of the values held.
    invoked: Option<(i64, u64, usize)>,
}

const BIG: f64 = 1.0e20;

/// Factory.
pub fn create(sim: &mut Sim, info: &ComputeInfo, args: &[String]) -> Result<Box<dyn Compute>> {
    if args.len() < 3 {
        bail!("Illegal compute reduce/chunk command: missing argument(s)");
    }
    let idchunk = args[0].clone();
    // the chunk count is known from the start (the vector's length for thermo checks)
    let nchunk = with_chunk(sim, &idchunk, "compute reduce/chunk", |c, s| {
        c.peek_nchunk(s)
    })?;
    let mode = match args[1].as_str() {
        "sum" => Mode::Sum,
        "min" => Mode::Min,
        "max" => Mode::Max,
        m => bail!("Unknown compute reduce/chunk mode: {m}"),
    };
    let mut inputs = Vec::new();
    for a in &args[2..] {
        match Ref::parse(a) {
            Ok(Some(r)) if r.index2 == 0 && !a.contains('*') => {
                r.check_peratom(sim, "compute reduce/chunk")?;
                inputs.push(r);
            }
            _ => bail!("Illegal compute reduce/chunk argument: {a}"),
        }
    }
    Ok(Box::new(ComputeReduceChunk {
        groupbit: info.groupbit,
        idchunk,
        mode,
        inputs,
        nchunk,
        values: Vec::new(),
        invoked: None,
    }))
}

impl ComputeReduceChunk {
    fn compute(&mut self, sim: &mut Sim) -> Result<()> {
        let key = (
            sim.update.ntimestep,
            sim.update.setup_count as u64,
            sim.atoms.len(),
        );
        if self.invoked == Some(key) {
            return Ok(());
        }
        let (nchunk, ichunk) = with_chunk(sim, &self.idchunk, "compute reduce/chunk", |c, s| {
            let n = c.setup_chunks(s)?;
            c.compute_ichunk(s)?;
            Ok((n, c.ichunk.clone()))
        })?;
        self.nchunk = nchunk;
        let nv = self.inputs.len();
        let init = match self.mode {
            Mode::Sum => 0.0,
            Mode::Min => BIG,
            Mode::Max => -BIG,
        };
        self.values = vec![init; nchunk * nv];
        for m in 0..nv {
            let per = self.inputs[m].peratom(sim, self.groupbit)?;
            let mask = &sim.atoms.mask;
            for i in 0..sim.atoms.len() {
                if mask[i] & self.groupbit == 0 {
                    continue;
                }
                let c = ichunk.get(i).copied().unwrap_or(0);
                if c < 1 || c as usize > nchunk {
                    continue;
                }
                let v = per.get(i).copied().unwrap_or(0.0);
                let one = &mut self.values[(c as usize - 1) * nv + m];
                match self.mode {
                    Mode::Sum => *one += v,
                    Mode::Min => {
                        if v < *one {
                            *one = v
                        }
                    }
                    Mode::Max => {
                        if v > *one {
                            *one = v
                        }
                    }
                }
            }
        }
        self.invoked = Some(key);
        Ok(())
    }
}

impl Compute for ComputeReduceChunk {
    fn size_vector(&self) -> usize {
        if self.inputs.len() == 1 {
            self.nchunk
        } else {
            0
        }
    }
    fn vector(&mut self, sim: &mut Sim, i: usize) -> Result<f64> {
        if self.inputs.len() != 1 {
            bail!("Compute reduce/chunk does not compute a vector");
        }
        self.compute(sim)?;
        Ok(self.values.get(i).copied().unwrap_or(0.0))
    }
    fn size_array(&self) -> (usize, usize) {
        if self.inputs.len() > 1 {
            (self.nchunk, self.inputs.len())
        } else {
            (0, 0)
        }
    }
    fn array_rows_variable(&self) -> bool {
        true
    }
    fn array(&mut self, sim: &mut Sim, i: usize, j: usize) -> Result<f64> {
        if self.inputs.len() < 2 {
            bail!("Compute reduce/chunk does not compute an array");
        }
        self.compute(sim)?;
        let nv = self.inputs.len();
        if j >= nv {
            return Ok(0.0);
        }
        Ok(self.values.get(i * nv + j).copied().unwrap_or(0.0))
    }
}
