//! Signal analysis used by validation, figures and benchmarks: amplitude
//! spectra, peak frequencies, least-squares fits.

pub mod fit;
pub mod spectrum;
