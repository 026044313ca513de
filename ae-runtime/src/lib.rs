//! The runtime of ae: components' contract, model flattening, integrators, linear
//! analysis and EASY5 file formats.

pub mod check;
pub mod component;
pub mod io;
pub mod linear;
pub mod model;
pub mod ode;
pub mod output;
pub mod random;
pub mod simulation;
pub mod solve;
pub mod table;

pub use component::{
    Component, ComponentMeta, Direction, JacobianBlocks, ParameterError, Port, SampleJacobianBlocks,
};
pub use model::{Instance, Link, Model, ModelError, Part, Signal, Step};
pub use ode::{OdeSystem, SparsityPattern};
pub use simulation::{Simulation, SimulationError};
pub use solve::{simulate, Event, LinearSolver, Method, RunSummary, SimOptions, SolveError, Stats};
pub use table::{Segment, Segment2, Table1, Table2, TableError};

/// Re-exported for the code `component!` generates.
#[doc(hidden)]
pub mod __private {
    pub use core;
}
