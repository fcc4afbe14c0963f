// heatpose compiled mode, for float and double: the grid's and the codec's checks, decoding
// (serial and threaded), the target renderer, the codec's free functions and the focal loss.
#include <heatpose/heatmap/codec.hpp>
#include <heatpose/heatmap/decode.hpp>
#include <heatpose/heatmap/decode_parallel.hpp>
#include <heatpose/heatmap/grid.hpp>
#include <heatpose/heatmap/loss.hpp>
#include <heatpose/heatmap/render.hpp>

namespace heatpose {
HEATPOSE_INSTANTIATE_GRID(, float)
HEATPOSE_INSTANTIATE_GRID(, double)
HEATPOSE_INSTANTIATE_DECODE(, float)
HEATPOSE_INSTANTIATE_DECODE(, double)
HEATPOSE_INSTANTIATE_DECODE_PARALLEL(, float)
HEATPOSE_INSTANTIATE_DECODE_PARALLEL(, double)
HEATPOSE_INSTANTIATE_RENDER(, float)
HEATPOSE_INSTANTIATE_RENDER(, double)
HEATPOSE_INSTANTIATE_CODEC(, float)
HEATPOSE_INSTANTIATE_CODEC(, double)
HEATPOSE_INSTANTIATE_LOSS()
}  // namespace heatpose
