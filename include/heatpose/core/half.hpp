// heatpose: keypoint heatmaps -> 6D object poses. MIT licence.
/// \file core/half.hpp
/// 16-bit floating-point elements as networks emit them: IEEE 754 binary16 (`Float16`) and
/// bfloat16 (`BFloat16`), each a standard-layout wrapper of the raw `uint16_t` bits.
///
/// To view a buffer of 16-bit words (ONNX Runtime's Ort::Float16_t, LibTorch's at::Half,
/// a plain uint16_t array), reinterpret the pointer: `reinterpret_cast<const Float16*>(p)`.
/// The types have the size and alignment of uint16_t (checked below).
///
/// Conversion to float is exact (every binary16 and bfloat16 value is a float). Conversion
/// from float rounds to nearest, ties to even, as hardware does; NaN stays NaN.
#pragma once

#include <cstdint>
#include <cstring>

namespace heatpose {

struct Float16 {
  std::uint16_t bits;
};
struct BFloat16 {
  std::uint16_t bits;
};
static_assert(sizeof(Float16) == 2 && alignof(Float16) == alignof(std::uint16_t), "Float16 layout");
static_assert(sizeof(BFloat16) == 2 && alignof(BFloat16) == alignof(std::uint16_t), "BFloat16 layout");

namespace detail {
inline float bits_to_float(std::uint32_t bits) noexcept {
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}
inline std::uint32_t float_to_bits(float f) noexcept {
  std::uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  return bits;
}
}  // namespace detail

/// Exact binary16 -> float, including subnormals, infinities and NaN payloads: the one fp16
/// reader (heatmap decoding, the focal loss and depth maps all read through it). Branch-free,
/// because heatmaps mix zeros and normals at random, which makes a branch per exponent class
/// mispredict on every other element: the exponent is rebased with one add, a subnormal
/// (m * 2^-24, a normal float) renormalised by an exact float subtraction, Inf/NaN rebased
/// once more. tests/test_core.cpp checks it over all 65536 halves against the binary16
/// definition and, bit for bit, against the textbook branchy conversion.
inline float to_float(Float16 h) noexcept {
  const std::uint32_t magnitude = static_cast<std::uint32_t>(h.bits & 0x7FFFu) << 13;
  const std::uint32_t exponent = magnitude & 0x0F800000u;
  std::uint32_t bits = magnitude + 0x38000000u;  // rebias 15 -> 127
  const std::uint32_t inf_nan = 0u - static_cast<std::uint32_t>(exponent == 0x0F800000u);
  bits += inf_nan & 0x38000000u;  // exponent 255
  const float subnormal = detail::bits_to_float(bits + 0x00800000u) - detail::bits_to_float(113u << 23);
  const std::uint32_t tiny = 0u - static_cast<std::uint32_t>(exponent == 0u);
  bits = (bits & ~tiny) | (detail::float_to_bits(subnormal) & tiny);
  return detail::bits_to_float(bits | (static_cast<std::uint32_t>(h.bits & 0x8000u) << 16));
}

/// Exact bfloat16 -> float (the upper half of a float).
inline float to_float(BFloat16 b) noexcept { return detail::bits_to_float(static_cast<std::uint32_t>(b.bits) << 16); }

/// float -> bfloat16, round to nearest even; NaN is kept quiet.
inline BFloat16 to_bfloat16(float f) noexcept {
  const std::uint32_t bits = detail::float_to_bits(f);
  if ((bits & 0x7F800000u) == 0x7F800000u && (bits & 0x7FFFFFu) != 0)
    return BFloat16{static_cast<std::uint16_t>((bits >> 16) | 0x40u)};
  const std::uint32_t rounding = 0x7FFFu + ((bits >> 16) & 1u);
  return BFloat16{static_cast<std::uint16_t>((bits + rounding) >> 16)};
}

/// float -> binary16, round to nearest even; overflow gives +-Inf, NaN stays NaN.
inline Float16 to_float16(float f) noexcept {
  const std::uint32_t bits = detail::float_to_bits(f);
  const std::uint16_t sign = static_cast<std::uint16_t>((bits >> 16) & 0x8000u);
  const std::uint32_t abs = bits & 0x7FFFFFFFu;
  if (abs >= 0x7F800000u)  // Inf or NaN
    return Float16{static_cast<std::uint16_t>(sign | 0x7C00u | (abs > 0x7F800000u ? 0x200u : 0u))};
  if (abs >= 0x477FF000u)  // rounds to >= 65520: overflow
    return Float16{static_cast<std::uint16_t>(sign | 0x7C00u)};
  if (abs < 0x38800000u) {                        // below 2^-14: subnormal or zero in binary16
    if (abs < 0x33000000u) return Float16{sign};  // below half the smallest subnormal: +-0
    const std::uint32_t exponent = abs >> 23;
    const std::uint32_t mantissa = (abs & 0x7FFFFFu) | 0x800000u;
    const std::uint32_t shift = 126u - exponent;  // value = mantissa * 2^(exponent-150); unit 2^-24
    const std::uint32_t half_mantissa = mantissa >> shift;
    const std::uint32_t remainder = mantissa & ((1u << shift) - 1u);
    const std::uint32_t halfway = 1u << (shift - 1u);
    std::uint32_t result = half_mantissa;
    if (remainder > halfway || (remainder == halfway && (half_mantissa & 1u))) ++result;
    return Float16{static_cast<std::uint16_t>(sign | result)};
  }
  // Normal: rebias 127 -> 15 and round the 13 dropped bits to nearest even.
  std::uint32_t value = abs - 0x38000000u;  // exponent - 112
  const std::uint32_t rounding = 0xFFFu + ((value >> 13) & 1u);
  value = (value + rounding) >> 13;
  return Float16{static_cast<std::uint16_t>(sign | value)};
}

/// Reads any supported element as float: float, double, Float16, BFloat16 (the one load set;
/// heatmap/detail/scan.hpp's planes read through it too).
inline float load_as_float(float v) noexcept { return v; }
inline float load_as_float(double v) noexcept { return static_cast<float>(v); }
inline float load_as_float(Float16 v) noexcept { return to_float(v); }
inline float load_as_float(BFloat16 v) noexcept { return to_float(v); }

}  // namespace heatpose
