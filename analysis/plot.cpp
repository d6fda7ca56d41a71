#include "analysis/plot.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "record/record.hpp"

extern char** environ;

namespace scole::plot {

std::string quoted(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'')
      q += "''";
    else if (c == '\n' || c == '\r')
      q += ' ';
    else
      q += c;
  }
  return q + "'";
}

std::string quoted_file(const std::string& path) {
  // gnuplot reads a file name beginning with '<' as a command to run.
  return quoted(!path.empty() && path[0] == '<' ? "./" + path : path);
}

namespace {

// Closes a file descriptor when it leaves scope.
struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
  void close() {
    if (fd >= 0) ::close(fd);
    fd = -1;
  }
};

struct SpawnActions {
  posix_spawn_file_actions_t a;
  SpawnActions() { posix_spawn_file_actions_init(&a); }
  ~SpawnActions() { posix_spawn_file_actions_destroy(&a); }
};

}  // namespace

void run_gnuplot(const std::string& script_path) {
  int p[2];
  if (::pipe(p) != 0)
    throw PlotError(std::string("cannot create a pipe for gnuplot: ") + std::strerror(errno));
  Fd rd{p[0]}, wr{p[1]};
  SpawnActions fa;
  posix_spawn_file_actions_addopen(&fa.a, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&fa.a, wr.fd, 1);
  posix_spawn_file_actions_adddup2(&fa.a, wr.fd, 2);
  posix_spawn_file_actions_addclose(&fa.a, rd.fd);
  std::string prog = "gnuplot", arg = script_path;
  char* argv[] = {prog.data(), arg.data(), nullptr};
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, "gnuplot", &fa.a, nullptr, argv, environ);
  wr.close();
  if (rc == ENOENT)
    throw PlotError(
        "gnuplot not found on PATH (Debian: apt-get install gnuplot-nox); the "
        "script is " +
        script_path);
  if (rc != 0) throw PlotError("cannot start gnuplot: " + std::string(std::strerror(rc)));
  std::string msg;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(rd.fd, buf, sizeof buf);
    if (n > 0) {
      if (msg.size() < 16384) msg.append(buf, static_cast<size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  while (!msg.empty() && (msg.back() == '\n' || msg.back() == ' ')) msg.pop_back();
  if (WIFSIGNALED(status))
    throw PlotError("gnuplot failed on " + script_path + " (signal " +
                    std::to_string(WTERMSIG(status)) + "): " + msg);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw PlotError("gnuplot failed on " + script_path + " (exit " +
                    std::to_string(WEXITSTATUS(status)) + "): " + msg);
}

void check_png(const std::string& png) {
  // gnuplot may exit 0 with its PNG cut short (a full disk): a complete PNG ends with IEND.
  std::ifstream in(png, std::ios::binary | std::ios::ate);
  const std::streamoff size = in ? static_cast<std::streamoff>(in.tellg()) : 0;
  char tail[8] = {};
  if (size >= 8) {
    in.seekg(size - 8);
    in.read(tail, 8);
  }
  if (size < 8 || std::string(tail, 4) != "IEND")
    throw OutputError("write failed: " + png + " is incomplete");
}

void run_script(const std::string& script, const std::string& script_path) {
  {
    std::ofstream out(script_path);
    out << script;
    out.close();
    if (!out) throw OutputError("write failed: " + script_path);
  }
  run_gnuplot(script_path);
}

void decimate(const std::vector<double>& x, const std::vector<double>& y, std::vector<double>& xo,
              std::vector<double>& yo, std::size_t max_pts) {
  const std::size_t n = std::min(x.size(), y.size());
  xo.clear();
  yo.clear();
  if (n <= max_pts || max_pts < 4) {
    xo.assign(x.begin(), x.begin() + static_cast<long>(n));
    yo.assign(y.begin(), y.begin() + static_cast<long>(n));
    return;
  }
  const std::size_t nb = max_pts / 2;
  for (std::size_t b = 0; b < nb; ++b) {
    const std::size_t lo = b * n / nb, hi = (b + 1) * n / nb;
    std::size_t imin = lo, imax = lo;
    for (std::size_t i = lo; i < hi; ++i) {
      if (!(y[i] >= y[imin])) imin = i;  // NaN is taken as the minimum, so it shows as a gap
      if (y[i] > y[imax]) imax = i;
    }
    const std::size_t a = std::min(imin, imax), c = std::max(imin, imax);
    xo.push_back(x[a]);
    yo.push_back(y[a]);
    if (c != a) {
      xo.push_back(x[c]);
      yo.push_back(y[c]);
    }
  }
}

namespace {

void put(std::string& s, double v) {
  if (!std::isfinite(v)) {
    s += "NaN";
    return;
  }
  char tmp[32];
  const auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
  s.append(tmp, r.ptr);
}

std::string label_text(std::string s) {
  s.erase(std::remove(s.begin(), s.end(), '"'), s.end());
  return "\"" + s + "\"";
}

// The data of every line, one gnuplot index block each, written to `dat` and closed before
// gnuplot starts. Returns each panel's blocks, line by line (-1: a line with no points).
std::vector<std::vector<int>> write_data(const Figure& f, const std::string& dat) {
  std::vector<std::vector<int>> index(f.panels.size());
  std::string body;
  int blocks = 0;
  std::vector<double> xs, ys;
  for (size_t p = 0; p < f.panels.size(); ++p)
    for (const Line& l : f.panels[p].lines) {
      if (l.labels.empty())
        decimate(l.x, l.y, xs, ys);
      else
        xs = l.x, ys = l.y;
      if (xs.empty()) {
        index[p].push_back(-1);
        continue;
      }
      body += "# " + l.title + "\n";
      for (size_t i = 0; i < xs.size(); ++i) {
        put(body, xs[i]);
        body += ' ';
        put(body, ys[i]);
        if (!l.labels.empty()) body += ' ' + label_text(i < l.labels.size() ? l.labels[i] : "");
        body += '\n';
      }
      body += "\n\n";
      index[p].push_back(blocks++);
    }
  std::ofstream out(dat);
  out << body;
  out.close();
  if (!out) throw OutputError("write failed: " + dat);
  return index;
}

// One panel of the multiplot: its axes and a plot of its lines' blocks in `dat`.
void panel_script(std::ostream& s, const Panel& pa, const std::vector<int>& blocks,
                  const std::string& dat) {
  s << "unset arrow\nunset label\nset xlabel " << quoted(pa.xlabel) << "\nset ylabel "
    << quoted(pa.ylabel) << "\n";
  if (pa.logy) {
    double hi = 0, lo = INFINITY;
    for (const Line& l : pa.lines)
      for (double v : l.y)
        if (v > 0 && std::isfinite(v)) hi = std::max(hi, v), lo = std::min(lo, v);
    s << "set logscale y\nset format y '%.0e'\n";
    if (hi > 0) s << "set yrange [" << std::max(lo, hi * 1e-10) / 2 << ":" << hi * 2 << "]\n";
  } else {
    s << "unset logscale y\nset format y '% h'\nset autoscale y\n";
  }
  s << pa.extra << "\nplot ";
  bool first = true;
  for (size_t i = 0; i < pa.lines.size(); ++i) {
    const Line& l = pa.lines[i];
    const int b = blocks[i];
    if (b < 0) continue;
    s << (first ? "" : ", \\\n  ") << quoted_file(dat) << " index " << b << " using 1:2 with "
      << l.with << " " << l.style << " title " << quoted(l.title);
    if (!l.labels.empty())
      s << ", \\\n  " << quoted_file(dat) << " index " << b
        << " using 1:2:3 with labels offset char " << l.label_offset << " left notitle";
    first = false;
  }
  if (first) s << "NaN notitle";  // an empty panel keeps its place
  s << "\n";
}

}  // namespace

void draw(const Figure& f) {
  const std::string stem = f.png.size() > 4 && f.png.compare(f.png.size() - 4, 4, ".png") == 0
                               ? f.png.substr(0, f.png.size() - 4)
                               : f.png;
  const std::string dat = stem + ".dat", gp = stem + ".gp";
  const std::vector<std::vector<int>> index = write_data(f, dat);
  const int n = static_cast<int>(f.panels.size());
  // The legend sits right of the plots; it is made wide enough for the longest title (about
  // 7 px a character at font 10, and the line sample), the plots taking what is left.
  std::size_t longest = 0;
  for (const Panel& pa : f.panels)
    for (const Line& l : pa.lines) longest = std::max(longest, l.title.size());
  const double legend = (static_cast<double>(longest) + 6) * 7.0 / std::max(1, f.width_px);
  const double key_x = std::clamp(0.99 - legend, 0.5, 0.715);
  std::ostringstream s;
  s << "set terminal pngcairo size " << f.width_px << ","
    << std::max(300, n * f.panel_height_px + 40) << " noenhanced font ',10'\n"
    << "set output " << quoted_file(f.png) << "\n"
    << "set multiplot layout " << n << ",1 title " << quoted(f.title) << " font ',12'\n"
    << "set grid\nset key at screen " << key_x
    << ", graph 1 left top Left reverse samplen 2 width 1\n"
    << "set lmargin at screen 0.09\nset rmargin at screen " << key_x - 0.015 << "\n";
  for (int p = 0; p < n; ++p)
    panel_script(s, f.panels[static_cast<size_t>(p)], index[static_cast<size_t>(p)], dat);
  s << "unset multiplot\n";
  run_script(s.str(), gp);
  check_png(f.png);
}

}  // namespace scole::plot
