#include "supervisor/render.hpp"

#include "core/text.hpp"

namespace iterum::supervisor {
namespace {

// Said, not left out: a report without the section reads as if the comparison were lost.
constexpr const char* kNoThesisFigures =
    "This config's thesis: section gives no figures (it has none, or is a baseline other experiments read): "
    "nothing is compared here. iterum reproduce compares the thesis configs (REPRODUCTION.md).";
using text::html;
using text::md;

const std::vector<std::string> kThesisHead{"figure", "thesis", "ours", "difference", "verdict", "why"};

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t i = 0; (i = s.find(from, i)) != std::string::npos; i += to.size()) s.replace(i, from.size(), to);
  return s;
}

std::string md_table(const std::vector<std::string>& head, const std::vector<std::vector<std::string>>& rows,
                     bool first_left) {
  std::string t = "|";
  for (const auto& c : head) t += " " + md(c) + " |";
  t += "\n|";
  for (std::size_t i = 0; i < head.size(); ++i) t += i == 0 && first_left ? "---|" : "---:|";
  t += "\n";
  for (const auto& r : rows) {
    t += "|";
    for (const auto& c : r) t += " " + md(c) + " |";
    t += "\n";
  }
  return t;
}

std::string html_table(const std::vector<std::string>& head, const std::vector<std::vector<std::string>>& rows,
                       bool first_left) {
  std::string t = "<table>\n<tr>";
  for (const auto& c : head) t += "<th>" + html(c) + "</th>";
  t += "</tr>\n";
  for (const auto& r : rows) {
    t += "<tr>";
    for (std::size_t i = 0; i < r.size(); ++i) {
      t += std::string(i == 0 && first_left ? "<td class=\"l\">" : "<td>") + html(r[i]) + "</td>";
    }
    t += "</tr>\n";
  }
  return t + "</table>\n";
}

const char* kCss =
    "body{font-family:sans-serif;max-width:960px;margin:2em auto;padding:0 1em;color:#222}\n"
    "table{border-collapse:collapse;margin:1em 0}\n"
    "th,td{border:1px solid #ccc;padding:.25em .6em;text-align:right}\n"
    "th{background:#f2f2f2}td.l,table.facts td{text-align:left}\n"
    ".plot svg{display:block;width:100%;height:auto;border:1px solid #ddd}\n"
    "code{background:#f4f4f4;padding:0 .2em}\n";

}  // namespace

std::string render_markdown(const ReportView& v) {
  std::string out = "# Run report: " + md(v.title) + "\n\n";
  out += "| | |\n|---|---|\n";
  for (const auto& [k, val] : v.facts) {
    const std::string cell = k == "config" && v.config_as_run
                                 ? "`" + md(v.config_file) + "` (as run: [config.yaml](config.yaml))"
                                 : md(val);
    out += "| " + k + " | " + cell + " |\n";
  }
  if (!v.convergence.empty()) {
    out += "\n## Convergence check (`iterum check`)\n\n";
    for (const auto& l : v.convergence) out += "- " + md(l) + "\n";
  }
  out += "\n## Thesis vs ours\n\n";
  out += v.thesis_rows.empty() ? std::string(kNoThesisFigures) + "\n"
                               : md_table(kThesisHead, v.thesis_rows, true) + "\nDifference: (ours − thesis) / |thesis|.\n";
  out += "\n## Per trial\n\n";
  if (!v.unit_note.empty()) out += v.unit_note + " ";
  out += "lag: trials between the record learned from and the trial, minus one; held: actuations the plant "
         "held because they came late (real time).\n\n";
  out += v.trial_rows.empty() ? "No trial finished.\n" : md_table(v.trial_head, v.trial_rows, false);
  if (!v.final_estimates.empty()) {
    out += "\nFinal estimates:";
    for (std::size_t i = 0; i < v.final_estimates.size(); ++i) {
      out += (i ? ", " : " ") + v.final_estimates[i].first + " = " + v.final_estimates[i].second;
    }
    out += ".\n";
  }
  out += "\n## Plots\n\n";
  if (!v.no_plots.empty()) out += v.no_plots + "\n\n";
  for (const auto& p : v.plots) {
    out += "### " + p.caption + "\n\n![" + p.caption + "](" + p.name + ".png)\n\n";
    if (!p.note.empty()) out += p.note + " ";
    out += "[SVG](" + p.name + ".svg)\n\n";
  }
  if (v.has_figures) {
    out += v.gnuplot_missing ? "With gnuplot installed, `gnuplot report.gp` in this directory draws them.\n"
                             : "The plots are drawn by `report.gp`: `gnuplot report.gp` in this directory redraws them.\n";
  }
  return out;
}

