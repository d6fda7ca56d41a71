// The run's files in the user's private registry (run/registry.hpp, common/paths/paths.hpp):
// the folder checked, every file opened without following a link, the entry written through a
// temporary of its own, the run id claimed once, an entry removed only by the run that wrote
// it, the domain locks. In one process, on a registry folder of the test's own; no DDS.
#include "run/registry.hpp"

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <stdlib.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "common/paths/paths.hpp"

namespace {

namespace fs = std::filesystem;
using scole::distributed::DomainLock;
using scole::distributed::RegistryEntry;

std::string text_of(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

mode_t mode_of(const fs::path& p) {
  struct stat st {};
  return ::lstat(p.c_str(), &st) == 0 ? st.st_mode & 07777 : 0;
}

// The error of f(), or "" when it passes.
template <class F>
std::string error_of(F f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

class Registry : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::path(::testing::TempDir()) /
            ("scole_registry_" + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
    dir_ = root_ / "registry";  // made by the code under test
    ::setenv("SCOLE_RUN_REGISTRY", dir_.c_str(), 1);
  }
  void TearDown() override {
    ::unsetenv("SCOLE_RUN_REGISTRY");
    std::error_code ec;
    fs::permissions(dir_, fs::perms::owner_all, ec);
    fs::remove_all(root_, ec);
  }
  static constexpr std::chrono::milliseconds kLease{1000};
  fs::path root_, dir_;
};

TEST_F(Registry, TheFolderIsMadePrivate) {
  EXPECT_EQ(scole::private_run_dir(false), dir_.string());
  EXPECT_FALSE(fs::exists(dir_)) << "made though not asked to";
  EXPECT_EQ(scole::private_run_dir(true), dir_.string());
  EXPECT_EQ(mode_of(dir_), 0700u);
  RegistryEntry e("r1", kLease);
  e.write({{"run_id", "r1"}});
  EXPECT_EQ(mode_of(dir_ / "r1.json"), 0600u);
  EXPECT_EQ(mode_of(dir_ / "r1.lock"), 0600u);
  EXPECT_FALSE(fs::exists(dir_ / "r1.json.tmp"));
  const auto j = nlohmann::json::parse(text_of(dir_ / "r1.json"));
  EXPECT_EQ(j["pid"], ::getpid());
  e.remove();
  EXPECT_TRUE(fs::is_empty(dir_)) << "the entry or its claim left behind";
}

TEST_F(Registry, AFolderOthersMayWriteIsRefused) {
  fs::create_directories(dir_);
  ::chmod(dir_.c_str(), 0775);
  const std::string err = error_of([] { scole::private_run_dir(true); });
  EXPECT_NE(
      err.find("the run registry " + dir_.string() + ": writable by group or others (mode 0775"),
      std::string::npos)
      << err;
  EXPECT_NE(error_of([] { RegistryEntry e("r", kLease); }).find("writable by group or others"),
            std::string::npos);
  EXPECT_NE(error_of([] { DomainLock d(-1, 1); }).find("writable by group or others"),
            std::string::npos);
}

TEST_F(Registry, AFolderThatIsALinkOrAFileIsRefused) {
  fs::create_directories(root_ / "real");
  fs::permissions(root_ / "real", fs::perms::owner_all);
  fs::create_symlink(root_ / "real", dir_);
  std::string err = error_of([] { scole::private_run_dir(true); });
  EXPECT_NE(err.find(dir_.string() + ": is a symlink"), std::string::npos) << err;
  fs::remove(dir_);
  std::ofstream(dir_) << "x";
  err = error_of([] { scole::private_run_dir(true); });
  EXPECT_NE(err.find(dir_.string() + ": not a directory"), std::string::npos) << err;
}

TEST_F(Registry, AFolderOfAnotherUserIsRefused) {
  if (::geteuid() != 0) GTEST_SKIP() << "giving a folder to another user needs root";
  fs::create_directories(dir_);
  fs::permissions(dir_, fs::perms::owner_all);
  ASSERT_EQ(::chown(dir_.c_str(), 65534, 65534), 0);
  const std::string err = error_of([] { scole::private_run_dir(false); });
  EXPECT_NE(err.find(dir_.string() + ": owned by uid 65534, not by this user (uid 0)"),
            std::string::npos)
      << err;
}

// A link owned by another user on the way is refused wherever it is (the folder, a parent,
// relative or absolute, behind a link of the user's own); the user's own links are followed.
TEST_F(Registry, ALinkOfAnotherUserOnTheWayIsRefused) {
  if (::geteuid() != 0) GTEST_SKIP() << "giving a link to another user needs root";
  const fs::path target = root_ / "target";
  fs::create_directories(target / "sub");
  const fs::path theirs = root_ / "theirs", mine = root_ / "mine", rel = root_ / "rel";
  fs::create_symlink(target, theirs);
  fs::create_symlink("target", rel);
  ASSERT_EQ(::lchown(theirs.c_str(), 65534, 65534), 0);
  ASSERT_EQ(::lchown(rel.c_str(), 65534, 65534), 0);
  fs::create_symlink(theirs, mine);
  const std::string says = " is a symlink owned by uid 65534, another user";
  EXPECT_EQ(scole::foreign_symlink_on(theirs.string()), theirs.string() + says);
  EXPECT_EQ(scole::foreign_symlink_on((theirs / "sub" / "new").string()), theirs.string() + says);
  EXPECT_EQ(scole::foreign_symlink_on((rel / "sub").string()), rel.string() + says);
  EXPECT_EQ(scole::foreign_symlink_on((mine / "sub").string()), theirs.string() + says);
  fs::create_symlink(target, root_ / "ours");
  EXPECT_EQ(scole::foreign_symlink_on((root_ / "ours" / "sub" / "new").string()), "");
  EXPECT_EQ(scole::foreign_symlink_on((target / "absent" / "new").string()), "");
  ::setenv("SCOLE_RUN_REGISTRY", (theirs / "sub").c_str(), 1);
  const std::string err = error_of([] { scole::private_run_dir(true); });
  EXPECT_NE(err.find(theirs.string() + says), std::string::npos) << err;
}

// The temporary of an entry is made O_EXCL in the registry: a link put there is removed, not
// written through.
TEST_F(Registry, ALinkAtTheTemporaryIsNotWrittenThrough) {
  scole::private_run_dir(true);
  const fs::path precious = root_ / "precious";
  std::ofstream(precious) << "precious\n";
  fs::create_symlink(precious, dir_ / "r2.json.tmp");
  RegistryEntry e("r2", kLease);
  e.write({{"run_id", "r2"}});
  EXPECT_EQ(text_of(precious), "precious\n");
  EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(dir_ / "r2.json")));
  EXPECT_FALSE(fs::exists(fs::symlink_status(dir_ / "r2.json.tmp")));
}

