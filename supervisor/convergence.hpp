// The thesis' convergence conditions, evaluated on the discretised model a run will use,
// before it runs (iterum check, and iterum run unless --allow-divergent).
#pragma once

#include <string>
#include <vector>

#include "core/config.hpp"

namespace iterum::supervisor {

struct ConvergenceFigure {
  std::string name;   // what was computed
  double value = 0.0;
  std::string meaning;
};

struct ConvergenceReport {
  bool applies = false;   // false: no condition for this learning law (yet)
  bool converges = true;  // the verdict
  std::vector<ConvergenceFigure> figures;
  std::vector<std::string> warnings;
};

// The configured law's condition (its registry entry, supervisor/learning_law.hpp).
ConvergenceReport check_convergence(const config::ExperimentConfig& cfg);

// The thesis' conditions, one per law family: (3.8)'s lifted and frequency figures on the
// motor loop or an LTI plant, Theorem 5.1 for repetitive control, Theorems 6.1/6.2.
ConvergenceReport check_p_type(const config::ExperimentConfig& cfg);
ConvergenceReport check_repetitive(const config::ExperimentConfig& cfg);
ConvergenceReport check_predictive(const config::ExperimentConfig& cfg);

}  // namespace iterum::supervisor
