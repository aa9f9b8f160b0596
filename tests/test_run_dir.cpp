// io/run_dir: the -o rules (docs/DESIGN.md §3.1), run.json, CsvLog.
#include "io/run_dir.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "io/atomic_file.h"
#include "tests/support/gpu_test.h"

namespace vksph::io {
namespace {

namespace fs = std::filesystem;

void touch(const fs::path& p) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << "x";
}

TEST(RunDir, NewDirIsCreated) {
  const std::string base = test::temp_dir("rundir_new");
  const std::string dir = base + "/a/b/run";
  EXPECT_NO_THROW(check_run_dir(dir));
  EXPECT_FALSE(fs::exists(base + "/a"));  // check has no side effects
  prepare_run_dir(dir);
  EXPECT_TRUE(fs::is_directory(dir));
  // An existing empty directory is fine too.
  EXPECT_NO_THROW(prepare_run_dir(dir));
}

TEST(RunDir, EarlierRunIsReplaced) {
  const std::string dir = test::temp_dir("rundir_earlier");
  const fs::path d(dir);
  for (const char* f : {"run.json", "particles.pvd", "log.csv", "probes.csv", "boundary.vtu", "surface.pvd",
                        "particles/frame_000000.vtu", "checkpoint/ckpt_000000000001.bin",
                        "surface/frame_000000.vtp", ".log.csv.tmp.abc123"})
    touch(d / f);
  touch(d / "notes.txt");
  touch(d / "plots/a.png");
  EXPECT_NO_THROW(check_run_dir(dir));
  EXPECT_TRUE(fs::exists(d / "particles.pvd"));  // check has no side effects
  prepare_run_dir(dir);
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(d)) left.push_back(e.path().filename().string());
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, (std::vector<std::string>{"notes.txt", "plots"}));
}

TEST(RunDir, ForeignNonEmptyDirIsRefused) {
  const std::string dir = test::temp_dir("rundir_foreign");
  touch(fs::path(dir) / "thesis.tex");
  try {
    check_run_dir(dir);
    FAIL();
  } catch (const RunDirError& e) {
    EXPECT_EQ(std::string(e.what()),
              dir + " is not empty and is not a vksph run directory; choose another -o");
  }
  EXPECT_THROW(prepare_run_dir(dir), RunDirError);
  EXPECT_TRUE(fs::exists(fs::path(dir) / "thesis.tex"));
  // Looks like our outputs, but no run.json: still refused, still untouched.
  touch(fs::path(dir) / "particles.pvd");
  EXPECT_THROW(prepare_run_dir(dir), RunDirError);
  EXPECT_TRUE(fs::exists(fs::path(dir) / "particles.pvd"));
}

TEST(RunDir, FileOrUncreatablePathIsRefused) {
  const std::string base = test::temp_dir("rundir_file");
  touch(fs::path(base) / "f");
  EXPECT_THROW(check_run_dir(base + "/f"), RunDirError);
  EXPECT_THROW(check_run_dir(base + "/f/sub"), RunDirError);
  EXPECT_THROW(check_run_dir(""), RunDirError);
  const RunDirError& as_runtime = RunDirError("x");
  EXPECT_STREQ(static_cast<const std::runtime_error&>(as_runtime).what(), "x");
}

TEST(RunDir, RunJsonIsAtomic) {
  const std::string dir = test::temp_dir("rundir_json");
  nlohmann::json j = {{"status", "running"}, {"steps", 3}};
  write_run_json(dir, j);
  j["status"] = "completed";
  write_run_json(dir, j);
  EXPECT_EQ(read_run_json(dir)["status"], "completed");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
  { std::ofstream(dir + "/run.json") << "{ broken"; }
  EXPECT_THROW(read_run_json(dir), std::runtime_error);
}

TEST(CsvLog, AppendRewritesWithHeader) {
  const std::string dir = test::temp_dir("csvlog");
  const std::string path = dir + "/log.csv";
  CsvLog log(path, {"t", "dt", "steps"});
  EXPECT_EQ(read_file(path), "t,dt,steps\n");
  log.append({0.0, 1e-4, 0});
  log.append({0.1 + 0.2, 1.0 / 3.0, 1234567});
  EXPECT_EQ(read_file(path), "t,dt,steps\n0,0.0001,0\n0.3,0.333333333,1234567\n");
  EXPECT_EQ(log.rows().size(), 2u);
  EXPECT_THROW(log.append({1.0}), std::invalid_argument);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 1);
}

TEST(CsvLog, ResumeKeepsRowsUpToT) {
  const std::string dir = test::temp_dir("csvlog_resume");
  const std::string path = dir + "/probes.csv";
  {
    CsvLog log(path, {"t", "p1", "p2"});
    for (int i = 0; i < 5; ++i) log.append({0.1 * i, 100.0 * i, -1.0 * i});
  }
  CsvLog log = CsvLog::resume(path, 0.2);
  EXPECT_EQ(log.columns(), (std::vector<std::string>{"t", "p1", "p2"}));
  ASSERT_EQ(log.rows().size(), 3u);
  EXPECT_EQ(log.rows()[2][1], 200.0);
  log.append({0.3, 1.0, 2.0});
  EXPECT_EQ(read_file(path), "t,p1,p2\n0,0,-0\n0.1,100,-1\n0.2,200,-2\n0.3,1,2\n");

  { std::ofstream(dir + "/bad.csv") << "t,a\n0,1\n0.1,oops\n"; }
  EXPECT_THROW(CsvLog::resume(dir + "/bad.csv", 1.0), std::runtime_error);
  { std::ofstream(dir + "/short.csv") << "t,a\n0,1\n0.1\n"; }
  EXPECT_THROW(CsvLog::resume(dir + "/short.csv", 1.0), std::runtime_error);
  EXPECT_THROW(CsvLog::resume(dir + "/missing.csv", 1.0), std::runtime_error);
}

// The row written at a checkpoint's time is that row however %.9g rounded its t: kept, or dropped
// with the interrupt frame it belongs to (an interrupted run's log used to keep it when the printing
// rounded t down: 0.0202855686 for the step that ended at 0.020285568625...).
TEST(CsvLog, ResumeFindsTheRowAtTWhicheverWayItsPrintingRounded) {
  const std::string dir = test::temp_dir("csvlog_resume_rounding");
  const double down = 0.020285568625, up = 0.020285568675;  // printed ...686 (down) and ...687 (up)
  for (double t : {down, up}) {
    const std::string path = dir + "/log.csv";
    {
      CsvLog log(path, {"t", "a"});
      log.append({0.01, 1});
      log.append({t, 2});
    }
    EXPECT_EQ(CsvLog::resume(path, t).rows().size(), 2u) << t;
    EXPECT_EQ(CsvLog::resume(path, t, {}, false).rows().size(), 1u) << t;
    EXPECT_EQ(read_file(path), "t,a\n0.01,1\n") << t;
  }
}

}  // namespace
}  // namespace vksph::io
