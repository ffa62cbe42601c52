//! Groups: up to 32 named bitmasks (LAMMPS's `Group`). Group 0 is `all`.

use crate::bail;
use crate::error::Result;

/// The group table. Membership lives in `Atoms::mask`.
#[derive(Debug, Clone)]
pub struct Groups {
    /// `names[k]` is group k's name (`None` for a deleted slot).
    pub names: Vec<Option<String>>,
    /// `dynamic[k]`: group k is dynamic (`group ID dynamic`, kept by fix GROUP_ID).
    pub dynamic: Vec<bool>,
}

impl Default for Groups {
    fn default() -> Self {
        let mut names = vec![None; 32];
        names[0] = Some("all".to_string());
        Groups {
            names,
            dynamic: vec![false; 32],
        }
    }
}

impl Groups {
    /// Index of a group by name.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n.as_deref() == Some(name))
    }

    /// Index of a group by name, or LAMMPS's error naming the command.
    pub fn find_or_err(&self, name: &str, what: &str) -> Result<usize> {
        match self.find(name) {
            Some(g) => Ok(g),
            None => bail!("Could not find {what} group ID {name}"),
        }
    }

    /// True when group `g` is dynamic.
    pub fn is_dynamic(&self, g: usize) -> bool {
        self.dynamic.get(g).copied().unwrap_or(false)
    }

    /// The bit of group `g`.
    pub fn bit(g: usize) -> u32 {
        1u32 << g
    }

    /// Find or create a group; errors past 32 groups.
    pub fn find_or_create(&mut self, name: &str) -> Result<usize> {
        if let Some(g) = self.find(name) {
            return Ok(g);
        }
        match self.names.iter().position(|n| n.is_none()) {
            Some(g) => {
                self.names[g] = Some(name.to_string());
                Ok(g)
            }
            None => bail!("Too many groups"),
        }
    }
}
