#include "components/foreign_writers.hpp"

#include <algorithm>

namespace iterum::nodes {

void WriterCensus::expect(const dds::PeerId& p) {
  std::lock_guard<std::mutex> lock(m_);
  for (std::size_t i = 0; i < n_expected_; ++i) {
    if (expected_[i] == p) return;
  }
  withdraw_matched_only(p);
  if (n_expected_ == kMaxExpected) {  // the oldest replaced peer goes
    std::rotate(expected_.begin(), expected_.begin() + 1, expected_.end());
    --n_expected_;
  }
  expected_[n_expected_++] = p;
}

void WriterCensus::withdraw_matched_only(const dds::PeerId& p) {
  for (std::size_t i = 0; i < n_foreign_; ++i) {
    if (foreign_[i].participant == p && foreign_[i].samples == 0) {
      std::move(foreign_.begin() + static_cast<std::ptrdiff_t>(i) + 1,
                foreign_.begin() + static_cast<std::ptrdiff_t>(n_foreign_), foreign_.begin() + static_cast<std::ptrdiff_t>(i));
      --n_foreign_;
      return;
    }
  }
}

void WriterCensus::expect_only(const dds::PeerId& p) {
  std::lock_guard<std::mutex> lock(m_);
  withdraw_matched_only(p);
  expected_[0] = p;
  n_expected_ = 1;
}

bool WriterCensus::is_expected(const dds::PeerId& p) const {
  std::lock_guard<std::mutex> lock(m_);
  return std::find(expected_.begin(), expected_.begin() + static_cast<std::ptrdiff_t>(n_expected_), p) !=
         expected_.begin() + static_cast<std::ptrdiff_t>(n_expected_);
}

bool WriterCensus::dropped_from(const dds::PeerId& p) const {
  std::lock_guard<std::mutex> lock(m_);
  for (std::size_t i = 0; i < n_foreign_; ++i) {
    if (foreign_[i].participant == p) return foreign_[i].samples > 0;
  }
  return false;
}

bool WriterCensus::knows_expected() const {
  std::lock_guard<std::mutex> lock(m_);
  return n_expected_ > 0;
}

ForeignSighting* WriterCensus::find_or_add(const dds::PeerId& p, int trial) {
  for (std::size_t i = 0; i < n_foreign_; ++i) {
    if (foreign_[i].participant == p) return &foreign_[i];
  }
  if (n_foreign_ == kMaxForeign) return nullptr;
  ForeignSighting& s = foreign_[n_foreign_++];
  s = ForeignSighting{p, trial, 0, false};
  news_.store(true, std::memory_order_relaxed);
  return &s;
}

bool WriterCensus::admit(const dds::PeerId& sender, int trial) {
  if (policy_ == config::ForeignWriterPolicy::kIgnore) return true;
  std::lock_guard<std::mutex> lock(m_);
  for (std::size_t i = 0; i < n_expected_; ++i) {
    if (expected_[i] == sender) return true;
  }
  if (ForeignSighting* s = find_or_add(sender, trial)) {
    ++s->samples;
  } else {
    ++overflow_samples_;
  }
  return false;
}

std::vector<ForeignSighting> WriterCensus::take_news() {
  std::lock_guard<std::mutex> lock(m_);
  news_.store(false, std::memory_order_relaxed);
  std::vector<ForeignSighting> out;
  for (std::size_t i = 0; i < n_foreign_; ++i) {
    if (!foreign_[i].reported) {
      out.push_back(foreign_[i]);
      foreign_[i].reported = true;
    }
  }
  return out;
}

std::vector<ForeignSighting> WriterCensus::sightings() const {
  std::lock_guard<std::mutex> lock(m_);
  return {foreign_.begin(), foreign_.begin() + static_cast<std::ptrdiff_t>(n_foreign_)};
}

std::uint64_t WriterCensus::foreign_samples() const {
  std::lock_guard<std::mutex> lock(m_);
  std::uint64_t n = overflow_samples_;
  for (std::size_t i = 0; i < n_foreign_; ++i) n += foreign_[i].samples;
  return n;
}

std::string sighting_text(const WriterCensus& c, const ForeignSighting& s) {
  std::string t = "foreign writer on " + c.topic() + ": participant " + dds::peer_text(s.participant) + ", not the " +
                  c.expected_role() + "'s (";
  t += s.samples ? std::to_string(s.samples) + " sample" + (s.samples == 1 ? "" : "s") + " dropped" : "matched, nothing written yet";
  t += s.first_trial ? ", first in trial " + std::to_string(s.first_trial) + ")" : ", first before trial 1)";
  return t;
}

}  // namespace iterum::nodes
