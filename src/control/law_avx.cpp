// The law of formation_law.cpp, attitude_law.cpp and law_kernel.cpp built a second time,
// for four vehicles at a time in AVX lanes (jet.hpp), and chosen at run time where the CPU
// has AVX (law_kernel.hpp): at n = 4 one register holds every vehicle's number.
//
// Only that code is built for AVX. Every header of the standard library, Eigen and the rest
// of multilift comes first, outside the target region, so that any function of theirs this
// file emits out of line stays plain x86-64 code, the same as every other file's copy of
// it (the linker keeps one); the law's own functions are in the namespace quads, which no
// other file defines (test: law_avx_emits_no_avx_outside_its_namespace). Without FMA,
// AVX rounds every operation as SSE2 does.
#include "law_kernel.hpp"

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)

#include <immintrin.h>
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "barrier_allocation.hpp"
#include "force_allocation.hpp"
#include "multilift/control/controller_config.hpp"
#include "multilift/control/geometric_controller.hpp"
#include "multilift/geometry/so3.hpp"
#include "multilift/geometry/types.hpp"
#include "multilift/model/model.hpp"
#include "multilift/model/state.hpp"
#include "multilift/reference/reference.hpp"
#include "multilift/spec/format.hpp"

#pragma GCC push_options
#pragma GCC target("avx")
#define MULTILIFT_LANES 4
// clang-format off
#include "formation_law.cpp"
#include "attitude_law.cpp"
#include "law_kernel.cpp"
// clang-format on
#pragma GCC pop_options

namespace multilift::detail {
std::unique_ptr<LawKernel> make_quad_kernel(const Model& model, const ControllerConfig& config,
                                            const Reference& reference) {
  if (!__builtin_cpu_supports("avx")) return nullptr;
  return make_quad_kernel_on_avx(model, config, reference);
}
}  // namespace multilift::detail

#else

namespace multilift::detail {
std::unique_ptr<LawKernel> make_quad_kernel(const Model&, const ControllerConfig&,
                                            const Reference&) {
  return nullptr;
}
}  // namespace multilift::detail

#endif

namespace multilift::detail {
std::unique_ptr<LawKernel> make_law_kernel(const Model& model, const ControllerConfig& config,
                                           const Reference& reference) {
  if (config.formation == Formation::rigid_body)
    return make_rigid_body_kernel(model, config, reference);
  if (model.n() >= 3)
    if (auto quads = make_quad_kernel(model, config, reference)) return quads;
  return make_pair_kernel(model, config, reference);
}
}  // namespace multilift::detail
