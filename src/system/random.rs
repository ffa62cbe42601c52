//! LAMMPS's random number generators. OWNER: setup helper.
//! `RanPark`: Park–Miller minimal standard (IA=16807, IM=2^31-1, Schrage IQ=127773,
//! IR=2836), with Marsaglia polar gaussians, as used by `velocity create`.
