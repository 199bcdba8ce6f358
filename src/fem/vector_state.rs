//! Leaving the CPU's wide vector registers clean after faer's kernels.
//!
//! faer's dense kernels (the `gemm` crate) run in AVX-512 on this machine and return with the
//! upper halves of the vector registers dirty. Until a `vzeroupper`, every legacy-SSE instruction
//! a thread executes afterwards carries a false dependency on those upper bits, and the rest of
//! helisim is compiled for baseline x86-64 (SSE2). Measured: in one `helisim sweep` the mesher of
//! the second case ran 2.2 times slower than alone (B4 coarse: 9.6 s after B3's solve, 3.9-4.4 s
//! alone or with the registers cleared; `helisim sweep cases/channel1-center/B3.toml
//! cases/channel1-center/B4.toml --preset coarse --out DIR`, `mesh_seconds` in results.jsonl),
//! all of it in the rayon workers' dihedral-angle and Jacobian code. The state is per thread, so
//! it is cleared on every rayon worker and on the calling thread after each factorisation and
//! each solve.

/// Execute `vzeroupper` on the calling thread and on every thread of rayon's global pool (where
/// the CPU has AVX; elsewhere nothing).
pub fn clear_upper_vector_registers() {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx") {
            let clear = || {
                // SAFETY: the intrinsic's one requirement is a CPU with AVX, checked above (the
                // compiler knows it clobbers the registers' upper bits).
                unsafe { std::arch::x86_64::_mm256_zeroupper() }
            };
            clear();
            rayon::broadcast(|_| clear());
        }
    }
}
