//! Multiple Timescales Recurrent Neural Network (Yamashita & Tani 2008) as used by devdraw's two
//! papers: forward pass, exact back-propagation through time (including the closed-loop path
//! where the network's own output is fed back), observation masks, SGD and Adam, recognition
//! of initial states, and generation/association. Runs in f32 or f64.
//!
//! The equations are docs/mtrnn.md's; [`config::Layout`] explains how they become one matrix product
//! per step, and `engine` how BPTT turns weight gradients into two large products.
#![warn(missing_docs)]

pub mod config;
pub mod data;
mod engine;
pub mod error;
pub mod network;
pub mod optim;
pub mod params;
pub mod real;
pub mod size;

pub use config::{Config, IoStart, Layout, Preset};
pub use data::Batch;
pub use engine::READOUT_BLOCK;
pub use error::{MtrnnError, Result};
pub use network::{Gradients, Network, Outputs, Recognition, StepState, Vjp};
pub use optim::{
    Inferred, Method, OptimizerSettings, OptimizerState, RecognitionSettings, Trainable,
};
pub use params::Params;
pub use real::Real;
pub use size::{MAX_UNITS, MAX_VALUES};