// The same run id twice: the second is refused while the first lives, naming it; once the
// first has ended the id is free again.
TEST_F(Registry, ARunIdIsClaimedOnce) {
  auto first = std::make_unique<RegistryEntry>("dup", kLease);
  const std::string err = error_of([] { RegistryEntry second("dup", kLease); });
  EXPECT_NE(err.find("run id 'dup' is taken: a run of that id is going on here"), std::string::npos)
      << err;
  EXPECT_NE(err.find("held by its orchestrator, pid " + std::to_string(::getpid())),
            std::string::npos)
      << err;
  first->write({{"run_id", "dup"}});
  EXPECT_NE(error_of([] { RegistryEntry second("dup", kLease); }).find("is taken"),
            std::string::npos);
  first.reset();
  EXPECT_EQ(error_of([] { RegistryEntry again("dup", kLease); }), "");
}

// An entry of the id whose orchestrator lives, though it holds no claim (a scole from before
// the claims), is refused too; one whose orchestrator is gone is written over.
TEST_F(Registry, ALiveEntryWithoutAClaimIsRefused) {
  scole::private_run_dir(true);
  const auto put = [&](int pid) {
    std::ofstream(dir_ / "old.json") << nlohmann::json{{"run_id", "old"}, {"pid", pid}}.dump();
    ::chmod((dir_ / "old.json").c_str(), 0600);
  };
  put(::getppid());
  const std::string err = error_of([] { RegistryEntry e("old", kLease); });
  EXPECT_NE(err.find("run id 'old' is taken"), std::string::npos) << err;
  EXPECT_NE(err.find("its orchestrator, pid " + std::to_string(::getppid()) + ", lives"),
            std::string::npos)
      << err;
  EXPECT_FALSE(fs::exists(dir_ / "old.lock")) << "the refused claim was left behind";
  put(0);
  EXPECT_EQ(error_of([] { RegistryEntry e("old", kLease); }), "");
}

// A run's end removes its own entry only: one put in its place meanwhile stays.
TEST_F(Registry, TheEndRemovesOnlyItsOwnEntry) {
  RegistryEntry e("r3", kLease);
  e.write({{"run_id", "r3"}});
  const fs::path other = dir_ / "other";
  std::ofstream(other) << R"({"run_id":"r3","pid":1})";
  fs::rename(other, dir_ / "r3.json");
  e.remove();
  EXPECT_TRUE(fs::exists(dir_ / "r3.json")) << "removed an entry it did not write";
  EXPECT_FALSE(fs::exists(dir_ / "r3.lock"));
}

