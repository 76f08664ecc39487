#include "supervisor/progress.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

using namespace iterum;

namespace {
std::string captured(const std::function<void(std::FILE*)>& f) {
  char* buf = nullptr;
  std::size_t len = 0;
  std::FILE* out = open_memstream(&buf, &len);
  f(out);
  std::fclose(out);
  std::string s(buf, len);
  std::free(buf);
  return s;
}
}  // namespace

TEST(Progress, PlainLinePerTrialWhenNotATerminal) {
  const auto s = captured([](std::FILE* out) {
    supervisor::ProgressLine p(out, "x", 3, 0);
    p.running(1, 0.5);  // nothing: plain output reports finished trials only
    p.trial_done(1, 17.5, 10.8, "um");
    p.trial_done(2, 14.9, 9.18, "um");
    p.trial_done(3, 14.0, 9.0, "um", 712);  // real time: the actuations the plant held
    p.finish("");
  });
  EXPECT_EQ(s.find('\r'), std::string::npos);
  EXPECT_EQ(s.rfind("trial 1/3  e_max = 17.5 µm  e_rms = 10.8 µm  elapsed 0:00\n", 0), 0u) << s;
  EXPECT_NE(s.find("\ntrial 2/3  e_max = 14.9 µm  e_rms = 9.18 µm  elapsed "), std::string::npos) << s;
  EXPECT_NE(s.find("\ntrial 3/3  e_max = 14 µm  e_rms = 9 µm  elapsed 0:00  held 712\n"), std::string::npos) << s;
}

TEST(Progress, OneLineRedrawnInPlaceOnATerminal) {
  const auto s = captured([](std::FILE* out) {
    supervisor::ProgressLine p(out, "exp", 4, 1);
    p.trial_done(1, 2.0, 1.0, "um");
    p.trial_done(2, 1.0, 0.5, "um");
    p.finish("done");
  });
  EXPECT_NE(s.find("\rexp  trial 2/4   0%  e_max 2 µm  e_rms 1 µm  elapsed 0:00  ETA "), std::string::npos) << s;
  EXPECT_NE(s.find("\rexp  trial 3/4   0%  e_max 1 µm  e_rms 0.5 µm"), std::string::npos) << s;
  // Each finished trial keeps a line of its own above the live one (the history stays).
  EXPECT_NE(s.find("trial 1/4  e_max = 2 µm  e_rms = 1 µm  elapsed 0:00\n"), std::string::npos) << s;
  EXPECT_NE(s.find("trial 2/4  e_max = 1 µm  e_rms = 0.5 µm  elapsed 0:00\n"), std::string::npos) << s;
  EXPECT_EQ(std::count(s.begin(), s.end(), '\n'), 4) << s;  // two trials, the progress line, "done"
  EXPECT_NE(s.find("\ndone\n"), std::string::npos);
}
