#pragma once
// Loops of the integrators over the blocks of a state space: one call per block, each
// working on the block's consecutive elements.
#include <stdexcept>
#include <vector>

#include "multilift/model/state.hpp"

namespace multilift::detail {

// A block as the integrators loop over it: what its factor is asked for once, kept, so
// that a stage costs one virtual call per block and operation.
struct Block {
  const Factor* factor;
  std::size_t count, x, a;
  bool completes_algebra, abelian;
};

inline std::vector<Block> blocks_of(const StateSpace& space) {
  std::vector<Block> out;
  for (const FactorBlock& b : space.blocks())
    out.push_back(
        {b.factor.get(), b.count, b.x, b.a, b.factor->completes_algebra(), b.factor->abelian()});
  return out;
}

inline void require_space(const State& x, const StateSpace& space) {
  if (&x.space() != &space && (x.space().coordinates() != space.coordinates() ||
                               x.space().blocks().size() != space.blocks().size()))
    throw std::invalid_argument("the state is not of the space the integrator was made for");
}

}  // namespace multilift::detail