// A stale entry whose run id a live run has claimed is left to it (it writes its own over it).
TEST_F(Registry, AStaleEntryOfAClaimedIdIsLeftToItsRun) {
  RegistryEntry claimed("r4", kLease);
  for (const char* id : {"r4", "r5"}) {
    std::ofstream(dir_ / (std::string(id) + ".json"))
        << nlohmann::json{{"run_id", id}, {"pid", 0}}.dump();
    ::chmod((dir_ / (std::string(id) + ".json")).c_str(), 0600);
  }
  const auto removed = scole::distributed::clean_stale_entries();
  ASSERT_EQ(removed.size(), 1u);
  EXPECT_EQ(removed[0].run_id, "r5");
  EXPECT_TRUE(fs::exists(dir_ / "r4.json"));
  EXPECT_FALSE(fs::exists(dir_ / "r5.lock")) << "the cleaner's claim was left behind";
}

// Entries that are not the user's alone are neither used nor removed.
TEST_F(Registry, AnUntrustedEntryIsLeftAlone) {
  scole::private_run_dir(true);
  std::ofstream(dir_ / "wide.json") << nlohmann::json{{"run_id", "wide"}, {"pid", 0}}.dump();
  ::chmod((dir_ / "wide.json").c_str(), 0666);
  EXPECT_TRUE(scole::distributed::registry_entries().empty());
  EXPECT_TRUE(scole::distributed::clean_stale_entries().empty());
  EXPECT_TRUE(fs::exists(dir_ / "wide.json"));
}

// Two runs of the user never share a domain, and an ended run leaves no lock; a lock that is a
// link is refused, not followed (the first tried that b does not hold).
TEST_F(Registry, DomainLocks) {
  auto a = std::make_unique<DomainLock>(-1, 1);
  DomainLock b(-1, 1);
  EXPECT_NE(a->domain(), b.domain());
  EXPECT_GE(std::min(a->domain(), b.domain()), 100);
  EXPECT_LT(std::max(a->domain(), b.domain()), 150);
  const fs::path lock_a = dir_ / ("domain-" + std::to_string(a->domain()) + ".lock");
  EXPECT_EQ(mode_of(lock_a), 0600u);
  a.reset();
  EXPECT_FALSE(fs::exists(fs::symlink_status(lock_a))) << "the lock of an ended run left behind";
  const fs::path target = root_ / "made-by-lock";
  for (int d = 100; d < 150; ++d) {
    const fs::path lock = dir_ / ("domain-" + std::to_string(d) + ".lock");
    if (d != b.domain()) fs::create_symlink(target, lock);
  }
  const std::string err = error_of([] { DomainLock c(-1, 1); });
  const int first = b.domain() == 100 ? 101 : 100;
  EXPECT_NE(err.find((dir_ / ("domain-" + std::to_string(first) + ".lock")).string() +
                     ": a symlink (not followed)"),
            std::string::npos)
      << err;
  EXPECT_FALSE(fs::exists(target));
  EXPECT_EQ(DomainLock(57, 1).domain(), 57);
}

// A participant index whose ports another process holds is not free; a domain with fewer free
// than the run needs is refused naming it (DDS domain 231: past kMaxDomain, so no run and no other
// test uses it).
TEST_F(Registry, ParticipantIndicesHeldByOthersAreCounted) {
  const int d = 231;
  const int before = scole::distributed::free_participant_indices(d);
  ASSERT_EQ(before, scole::distributed::kParticipantIndices) << "domain 231 in use here";
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(7400 + 250 * d + 11 + 2 * 7));  // index 7
  a.sin_addr.s_addr = htonl(INADDR_ANY);
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  EXPECT_EQ(scole::distributed::free_participant_indices(d), before - 1);
  const std::string err = error_of([&] { DomainLock l(d, before); });
  EXPECT_NE(err.find("--domain 231: 60 of the 61 DDS participant indices of this host are free"),
            std::string::npos)
      << err;
  EXPECT_EQ(DomainLock(d, before - 1).domain(), d);
  ::close(fd);
}

TEST_F(Registry, ARunIdNamingAnotherFolderIsRefused) {
  for (const std::string id : {"../r", "a/b", ".", ".."}) {
    const std::string err = error_of([&] { RegistryEntry e(id, kLease); });
    EXPECT_NE(err.find("run id '" + id + "': expected a name"), std::string::npos) << err;
  }
  EXPECT_FALSE(fs::exists(root_ / "r.json"));
}

}  // namespace
