#include "core/config.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <functional>

#include <filesystem>
#include <regex>
#include <utility>

#include "test_util.hpp"

using iterum::config::ConfigError;
using iterum::config::load_config;
using namespace iterum::test;

namespace {
// Loads a variant of the shipped config and returns the error message.
std::string error_of(const std::string& from, const std::string& to) {
  std::filesystem::create_directories(scratch_dir("cfg"));
  const std::string path = write_text(scratch_dir("cfg") + "/bad.yaml", shipped_config_with(from, to));
  try {
    load_config(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Config, ShippedConfigHoldsSection3_4) {
  const auto c = load_config(source_dir() + "/configs/ch3_ilc_pmlm.yaml");
  EXPECT_EQ(c.name, "ch3_ilc_pmlm");
  EXPECT_EQ(c.trials, 20);
  EXPECT_EQ(c.samples_per_trial(), 12001);  // 6 s at 2 kHz, both ends
  EXPECT_DOUBLE_EQ(c.controller.gains.kp_V_per_um, 0.15);
  EXPECT_DOUBLE_EQ(c.controller.gains.kd_V_s_per_um, 0.00024);
  EXPECT_DOUBLE_EQ(c.learning.gain, 0.15);
  EXPECT_EQ(c.plant.pmlm.ripple_harmonics, 1u);
  EXPECT_DOUBLE_EQ(c.plant.pmlm.ripple[0].period_m, 0.0712);
  EXPECT_DOUBLE_EQ(c.plant.pmlm.coulomb_friction_N, 10.0);
  EXPECT_EQ(c.as_run_yaml, read_text(source_dir() + "/configs/ch3_ilc_pmlm.yaml"));
}

TEST(Config, UnknownKeyNamesFileLineAndKey) {
  const std::string msg = error_of("  mass_kg: 5.4", "  mass_kg: 5.4\n  mas_kg: 5.4");
  EXPECT_NE(msg.find("bad.yaml:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("plant.mas_kg: unknown key"), std::string::npos) << msg;
}

TEST(Config, WrongTypeNamesTheLine) {
  const std::string msg = error_of("gain: 0.15", "gain: fast");
  EXPECT_NE(msg.find("learning.gain: expected a number, got 'fast'"), std::string::npos) << msg;
  // The gain sits on its own line of the shipped file; the message must name it.
  const std::string text = shipped_config_with("gain: 0.15", "gain: fast");
  const auto pos = text.find("gain: fast");
  const int line = 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
  EXPECT_NE(msg.find("bad.yaml:" + std::to_string(line) + ":"), std::string::npos) << msg;
}

TEST(Config, MissingRequiredValue) {
  const std::string msg = error_of("  mass_kg: 5.4\n", "");
  EXPECT_NE(msg.find("plant.mass_kg: required value is missing"), std::string::npos) << msg;
}

TEST(Config, ImpossibleValues) {
  EXPECT_NE(error_of("sample_time_s: 0.0005", "sample_time_s: -0.001").find("experiment.sample_time_s: must be positive"),
            std::string::npos);
  EXPECT_NE(error_of("trials: 20", "trials: 0").find("experiment.trials: must be between"), std::string::npos);
  EXPECT_NE(error_of("distance_m: 0.3", "distance_m: 3.0").find("trajectory.distance_m: the move"), std::string::npos);
  EXPECT_NE(error_of("timing: lockstep", "timing: fast").find("experiment.timing: 'fast' is not one of"),
            std::string::npos);
}

TEST(Config, WholeNumbersBeyondIntAreRejectedNotWrapped) {
  // 4294967298 = 2^32 + 2 once wrapped to an int as 2 trials.
  EXPECT_PRED_FORMAT2(testing::IsSubstring, "experiment.trials: must be between 1 and 100000",
                      error_of("trials: 20", "trials: 4294967298"));
  EXPECT_PRED_FORMAT2(testing::IsSubstring, "experiment.trials: must be between 1 and 100000",
                      error_of("trials: 20", "trials: -4294967295"));
  EXPECT_PRED_FORMAT2(testing::IsSubstring, "dds.domain_id: must be between 0 and 232",
                      error_of("domain_id: 0", "domain_id: 4294967296"));
  // ilc_trials + 3 == trials overflowed an int at int's maximum: undefined behaviour, which
  // only the sanitizer build (scripts/sanitize) sees.
  std::filesystem::create_directories(scratch_dir("cfg"));
  std::string text = read_text(source_dir() + "/configs/ch4_pid_tune_lpm.yaml");
  text = std::regex_replace(text, std::regex("ilc_trials: 20"), "ilc_trials: 2147483647");
  const std::string path = write_text(scratch_dir("cfg") + "/ilc.yaml", text);
  try {
    load_config(path);
    ADD_FAILURE() << "ilc_trials: 2147483647 accepted";
  } catch (const ConfigError& e) {
    EXPECT_PRED_FORMAT2(testing::IsSubstring, "tuning.ilc_trials: experiment.trials must be ilc_trials + 3", e.what());
  }
}

TEST(Config, YamlSyntaxErrorNamesTheLine) {
  const std::string msg = error_of("learning:", "learning: [");
  EXPECT_NE(msg.find("YAML syntax error"), std::string::npos) << msg;
}

TEST(Config, OverridesApplyAndAreRecorded) {
  const auto c = load_config(source_dir() + "/configs/ch3_ilc_pmlm.yaml",
                             iterum::config::parse_overrides({"learning.gain=0.1", "dds.domain_id=7"}));
  EXPECT_DOUBLE_EQ(c.learning.gain, 0.1);
  EXPECT_EQ(c.dds.domain_id, 7);
  EXPECT_NE(c.as_run_yaml.find("gain: 0.1"), std::string::npos);
  EXPECT_THROW(load_config(source_dir() + "/configs/ch3_ilc_pmlm.yaml", iterum::config::parse_overrides({"nokey"})),
               ConfigError);
  try {
    load_config(source_dir() + "/configs/ch3_ilc_pmlm.yaml", iterum::config::parse_overrides({"learning.gian=1"}));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("(--set learning.gian=1): unknown key"), std::string::npos) << e.what();
  }
}

TEST(Config, RippleFrequencyFromAnIdentification) {
  const std::string dir = scratch_dir("ident");
  std::filesystem::create_directories(dir);
  write_text(dir + "/identification.json", "{\"dominant_frequency_per_mm\": 0.0145, \"peaks\": []}\n");
  std::string text = read_text(source_dir() + "/configs/ch2_rls_pmlm.yaml");
  text = std::regex_replace(text, std::regex("ripple_frequency_per_mm: 0.0143"), "ripple_frequency_from: identification.json");
  const auto c = load_config(write_text(dir + "/rls.yaml", text));  // relative to the config's folder
  EXPECT_DOUBLE_EQ(c.controller.adaptive.ripple_spatial_frequency_per_m, 14.5);
  write_text(dir + "/identification.json", "{\"peaks\": []}\n");
  try {
    load_config(dir + "/rls.yaml");
    FAIL() << "accepted a file without a dominant frequency";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("controller.feedforward.ripple_frequency_from"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(Config, DdsSectionIsDeploymentAndLeftOutOfTheDigest) {
  using iterum::config::parse_overrides;
  const std::string f = source_dir() + "/configs/ch3_ilc_pmlm.yaml";
  const auto a = load_config(f);
  const auto b = load_config(f, parse_overrides({"dds.interfaces=[10.0.0.2]", "dds.discovery=unicast",
                                                 "dds.peers=[10.0.0.1, 10.0.0.3]", "dds.stall_timeout_s=3"}));
  EXPECT_EQ(a.digest, b.digest);  // hosts may differ in their dds: section
  EXPECT_EQ(b.dds.discovery, iterum::config::Discovery::kUnicast);
  ASSERT_EQ(b.dds.peers.size(), 2u);
  EXPECT_EQ(b.dds.interfaces, std::vector<std::string>{"10.0.0.2"});
  EXPECT_EQ(a.dds.interfaces, std::vector<std::string>{"127.0.0.1"});  // loopback unless told
  const auto c = load_config(f, parse_overrides({"learning.gain=0.1"}));
  EXPECT_NE(a.digest, c.digest);  // the experiment is not
  const auto s = load_config(f, parse_overrides({"dds.discovery=server", "dds.server.address=10.0.0.9"}));
  EXPECT_EQ(s.dds.server_address, "10.0.0.9");
  EXPECT_EQ(s.dds.server_port, 11811);
}

TEST(Config, RealtimeSectionIsDeploymentAndLeftOutOfTheDigest) {
  using iterum::config::parse_overrides;
  const std::string f = source_dir() + "/configs/ch3_ilc_pmlm.yaml";
  const auto a = load_config(f);
  EXPECT_EQ(a.realtime.fifo_priority, 40);
  EXPECT_TRUE(a.realtime.keep_cpus_awake);
  EXPECT_EQ(a.realtime.servo_cpu, -1);  // any CPU
  EXPECT_EQ(a.realtime.servo_receive_port, -1);  // off
  const auto b = load_config(f, parse_overrides({"realtime.fifo_priority=60", "realtime.keep_cpus_awake=false",
                                                 "realtime.servo_cpu=1", "realtime.servo_receive_port=39000"}));
  EXPECT_EQ(b.realtime.fifo_priority, 60);
  EXPECT_FALSE(b.realtime.keep_cpus_awake);
  EXPECT_EQ(b.realtime.servo_cpu, 1);
  EXPECT_EQ(b.realtime.servo_receive_port, 39000);
  EXPECT_EQ(a.digest, b.digest);  // hosts may schedule differently
  const std::pair<const char*, const char*> rejected[] = {
      {"  fifo_priority: 99", "realtime.fifo_priority: must be between 1 and 98"},
      {"  servo_cpu: -2", "realtime.servo_cpu: must be -1 (any CPU) or a CPU number, 0 to 1023"},
      {"  servo_cpu: 1024", "realtime.servo_cpu: must be -1"},
      {"  servo_receive_port: 65535", "realtime.servo_receive_port: must be -1 (off) or a UDP port from 1024 to 65534"},
      {"  servo_receive_port: 80", "realtime.servo_receive_port: must be -1"},
      {"  spin: true", "realtime.spin"},
  };
  for (const auto& [line, message] : rejected) {
    EXPECT_PRED_FORMAT2(testing::IsSubstring, message, error_of("dds:\n", std::string("realtime:\n") + line + "\ndds:\n"));
  }
}

TEST(Config, BadDdsAndThesisSectionsNameTheKey) {
  EXPECT_PRED_FORMAT2(testing::IsSubstring, "dds.interfaces: '10.0.0' is not an IPv4 address",
                      error_of("dds:\n", "dds:\n  interfaces: [10.0.0]\n"));
  EXPECT_PRED_FORMAT2(testing::IsSubstring, "dds.peers: required value is missing",
                      error_of("dds:\n", "dds:\n  discovery: unicast\n"));
  EXPECT_PRED_FORMAT2(testing::IsSubstring, "dds.server: required section is missing",
                      error_of("dds:\n", "dds:\n  discovery: server\n"));
  EXPECT_PRED_FORMAT2(testing::IsSubstring, "dds.security.pki_dir: '/nonexistent' is not a directory",
                      error_of("dds:\n", "dds:\n  security: {enabled: true, pki_dir: /nonexistent}\n"));
  const std::string bad_ours = error_of("thesis: +# what iterum reproduce and report.md compare\n", "thesis:\n  chapter: 3\n  figures:\n    - {label: x, value: 1, ours: e_max@0}\nxthesis:\n");
  EXPECT_PRED_FORMAT2(testing::IsSubstring, "thesis.figures[1].ours: 'e_max@0': expected", bad_ours);
  EXPECT_PRED_FORMAT2(testing::IsSubstring, "thesis.figures[1].check: 'exact' is not one of",
                      error_of("thesis: +# what iterum reproduce and report.md compare\n", "thesis:\n  chapter: 3\n  figures:\n    - {label: x, value: 1, ours: e_max@1, check: exact}\nxthesis:\n"));
}

// Issue "config input accepted or misreported": two equal keys are refused with both
// lines named; a trial between two sample counts is refused with the nearest valid values.
TEST(Config, DuplicatedKeysAndPeriodsBetweenSamplesAreRefused) {
  const std::string dir = scratch_dir("config-dup");
  std::filesystem::create_directories(dir);
  const std::string dup = write_text(dir + "/dup.yaml", shipped_config_with(
      "  kp_V_per_um: 0.15 ", "  kp_V_per_um: 0.15\n  kp_V_per_um: 99 #"));
  try {
    load_config(dup);
    FAIL() << "a duplicated key was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("controller.kp_V_per_um: duplicated key (first at line"), std::string::npos)
        << e.what();
  }
  try {
    load_config(source_dir() + "/configs/ch5_rc_delay.yaml",
                        iterum::config::parse_overrides({"trajectory.period_s=4.0037"}));
    FAIL() << "a period between two sample counts was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("nearest valid values are 4 and 4.01"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

// Issue "config input": a bad --set value is named as "(--set KEY=VALUE)", not as line 1 of
// the file; a directory, a non-regular file and a too deeply nested file each say what they are.
TEST(Config, SetErrorsDirectoriesFifosAndDeepNestingSayWhatTheyAre) {
  const std::string cfg = source_dir() + "/configs/ch3_ilc_pmlm.yaml";
  auto message = [](const std::function<void()>& load) {
    try {
      load();
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("(accepted)");
  };
  for (const auto& [set, expect] : std::vector<std::pair<std::string, std::string>>{
           {"experiment.sample_time_s=abc", "ch3_ilc_pmlm.yaml (--set experiment.sample_time_s=abc): expected a number"},
           {"experiment.trials=-3", "ch3_ilc_pmlm.yaml (--set experiment.trials=-3): must be between"},
           {"learning.gain=nan", "ch3_ilc_pmlm.yaml (--set learning.gain=nan): expected a number"},
           {"learning.gian=0.1", "ch3_ilc_pmlm.yaml (--set learning.gian=0.1): unknown key"},
       }) {
    const std::string m = message([&] { load_config(cfg, iterum::config::parse_overrides({set})); });
    EXPECT_NE(m.find(expect), std::string::npos) << set << ": " << m;
    EXPECT_EQ(m.find(".yaml:1:"), std::string::npos) << set << ": " << m;
  }
  const std::string dir = scratch_dir("config-kinds");
  std::filesystem::create_directories(dir);
  EXPECT_NE(message([&] { load_config(dir); }).find(dir + ": is a directory"), std::string::npos);
  const std::string fifo = dir + "/fifo.yaml";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_NE(message([&] { load_config(fifo); }).find(fifo + ": not a regular file"), std::string::npos);  // not a hang
  const std::string deep = write_text(dir + "/deep.yaml", "a: " + std::string(10000, '[') + std::string(10000, ']') + "\n");
  EXPECT_NE(message([&] { load_config(deep); }).find("deep.yaml:1: (document): nested "), std::string::npos)
      << message([&] { load_config(deep); });
  std::filesystem::remove_all(dir);
}

// tuning.equivalent: both adds the fourth validation trial and reads the plant's ripple pitch;
// ripple_harmonics without it, or a learner the tuner cannot fit from, is refused by name.
TEST(Config, TheNonlinearEquivalentsTrialsAndKeys) {
  const auto nl = load_config(source_dir() + "/configs/ch4_pid_tune_lpm_nonlinear.yaml");
  EXPECT_TRUE(nl.tuning.nonlinear_equivalent);
  EXPECT_EQ(nl.tuning.validation_trials(), 4);
  EXPECT_DOUBLE_EQ(nl.tuning.ripple_period_m, 0.0712);
  EXPECT_EQ(nl.tuning.ripple_harmonics, 1);
  auto error_with = [](const std::string& config, std::vector<std::string> sets) {
    try {
      load_config(source_dir() + "/configs/" + config + ".yaml", iterum::config::parse_overrides(sets));
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_PRED_FORMAT2(testing::IsSubstring, "tuning.ilc_trials: experiment.trials must be ilc_trials + 4",
                      error_with("ch4_pid_tune_lpm_nonlinear", {"experiment.trials=23"}));
  EXPECT_PRED_FORMAT2(testing::IsSubstring, "tuning.ripple_harmonics",
                      error_with("ch4_pid_tune_lpm", {"tuning.ripple_harmonics=2"}));
  EXPECT_PRED_FORMAT2(testing::IsSubstring, "learning.law: task tune_pid needs p_type_ilc",
                      error_with("ch6_gradient_ilc_none", {"experiment.task=tune_pid", "experiment.trials=23",
                                                           "tuning.ilc_trials=20", "tuning.steps_m=[0.0]",
                                                           "tuning.step_hold_s=1"}));
  EXPECT_EQ(error_with("ch5_rc_delay_pid_tune", {}), "");  // chapter 5's RC learns for the tuner
}
