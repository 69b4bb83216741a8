//! Sample streams and signals the real-time cores and the offline closed loop share, with
//! no threads, clocks or DDS: validation and hold of stamped input samples with decay after a
//! timeout (`input_hold`), and the known multisine the online PAO estimate probes with
//! (`pao_dither`).
pub mod input_hold;
pub mod pao_dither;
