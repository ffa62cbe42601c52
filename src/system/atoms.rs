//! Atoms as a structure of arrays (LAMMPS's `Atom` plus its atom style).
//!
//! Every per-atom array has one entry per local atom, in storage order. Storage order
//! changes when atoms are sorted spatially or deleted; [`Atoms::permute`] and
//! [`Atoms::retain`] keep all arrays in step, and fixes with per-atom state are told
//! through their `reorder` hook.

use super::Vec3;
use crate::bail;
use crate::error::Result;
use std::collections::HashMap;

/// What the `atom_style` command chose: which per-atom fields exist and the data-file
/// column order.
#[derive(Debug, Clone, PartialEq)]
pub struct AtomStyle {
    /// The style name as given (`atomic`, `bond`, `sph`, `hybrid`).
    pub name: String,
    /// Sub-styles in the order listed (one entry for a non-hybrid style).
    pub substyles: Vec<String>,
    /// Has molecule IDs and bonds.
    pub molecular: bool,
    /// Has rho, drho, esph, desph, cv, vest.
    pub sph: bool,
}

impl Default for AtomStyle {
    fn default() -> Self {
        AtomStyle {
            name: "atomic".into(),
            substyles: vec!["atomic".into()],
            molecular: false,
            sph: false,
        }
    }
}

impl AtomStyle {
    /// Build from the `atom_style` arguments. Accepts `meso` as an old alias of `sph`.
    pub fn from_args(args: &[String]) -> Result<AtomStyle> {
        if args.is_empty() {
            bail!("Illegal atom_style command");
        }
        let canon = |s: &str| -> Result<String> {
            match s {
                "atomic" | "bond" | "sph" => Ok(s.to_string()),
                "meso" => Ok("sph".to_string()),
                "molecular" | "full" | "angle" | "charge" | "sphere" | "ellipsoid" => {
                    bail!("Atom style {s} is not supported by rlmp")
                }
                _ => bail!("Unrecognized atom style '{s}'"),
            }
        };
        let (name, subs) = if args[0] == "hybrid" {
            if args.len() < 2 {
                bail!("Illegal atom_style hybrid command");
            }
            let subs = args[1..]
                .iter()
                .map(|s| canon(s))
                .collect::<Result<Vec<_>>>()?;
            ("hybrid".to_string(), subs)
        } else {
            let s = canon(&args[0])?;
            (s.clone(), vec![s])
        };
        let molecular = subs.iter().any(|s| s == "bond");
        let sph = subs.iter().any(|s| s == "sph");
        Ok(AtomStyle {
            name,
            substyles: subs,
            molecular,
            sph,
        })
    }
}

/// The most atom (or bond) types rlmp accepts: per-type-pair tables hold `n * n`
/// entries, so a mistyped count must not allocate gigabytes.
pub const MAX_TYPES: usize = 4096;

/// `n` as a count of `what` types (`atom`, `bond`), or an error above [`MAX_TYPES`].
pub fn check_types(n: usize, what: &str) -> crate::error::Result<usize> {
    if n > MAX_TYPES {
        crate::bail!("Too many {what} types: {n} (rlmp supports at most {MAX_TYPES})");
    }
    Ok(n)
}

/// One atom's data, used to add atoms (create_atoms, read_data).
#[derive(Debug, Clone, Default)]
pub struct NewAtom {
    pub tag: i64,
    pub typ: i32,
    pub x: Vec3,
    pub v: Vec3,
    pub image: [i32; 3],
    pub molecule: i64,
    pub rho: f64,
    pub esph: f64,
    pub cv: f64,
}

/// All per-atom data plus per-type data.
#[derive(Debug, Clone, Default)]
pub struct Atoms {
    pub style: AtomStyle,
    pub tag: Vec<i64>,
    pub typ: Vec<i32>,
    pub mask: Vec<u32>,
    pub image: Vec<[i32; 3]>,
    pub x: Vec<Vec3>,
    pub v: Vec<Vec3>,
    pub f: Vec<Vec3>,
    /// Molecule IDs (atom styles with bonds; all zero otherwise).
    pub molecule: Vec<i64>,
    /// Bonds owned by each atom: (bond type, partner tag). A negative type is a bond
    /// turned off by `delete_bonds` without `remove`. Empty (no entry per atom) in a
    /// style that is not molecular, as `special` and `nspecial`.
    pub bonds: Vec<Vec<(i32, i64)>>,
    /// 1-2, 1-3 and 1-4 special neighbours (tags), in that order; `nspecial` gives the
    /// cumulative counts.
    pub special: Vec<Vec<i64>>,
    pub nspecial: Vec<[usize; 3]>,
    /// The inputs and result of the last special-list build (reused when the IDs and
    /// bonds are unchanged, see [`crate::engine::special::SpecialCache`]).
    pub special_cache: Option<Box<crate::engine::special::SpecialCache>>,
    // SPH fields (atom_style sph); empty unless `style.sph`.
    pub rho: Vec<f64>,
    pub drho: Vec<f64>,
    pub esph: Vec<f64>,
    pub desph: Vec<f64>,
    pub cv: Vec<f64>,
    pub vest: Vec<Vec3>,

