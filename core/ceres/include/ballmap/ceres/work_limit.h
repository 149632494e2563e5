// SPDX-License-Identifier: GPL-3.0-or-later
// A Ceres iteration callback that ends a solve once an energy's counted work reaches a limit, so
// the untanglers (flipfix, fit) are bounded by work, not time (target ballmap_work_limit).
#pragma once

#include <ceres/iteration_callback.h>

namespace ballmap {

// Energy: anything with `long work() const`. The solve ends (with its latest iterate) after the
// iteration at which energy.work() >= limit.
template <class Energy>
class WorkLimit final : public ceres::IterationCallback {
 public:
  WorkLimit(const Energy& energy, long limit) : energy_(energy), limit_(limit) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    return energy_.work() >= limit_ ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

 private:
  const Energy& energy_;
  long limit_;
};

}  // namespace ballmap
