// Output files: unique temporaries, commit by rename, refusal of what is not ours to replace, and
// the CSV writer's fields.
#include "flotilla/output_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "flotilla/runner.h"

namespace flotilla {
namespace {

namespace fs = std::filesystem;

std::string Dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("flotilla_output_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

std::string Read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

size_t Entries(const std::string& dir) {
  return static_cast<size_t>(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

TEST(OutputFile, NothingAppearsBeforeCommitAndNothingStaysWithout) {
  const std::string dir = Dir("commit");
  {
    OutputFile a(dir + "/x.txt"), b(dir + "/x.txt");
    EXPECT_NE(a.temporary_path(), b.temporary_path());  // unique temporaries
    EXPECT_TRUE(IsTemporaryName(fs::path(a.temporary_path()).filename().string()));
    a.Write("hello ");
    a.Write(std::string(3 << 20, 'z'));  // beyond the buffer
    EXPECT_FALSE(fs::exists(dir + "/x.txt"));
    a.Commit();
    EXPECT_EQ(Read(dir + "/x.txt").substr(0, 7), "hello z");
    EXPECT_EQ(fs::file_size(dir + "/x.txt"), 6u + (3u << 20));
  }  // b abandoned
  EXPECT_EQ(Entries(dir), 1u);
  // replacing our own regular file is fine
  WriteFileAtomically(dir + "/x.txt", "new");
  EXPECT_EQ(Read(dir + "/x.txt"), "new");
  EXPECT_EQ(Entries(dir), 1u);
}

// a resumable run's in-progress file: kept when the writer goes without a commit (an exception,
// a failure), so that the checkpoint that counts on it can still be resumed; renamed on commit
TEST(OutputFile, AnInProgressFileIsKeptUntilItIsCommitted) {
  const std::string dir = Dir("in_progress");
  {
    OutputFile f(dir + "/t.csv", dir + "/t.csv.part", -1);
    f.Write("first");
    f.Sync();
  }  // destroyed without a commit
  EXPECT_EQ(Read(dir + "/t.csv.part"), "first");
  EXPECT_THROW(OutputFile(dir + "/t.csv", dir + "/t.csv.part", -1), OutputError);  // never made over one that is there
  EXPECT_THROW(OutputFile(dir + "/t.csv", dir + "/t.csv.part", 99), OutputError);  // shorter than asked for
  {
    OutputFile f(dir + "/t.csv", dir + "/t.csv.part", 3);
    EXPECT_EQ(f.Read(0, 3), "fir");
    f.Cut(3);
    f.Write("m");
    f.Commit();
  }
  EXPECT_EQ(Read(dir + "/t.csv"), "firm");
  EXPECT_FALSE(fs::exists(dir + "/t.csv.part"));
  fs::create_symlink(dir + "/t.csv", dir + "/link.part");
  EXPECT_THROW(OutputFile(dir + "/u.csv", dir + "/link.part", 1), OutputError);  // a link is not followed
  EXPECT_EQ(Read(dir + "/t.csv"), "firm");
}

TEST(OutputFile, RefusesSymlinksFifosAndDirectories) {
  const std::string dir = Dir("refuse");
  { std::ofstream(dir + "/target") << "keep"; }
  fs::create_symlink(dir + "/target", dir + "/link");
  ASSERT_EQ(mkfifo((dir + "/fifo").c_str(), 0644), 0);
  fs::create_directories(dir + "/sub");
  for (const char* name : {"/link", "/fifo", "/sub"}) {
    EXPECT_THROW(OutputFile(dir + name), OutputError) << name;
    EXPECT_THROW(WriteFileAtomically(dir + name, "x"), OutputError) << name;
  }
  EXPECT_EQ(Read(dir + "/target"), "keep");
  EXPECT_TRUE(fs::is_symlink(dir + "/link"));
  EXPECT_EQ(Entries(dir), 4u);  // no temporaries left
}

TEST(OutputFile, ATargetTurnedSymlinkWhileWritingIsNotReplaced) {
  const std::string dir = Dir("race");
  { std::ofstream(dir + "/target") << "keep"; }
  OutputFile file(dir + "/out");
  file.Write("data");
  fs::create_symlink(dir + "/target", dir + "/out");
  EXPECT_THROW(file.Commit(), OutputError);
  EXPECT_TRUE(fs::is_symlink(dir + "/out"));
  EXPECT_EQ(Read(dir + "/target"), "keep");
  EXPECT_EQ(Entries(dir), 2u);
}

TEST(OutputFile, AFailedWriteNamesTheFileAndTheReason) {
  // (the full-disk cases are in hostile_test, on a small tmpfs)
  if (geteuid() == 0) GTEST_SKIP() << "root writes into read-only directories";
  const std::string dir = Dir("readonly");
  fs::permissions(dir, fs::perms::owner_read | fs::perms::owner_exec);
  try {
    OutputFile file(dir + "/x");
    FAIL() << "created a file in a read-only directory";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find(dir + "/x"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("Permission denied"), std::string::npos) << e.what();
  }
}

TEST(OutputDirectory, LocksAndRemovesExactlyWhatThePreviousRunClaimed) {
  const std::string dir = Dir("lock");
  const std::vector<std::string> known = {"summary.json", "trajectory.csv", "errors.png"};
  { std::ofstream(dir + "/errors.png") << "the user's own"; }
  {
    OutputDirectory first(dir);
    EXPECT_THROW(OutputDirectory second(dir), OutputError);  // one run at a time
    first.Claim({"summary.json", "trajectory.csv"}, known);
    WriteFileAtomically(first.File("summary.json"), "{}");
    WriteFileAtomically(first.File("trajectory.csv"), "t\n");
  }
  { std::ofstream(dir + "/.trajectory.csv.Ab12Cd.flotilla-tmp") << "a killed run's"; }
  { std::ofstream(dir + "/.scene.xml.Xy12Zw.flotilla-tmp") << "generate's, live"; }
  {
    OutputDirectory next(dir);
    next.Claim({"summary.json"}, known);
  }
  EXPECT_FALSE(fs::exists(dir + "/summary.json"));
  EXPECT_FALSE(fs::exists(dir + "/trajectory.csv"));
  EXPECT_FALSE(fs::exists(dir + "/.trajectory.csv.Ab12Cd.flotilla-tmp"));
  EXPECT_EQ(Read(dir + "/errors.png"), "the user's own");  // never claimed: never removed
  EXPECT_TRUE(fs::exists(dir + "/.scene.xml.Xy12Zw.flotilla-tmp"));
  // what must not be replaced is refused before anything is removed
  {
    OutputDirectory d(dir);
    d.Claim({"summary.json", "trajectory.csv"}, known);
    WriteFileAtomically(d.File("trajectory.csv"), "t\n");
  }
  fs::create_symlink("/etc/passwd", dir + "/summary.json");
  OutputDirectory again(dir);
  EXPECT_THROW(again.Claim({"summary.json"}, known), OutputError);
  EXPECT_TRUE(fs::is_symlink(dir + "/summary.json"));
  EXPECT_TRUE(fs::exists(dir + "/trajectory.csv"));
}

TEST(Csv, FieldsAreQuotedAsRfc4180Says) {
  EXPECT_EQ(CsvField("usv3"), "usv3");
  EXPECT_EQ(CsvField("a,b"), "\"a,b\"");
  EXPECT_EQ(CsvField("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(CsvField("two\nlines"), "\"two\nlines\"");
}

}  // namespace
}  // namespace flotilla
