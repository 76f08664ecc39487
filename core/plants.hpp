// The plant registry: the config's plant.type to a model behind plant::Plant, with the
// configured initial state. Adding a plant = its model in plant/, its section reader in
// core/config, one line in the table of core/plants.cpp.
#pragma once

#include <memory>

#include "core/config.hpp"
#include "plant/plant.hpp"

namespace iterum::plants {

// The configured model at its initial state (no initial-state error drawn yet).
// Throws std::invalid_argument when the type has no entry.
std::unique_ptr<plant::Plant> make_plant(const config::ExperimentConfig& cfg);

// Every axis of the configured drive in one model: a gantry's coupled axes, or each axis'
// own model (make_plant of cfg.axis(a)).
std::unique_ptr<plant::MultiAxisPlant> make_axes_plant(const config::ExperimentConfig& cfg);

}  // namespace iterum::plants
