// RunOutputs: a run's files finished and committed in one order, a stop between them, and what a
// stopped run keeps.
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "flotilla/output_file.h"
#include "flotilla/run_session.h"

namespace flotilla {
namespace {

struct Counting final : SampleSink {
  int samples = 0;
  bool fail = false;
  void Write(double, const std::vector<AgentSample>&) override {
    if (fail) throw OutputError("disk full");
    ++samples;
  }
};

RunOutputs::Output Logged(std::vector<std::string>* log, const std::string& name, SampleSink* sink, bool kept) {
  return {sink, [log, name] { log->push_back("finish " + name); }, [log, name] { log->push_back("commit " + name); }, kept,
          "while " + name};
}

TEST(RunOutputs, FinishesAllThenCommitsAllInTheOrderAdded) {
  std::vector<std::string> log;
  Counting csv, video;
  RunOutputs outputs;
  outputs.Add(Logged(&log, "csv", &csv, true));
  outputs.Add(Logged(&log, "video", &video, false));
  outputs.Add(Logged(&log, "summary", nullptr, false));
  outputs.Write(0, {});
  outputs.Write(1, {});
  EXPECT_EQ(csv.samples, 2);
  EXPECT_EQ(video.samples, 2);
  EXPECT_EQ(outputs.Finish([] { return false; }), "");
  outputs.Commit();
  EXPECT_EQ(log, (std::vector<std::string>{"finish csv", "finish video", "finish summary", "commit csv", "commit video",
                                          "commit summary"}));
}

TEST(RunOutputs, AStopEndsTheFinishingAndAStoppedRunKeepsOnlyWhatItMay) {
  std::vector<std::string> log;
  RunOutputs outputs;
  outputs.Add(Logged(&log, "csv", nullptr, true));
  outputs.Add(Logged(&log, "figures", nullptr, false));
  outputs.Add(Logged(&log, "summary", nullptr, false));
  int asked = 0;
  // stopped while the figures were finished: the summary is not begun
  EXPECT_EQ(outputs.Finish([&asked] { return ++asked == 3; }), "while figures");
  outputs.Commit(/*stopped=*/true);
  EXPECT_EQ(log, (std::vector<std::string>{"finish csv", "finish figures", "commit csv"}));
  // a stop before the first: nothing finished
  log.clear();
  EXPECT_EQ(outputs.Finish([] { return true; }), "while csv");
  EXPECT_TRUE(log.empty());
}

// an output that cannot be finished (a full disk) raises before anything is committed
TEST(RunOutputs, AFailedFinishCommitsNothing) {
  std::vector<std::string> log;
  RunOutputs outputs;
  outputs.Add(Logged(&log, "csv", nullptr, true));
  outputs.Add({nullptr, [] { throw OutputError("no space"); }, [&log] { log.push_back("commit video"); }, false, ""});
  outputs.Add(Logged(&log, "summary", nullptr, false));
  EXPECT_THROW(outputs.Finish({}), OutputError);
  EXPECT_EQ(log, (std::vector<std::string>{"finish csv"}));
}

TEST(RunOutputs, ASinksWriteFailureIsKeptAndRaised) {
  Counting good, bad;
  bad.fail = true;
  RunOutputs outputs;
  outputs.Add({&good, {}, {}, true, ""});
  outputs.Add({&bad, {}, {}, false, ""});
  EXPECT_THROW(outputs.Write(0, {}), OutputError);
  ASSERT_TRUE(outputs.write_failure());
  try {
    std::rethrow_exception(outputs.write_failure());
  } catch (const OutputError& e) {
    EXPECT_STREQ(e.what(), "disk full");
  }
  // a sink's other exceptions are not the outputs' failure
  struct Throwing final : SampleSink {
    void Write(double, const std::vector<AgentSample>&) override { throw std::runtime_error("law"); }
  } throwing;
  RunOutputs other;
  other.Add({&throwing, {}, {}, false, ""});
  EXPECT_THROW(other.Write(0, {}), std::runtime_error);
  EXPECT_FALSE(other.write_failure());
}

}  // namespace
}  // namespace flotilla
