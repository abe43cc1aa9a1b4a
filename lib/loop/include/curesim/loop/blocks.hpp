#pragma once
// The two blocks the closed loop plugs in besides the plant: an estimator and a controller, as
// the loop sees them. Each block is immutable after construction and owns a typed memory of its
// own (the DEKF its per-cell filters, the MPC its dose, plan and warm start) that goes in and
// comes out of every step; the loop keeps that memory between steps without knowing its insides.
//
// The blocks themselves live below the loop (estimation/, control/) and know nothing of it: the
// adapters here own any class with the shape the loop needs and present it to the loop.
//   estimator:  State Initial(const Measurement&) const;
//               State Update(const State&, const Measurement&) const;   State::estimate
//   controller: State Initial() const;
//               Step Compute(const State&, const Estimate&, const ControlContext&) const;
//               Step::{input, state, report}

#include <any>
#include <utility>

#include "curesim/plant/curing_plant.hpp"
#include "curesim/signals/actuator_input.hpp"
#include "curesim/signals/control_step.hpp"
#include "curesim/signals/estimate.hpp"
#include "curesim/signals/measurement.hpp"

namespace curesim::loop {

// What the loop wires to an estimator: the camera frame, and the plant's truth, which only an
// estimator wired to it (`perfect`) reads; a real estimator works from the frame alone.
struct EstimatorInputs {
  const signals::Measurement& frame;
  const plant::PlantState& truth;
};

class Estimator {
 public:
  using Memory = std::any;
  virtual ~Estimator() = default;
  virtual Memory Initial(const EstimatorInputs& inputs) const = 0;
  virtual Memory Update(const Memory& memory, const EstimatorInputs& inputs) const = 0;
  virtual const signals::Estimate& EstimateOf(const Memory& memory) const = 0;
};

// An estimator that reads the camera frame.
template <class Filter>
class FrameEstimator final : public Estimator {
 public:
  using State =
      decltype(std::declval<const Filter&>().Initial(std::declval<const signals::Measurement&>()));

  template <class... Args>
  explicit FrameEstimator(Args&&... args) : filter_(std::forward<Args>(args)...) {}
  const Filter& filter() const { return filter_; }

  Memory Initial(const EstimatorInputs& inputs) const override {
    return filter_.Initial(inputs.frame);
  }
  Memory Update(const Memory& memory, const EstimatorInputs& inputs) const override {
    return filter_.Update(std::any_cast<const State&>(memory), inputs.frame);
  }
  const signals::Estimate& EstimateOf(const Memory& memory) const override {
    return std::any_cast<const State&>(memory).estimate;
  }

 private:
  Filter filter_;
};

// An estimator wired to the plant's truth: `Estimate FromTruth(const PlantState&) const`.
template <class Oracle>
class TruthEstimator final : public Estimator {
 public:
  template <class... Args>
  explicit TruthEstimator(Args&&... args) : oracle_(std::forward<Args>(args)...) {}
  const Oracle& oracle() const { return oracle_; }

  Memory Initial(const EstimatorInputs& inputs) const override {
    return oracle_.FromTruth(inputs.truth);
  }
  Memory Update(const Memory&, const EstimatorInputs& inputs) const override {
    return oracle_.FromTruth(inputs.truth);
  }
  const signals::Estimate& EstimateOf(const Memory& memory) const override {
    return std::any_cast<const signals::Estimate&>(memory);
  }

 private:
  Oracle oracle_;
};

class Controller {
 public:
  using Memory = std::any;
  struct Step {
    signals::ActuatorInput input;
    Memory memory;
    signals::SolveReport report;
  };
  virtual ~Controller() = default;
  virtual Memory Initial() const = 0;
  virtual Step Compute(const Memory& memory, const signals::Estimate& estimate,
                       const signals::ControlContext& context) const = 0;
};

template <class Law>
class ControllerBlock final : public Controller {
 public:
  using State = decltype(std::declval<const Law&>().Initial());

  template <class... Args>
  explicit ControllerBlock(Args&&... args) : law_(std::forward<Args>(args)...) {}
  const Law& law() const { return law_; }

  Memory Initial() const override { return law_.Initial(); }
  Step Compute(const Memory& memory, const signals::Estimate& estimate,
               const signals::ControlContext& context) const override {
    auto step = law_.Compute(std::any_cast<const State&>(memory), estimate, context);
    return {step.input, std::move(step.state), step.report};
  }

 private:
  Law law_;
};

}  // namespace curesim::loop