std::string render_html(const ReportView& v) {
  const std::string name = html(v.title);
  std::string hp = "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>Run report: " + name +
                   "</title>\n<style>\n" + kCss + "</style>\n</head>\n<body>\n";
  hp += "<h1>Run report: " + name + "</h1>\n<table class=\"facts\">\n";
  for (const auto& [k, val] : v.facts) {
    const std::string cell = k == "config" && v.config_as_run
                                 ? "<code>" + html(v.config_file) + "</code> (as run: <a href=\"config.yaml\">config.yaml</a>)"
                                 : html(val);
    hp += "<tr><th>" + html(k) + "</th><td>" + cell + "</td></tr>\n";
  }
  hp += "</table>\n";
  if (!v.convergence.empty()) {
    hp += "<h2>Convergence check</h2>\n<ul>\n";
    for (const auto& l : v.convergence) hp += "<li>" + html(l) + "</li>\n";
    hp += "</ul>\n";
  }
  hp += "<h2>Thesis vs ours</h2>\n";
  hp += v.thesis_rows.empty() ? "<p>" + html(kNoThesisFigures) + "</p>\n"
                              : html_table(kThesisHead, v.thesis_rows, true) + "<p>Difference: (ours − thesis) / |thesis|.</p>\n";
  hp += "<h2>Per trial</h2>\n<p>" + html(v.unit_note) + "</p>\n";
  hp += v.trial_rows.empty() ? "<p>No trial finished.</p>\n" : html_table(v.trial_head, v.trial_rows, false);
  if (!v.final_estimates.empty()) {
    hp += "<p>Final estimates:";
    for (std::size_t i = 0; i < v.final_estimates.size(); ++i) {
      hp += (i ? ", " : " ") + html(v.final_estimates[i].first + " = " + v.final_estimates[i].second);
    }
    hp += ".</p>\n";
  }
  hp += "<h2>Plots</h2>\n";
  if (!v.no_plots.empty()) hp += "<p>" + html(replace_all(v.no_plots, "`", "")) + "</p>\n";
  for (const auto& p : v.plots) {
    hp += "<h3>" + html(p.caption) + "</h3>\n";
    if (!p.svg.empty()) {
      hp += "<div class=\"plot\" style=\"max-width:" + std::to_string(p.width) + "px\">\n" +
            inline_svg(p.svg, p.name + "-", p.caption) + "</div>\n";
    }
    hp += "<p>" + html(p.note) + (p.note.empty() ? "" : " ") + "<a href=\"" + p.name + ".svg\">SVG</a></p>\n";
  }
  hp += "</body>\n</html>\n";
  return hp;
}

std::string inline_svg(const std::string& svg_file_text, const std::string& id_prefix, const std::string& title) {
  const auto start = svg_file_text.find("<svg");
  if (start == std::string::npos) return {};
  std::string s = svg_file_text.substr(start);  // no <?xml ...?> or <!DOCTYPE> inside HTML
  for (const char* q : {"'", "\""}) {
    s = replace_all(s, std::string(" id=") + q, std::string(" id=") + q + id_prefix);
    s = replace_all(s, std::string("href=") + q + "#", std::string("href=") + q + "#" + id_prefix);
  }
  s = replace_all(s, "url(#", "url(#" + id_prefix);
  const std::string t = "<title>" + html(title) + "</title>";
  if (const auto b = s.find("<title>"), e = s.find("</title>"); b != std::string::npos && e != std::string::npos && b < e) {
    s.replace(b, e + 8 - b, t);
  }
  s.insert(4, " role=\"img\" aria-label=\"" + html(title) + "\"");
  if (!s.empty() && s.back() != '\n') s += '\n';
  return s;
}

}  // namespace iterum::supervisor
