#include "dem/force_kernel.h"

#include <cmath>

namespace chuteflow::dem::kernels {

namespace {

using Rule = contact::HertzMindlin::TangentialRule;

template <Rule kRule>
[[gnu::always_inline]] inline void evaluate_contacts(const contact::HertzMindlin& law, double dt,
                                                     ContactBatch& b) {
  const int count = b.count;
#pragma omp simd
  for (int c = 0; c < count; ++c) evaluate_contact<kRule>(law, dt, b, c);
}

}  // namespace

// The loop has no branch and no dependence between iterations, so it runs in SIMD lanes: 2 with
// SSE2, 4 with AVX2, 8 with AVX-512. The widest clone the CPU has is taken. This file is compiled
// without FMA contraction (dem/CMakeLists.txt), so every clone performs the same correctly
// rounded operations and gives the same bits.
[[gnu::target_clones("avx512f", "avx2", "default")]] void evaluate_batch(
    const contact::HertzMindlin& law, double dt, ContactBatch& batch) {
  if (law.tangential_rule() == Rule::kSpringOnly) {
    evaluate_contacts<Rule::kSpringOnly>(law, dt, batch);
  } else {
    evaluate_contacts<Rule::kStrictCone>(law, dt, batch);
  }
}

[[gnu::target_clones("avx2", "default"), gnu::flatten]] void pair_pass(
    const PairKernel& kernel, RowBlock block, bool rolling, ContactBatch& batch,
    StepTally& tally) {
  if (rolling) {
    pair_rows_rolling(kernel, block, tally);
  } else {
    pair_rows(kernel, block, batch, tally);
  }
}

namespace {

template <bool kRolling>
[[gnu::always_inline]] inline void gather_sweep_of(const GatherKernel& kernel, RowBlock block,
                                                   Sweep sweep, bool open_next_step,
                                                   StepTally& tally, DisplacementBins* bins) {
  switch (sweep) {
    case Sweep::kAll:
      gather_block<kRolling, Sweep::kAll>(kernel, block, open_next_step, tally, bins);
      break;
    case Sweep::kUnlisted:
      gather_block<kRolling, Sweep::kUnlisted>(kernel, block, open_next_step, tally, bins);
      break;
    case Sweep::kListed:
      gather_block<kRolling, Sweep::kListed>(kernel, block, open_next_step, tally, bins);
      break;
  }
}

}  // namespace

[[gnu::target_clones("avx2", "default"), gnu::flatten]] void gather_sweep(
    const GatherKernel& kernel, RowBlock block, bool rolling, Sweep sweep, bool open_next_step,
    StepTally& tally, DisplacementBins* bins) {
  if (rolling) {
    gather_sweep_of<true>(kernel, block, sweep, open_next_step, tally, bins);
  } else {
    gather_sweep_of<false>(kernel, block, sweep, open_next_step, tally, bins);
  }
}

}  // namespace chuteflow::dem::kernels
