//! Measurements on micelle runs (chapter 5): chains of bonded A–B monomers ([`chains`]),
//! the layer profiles of v_x, temperature and density with their deviation from the linear
//! shear profile ([`profile`]), the layer stress and the flow curve ([`stress`]), bond
//! extension, alignment and branching per layer ([`orientation`]) and the persistence length
//! ([`persistence`]).

pub mod chains;
pub mod csv;
pub mod orientation;
pub mod persistence;
pub mod profile;
pub mod result;
pub mod stress;
