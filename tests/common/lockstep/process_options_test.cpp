// A member's options: the command line and a run's registry entry (--join), every bound
// refused with the option's or the key's name and nothing converted on the way; an entry
// trusted only in the user's private registry, as a file of the user's alone.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/lockstep/lockstep.hpp"

namespace {

using scole::lockstep::parse_process_options;
using scole::lockstep::ProcessOptions;

ProcessOptions parse(std::vector<std::string> args) {
  args.insert(args.begin(), "scole-test");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return parse_process_options("sensors", static_cast<int>(argv.size()), argv.data());
}

// The error of parse(args), or "" when it passes.
std::string error_of(const std::vector<std::string>& args) {
  try {
    parse(args);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

const std::string kKey(64, 'a');

// A run key's file as the orchestrator writes it (0600), made once.
std::string key_file() {
  static const std::string path = [] {
    const std::string p =
        ::testing::TempDir() + "/scole_key_" + std::to_string(::getpid()) + ".key";
    std::filesystem::remove(p);
    std::ofstream(p) << kKey << "\n";
    ::chmod(p.c_str(), 0600);
    return p;
  }();
  return path;
}

const std::vector<std::string> kBase = {"--scenario", "s.toml",  "--run-id", "r",
                                        "--domain",   "7",       "--dds",    "cyclone",
                                        "--key-file", key_file()};

std::vector<std::string> with(std::vector<std::string> a, const std::string& key,
                              const std::string& v) {
  a.push_back(key);
  a.push_back(v);
  return a;
}

TEST(ProcessOptions, CommandLineBoundsAreNamed) {
  EXPECT_EQ(error_of(kBase), "");
  EXPECT_EQ(parse(with(kBase, "--steps", "-1")).steps, -1);
  EXPECT_EQ(parse(with(kBase, "--steps", "12")).steps, 12);
  for (const auto& [key, v] :
       std::vector<std::pair<std::string, std::string>>{{"--domain", "231"},
                                                        {"--domain", "-1"},
                                                        {"--domain", "1.5"},
                                                        {"--steps", "0"},
                                                        {"--steps", "-2"},
                                                        {"--steps", "100000001"},
                                                        {"--grant-window", "0"},
                                                        {"--grant-window", "1000001"},
                                                        {"--record-batch", "0"},
                                                        {"--record-batch", "1025"},
                                                        {"--lease-ms", "99"},
                                                        {"--lease-ms", "60001"},
                                                        {"--lease-ms", "x"}}) {
    const std::string e = error_of(with(kBase, key, v));
    EXPECT_NE(e.find(key), std::string::npos) << key << " " << v << ": " << e;
  }
}

// The run key comes from a file of the user's alone, never from the command line: without
// one, or from a file another user may read or write, a link or not a key, a member does not
// start, and the error names the option and the file.
TEST(ProcessOptions, TheRunKeyComesFromAPrivateFile) {
  EXPECT_EQ(parse(kBase).key, kKey);
  EXPECT_EQ(parse(kBase).key_file, key_file());
  std::vector<std::string> none(kBase.begin(), kBase.end() - 2);
  EXPECT_NE(error_of(none).find("no run key: give --key-file FILE"), std::string::npos);
  const std::string dir = ::testing::TempDir() + "/scole_keys_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  auto made = [&](const std::string& name, const std::string& text, mode_t mode) {
    const std::string p = dir + "/" + name;
    std::filesystem::remove(p);
    std::ofstream(p) << text;
    ::chmod(p.c_str(), mode);
    return p;
  };
  const std::pair<std::string, std::string> bad[] = {
      {made("readable.key", kKey, 0644), "other users may read or write it"},
      {made("short.key", "abc", 0600), "expected 64 hex digits"},
      {made("upper.key", std::string(64, 'A'), 0600), "expected 64 hex digits"},
      {dir + "/absent.key", "No such file"}};
  for (const auto& [path, why] : bad) {
    const std::string e = error_of(with(none, "--key-file", path));
    EXPECT_NE(e.find("--key-file " + path + ": " + why), std::string::npos) << e;
  }
  const std::string link = dir + "/link.key";
  std::filesystem::remove(link);
  std::filesystem::create_symlink(key_file(), link);
  EXPECT_NE(error_of(with(none, "--key-file", link)).find("--key-file " + link), std::string::npos);
  std::filesystem::remove_all(dir);
}

// `--key-file -`: the first line of stdin (how the orchestrator hands it to a process it
// starts); anything else there is refused naming stdin.
TEST(ProcessOptions, TheRunKeyOnStdin) {
  std::vector<std::string> none(kBase.begin(), kBase.end() - 2);
  auto with_stdin = [&](const std::string& text) {
    int fd[2];
    EXPECT_EQ(::pipe(fd), 0);
    EXPECT_EQ(::write(fd[1], text.data(), text.size()), static_cast<ssize_t>(text.size()));
    ::close(fd[1]);
    const int saved = ::dup(0);
    ::dup2(fd[0], 0);
    ::close(fd[0]);
    std::string key, err;
    try {
      key = parse(with(none, "--key-file", "-")).key;
    } catch (const std::invalid_argument& e) {
      err = e.what();
    }
    ::dup2(saved, 0);
    ::close(saved);
    return std::make_pair(key, err);
  };
  EXPECT_EQ(with_stdin(kKey + "\n").first, kKey);
  EXPECT_EQ(with_stdin(kKey).first, kKey);
  EXPECT_EQ(with_stdin(kKey + "\nmore\n").first, kKey);
  for (const std::string& bad : std::vector<std::string>{"", "\n", "abc\n", " " + kKey + "\n"})
    EXPECT_NE(with_stdin(bad).second.find("--key-file -: stdin: expected 64 hex digits"),
              std::string::npos)
        << bad;
}

TEST(ProcessOptions, TheOrchestratorIsAParticipantsId) {
  const std::string id = "0123456789abcdef01234567";
  EXPECT_EQ(parse(with(kBase, "--orchestrator", id)).orchestrator.hex(), id);
  for (const std::string bad : {"", "xyz", "0123456789abcdef0123456", "0123456789abcdef012345678"})
    EXPECT_NE(error_of(with(kBase, "--orchestrator", bad)).find("--orchestrator " + bad),
              std::string::npos)
        << bad;
}

class RegistryEntry : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::path(::testing::TempDir()) /
           ("scole_registry_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
    // The user's alone: a registry others may write is refused.
    std::filesystem::permissions(dir_, std::filesystem::perms::owner_all);
    ::setenv("SCOLE_RUN_REGISTRY", dir_.c_str(), 1);
    good_ = {{"run_id", "run-1"}, {"domain", 9},
             {"dds", "cyclone"},  {"scenario", "s.toml"},
             {"steps", 40},       {"grant_window", 32},
             {"record_batch", 4}, {"lease_ms", 2000},
             {"run_key", kKey},   {"orchestrator_id", "0123456789abcdef01234567"}};
  }
  void TearDown() override {
    ::unsetenv("SCOLE_RUN_REGISTRY");
    std::filesystem::remove_all(dir_);
  }
  // Writes the entry of run "run-1" and joins it; the error, or "" with `out` set.
  std::string join(const nlohmann::json& entry, ProcessOptions* out = nullptr) {
    write(entry);
    return join_only(out);
  }
  void write(const nlohmann::json& entry) {
    std::filesystem::remove(dir_ / "run-1.json");
    std::ofstream(dir_ / "run-1.json") << entry.dump();
    ::chmod((dir_ / "run-1.json").c_str(), 0600);
  }
  // Joins run "run-1" as its entry is now.
  std::string join_only(ProcessOptions* out = nullptr) {
    try {
      const ProcessOptions o = parse({"--join", "run-1"});
      if (out) *out = o;
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  }
  std::filesystem::path dir_;
  nlohmann::json good_;
};

TEST_F(RegistryEntry, AGoodEntryGivesItsValues) {
  ProcessOptions o;
  ASSERT_EQ(join(good_, &o), "");
  EXPECT_EQ(o.run_id, "run-1");
  EXPECT_EQ(o.domain, 9u);
  EXPECT_EQ(o.steps, 40);
  EXPECT_EQ(o.grant_window, 32);
  EXPECT_EQ(o.record_batch, 4);
  EXPECT_EQ(o.lease.count(), 2000);
  EXPECT_EQ(o.key, kKey);
  EXPECT_EQ(o.orchestrator.hex(), "0123456789abcdef01234567");
  nlohmann::json lean = good_;
  for (const char* k : {"steps", "grant_window", "record_batch", "lease_ms"}) lean.erase(k);
  ASSERT_EQ(join(lean, &o), "");
  const ProcessOptions defaults;
  EXPECT_EQ(o.steps, defaults.steps);
  EXPECT_EQ(o.grant_window, defaults.grant_window);
  EXPECT_EQ(o.record_batch, defaults.record_batch);
  EXPECT_EQ(o.lease, defaults.lease);
}

TEST_F(RegistryEntry, EveryBadNumberIsRefusedNamingFileAndKey) {
  const nlohmann::json bad_values[] = {1.5, -1, "7", 1e20, nullptr, 18446744073709551615ull};
  for (const char* key : {"domain", "steps", "grant_window", "record_batch", "lease_ms", "pid"}) {
    for (const auto& v : bad_values) {
      if (std::string(key) == "steps" && v.is_number_integer() && v.get<long long>() == -1)
        continue;  // -1: the scenario's steps
      nlohmann::json e = good_;
      e[key] = v;
      const std::string err = join(e);
      SCOPED_TRACE(std::string(key) + " = " + v.dump());
      EXPECT_NE(err.find("'" + std::string(key) + "'"), std::string::npos) << err;
      EXPECT_NE(err.find("run-1.json"), std::string::npos) << err;
    }
  }
  // Out of range, as on the command line.
  for (const auto& [key, v] :
       std::vector<std::pair<std::string, long long>>{{"domain", 231},
                                                      {"steps", 0},
                                                      {"steps", -2},
                                                      {"grant_window", 0},
                                                      {"record_batch", 1025},
                                                      {"record_batch", 4294967304LL},
                                                      {"lease_ms", 99},
                                                      {"lease_ms", 60001}}) {
    nlohmann::json e = good_;
    e[key] = v;
    const std::string err = join(e);
    EXPECT_NE(err.find("'" + key + "'"), std::string::npos) << key << " " << v << ": " << err;
  }
  nlohmann::json no_domain = good_;
  no_domain.erase("domain");
  EXPECT_NE(join(no_domain).find("'domain'"), std::string::npos);
}

// Only a file of the user's alone, in a registry of the user's alone, is an entry: what it
// names (a scenario, a DDS configuration, a DDS Security folder) is loaded as it is.
TEST_F(RegistryEntry, AnEntryOthersMayWriteIsNotTrusted) {
  write(good_);
  ::chmod((dir_ / "run-1.json").c_str(), 0666);
  const std::string err = join_only();
  EXPECT_NE(err.find("run-1.json: writable by group or others (mode 0666): not trusted"),
            std::string::npos)
      << err;
}

TEST_F(RegistryEntry, ASymlinkIsNotFollowed) {
  const auto target = dir_ / "elsewhere";
  std::ofstream(target) << good_.dump();
  ::chmod(target.c_str(), 0600);
  std::filesystem::create_symlink(target, dir_ / "run-1.json");
  const std::string err = join_only();
  EXPECT_NE(err.find("run-1.json: a symlink (not followed)"), std::string::npos) << err;
}

TEST_F(RegistryEntry, AnEntryOfAnotherUserIsNotTrusted) {
  if (::geteuid() != 0) GTEST_SKIP() << "giving a file to another user needs root";
  write(good_);
  ASSERT_EQ(::chown((dir_ / "run-1.json").c_str(), 65534, 65534), 0);
  const std::string err = join_only();
  EXPECT_NE(err.find("run-1.json: owned by uid 65534, not by this user (uid 0): not trusted"),
            std::string::npos)
      << err;
}

TEST_F(RegistryEntry, ARegistryOthersMayWriteIsRefused) {
  write(good_);
  ::chmod(dir_.c_str(), 0777);
  const std::string err = join_only();
  EXPECT_NE(err.find("--join run-1: the run registry " + dir_.string() +
                     ": writable by group or others (mode 0777"),
            std::string::npos)
      << err;
}

// An entry without the run key is no run a member can take part in.
TEST_F(RegistryEntry, AnEntryWithoutItsRunKeyIsRefused) {
  for (const nlohmann::json& bad : {nlohmann::json(), nlohmann::json("abc"), nlohmann::json(7)}) {
    nlohmann::json e = good_;
    if (bad.is_null())
      e.erase("run_key");
    else
      e["run_key"] = bad;
    const std::string err = join(e);
    EXPECT_NE(err.find("run-1.json: 'run_key'"), std::string::npos) << err;
  }
}

TEST_F(RegistryEntry, ARunIdNamingAnotherFolderIsRefused) {
  for (const std::string id : {"../run-1", "a/b", "..", ""}) {
    const std::string err = error_of({"--join", id});
    EXPECT_NE(err.find("run id '" + id + "': expected a name"), std::string::npos) << err;
  }
}

}  // namespace
