//! The models of the guide's demos, shared by the examples, tests and benchmarks.

pub mod atmosphere;
pub mod b1;
pub mod b1_components;
pub mod demo1;
pub mod demo2;
pub mod demo3;
pub mod demo4;
pub mod demo5;
pub mod hy_test;
pub mod monte_carlo;
pub mod turbulence;

use std::path::PathBuf;

/// The data files shipped with ae (`.ax`, matrix-editor files, appendix C as JSON).
pub fn data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data")
}

/// Refuses a `--t-stop` that is not a positive, finite number of seconds (every demo's
/// first check).
pub fn check_t_stop(t_stop: f64) -> Result<(), String> {
    if t_stop > 0.0 && t_stop.is_finite() {
        Ok(())
    } else {
        Err(format!(
            "--t-stop {t_stop} must be a positive number of seconds"
        ))
    }
}

/// Why a demo could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum DemoError {
    #[error(transparent)]
    File(#[from] crate::runtime::io::AuxError),
    #[error(transparent)]
    Model(#[from] crate::runtime::ModelError),
    #[error(transparent)]
    Trim(#[from] crate::runtime::TrimError),
    #[error(transparent)]
    Simulation(#[from] Box<crate::runtime::SimulationError>),
    #[error("linear analysis: {0}")]
    Analysis(String),
}
