// supervisor/archive.hpp: run.mat from a small hand-written results directory, read back
// with matio (what MATLAB's load sees); the names and units of the columns.
#include "supervisor/archive.hpp"

#include <gtest/gtest.h>
#include <matio.h>

#include <cmath>
#include <filesystem>

#include "test_util.hpp"

namespace iterum::supervisor {
namespace {
namespace fs = std::filesystem;

using Scratch = test::ScratchDir;

// A MAT-file open for reading, and its variables, freed at the end of the test.
struct Reader {
  mat_t* mat;
  std::vector<matvar_t*> vars;
  explicit Reader(const std::string& path) : mat(Mat_Open(path.c_str(), MAT_ACC_RDONLY)) {}
  ~Reader() {
    for (auto* v : vars) Mat_VarFree(v);
    if (mat) Mat_Close(mat);
  }
  matvar_t* read(const char* name) {
    matvar_t* v = Mat_VarRead(mat, name);
    if (v) vars.push_back(v);
    return v;
  }
};

matvar_t* field(matvar_t* s, const char* name) {
  return s && s->class_type == MAT_C_STRUCT ? Mat_VarGetStructFieldByName(s, name, 0) : nullptr;
}

std::vector<double> numbers(const matvar_t* v) {
  if (!v || v->class_type != MAT_C_DOUBLE || !v->data) return {};
  const auto* d = static_cast<const double*>(v->data);
  return {d, d + v->nbytes / sizeof(double)};
}

// Row `r` of a char matrix, as UTF-16 code units.
std::u16string char_row(const matvar_t* v, std::size_t r) {
  std::u16string out;
  if (!v || v->class_type != MAT_C_CHAR || !v->data) return out;
  const auto* d = static_cast<const std::uint16_t*>(v->data);
  for (std::size_t j = 0; j < v->dims[1]; ++j) out += static_cast<char16_t>(d[j * v->dims[0] + r]);
  return out;
}

std::vector<std::size_t> dims(const matvar_t* v) {
  if (!v) return {};
  return {v->dims[0], v->dims[1]};
}

TEST(Archive, HoldsEveryTrialsSignalsTheTablesTheConfigAndTheGuardEvents) {
  const Scratch s("archive");
  test::write_text(s.dir + "/config.yaml", "experiment:\n  name: x   # \xCE\xB8 (theta)\n");
  test::write_text(s.dir + "/summary.json",
                   R"({"status": "interrupted", "learning_guard": {"rejected_updates": 1,
                       "events": [{"trial": 2, "reason": "non-finite values"}]}})");
  test::write_text(s.dir + "/trials.csv", "trial,e_max_um,e_rms_um,rollout\n1,8,4,learn\n3,0.5,0.25,probe_mean\n");
  // Trial 2 missing (it never finished), trial 3 shorter.
  test::write_text(s.dir + "/trial_001.csv", "time_s,position_um,control_V\n0,1,0.5\n0.001,2,-0.5\n0.002,3,0\n");
  test::write_text(s.dir + "/trial_003.csv", "time_s,position_um,control_V\n0,4,1\n0.001,5,2\n");
  test::write_text(s.dir + "/estimates_001.csv", "time_s,b_m_per_V_s2\n0,1.433\n");
  test::write_text(s.dir + "/learned_map_x_ilc_um.csv", "3,0,1,2\n1,0,0,0\n");  // the report's: not archived
  write_archive(s.dir);

