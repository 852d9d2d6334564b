#pragma once
// Sine and cosine of a block of arguments through glibc's vector math library (libmvec), whose
// functions are within 4 ulp of the correctly rounded result (the scalar std::sin is within 1 ulp).
// On x86-64 the 4-wide AVX2 variant is used when the CPU has AVX2 (checked once at run time), else
// the 2-wide SSE2 one, which every x86-64 CPU has; elsewhere, or without libmvec, std::sin/std::cos.
// Every element goes through the same variant (a short tail is padded to a full vector), so a value
// does not depend on where it sits in the block.
#include <span>

namespace scanbound::detail {

// out[i] = sin(a[i]); sizes equal, out may alias a.
void sin_block(std::span<const double> a, std::span<double> out);
// out[i] = cos(a[i]); sizes equal, out may alias a.
void cos_block(std::span<const double> a, std::span<double> out);

}  // namespace scanbound::detail
