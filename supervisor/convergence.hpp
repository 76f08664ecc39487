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

ConvergenceReport check_convergence(const config::ExperimentConfig& cfg);

}  // namespace iterum::supervisor
