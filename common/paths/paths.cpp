#include "common/paths/paths.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <vector>

namespace scole {

namespace fs = std::filesystem;

std::string exe_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot read /proc/self/exe: " + ec.message());
  return exe.parent_path().string();
}

std::string data_dir() {
  if (const char* env = std::getenv("SCOLE_DATA_DIR"); env && env[0] != '\0') {
    std::error_code ec;
    if (!fs::is_directory(env, ec))
      throw std::runtime_error(std::string("SCOLE_DATA_DIR=") + env + ": no such directory");
    return env;
  }
  const fs::path d = (fs::path(exe_dir()) / ".." / "share" / "scole").lexically_normal();
  std::error_code ec;
  if (fs::is_directory(d, ec)) return d.string();
  if (fs::is_directory(SCOLE_INSTALL_DATA_DIR, ec)) return SCOLE_INSTALL_DATA_DIR;
  throw std::runtime_error("no data directory: neither " + d.string() + " nor " +
                           SCOLE_INSTALL_DATA_DIR + " exists, and SCOLE_DATA_DIR is not set");
}

namespace {

// "0755"
std::string mode_of(mode_t m) {
  char s[8];
  std::snprintf(s, sizeof s, "%04o", static_cast<unsigned>(m & 07777));
  return s;
}

// `path` without its trailing slashes (a trailing slash makes lstat follow a last symlink).
std::string without_trailing_slash(std::string path) {
  while (path.size() > 1 && path.back() == '/') path.pop_back();
  return path;
}

// Pushes the components of `path` on `todo`, its first component last (the next to walk).
void push_components(const std::string& path, std::vector<std::string>& todo) {
  std::vector<std::string> parts;
  std::string cur;
  for (char c : path) {
    if (c == '/') {
      if (!cur.empty()) parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) parts.push_back(cur);
  todo.insert(todo.end(), parts.rbegin(), parts.rend());
}

}  // namespace

std::string run_registry_dir() {
  if (const char* env = std::getenv("SCOLE_RUN_REGISTRY"); env && env[0] != '\0')
    return without_trailing_slash(env);
  const uid_t uid = ::geteuid();
  // The user's runtime directory, if it is theirs (root keeps the XDG_RUNTIME_DIR of the user
  // it was started from by su: that folder is another user's).
  if (const char* x = std::getenv("XDG_RUNTIME_DIR"); x && x[0] == '/') {
    struct stat st {};
    if (::lstat(x, &st) == 0 && S_ISDIR(st.st_mode) && st.st_uid == uid && (st.st_mode & 022) == 0)
      return without_trailing_slash(x) + "/scole";
  }
  if (uid == 0) return "/run/scole";
  return "/tmp/scole-" + std::to_string(uid);
}

std::string foreign_symlink_on(const std::string& path) {
  if (path.empty()) return "";
  const uid_t uid = ::geteuid();
  std::vector<std::string> todo;
  if (path[0] != '/') {
    std::error_code ec;
    push_components(path, todo);
    push_components(fs::current_path(ec).string(), todo);
  } else {
    push_components(path, todo);
  }
  std::string cur;  // the folder walked so far, its links resolved ("" is /)
  int links = 0;
  while (!todo.empty()) {
    const std::string c = todo.back();
    todo.pop_back();
    if (c == ".") continue;
    if (c == "..") {
      cur = cur.substr(0, cur.rfind('/') == std::string::npos ? 0 : cur.rfind('/'));
      continue;
    }
    const std::string next = cur + "/" + c;
    struct stat st {};
    if (::lstat(next.c_str(), &st) != 0) return "";  // made by us from here on
    if (!S_ISLNK(st.st_mode)) {
      cur = next;
      continue;
    }
    if (st.st_uid != uid && st.st_uid != 0)
      return next + " is a symlink owned by uid " + std::to_string(st.st_uid) + ", another user";
    if (++links > 40) return next + ": too many levels of symlinks";
    std::error_code ec;
    const std::string target = fs::read_symlink(next, ec).string();
    if (ec) return next + ": " + ec.message();
    if (!target.empty() && target[0] == '/') cur.clear();
    push_components(target, todo);
  }
  return "";
}

std::string private_run_dir(bool create) {
  const std::string dir = run_registry_dir();
  const uid_t uid = ::geteuid();
  const std::string where = "the run registry " + dir;
  if (const std::string bad = foreign_symlink_on(dir); !bad.empty())
    throw std::invalid_argument(where + ": " + bad);
  struct stat st {};
  if (::lstat(dir.c_str(), &st) != 0) {
    if (errno != ENOENT) throw std::invalid_argument(where + ": " + std::strerror(errno));
    if (!create) return dir;
    // Its missing parents too, private as well (a folder a test names).
    for (size_t i = 1; i < dir.size(); ++i)
      if (dir[i] == '/') ::mkdir(dir.substr(0, i).c_str(), 0700);
    if (::mkdir(dir.c_str(), 0700) != 0 && errno != EEXIST)
      throw std::invalid_argument(where + ": cannot create it: " + std::strerror(errno));
    if (::lstat(dir.c_str(), &st) != 0)
      throw std::invalid_argument(where + ": " + std::strerror(errno));
  }
  if (S_ISLNK(st.st_mode))
    throw std::invalid_argument(where + ": is a symlink (it must be a directory of this user's)");
  if (!S_ISDIR(st.st_mode)) throw std::invalid_argument(where + ": not a directory");
  if (st.st_uid != uid)
    throw std::invalid_argument(where + ": owned by uid " + std::to_string(st.st_uid) +
                                ", not by this user (uid " + std::to_string(uid) + ")");
  if ((st.st_mode & 022) != 0)
    throw std::invalid_argument(where + ": writable by group or others (mode " +
                                mode_of(st.st_mode) + "; a registry is written by its user alone)");
  return dir;
}

const std::string& checked_run_id(const std::string& run_id, const std::string& what) {
  bool ok = !run_id.empty() && run_id.size() <= 200 && run_id != "." && run_id != "..";
  for (char ch : run_id)
    ok =
        ok && (std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_' || ch == '.');
  if (!ok)
    throw std::invalid_argument(what + " '" + run_id +
                                "': expected a name of 1..200 letters, digits, '-', '_', '.' (not "
                                ". or ..): it names the run's files in the registry");
  return run_id;
}

std::optional<std::string> read_private_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) {
    if (errno == ENOENT) return std::nullopt;
    if (errno == ELOOP) throw std::invalid_argument(path + ": a symlink (not followed)");
    throw std::invalid_argument(path + ": " + std::strerror(errno));
  }
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw std::invalid_argument(path + ": " + std::strerror(errno));
  const uid_t uid = ::geteuid();
  if (!S_ISREG(st.st_mode)) throw std::invalid_argument(path + ": not a regular file");
  if (st.st_uid != uid)
    throw std::invalid_argument(path + ": owned by uid " + std::to_string(st.st_uid) +
                                ", not by this user (uid " + std::to_string(uid) +
                                "): not trusted");
  if ((st.st_mode & 022) != 0)
    throw std::invalid_argument(path + ": writable by group or others (mode " +
                                mode_of(st.st_mode) + "): not trusted");
  constexpr off_t kMax = 1 << 20;
  if (st.st_size > kMax) throw std::invalid_argument(path + ": larger than 1 MiB");
  std::string text(static_cast<size_t>(st.st_size), '\0');
  size_t got = 0;
  while (got < text.size()) {
    const ssize_t n = ::read(fd, text.data() + got, text.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw std::invalid_argument(path + ": " + std::strerror(errno));
    if (n == 0) break;
    got += static_cast<size_t>(n);
  }
  text.resize(got);
  return text;
}

}  // namespace scole
