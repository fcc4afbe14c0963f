// A DLPack-shaped tensor struct, laid out as dlpack.h declares DLTensor (view_from_dlpack is
// templated on the struct, so tests and fuzz targets need no dlpack.h).
#pragma once

#include <cstdint>

namespace heatpose_test {

struct FakeDevice {
  int device_type;
  int device_id;
};
struct FakeDType {
  std::uint8_t code;
  std::uint8_t bits;
  std::uint16_t lanes;
};
struct FakeDLTensor {
  void* data;
  FakeDevice device;
  int ndim;
  FakeDType dtype;
  std::int64_t* shape;
  std::int64_t* strides;
  std::uint64_t byte_offset;
};

}  // namespace heatpose_test
