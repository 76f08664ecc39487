// `iterum reproduce`: every thesis config, run one after the other, then REPRODUCTION.md.
#pragma once

#include <atomic>
#include <string>

namespace iterum::apps {

struct ReproduceOptions {
  std::string executable;   // this binary: each experiment is an `iterum run` of its own
  std::string configs_dir;  // configs with a thesis: section are run
  std::string out_root;     // one results directory per experiment, named after it
  std::string write_file;   // the Markdown file ("": out_root/REPRODUCTION.md)
  std::string notes_file;   // appended analysis (optional)
  std::string mode;         // inprocess or distributed
  int domain = -1;          // distributed: the DDS domain of every run (-1: each config's own)
  std::string log_level = "info";  // each run's --log-level
};

// 0 when every experiment ran (whatever the verdicts), 1 when one failed, 2 on bad
// options, 130 when interrupted (nothing is written then).
int reproduce(const ReproduceOptions& opt, const std::atomic<bool>& stop);

}  // namespace iterum::apps
