//! The EASY5 Aerospace (AE) library components, written in ae's `component!` DSL.
//! One file per component, named after what it is; the EASY5 code is in each doc.
//! The general-purpose control blocks (gains, lags, limiters, sampled filters,
//! sources, switches) share one file, [`blocks`]; the control surface and its
//! hydraulic actuator (CS, HY) share `actuator.rs`; the two instruments, AC and RC,
//! share one limited sensor machine ([`instruments`]).

mod actuator;
mod aero_forces;
mod aero_parameters;
mod atmosphere;
pub mod blocks;
pub mod earth;
mod engine;
mod force_transform;
mod functions;
mod gust;
pub mod instruments;
mod lateral_derivatives;
mod linear_lateral;
mod linear_longitudinal;
mod longitudinal_derivatives;
mod noise;
mod point_mass;
mod rigid_body;
mod station_accelerometers;
pub mod turbulence;
mod units;

pub use actuator::{ControlSurface, HydraulicActuator};
pub use aero_forces::AeroForces;
pub use aero_parameters::AeroParameters;
pub use atmosphere::StandardAtmosphere;
pub use blocks::{
    Constant, Differentiator, DigitalPid, Gain, Integrator, Lag, Limiter, Pulse, SampleHold,
    ScalarToVector, Step, Summer, Switch, TustinIntegrator, VectorSummer, Washout,
};
pub use earth::Earth;
pub use engine::Engine;
pub use force_transform::ForceTransform;
pub use functions::{FunctionsOfOne, FunctionsOfTwo};
pub use gust::Gust;
pub use instruments::{Accelerometer, RateSensor};
pub use lateral_derivatives::LateralDerivatives;
pub use linear_lateral::LinearLateral;
pub use linear_longitudinal::LinearLongitudinal;
pub use longitudinal_derivatives::LongitudinalDerivatives;
pub use noise::{BandLimitedNoise, GaussianNoise};
pub use point_mass::PointMass;
pub use rigid_body::RigidBody;
pub use station_accelerometers::StationAccelerometers;
pub use turbulence::WindModel;
pub use units::Units;
