//! NAO planar arm and pen tablet (paper 1's embodiment), and the NAO constants shared by the
//! whole project.
#![warn(missing_docs)]

pub mod nao;
