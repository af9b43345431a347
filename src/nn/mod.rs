//! Small dense networks trained by hand: an MLP with tanh hidden layers whose forward and
//! backward passes are written out (no autograd), orthogonal initialisation, Adam, global
//! gradient-norm clipping and a fast tanh. Generic over `f32` (training) and `f64` (the gradient
//! check), and allocation-free once its [`Workspace`] exists.

pub mod adam;
pub mod init;
pub mod kernels;
pub mod mlp;
pub mod real;
pub mod rows;
#[cfg(target_arch = "x86_64")]
mod rows_avx512;
pub mod screen;
pub mod screen_reference;
pub mod tanh;

pub use adam::{clip_global_norm, linear_anneal, Adam};
pub use mlp::{Mlp, Workspace};
pub use real::Real;
pub use rows::RowScratch;
