#pragma once
// The engine's hot loops are compiled twice on x86-64 with GCC: for the baseline instruction
// set (SSE2, which every x86-64 machine has) and for AVX2, and the dynamic loader picks one for
// the machine it runs on (function multiversioning, an ifunc per function). The loops written
// to vectorise run two doubles wide with baseline SSE2, four with AVX2, and AVX2's blends make
// their selects one instruction instead of three.
//
// Both versions compute the same bits. AVX2 brings wider registers and new instructions but no
// new arithmetic: fused multiply-add is a separate extension (FMA), not enabled here, and the
// engine is built with -ffp-contract=off, so no flag can let the compiler fuse a multiply and
// an add, which rounds once instead of twice. Operation order is the source's in both.
//
// -DMESOSHOCK_BASELINE_ONLY=ON at configure time builds the baseline version alone.
//
// The attribute clones a function and the OpenMP regions written directly in its body; a
// lambda holding its own OpenMP region is not cloned, so the hot functions keep their parallel
// loops in their own bodies. It goes on the definition of a function that other files call
// (they then call its dispatcher), and on the in-class declaration of a member template (its
// instantiations are made and called in its own file): on a declaration that other files see,
// each of them would emit a dispatcher naming clones that only the defining file has.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && \
    !defined(MESOSHOCK_BASELINE_ONLY)
#define MESOSHOCK_HOT_LOOPS __attribute__((target_clones("avx2", "default")))
#else
#define MESOSHOCK_HOT_LOOPS
#endif
