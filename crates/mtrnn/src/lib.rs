//! Multiple Timescales Recurrent Neural Network.
#![warn(missing_docs)]
