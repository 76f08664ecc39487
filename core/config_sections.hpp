// The config's sections, one reader each, declared beside it (core/config_*.cpp) with the
// schema machinery of core/schema.hpp. Internal to core: other code includes core/config.hpp.
#pragma once

#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/schema.hpp"

namespace iterum::config::sections {

using schema::Section;
using schema::SectionSpec;

// The whole config: the top-level sections in the order load_config reads them.
const SectionSpec& config_spec();

// Each reader takes the top-level mapping and reads its own section from it; `c` holds what
// the sections before it read (the plant's travel for the trajectory, ...).
const SectionSpec& experiment_spec();  // config_experiment.cpp
void read_experiment(Section& top, ExperimentConfig& c);
const SectionSpec& supervisor_spec();
void read_supervisor(Section& top, ExperimentConfig& c);
const SectionSpec& signals_spec();  // signals:, after the plant (its defaults depend on it)
void read_signals(Section& top, ExperimentConfig& c);
// A name for a signal, unit or axis in a CSV header: letters, digits and '_', 1 to 32.
bool valid_signal_name(const std::string& n);
const SectionSpec& axis_spec();  // one entry of axes: (read in config.cpp)

const SectionSpec& plant_spec();  // config_plant.cpp
void read_plant(Section& top, ExperimentConfig& c);
// An LTI model (transfer_function, state_space or poles; input delay; x0): the plant's, and
// learning.predictive.nominal_model. `when` is the keys' condition in the plant section.
std::vector<schema::Key> lti_keys(const std::string& when);
void read_lti(Section& s, LtiConfig& lti, double sample_time_s);

const SectionSpec& gantry_spec();  // gantry:, after the plant
void read_gantry(Section& top, ExperimentConfig& c);

const SectionSpec& controller_spec();  // config_controller.cpp
void read_controller(Section& top, ExperimentConfig& c);

const SectionSpec& trajectory_spec();  // config_trajectory.cpp
void read_trajectory(Section& top, ExperimentConfig& c);

const SectionSpec& tuning_spec();  // config_task.cpp: the tasks' own sections
void read_tuning(Section& top, ExperimentConfig& c);
const SectionSpec& identification_spec();
void read_identification(Section& top, ExperimentConfig& c);

const SectionSpec& learning_spec();  // config_learning.cpp
void read_learning(Section& top, ExperimentConfig& c);

const SectionSpec& dds_spec();  // config_dds.cpp: the deployment sections
void read_dds(Section& top, ExperimentConfig& c);
const SectionSpec& realtime_spec();
void read_realtime(Section& top, ExperimentConfig& c);

const SectionSpec& thesis_spec();  // config_thesis.cpp
void read_thesis(Section& top, ThesisConfig& out);

// After parsing, in one step: what the config names on the file system (an identification's
// results, the PKI directory), relative to the config's folder. config_files.cpp.
void resolve_files(ExperimentConfig& c, const YAML::Node& root);

}  // namespace iterum::config::sections
