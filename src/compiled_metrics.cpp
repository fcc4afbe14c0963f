// heatpose compiled mode: ADD, ADD-S, the pose errors, recalls, the BOP errors (MSSD, MSPD,
// VSD, CoU), the BOP results CSV and the dataset-level BOP19 matching, for float and double.
#include <heatpose/metrics/add.hpp>
#include <heatpose/metrics/adds.hpp>
#include <heatpose/metrics/bop.hpp>
#include <heatpose/metrics/bop_evaluation.hpp>
#include <heatpose/metrics/bop_results.hpp>
#include <heatpose/metrics/errors.hpp>
#include <heatpose/metrics/recall.hpp>
#include <heatpose/metrics/vsd.hpp>

namespace heatpose {
HEATPOSE_INSTANTIATE_ADD(, float)
HEATPOSE_INSTANTIATE_ADD(, double)
HEATPOSE_INSTANTIATE_ADDS(, float)
HEATPOSE_INSTANTIATE_ADDS(, double)
HEATPOSE_INSTANTIATE_ERRORS(, float)
HEATPOSE_INSTANTIATE_ERRORS(, double)
HEATPOSE_INSTANTIATE_RECALL(, float)
HEATPOSE_INSTANTIATE_RECALL(, double)
HEATPOSE_INSTANTIATE_BOP(, float)
HEATPOSE_INSTANTIATE_BOP(, double)
HEATPOSE_INSTANTIATE_VSD(, float)
HEATPOSE_INSTANTIATE_VSD(, double)
HEATPOSE_INSTANTIATE_BOP_RESULTS(, float)
HEATPOSE_INSTANTIATE_BOP_RESULTS(, double)
HEATPOSE_INSTANTIATE_COU_MASK()
HEATPOSE_INSTANTIATE_BOP_EVALUATION()
}  // namespace heatpose
