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
    const PairKernel& kernel, RowBlock rows, std::int64_t block_last, bool rolling,
    ContactBatch& batch, StepTally& tally) {
  if (rolling) {
    pair_rows_rolling(kernel, rows, block_last, tally);
  } else {
    pair_rows(kernel, rows, block_last, batch, tally);
  }
}

[[gnu::target_clones("avx2", "default")]] void cross_pass(const GatherKernel& kernel,
                                                          RowBlock block, bool rolling) {
  if (rolling) {
    add_cross_pairs<true>(kernel, block);
  } else {
    add_cross_pairs<false>(kernel, block);
  }
}

[[gnu::target_clones("avx2", "default"), gnu::flatten]] void gather_sweep(
    const GatherKernel& kernel, RowBlock block, bool rolling, bool open_next_step,
    StepTally& tally, DisplacementBins* bins) {
  if (rolling) {
    gather_block<true>(kernel, block, open_next_step, tally, bins);
  } else {
    gather_block<false>(kernel, block, open_next_step, tally, bins);
  }
}

}  // namespace chuteflow::dem::kernels
