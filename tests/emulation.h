// Whether the tests run under qemu-user, as a cross build's do
// (cmake/toolchains/): there the published network runs about 45 times
// slower than natively with AVX-512 (docs/firmware.md), so the few tests that
// plan thousands of times do a smaller share of their work. The native run
// does all of it.
#ifndef ARIADNE_TESTS_EMULATION_H_
#define ARIADNE_TESTS_EMULATION_H_

namespace ariadne::testing {

#if defined(ARIADNE_TEST_EMULATED)
inline constexpr bool kEmulated = true;
#else
inline constexpr bool kEmulated = false;
#endif

}  // namespace ariadne::testing

#endif  // ARIADNE_TESTS_EMULATION_H_
