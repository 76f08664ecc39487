// The report's text: what report.cpp decided to say, as Markdown (report.md, the plots as
// PNG links) and as standalone HTML (report.html, the plots' SVGs inline: vector, zoomable).
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace iterum::supervisor {

struct ReportPlot {
  std::string name;     // file stem: NAME.png, NAME.svg
  std::string caption;
  std::string note;     // under the plot; optional
  int width = 900;      // px, the most the plot is shown at
  std::string svg;      // NAME.svg's text, for the HTML ("" : only linked)
};

struct ReportView {
  std::string title;  // the experiment, or the results directory
  std::vector<std::pair<std::string, std::string>> facts;  // label, value (plain text)
  std::string config_file;  // the "config" fact links config.yaml when config_as_run
  bool config_as_run = false;
  std::vector<std::string> convergence;                 // a line each
  std::vector<std::vector<std::string>> thesis_rows;    // figure, thesis, ours, difference, verdict, why
  std::vector<std::string> trial_head;
  std::vector<std::vector<std::string>> trial_rows;
  std::string unit_note;
  std::vector<std::pair<std::string, std::string>> final_estimates;  // name, value with unit
  std::string no_plots;  // why some or all plots are missing ("" : none is)
  std::vector<ReportPlot> plots;
  bool has_figures = false;    // the data allowed plots (drawn or not)
  bool gnuplot_missing = false;
};

std::string render_markdown(const ReportView& v);
std::string render_html(const ReportView& v);

// gnuplot's SVG file as an element of an HTML page: the XML prolog dropped, the ids (and
// the references to them) prefixed with `id_prefix` so several plots share one page, the
// title set to `title`.
std::string inline_svg(const std::string& svg_file_text, const std::string& id_prefix, const std::string& title);

}  // namespace iterum::supervisor
