//! Integration tests of ae, one crate of modules (one link step for all of them).
//! Every test says where its expected numbers come from.

mod actuator;
mod aero;
mod analysis;
mod appendix_c;
mod atmosphere;
mod b1;
mod bad_api;
mod bad_files;
mod bad_inputs;
mod blocks;
mod compile_errors;
mod components;
mod control;
mod demo1;
mod demo3;
mod demo4;
mod demo5;
mod dsl;
mod earth;
mod engine;
mod force_transform;
mod functions;
mod hybrid;
mod instruments;
mod lookup2;
mod model;
mod monte_carlo;
mod noise;
mod point_mass;
mod rigid_body;
mod sampled;
mod station_accelerometers;
mod structure;
mod trim;
mod turbulence;
