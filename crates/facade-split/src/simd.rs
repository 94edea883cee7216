//! Hot loops compiled for the widest vectors the processor has, chosen at run time by
//! `pulp`'s dispatch (AVX2 on most x86-64 machines; the baseline's SSE2 or plain code
//! elsewhere), with no `unsafe` of ours. A [`Kernel`]'s `run` and everything it calls are
//! `#[inline(always)]`, so the whole loop is compiled inside the dispatched function (a
//! closure would be compiled on its own, for the baseline). Integer and in-order float
//! arithmetic gives the same results at any width.

/// A loop to run with [`wide`].
pub(crate) trait Kernel {
    type Output;
    /// The loop; its implementation must be `#[inline(always)]`, and so must what it calls.
    fn run(self) -> Self::Output;
}

struct Dispatch<K>(K);

impl<K: Kernel> pulp::WithSimd for Dispatch<K> {
    type Output = K::Output;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> K::Output {
        self.0.run()
    }
}

/// Runs `kernel` compiled for the processor's widest vectors.
pub(crate) fn wide<K: Kernel>(kernel: K) -> K::Output {
    pulp::Arch::new().dispatch(Dispatch(kernel))
}
