#include "supervisor/identification.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "supervisor/results.hpp"

namespace iterum::supervisor {

learning::Spectrum identify_ripple(const config::IdentificationConfig& cfg, double h, const roles::TrialData& d) {
  const auto first = static_cast<Eigen::Index>(std::ceil(cfg.settle_s / h));
  const Eigen::Index n = d.samples() - first;
  if (n < 16) throw std::invalid_argument("identify_ripple: too few samples after the settle time");
  // Motion in either direction: analyse against increasing position.
  Eigen::VectorXd x = d.position_m.tail(n), u = d.control_V.tail(n);
  if (x[n - 1] < x[0]) {
    x = x.reverse().eval();
    u = u.reverse().eval();
  }
  const Eigen::VectorXd grid = learning::resample_on_position(x, u, cfg.spacing_m);
  const learning::RippleSpectrumAnalyzer fft(static_cast<std::size_t>(grid.size()), cfg.spacing_m, cfg.zero_pad_factor);
  return fft.analyze(grid, static_cast<std::size_t>(cfg.peaks));
}

std::string write_identification(const std::string& dir, const learning::Spectrum& s) {
  std::string csv = "frequency_per_mm,amplitude_V\n";
  char buf[96];
  for (std::size_t k = 0; k < s.frequency_per_m.size(); ++k) {
    std::snprintf(buf, sizeof buf, "%.9g,%.9g\n", s.frequency_per_m[k] * 1e-3, s.amplitude[k]);
    csv += buf;
  }
  nlohmann::ordered_json j;
  auto peaks = nlohmann::ordered_json::array();
  for (const auto& p : s.peaks) {
    peaks.push_back({{"frequency_per_mm", p.frequency_per_m * 1e-3},
                     {"period_mm", 1e3 / p.frequency_per_m},
                     {"amplitude_V", p.amplitude}});
  }
  std::string line = "ripple: no spectral peak found";
  if (!s.peaks.empty()) {
    j["dominant_frequency_per_mm"] = s.peaks[0].frequency_per_m * 1e-3;
    std::snprintf(buf, sizeof buf, "ripple: dominant %.5f /mm (period %.2f mm, %.3f V)", s.peaks[0].frequency_per_m * 1e-3,
                  1e3 / s.peaks[0].frequency_per_m, s.peaks[0].amplitude);
    line = buf;
    for (std::size_t i = 1; i < s.peaks.size(); ++i) {
      std::snprintf(buf, sizeof buf, "%s %.5f /mm (%.3f V)", i == 1 ? "; next" : ",", s.peaks[i].frequency_per_m * 1e-3,
                    s.peaks[i].amplitude);
      line += buf;
    }
  }
  j["peaks"] = peaks;
  if (!dir.empty()) {
    write_file_atomically(dir + "/ripple_spectrum.csv", csv);
    write_file_atomically(dir + "/identification.json", j.dump(2) + "\n");
  }
  return line;
}

}  // namespace iterum::supervisor