    /// Number of atom types; per-type arrays are indexed 1..=ntypes.
    pub ntypes: usize,
    pub mass: Vec<f64>,
    pub mass_set: Vec<bool>,
    pub nbondtypes: usize,
    pub extra_bond_per_atom: usize,
    pub extra_special_per_atom: usize,
    /// Tag → storage index; rebuilt by [`Atoms::map_rebuild`].
    map: TagMap,
    /// `atom_modify map` was given (accepted for compatibility).
    pub map_style: Option<String>,
    /// `atom_modify sort Nfreq binsize`.
    pub sortfreq: i64,
    pub userbinsize: f64,
    /// `atom_modify first` is not supported; kept None.
    pub firstgroup: Option<String>,
}

impl Atoms {
    /// A fresh atom container with LAMMPS's defaults (sort every 1000 steps).
    pub fn new() -> Self {
        Atoms {
            sortfreq: 1000,
            ..Default::default()
        }
    }

    /// Number of local atoms.
    pub fn len(&self) -> usize {
        self.tag.len()
    }

    pub fn is_empty(&self) -> bool {
        self.tag.is_empty()
    }

    /// Set the number of atom types and size the per-type arrays.
    pub fn set_ntypes(&mut self, n: usize) {
        self.ntypes = n;
        self.mass = vec![0.0; n + 1];
        self.mass_set = vec![false; n + 1];
    }

    /// Mass of atom `i` (per-type).
    #[inline]
    pub fn mass_of(&self, i: usize) -> f64 {
        self.mass[self.typ[i] as usize]
    }

    /// LAMMPS's `Atom::check_mass`: every per-type mass must be set (run init,
    /// velocity).
    pub fn check_mass(&self) -> Result<()> {
        for t in 1..=self.ntypes {
            if !self.mass_set.get(t).copied().unwrap_or(false) {
                bail!("Not all per-type masses are set. Type {t} is missing.");
            }
        }
        Ok(())
    }

    /// Largest atom ID (0 when empty).
    pub fn max_tag(&self) -> i64 {
        self.tag.iter().copied().max().unwrap_or(0)
    }

    /// Append one atom; every per-atom array grows together. `mask` starts as the `all`
    /// group bit.
    pub fn push(&mut self, a: NewAtom) {
        self.tag.push(a.tag);
        self.typ.push(a.typ);
        self.mask.push(1);
        self.image.push(a.image);
        self.x.push(a.x);
        self.v.push(a.v);
        self.f.push(Vec3::zeros());
        self.molecule.push(a.molecule);
        // bonds and special lists exist only in a molecular style (an atomic one
        // leaves the arrays empty: 72 bytes per atom less)
        if self.style.molecular {
            self.bonds.push(Vec::new());
            self.special.push(Vec::new());
            self.nspecial.push([0; 3]);
        }
        if self.style.sph {
            self.rho.push(a.rho);
            self.drho.push(0.0);
            self.esph.push(a.esph);
            self.desph.push(0.0);
            self.cv.push(a.cv);
            self.vest.push(Vec3::zeros());
        }
        self.map.insert(a.tag, self.tag.len() - 1, self.tag.len());
    }

    /// Reorder all per-atom arrays: new index `k` takes old index `order[k]` (each
    /// old index at most once: a permutation or a subset, as sort and exchange give).
    pub fn permute(&mut self, order: &[usize]) {
        // the old values are moved, not cloned (the bond and special lists of each
        // atom are vectors of their own): `order` holds each old index at most once
        fn perm<T: Default>(v: &mut Vec<T>, order: &[usize]) {
            if v.is_empty() {
                return;
            }
            let mut old = std::mem::take(v);
            *v = order.iter().map(|&i| std::mem::take(&mut old[i])).collect();
        }
        perm(&mut self.tag, order);
        perm(&mut self.typ, order);
        perm(&mut self.mask, order);
        perm(&mut self.image, order);
        perm(&mut self.x, order);
        perm(&mut self.v, order);
        perm(&mut self.f, order);
        perm(&mut self.molecule, order);
        perm(&mut self.bonds, order);
        perm(&mut self.special, order);
        perm(&mut self.nspecial, order);
        perm(&mut self.rho, order);
        perm(&mut self.drho, order);
        perm(&mut self.esph, order);
        perm(&mut self.desph, order);
        perm(&mut self.cv, order);
        perm(&mut self.vest, order);
        self.map_rebuild();
    }

    /// Keep only atoms with `keep[i]`, preserving order. Returns the kept old indices
    /// (the `order` to pass to fixes' `reorder`).
    pub fn retain(&mut self, keep: &[bool]) -> Vec<usize> {
        let order: Vec<usize> = (0..self.len()).filter(|&i| keep[i]).collect();
        self.permute(&order);
        order
    }

    /// Rebuild the tag → index map.
    pub fn map_rebuild(&mut self) {
        self.map.rebuild(&self.tag);
    }

