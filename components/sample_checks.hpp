// What a node accepts from the wire, as pure functions of the sample (fuzzed in
// tests/fuzz_test.cpp): the right run, lengths that fit the trial, finite values.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/roles.hpp"
#include "iterum.h"

namespace iterum::checks {

bool all_finite(const std::vector<double>& v);

// A trial record of `axes` axes of n samples each per channel, every value finite:
// converted into d (true), or left alone (false).
bool to_trial(const msg::TrialRecord& m, std::size_t n, int axes, roles::TrialData& d);

// A learning update of run `run` for trial min_trial or later, each vector empty or of
// axes x n samples, gains empty or three non-negative ones per axis, everything finite.
bool valid_update(const msg::LearningUpdate& u, std::uint64_t run, std::uint32_t min_trial, std::size_t n,
                  int axes = 1);

}  // namespace iterum::checks
