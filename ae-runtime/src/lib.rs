//! The runtime of ae: components' contract, model flattening, integrators, linear
//! analysis and EASY5 file formats.
//!
//! Bad input never panics here: `unwrap`, `expect` and `panic!` are lint errors
//! outside tests, and the readers (`io`) index only through checked access (a lint
//! error too). Elsewhere an index is into a buffer whose length the model or the
//! integrator fixed when it was built (states, outputs, Jacobian entries) or one a
//! name resolved to, never a number taken from what the user gave unchecked.

#![cfg_attr(
    not(test),
    deny(clippy::unwrap_used, clippy::expect_used, clippy::panic)
)]

pub mod check;
pub mod component;
pub mod io;
pub mod lanes;
pub mod linear;
pub mod model;
pub mod monte_carlo;
pub mod ode;
pub mod output;
pub mod random;
pub mod simulation;
pub mod solve;
pub mod spectrum;

pub mod table;

pub use component::{
    Component, ComponentMeta, Direction, Held, JacobianBlocks, ParameterError, Port,
    SampleJacobianBlocks,
};
pub use model::{
    Instance, Link, Model, ModelError, Part, Signal, Step, Trim, TrimError, TrimReport,
};
pub use ode::{OdeSystem, SparsityPattern};
pub use simulation::{Simulation, SimulationError};
pub use solve::{simulate, Event, LinearSolver, Method, RunSummary, SimOptions, SolveError, Stats};
pub use table::{Segment, Segment2, Table1, Table2, TableError};

/// Re-exported for the code `component!` generates.
#[doc(hidden)]
pub mod __private {
    pub use core;
}

/// The matrix types of the linear models (`DMatrix`, `Complex`), re-exported so that a
/// user of ae need not pin the same nalgebra version.
pub use nalgebra;
