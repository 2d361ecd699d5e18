// OutputDir: a command's results as one set. Files go to a temporary sibling directory that
// `commit` puts in place in one step, replacing an earlier output directory as a whole; an
// uncommitted set (a failure) leaves the previous state exactly, including the directories
// the command had to create, and no temporaries.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>

#include "rotsync/report/atomic_file.hpp"

namespace rotsync::report {
namespace {
namespace fs = std::filesystem;

fs::path base(const std::string& name) {
  const fs::path b = fs::temp_directory_path() /
                     ("rotsync_outdir_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(b);
  fs::create_directories(b);
  return b;
}

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

int entries(const fs::path& d) {
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d)) ++n;
  return n;
}

TEST(OutputDir, UncommittedSetLeavesNothingNotEvenTheCreatedParents) {
  const fs::path b = base("empty");
  {
    auto d = OutputDir::create(b / "a" / "b" / "c", "--out");
    ASSERT_TRUE(d) << d.error().message;
    EXPECT_FALSE(fs::exists(b / "a" / "b" / "c"));  // not before commit
    auto f = AtomicFile::open(d->path() / "x.csv");  // a run that fails: no commit
    ASSERT_TRUE(f);
    f->write("partial");
  }
  EXPECT_FALSE(fs::exists(b / "a"));
  EXPECT_TRUE(fs::is_directory(b));  // existed before
  EXPECT_EQ(entries(b), 0);
  fs::remove_all(b);
}

TEST(OutputDir, CommitPutsTheWholeSetInPlaceWithItsMarker) {
  const fs::path b = base("kept");
  {
    auto d = OutputDir::create(b / "a" / "b", "--out");
    ASSERT_TRUE(d);
    ASSERT_TRUE(write_file_atomic(d->path() / "summary.json", "[]\n"));
    ASSERT_TRUE(d->commit());
  }
  EXPECT_EQ(slurp(b / "a" / "b" / "summary.json"), "[]\n");
  EXPECT_TRUE(fs::exists(b / "a" / "b" / OutputDir::k_marker));
  EXPECT_EQ(entries(b / "a"), 1);  // no temporary left beside it
  fs::remove_all(b);
}

TEST(OutputDir, EarlierResultsAreReplacedAsAWholeOrKeptExactly) {
  const fs::path b = base("replace");
  const fs::path out = b / "out";
  {
    auto d = OutputDir::create(out, "--out");
    ASSERT_TRUE(write_file_atomic(d->path() / "old.csv", "old"));
    ASSERT_TRUE(write_file_atomic(d->path() / "summary.json", "1"));
    ASSERT_TRUE(d->commit());
  }
  {  // a failed second run: the first one's files stay exactly
    auto d = OutputDir::create(out, "--out");
    ASSERT_TRUE(d);
    ASSERT_TRUE(write_file_atomic(d->path() / "summary.json", "2"));
  }
  EXPECT_EQ(slurp(out / "summary.json"), "1");
  EXPECT_TRUE(fs::exists(out / "old.csv"));
  {  // a good second run: only its files
    auto d = OutputDir::create(out, "--out");
    ASSERT_TRUE(write_file_atomic(d->path() / "summary.json", "3"));
    ASSERT_TRUE(d->commit());
  }
  EXPECT_EQ(slurp(out / "summary.json"), "3");
  EXPECT_FALSE(fs::exists(out / "old.csv"));
  EXPECT_EQ(entries(b), 1);
  fs::remove_all(b);
}

TEST(OutputDir, ForeignSystemAndLinkedDirectoriesAreRefused) {
  const fs::path b = base("refuse");
  fs::create_directories(b / "mine");
  std::ofstream(b / "mine" / "notes.txt") << "keep";
  auto d = OutputDir::create(b / "mine", "--out");
  ASSERT_FALSE(d);
  EXPECT_NE(d.error().message.find("not an output directory of rotsync"), std::string::npos);
  for (const char* sys : {"/", "/etc", "/usr/", "/tmp"}) {
    auto s = OutputDir::create(sys, "--out");
    ASSERT_FALSE(s) << sys;
    EXPECT_NE(s.error().message.find("refusing"), std::string::npos) << s.error().message;
    EXPECT_TRUE(is_system_directory(sys));
  }
  EXPECT_FALSE(is_system_directory(b / "mine"));
  fs::create_directory_symlink(b / "mine", b / "link");
  EXPECT_FALSE(OutputDir::create(b / "link", "--out"));
  fs::remove_all(b);
}

TEST(OutputDir, StaleTemporaryOfADeadProcessIsRemoved) {
  const fs::path b = base("stale");
  // A pid that cannot be running: above the kernel's pid_max.
  const fs::path stale = b / ".out.rotsync-tmp.99999999";
  fs::create_directories(stale / "sub");
  std::ofstream(stale / "sub" / "x.csv") << "x";
  {
    auto d = OutputDir::create(b / "out", "--out");
    ASSERT_TRUE(d);
    ASSERT_TRUE(d->commit());
  }
  EXPECT_FALSE(fs::exists(stale));
  fs::remove_all(b);
}

TEST(OutputDir, UncreatableDirectoryNamesTheOption) {
  const fs::path b = base("file");
  std::ofstream(b / "plain") << "x";
  auto d = OutputDir::create(b / "plain" / "sub", "--out");
  ASSERT_FALSE(d);
  EXPECT_EQ(d.error().code, ErrorCode::Io);
  EXPECT_NE(d.error().message.find("--out"), std::string::npos) << d.error().message;
  fs::remove_all(b);
}

}  // namespace
}  // namespace rotsync::report
