// The web monitor's files, embedded into the binary at build time (cmake/embed.cmake):
// its page (components/web/) and the vendored uPlot (scripts/fetch-uplot), so an
// installed iterum serves them without a path to the source or build tree.
#pragma once

#include <cstddef>
#include <vector>

namespace iterum::monitor {

struct WebAsset {
  const char* path;          // URL path, e.g. "/uPlot.iife.min.js"
  const char* content_type;  // e.g. "text/javascript; charset=utf-8"
  const unsigned char* data;
  std::size_t size;
};

const std::vector<WebAsset>& web_assets();

}  // namespace iterum::monitor
