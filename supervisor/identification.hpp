// Section 2.3's frequency analysis applied to a recorded constant-velocity trial.
#pragma once

#include <string>

#include "core/config.hpp"
#include "core/roles.hpp"
#include "learning/ripple_spectrum.hpp"

namespace iterum::supervisor {

// Control signal against position (settle time left out), on a uniform grid, spectrum.
learning::Spectrum identify_ripple(const config::IdentificationConfig& cfg, double sample_time_s,
                                   const roles::TrialData& trial);

// ripple_spectrum.csv and identification.json in dir; returns the line to print.
std::string write_identification(const std::string& dir, const learning::Spectrum& s);

}  // namespace iterum::supervisor
