#include "tests/support/resumed_run.h"

#include <gtest/gtest.h>

namespace vksph::test {

void run_straight_and_resumed(const Scene& scene, const std::string& base, StraightAndResumed& out) {
  RunOptions straight;
  straight.scene = scene;
  straight.out_dir = out.straight_dir = base + "/straight";
  out.straight = run_simulation(straight);
  ASSERT_EQ(out.straight.exit_code, 0) << out.straight.message;
  RunOptions first = straight;
  first.out_dir = out.resumed_dir = base + "/resumed";
  first.max_steps = out.straight.steps / 2 + 1;  // between output times
  out.stopped = run_simulation(first);
  ASSERT_EQ(out.stopped.status, "interrupted") << out.stopped.message;
  RunOptions second = first;
  second.max_steps = 0;
  second.resume = true;
  out.resumed = run_simulation(second);
  ASSERT_EQ(out.resumed.exit_code, 0) << out.resumed.message;
}

}  // namespace vksph::test
