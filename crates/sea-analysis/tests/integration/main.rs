//! The integration tests of sea-analysis, one binary: the sampled-data loop responses
//! against time-domain runs, the impedance under (31), measured responses, and the
//! identification of K_j, D_j, B and friction from simulated logs.

mod identify;
mod impedance;
mod measured;
mod response;
