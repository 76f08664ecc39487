// The three DDS nodes. Each is thin: wait for samples, validate them, call its role,
// publish. They return a process exit status and report why they failed on stderr.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>

#include "core/config.hpp"

namespace iterum::nodes {

struct NodeOptions {
  const config::ExperimentConfig* config = nullptr;
  std::uint64_t run_id = 0;  // 0: plant/controller join the supervisor's run; supervisor draws one
  std::string out_dir;       // supervisor only: where results go
  const std::atomic<bool>* stop = nullptr;  // set by a signal handler
  // Plant only, dds.plant_nodes: per_axis: the axis this node serves (its index; -1: every axis).
  int plant_axis = -1;
};

// Exit statuses shared by the nodes and the launcher.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitUsage = 2;
inline constexpr int kExitInterrupted = 130;

int run_plant_node(const NodeOptions& opt);
int run_controller_node(const NodeOptions& opt);
int run_supervisor_node(const NodeOptions& opt);

}  // namespace iterum::nodes
