//! rheo-analysis: pure functions that turn observables into material functions, plus the
//! tables and plots that publish them. No dependency on the engine.

pub mod contour;
pub mod convergence;
pub mod droplet;
pub mod film;
pub mod fit;
pub mod fourier;
pub mod harmonics;
pub mod heatmap;
pub mod maxwell;
pub mod moduli;
pub mod plot;
pub mod table;
pub mod viscous_drop;