    /// Storage index of atom ID `tag`.
    #[inline]
    pub fn index_of(&self, tag: i64) -> Option<usize> {
        self.map.get(tag)
    }

    /// Total number of bonds (active or turned off) in the system.
    pub fn nbonds(&self) -> usize {
        self.bonds.iter().map(|b| b.len()).sum()
    }

    /// Zero forces (and drho/desph for SPH), LAMMPS's `force_clear`: one parallel
    /// pass over [`super::PAR_STREAM`]-atom chunks of the three arrays.
    pub fn force_clear(&mut self) {
        use rayon::prelude::*;
        const C: usize = super::PAR_STREAM;
        let n = self.f.len();
        if !self.style.sph || self.drho.len() != n || self.desph.len() != n {
            self.f.par_chunks_mut(C).for_each(|f| f.fill(Vec3::zeros()));
            if self.style.sph {
                self.drho.fill(0.0);
                self.desph.fill(0.0);
            }
            return;
        }
        self.f
            .par_chunks_mut(C)
            .zip(self.drho.par_chunks_mut(C))
            .zip(self.desph.par_chunks_mut(C))
            .for_each(|((f, d), e)| {
                f.fill(Vec3::zeros());
                d.fill(0.0);
                e.fill(0.0);
            });
    }
}

/// Tag → storage index (LAMMPS's atom map): an array indexed by tag (4 bytes a tag,
/// LAMMPS's `map_style array`) while the tags are dense (the largest at most twice the
/// atom count plus 1024), else a hash map. A tag listed twice maps to its last index.
#[derive(Debug, Clone, Default)]
struct TagMap {
    /// `dense[tag]`: the index, `u32::MAX` for none (used when `hash` is `None`).
    dense: Vec<u32>,
    hash: Option<HashMap<i64, usize>>,
}

impl TagMap {
    /// Largest tag the array form takes for `n` atoms.
    fn dense_limit(n: usize) -> i64 {
        (2 * n + 1024).min(u32::MAX as usize - 1) as i64
    }

    fn get(&self, tag: i64) -> Option<usize> {
        match &self.hash {
            Some(h) => h.get(&tag).copied(),
            None => {
                let k = usize::try_from(tag).ok()?;
                match self.dense.get(k) {
                    Some(&i) if i != u32::MAX => Some(i as usize),
                    _ => None,
                }
            }
        }
    }

    /// Map `tag` to index `i` (`n` atoms after it).
    fn insert(&mut self, tag: i64, i: usize, n: usize) {
        if self.hash.is_none() {
            if (0..=Self::dense_limit(n)).contains(&tag) && i < u32::MAX as usize {
                let k = tag as usize;
                if self.dense.len() <= k {
                    self.dense.resize(k + 1, u32::MAX);
                }
                self.dense[k] = i as u32;
                return;
            }
            let h: HashMap<i64, usize> = self
                .dense
                .iter()
                .enumerate()
                .filter(|(_, &v)| v != u32::MAX)
                .map(|(t, &v)| (t as i64, v as usize))
                .collect();
            self.dense = Vec::new();
            self.hash = Some(h);
        }
        if let Some(h) = self.hash.as_mut() {
            h.insert(tag, i);
        }
    }

    fn rebuild(&mut self, tags: &[i64]) {
        let n = tags.len();
        let dense = tags
            .iter()
            .all(|&t| (0..=Self::dense_limit(n)).contains(&t))
            && n < u32::MAX as usize;
        if dense {
            let top = tags.iter().copied().max().unwrap_or(-1);
            self.hash = None;
            self.dense.clear();
            self.dense.resize((top + 1) as usize, u32::MAX);
            for (i, &t) in tags.iter().enumerate() {
                self.dense[t as usize] = i as u32;
            }
        } else {
            self.dense = Vec::new();
            let h = self.hash.get_or_insert_with(HashMap::new);
            h.clear();
            for (i, &t) in tags.iter().enumerate() {
                h.insert(t, i);
            }
        }
    }
}

#[cfg(test)]
mod tag_map_tests {
    use super::TagMap;

    #[test]
    fn dense_and_sparse_tags_map_alike() {
        let tags = [5i64, 1, 3, 1 << 40, 2];
        let mut m = TagMap::default();
        for (i, &t) in tags.iter().enumerate() {
            m.insert(t, i, i + 1);
        }
        assert!(m.hash.is_some(), "a huge tag switches to the hash map");
        let mut r = TagMap::default();
        r.rebuild(&tags);
        for (i, &t) in tags.iter().enumerate() {
            assert_eq!(m.get(t), Some(i));
            assert_eq!(r.get(t), Some(i));
        }
        assert_eq!(m.get(4), None);
        assert_eq!(r.get(-1), None);
        let mut d = TagMap::default();
        d.rebuild(&[3, 1, 2, 1]);
        assert!(d.hash.is_none());
        assert_eq!(d.get(1), Some(3), "a repeated tag maps to its last index");
        assert_eq!(d.get(0), None);
        assert_eq!(d.get(7), None);
    }
}
