//! `reach`: an FMI 2.0 co-simulation master for the reaching experiment.
//!
//! It drives FMUs only through FMI (the `fmi` crate): any plant FMU with the
//! contract's variables can replace ArmPlant. See README.md.

pub mod analysis;
pub mod archive;
pub mod bench;
pub mod cosim;
pub mod figures;
pub mod fmu;
pub mod locate;
pub mod logcap;
pub mod pyfmu;
pub mod report;
pub mod results;
pub mod simulate;
pub mod ssp;
pub mod sweep;
pub mod system;
pub mod train;