  ASSERT_TRUE(fs::exists(s.dir + "/run.mat"));
  for (const auto& e : fs::directory_iterator(s.dir)) EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos);
  Reader r(s.dir + "/run.mat");
  ASSERT_NE(r.mat, nullptr);
  EXPECT_EQ(Mat_GetVersion(r.mat), MAT_FT_MAT73);
  EXPECT_EQ(numbers(r.read("archive_version")), std::vector<double>{1.0});

  // samples x trials, column t = trial t; NaN where a trial has no sample.
  matvar_t* sig = r.read("signals");
  ASSERT_NE(sig, nullptr);
  const auto pos = numbers(field(sig, "position_um"));
  EXPECT_EQ(dims(field(sig, "position_um")), (std::vector<std::size_t>{3, 3}));
  ASSERT_EQ(pos.size(), 9u);
  EXPECT_EQ(pos[0], 1);
  EXPECT_EQ(pos[2], 3);
  for (int k : {3, 4, 5, 8}) EXPECT_TRUE(std::isnan(pos[static_cast<std::size_t>(k)])) << k;
  EXPECT_EQ(pos[6], 4);
  EXPECT_EQ(pos[7], 5);
  EXPECT_EQ(numbers(field(sig, "control_V"))[1], -0.5);
  EXPECT_EQ(numbers(field(sig, "time_s"))[1], 0.001);  // the same double as the text's
  EXPECT_EQ(numbers(field(r.read("estimates"), "b_m_per_V_s2")), std::vector<double>{1.433});
  EXPECT_EQ(r.read("learned_map_x_ilc_um"), nullptr);

  matvar_t* trials = r.read("trials");
  EXPECT_EQ(numbers(field(trials, "trial")), (std::vector<double>{1, 3}));
  EXPECT_EQ(numbers(field(trials, "e_rms_um")), (std::vector<double>{4, 0.25}));
  matvar_t* rollout = field(trials, "rollout");
  EXPECT_EQ(dims(rollout), (std::vector<std::size_t>{2, 10}));
  EXPECT_EQ(char_row(rollout, 0), u"learn     ");
  EXPECT_EQ(char_row(rollout, 1), u"probe_mean");

  matvar_t* guard = r.read("learning_guard");
  EXPECT_EQ(numbers(field(guard, "trial")), std::vector<double>{2});
  EXPECT_EQ(char_row(field(guard, "reason"), 0), u"non-finite values");

  EXPECT_EQ(char_row(r.read("config_yaml"), 0), u"experiment:\n  name: x   # \u03B8 (theta)\n");
  EXPECT_NE(char_row(r.read("summary_json"), 0).find(u"\"interrupted\""), std::u16string::npos);

  matvar_t* columns = r.read("columns");
  EXPECT_EQ(char_row(field(columns, "signals"), 1), u"position_um");
  EXPECT_EQ(char_row(field(columns, "trials"), 3), u"rollout ");
  matvar_t* units = r.read("units");
  EXPECT_EQ(char_row(field(units, "signals"), 0), u"s ");  // padded to "um"
  EXPECT_EQ(char_row(field(units, "signals"), 2), u"V ");
  EXPECT_EQ(char_row(field(units, "signals"), 1), u"um");
  EXPECT_EQ(char_row(field(units, "estimates"), 1), u"m_per_V_s2");
  EXPECT_EQ(char_row(field(units, "trials"), 0), u"  ");  // "trial": no unit (padded to "um")
}

TEST(Archive, WithoutGuardEventsOrTrialsStillOpens) {
  const Scratch s("archive-empty");
  test::write_text(s.dir + "/config.yaml", "experiment: {}\n");
  write_archive(s.dir);  // a supervisor that died before its first trial: no summary, no trial
  Reader r(s.dir + "/run.mat");
  ASSERT_NE(r.mat, nullptr);
  matvar_t* guard = r.read("learning_guard");
  ASSERT_NE(guard, nullptr);
  EXPECT_TRUE(numbers(field(guard, "trial")).empty());
  EXPECT_EQ(r.read("signals"), nullptr);
}

TEST(Archive, AnUnwritableDirectoryIsAnErrorNamingTheFile) {
  try {
    write_archive("/nonexistent/iterum-run");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/iterum-run/.run.mat"), std::string::npos) << e.what();
  }
}

TEST(Archive, UnitIsTheHeadersSuffixOfUnitWords) {
  EXPECT_EQ(unit_of("position_um"), "um");
  EXPECT_EQ(unit_of("time_s"), "s");
  EXPECT_EQ(unit_of("b_m_per_V_s2"), "m_per_V_s2");
  EXPECT_EQ(unit_of("A1_m_per_s2"), "m_per_s2");
  EXPECT_EQ(unit_of("w_rad_s"), "rad_s");
  EXPECT_EQ(unit_of("position_1"), "1");  // the plant's own unit
  EXPECT_EQ(unit_of("e_max"), "");
  EXPECT_EQ(unit_of("held_actuations"), "");
  EXPECT_EQ(unit_of("s"), "");  // a whole header is a name, never only a unit
}

TEST(Archive, FieldNamesAreMatlabIdentifiers) {
  EXPECT_EQ(field_name("position_um", {}), "position_um");
  EXPECT_EQ(field_name("1st col", {}), "x1st_col");
  EXPECT_EQ(field_name("e-max", {"e_max"}), "e_max_2");
  EXPECT_EQ(field_name("e-max", {"e_max", "e_max_2"}), "e_max_3");
  EXPECT_EQ(field_name(std::string(70, 'a'), {}).size(), 63u);
  EXPECT_EQ(field_name(std::string(70, 'a'), {std::string(63, 'a')}), std::string(61, 'a') + "_2");
}

}  // namespace
}  // namespace iterum::supervisor
