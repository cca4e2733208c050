//! Measurements on micelle runs (chapter 5): chains of bonded A–B monomers ([`chains`]) and
//! the layer profiles of v_x, temperature and density with their deviation from the linear
//! shear profile ([`profile`]).

pub mod chains;
pub mod csv;
pub mod profile;
pub mod result;
