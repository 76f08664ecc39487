// thesis: the figures the thesis gives for this experiment and how to read ours from the
// results (report.md's and REPRODUCTION.md's "thesis vs ours").
#include <regex>

#include "core/config_sections.hpp"
#include "core/text.hpp"

namespace iterum::config::sections {
using namespace schema;

namespace {

bool valid_ours_term(const std::string& t) {
  static const std::regex term(R"(^([A-Za-z0-9_.-]+::)?((e_max|e_rms)@([1-9][0-9]*|last)|[a-z_]+\.json:/[^ ]*)$)");
  return std::regex_match(t, term);
}

const SectionSpec& figure_spec() {
  static const ThesisFigure d{};
  static const SectionSpec spec{
      "one figure of the thesis",
      {
          text("label", std::nullopt, "what the figure is"),
          text("source", "", "where the thesis gives it, e.g. section 3.4.1"),
          number("value", std::nullopt, "unit", "the thesis' figure"),
          text("ours", std::nullopt,
               "how to read ours: TERM or TERM / TERM, TERM = [EXPERIMENT::](e_max|e_rms)@(N|last) or "
               "[EXPERIMENT::]FILE.json:/json/pointer; EXPERIMENT: a sibling results directory of the same iterum "
               "reproduce run")
              .typed("text (a term)"),
          text("unit", "", "the figure's unit"),
          choice("check", {"value", "above", "below", "calibrated"}, "value",
                 "value: within tolerance; above, below: a bound; calibrated: chosen to match"),
          number("tolerance", d.tolerance, "", "relative: within it reproduced, within 3x close",
                 rule("in (0, 1)", [](double v) { return v > 0.0 && v < 1.0; }, "must lie in (0, 1)")),
          text("note", "", "why ours differs, where it does"),
      }};
  return spec;
}

ThesisFigure read_figure(Section& f) {
  ThesisFigure t;
  t.label = f.text("label");
  t.source = f.text("source");
  t.value = f.number("value");
  t.ours = f.text("ours");
  // A JSON pointer contains '/': split on " / " only.
  const auto sep = t.ours.find(" / ");
  const bool ok = sep != std::string::npos
                      ? valid_ours_term(text::trim(t.ours.substr(0, sep))) && valid_ours_term(text::trim(t.ours.substr(sep + 3)))
                      : valid_ours_term(text::trim(t.ours));
  if (!ok) f.fail("ours", "'" + t.ours + "': expected [EXPERIMENT::](e_max|e_rms)@(N|last) or FILE.json:/pointer, or A / B");
  t.unit = f.text("unit");
  const std::string check = f.choice("check");
  t.check = check == "above"        ? ThesisFigure::Check::kAbove
            : check == "below"      ? ThesisFigure::Check::kBelow
            : check == "calibrated" ? ThesisFigure::Check::kCalibrated
                                    : ThesisFigure::Check::kValue;
  t.tolerance = f.number("tolerance");
  t.note = f.text("note");
  return t;
}

}  // namespace

const SectionSpec& thesis_spec() {
  static const SectionSpec spec{
      "what iterum reproduce and report.md compare (not in the digest)",
      {
          whole("chapter", std::nullopt, "", "the thesis chapter", between(2, 6)),
          text("section", "", "the section, e.g. 3.4"),
          entries("figures", figure_spec(), "the figures (may be empty: a baseline other experiments' figures read)"),
      }};
  return spec;
}

void read_thesis(Section& top, ThesisConfig& out) {
  if (!top.has_child("thesis")) {
    top.mark_used("thesis");
    return;
  }
  Section s = top.child("thesis");
  out.chapter = s.whole("chapter");
  out.section = s.text("section");
  const YAML::Node list = s.node_of("figures");
  // An empty list: a baseline that other experiments' figures read (EXPERIMENT::...).
  if (!list.IsSequence()) s.fail("figures", "expected a list of figures (may be empty: [])");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const YAML::Node n = list[i];
    if (!n.IsMap()) s.fail("figures", "entry " + std::to_string(i + 1) + ": expected a mapping");
    Section f = s.entry("figures", n, "[" + std::to_string(i + 1) + "]", n.Mark().line);
    out.figures.push_back(read_figure(f));
    f.done();
  }
  s.done();
}

}  // namespace iterum::config::sections
