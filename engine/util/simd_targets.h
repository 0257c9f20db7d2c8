// The target strings of the vector paths chosen at run time, for their functions' target
// attributes: AVX2 (four doubles per vector) and AVX-512 F/DQ/VL (eight). A function marked
// with one may run only where the CPU has it (engine/core/integrate.h cpu_has_avx2,
// cpu_has_avx512 check the same features).
#pragma once

#define SPREADLAB_TARGET_AVX2 "avx2"
#define SPREADLAB_TARGET_AVX512 "avx2,avx512f,avx512dq,avx512vl"
