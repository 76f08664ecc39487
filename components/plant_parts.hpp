// Plant nodes per axis (dds.plant_nodes: per_axis): their roles, and how the controller
// gathers one step's measurement from the parts the plant nodes publish. A part is what one
// node's Measurement carries: axes first_axis .. first_axis + len - 1 (one node for the
// whole plant: one part of every axis). Pure: no DDS; the controller feeds it values.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace iterum::components {

// The role (NodeStatus key, log file, verdict) of the plant node serving one axis, by the
// axis' name: "plant-y2". One node for the whole plant is "plant".
inline std::string plant_axis_role(const std::string& axis_name) { return "plant-" + axis_name; }
inline bool is_plant_role(const std::string& role) { return role == "plant" || role.rfind("plant-", 0) == 0; }

// One step's measurement assembled from its parts, as the controller's servo answers it.
struct AssembledStep {
  std::uint32_t held = 0;      // the nodes' held actuations, summed (each holds on its own clock)
  std::uint32_t saturated = 0; // the largest count: every node simulates the whole drive
  std::uint32_t end_stop = 0;
  std::int64_t skew_ns = 0;    // the last part's reception minus the first's
};

// Per part a bounded queue of the steps it has sent, in the order a node sends them (trial
// by trial, step 0..n-1): the servo path only copies into storage sized at construction.
// A part of a step that is not the one its node must send next is refused (stale, a
// duplicate, a gap): the caller drops it.
class StepAssembly {
 public:
  enum class Offer { kQueued, kOutOfOrder, kFull, kUnknownPart };

  // axes: values per step; per_axis: one part per axis (else one part of every axis);
  // samples_per_trial: the steps of a trial; depth: steps a part may run ahead (its queue);
  // first_trial: the trial whose step 0 every part sends first.
  StepAssembly(std::size_t axes, bool per_axis, int samples_per_trial, std::size_t depth, int first_trial)
      : axes_(axes), n_(samples_per_trial), depth_(depth) {
    const std::size_t parts = per_axis ? axes : 1;
    const std::size_t len = per_axis ? 1 : axes;
    parts_.resize(parts);
    for (std::size_t p = 0; p < parts; ++p) {
      Part& q = parts_[p];
      q.first = p * len;
      q.len = len;
      q.entries.resize(depth);
      q.values.assign(depth * 2 * len, 0.0);
      q.want_trial = first_trial;
    }
  }

  std::size_t parts() const { return parts_.size(); }
  std::size_t first_axis(std::size_t part) const { return parts_[part].first; }
  std::size_t axes_of(std::size_t part) const { return parts_[part].len; }
  // The part a sample of (first_axis, len axes) is (parts() if none: a layout not the run's).
  std::size_t part_of(std::size_t first_axis, std::size_t len) const {
    for (std::size_t p = 0; p < parts_.size(); ++p) {
      if (parts_[p].first == first_axis && parts_[p].len == len) return p;
    }
    return parts_.size();
  }

  // A part's sample of (trial, step): its outputs and applied inputs (axes_of(part) each).
  Offer offer(std::size_t part, int trial, int step, const double* output, const double* applied, std::uint32_t held,
              std::uint32_t saturated, std::uint32_t end_stop, std::int64_t received_ns) {
    if (part >= parts_.size()) return Offer::kUnknownPart;
    Part& q = parts_[part];
    if (trial != q.want_trial || step != q.want_step) return Offer::kOutOfOrder;
    if (q.count == depth_) return Offer::kFull;
    const std::size_t at = (q.head + q.count) % depth_;
    q.entries[at] = Entry{trial, step, held, saturated, end_stop, received_ns};
    double* v = &q.values[at * 2 * q.len];
    std::copy(output, output + q.len, v);
    std::copy(applied, applied + q.len, v + q.len);
    ++q.count;
    if (++q.want_step == n_) {
      q.want_step = 0;
      ++q.want_trial;
    }
    return Offer::kQueued;
  }

  // Every part's next queued step is (trial, step).
  bool complete(int trial, int step) const { return missing(trial, step) == parts_.size(); }
  // The first part whose (trial, step) has not arrived (parts() if none is missing).
  std::size_t missing(int trial, int step) const {
    for (std::size_t p = 0; p < parts_.size(); ++p) {
      const Part& q = parts_[p];
      if (q.count == 0 || q.entries[q.head].trial != trial || q.entries[q.head].step != step) return p;
    }
    return parts_.size();
  }

  // The complete step at the queues' heads into output[axes] and applied[axes]; taken off
  // the queues. Call only when complete().
  AssembledStep take(double* output, double* applied) {
    AssembledStep s;
    std::int64_t first = 0, last = 0;
    for (std::size_t p = 0; p < parts_.size(); ++p) {
      Part& q = parts_[p];
      const Entry& e = q.entries[q.head];
      const double* v = &q.values[q.head * 2 * q.len];
      std::copy(v, v + q.len, output + q.first);
      std::copy(v + q.len, v + 2 * q.len, applied + q.first);
      s.held += e.held;
      s.saturated = std::max(s.saturated, e.saturated);
      s.end_stop = std::max(s.end_stop, e.end_stop);
      first = p == 0 ? e.received_ns : std::min(first, e.received_ns);
      last = p == 0 ? e.received_ns : std::max(last, e.received_ns);
      q.head = (q.head + 1) % depth_;
      --q.count;
    }
    s.skew_ns = last - first;
    return s;
  }

  std::size_t axes() const { return axes_; }

 private:
  struct Entry {
    int trial = 0, step = 0;
    std::uint32_t held = 0, saturated = 0, end_stop = 0;
    std::int64_t received_ns = 0;
  };
  struct Part {
    std::size_t first = 0, len = 0;
    std::vector<Entry> entries;  // a ring of depth entries
    std::vector<double> values;  // per entry: len outputs, then len applied inputs
    std::size_t head = 0, count = 0;
    int want_trial = 1, want_step = 0;  // what the part's node must send next
  };
  std::size_t axes_;
  int n_;
  std::size_t depth_;
  std::vector<Part> parts_;
};

}  // namespace iterum::components
