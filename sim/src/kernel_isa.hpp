#pragma once
// The pair kernel's instruction sets (issue 19, docs/performance.md "Portable and native"). The
// portable build (the default, -march=x86-64-v2: any x86-64 CPU since about 2009) compiles the
// pair loop three times with GCC's target_clones: for x86-64-v2, x86-64-v3 (AVX2, FMA; 2013 on)
// and x86-64-v4 (AVX-512; 2017 on), and the loader's ifunc resolver picks the best the CPU has,
// once, at start. Everything outside the pair loop stays x86-64-v2. The results do not depend on
// the clone: sim is compiled with -ffp-contract=off (sim/CMakeLists.txt), so no clone fuses a
// multiply-add, and without -ffast-math no reduction is reordered: every clone computes the same
// floating-point operations in the same order (tests/sim determinism tests run whichever clone
// the machine picks, against results recorded on other machines). A -march=native build
// (RIGTWIN_NATIVE, the `native` preset) has one version only, for its own CPU.
#if defined(RIGTWIN_KERNEL_CLONES_ON) && defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define RIGTWIN_KERNEL_CLONES [[gnu::target_clones("default", "arch=x86-64-v3", "arch=x86-64-v4")]]
#else
#define RIGTWIN_KERNEL_CLONES
#endif
