// The interfaces the plant role, the convergence check and the in-process runner see a
// model through (Drake's LeafSystem in small): an input u held over a sample (zero-order
// hold), an output y, a state it can be put back to; Plant for one axis, MultiAxisPlant for
// all of a drive's. The models (PmlmPlant, LpmPlant,
// LtiPlant) stay plain classes with their own typed API; core/plants.cpp adapts each to
// this interface with its configured initial state. Pure: no I/O, no clocks.
#pragma once

#include <memory>

#include "plant/measurement_noise.hpp"

namespace iterum::plant {

class Plant {
 public:
  virtual ~Plant() = default;
  virtual std::unique_ptr<Plant> clone() const = 0;  // the whole state, for snapshots

  // y_k: the model's output before the sensor (position in m, or an LTI plant's output
  // in its own unit).
  virtual double output() const = 0;
  // Holds u over one sample period and advances to the next sample.
  virtual void step(double u) = 0;
  // The last step clipped the drive inside the model (an amplifier's current or force limit).
  virtual bool drive_limited() const = 0;

  // Back to the configured initial state, each state the sensor-like spread applies to
  // moved by one draw of initial_error (initial_error.measure(x) is x when it is inactive).
  virtual void reset(MeasurementNoise& initial_error) = 0;

  // A mechanical axis reports where it is and how fast it moves (for end stops) and can be
  // halted at a position; a model without travel returns false and ignores stop_at.
  virtual bool motion(double& position_m, double& velocity_m_s) const = 0;
  virtual void stop_at(double position_m) = 0;

  // The model's linear part (friction, ripple and other nonlinear terms left out), at rest
  // at the origin: what the convergence check linearises a feedback loop around. nullptr
  // when the model has no such part separate from itself (an LTI plant: the check uses its
  // lifted model).
  virtual std::unique_ptr<Plant> linear_part() const = 0;
};

// Every axis of a drive in one model, u and y one per axis: independent axes (one Plant
// each), or axes coupled by their mechanics (a gantry's beam). Axis a's methods are Plant's.
class MultiAxisPlant {
 public:
  virtual ~MultiAxisPlant() = default;
  virtual std::unique_ptr<MultiAxisPlant> clone() const = 0;
  virtual int axes() const = 0;
  virtual double output(int axis) const = 0;
  virtual void step(const double* u) = 0;  // u[0..axes()), held over one sample period
  virtual bool drive_limited(int axis) const = 0;
  // Axis `axis` back to its configured initial state, moved by one draw of initial_error.
  virtual void reset(int axis, MeasurementNoise& initial_error) = 0;
  virtual bool motion(int axis, double& position_m, double& velocity_m_s) const = 0;
  virtual void stop_at(int axis, double position_m) = 0;
  // Every axis' linear part (as Plant's), coupled as the model is, at rest; nullptr when an
  // axis has none.
  virtual std::unique_ptr<MultiAxisPlant> linear_part() const = 0;
};

}  // namespace iterum::plant
