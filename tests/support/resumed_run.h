// Test support: a run, and the same run stopped half way and resumed (tools/app/run.h).
#pragma once

#include <string>

#include "engine/scene.h"
#include "tools/app/run.h"

namespace vksph::test {

struct StraightAndResumed {
  std::string straight_dir;  // BASE/straight: the run in one go
  std::string resumed_dir;   // BASE/resumed: stopped after half the steps + 1, then resumed there
  RunResult straight, stopped, resumed;
};

// Runs `scene` straight, then again stopped after half the straight run's steps + 1 (between output
// times) and resumed from its checkpoint to the end. A fatal failure (call it inside
// ASSERT_NO_FATAL_FAILURE) when the straight or the resumed run does not complete or the stopped one
// is not interrupted.
void run_straight_and_resumed(const Scene& scene, const std::string& base, StraightAndResumed& out);

}  // namespace vksph::test
