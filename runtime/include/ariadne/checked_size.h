// Size arithmetic on values from outside (a file header, a message, a command
// line): every product or sum of such sizes goes through these, so that a
// value chosen to wrap around (a count times 4 that lands on the real size)
// is refused instead of passing a size check.
//
// Each function writes the exact result to *out and returns true when it
// fits in *out's type; otherwise it returns false and *out is unspecified.
// The operands may have any integer types, signed or not: the result is
// judged as a mathematical integer, so a negative result into an unsigned
// type is refused too (but -1 x -1 = 1 fits: refuse negative sizes before
// multiplying them). No exceptions, no allocation: usable in the runtime.
// GCC and Clang builtins (the only compilers the project builds with).
#ifndef ARIADNE_CHECKED_SIZE_H_
#define ARIADNE_CHECKED_SIZE_H_

namespace ariadne {

// *out = a * b.
template <typename T, typename A, typename B>
[[nodiscard]] constexpr bool CheckedMul(A a, B b, T* out) {
  return !__builtin_mul_overflow(a, b, out);
}

// *out = a + b.
template <typename T, typename A, typename B>
[[nodiscard]] constexpr bool CheckedAdd(A a, B b, T* out) {
  return !__builtin_add_overflow(a, b, out);
}

// *out = the product of `factors` (1 when there are none), e.g. width, height
// and bytes per cell; each partial product must fit too.
template <typename T, typename... Factors>
[[nodiscard]] constexpr bool CheckedProduct(T* out, Factors... factors) {
  T product = 1;
  const bool fits = (CheckedMul(product, factors, &product) && ...);
  *out = product;
  return fits;
}

// *out = the product of the elements of `range` (a shape's dimensions).
template <typename T, typename Range>
[[nodiscard]] constexpr bool CheckedRangeProduct(const Range& range, T* out) {
  T product = 1;
  for (const auto factor : range) {
    if (!CheckedMul(product, factor, &product)) return false;
  }
  *out = product;
  return true;
}

}  // namespace ariadne

#endif  // ARIADNE_CHECKED_SIZE_H_
