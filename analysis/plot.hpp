// Figures drawn with gnuplot (PNG): a figure is panels of lines over a shared x axis; the
// data go to a file beside the PNG (FIG.dat, written and closed before gnuplot starts), the
// script to FIG.gp, and gnuplot runs on that script as a file argument, without a shell.
// Every path and text that enters the script is quoted for gnuplot, so spaces and quotes in
// directories and scenario names are harmless.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace scole::plot {

// gnuplot could not be started (not on PATH) or ended with an error. what() names the cause:
// "gnuplot not found ..." or "gnuplot failed on SCRIPT (exit N): its stderr".
struct PlotError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A gnuplot single-quoted string literal of s: quotes doubled, line breaks made spaces.
std::string quoted(const std::string& s);
// A data file name as gnuplot's plot command takes it ('<...' would run a shell command).
std::string quoted_file(const std::string& path);

// Runs `gnuplot SCRIPT`; throws PlotError naming the real cause.
void run_gnuplot(const std::string& script_path);
// Throws OutputError unless `png` is a complete PNG file (gnuplot can exit 0 on a full disk).
void check_png(const std::string& png);
// Writes `script` to script_path (throws OutputError when it cannot) and runs it.
void run_script(const std::string& script, const std::string& script_path);

struct Line {
  std::string title;
  std::vector<double> x, y;
  std::string style = "lw 2";            // gnuplot style after `with WITH`
  std::string with = "lines";            // lines, steps (held until the next sample), points, ...
  std::vector<std::string> labels;       // non-empty: a text label at each point
  std::string label_offset = "0.6,0.7";  // of the labels, characters right and up
};

struct Panel {
  std::string ylabel;  // quantity and unit, e.g. "energy (ft lbf)"
  std::vector<Line> lines;
  bool logy = false;
  std::string xlabel = "time t (s)";
  std::string extra;  // further gnuplot commands for this panel
  Panel(std::string yl, std::vector<Line> ls = {}, bool log = false, std::string xl = "time t (s)",
        std::string more = "")
      : ylabel(std::move(yl)),
        lines(std::move(ls)),
        logy(log),
        xlabel(std::move(xl)),
        extra(std::move(more)) {}
};

struct Figure {
  std::string png;  // FIG.png; data FIG.dat, script FIG.gp beside it
  std::string title;
  std::vector<Panel> panels;  // stacked top to bottom
  int width_px = 1200;
  int panel_height_px = 360;
  Figure(std::string file, std::string t, std::vector<Panel> ps = {})
      : png(std::move(file)), title(std::move(t)), panels(std::move(ps)) {}
};

// At most this many points per line are drawn: longer histories are reduced to the minimum
// and maximum of each of max_points / 2 buckets (in their order of occurrence), which keeps
// every peak and the envelope of oscillations faster than a pixel.
constexpr std::size_t max_points = 4000;
void decimate(const std::vector<double>& x, const std::vector<double>& y, std::vector<double>& xo,
              std::vector<double>& yo, std::size_t max_pts = max_points);

// Draws the figure; throws PlotError on a gnuplot failure.
void draw(const Figure& f);

}  // namespace scole::plot
