//! Small dense networks trained by hand: an MLP with tanh hidden layers whose forward and
//! backward passes are written out (no autograd), orthogonal initialisation, Adam, global
//! gradient-norm clipping and a fast tanh. Generic over `f32` (training) and `f64` (the gradient
//! check), and allocation-free once its [`Workspace`] exists.

pub mod adam;
pub mod init;
pub mod isa;
pub mod kernels;
pub mod mlp;
pub mod real;
pub mod rounding;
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

/// Storage for the arrays the kernels stream through — parameters, gradients, Adam's moments and
/// a pass's activations and deltas — aligned to a 64-byte cache line. A 16-float AVX-512 load or
/// store from a row that is not aligned straddles two lines and costs two accesses; with every
/// such array aligned, a minibatch step took about 9 % less time (`bench ppo`, measured with an
/// allocator that aligned everything, before this type replaced `Vec` here).
pub type Aligned<T> = aligned_vec::AVec<T, aligned_vec::ConstAlign<CACHE_LINE>>;

/// The alignment of [`Aligned`] storage, in bytes: the argument its constructors take (which
/// must agree with the type's).
pub const CACHE_LINE: usize = 64;

/// `n` zeros in [`Aligned`] storage.
pub fn aligned_zeros<T: Real>(n: usize) -> Aligned<T> {
    aligned_vec::avec![[CACHE_LINE] | T::ZERO; n]
}
