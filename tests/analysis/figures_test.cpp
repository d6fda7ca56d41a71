// The figures of a run: drawn from data that is complete when gnuplot reads it, in a
// directory whose name has a space and a quote, in the paper's view, and a plot failure names
// its cause.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "analysis/report.hpp"
#include "run/inprocess.hpp"
#include "scenario/scenario.hpp"

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// One uncontrolled 30 deg roll (Fig. 5), run once into a directory named with a space and a
// quote, and plotted.
struct Fig5 {
  std::string dir;
  std::vector<std::string> files;
  Fig5() {
    char tmpl[] = "/tmp/scole_figures_XXXXXX";
    const char* base = ::mkdtemp(tmpl);
    if (!base) throw std::runtime_error("mkdtemp failed");
    dir = std::string(base) + "/it's a run";
    scole::Scenario sc =
        scole::load_scenario(std::string(SCOLE_SOURCE_DIR) + "/scenarios/fig5_roll30_none.toml");
    sc.steps = 400;  // 4 s: the 2.8 s maneuver and a while after it
    scole::RunOptions o;
    o.out_dir = dir;
    o.record_dofs = true;
    scole::run_inprocess(scole::make_setup(sc), o);
    files = scole::report::plot_run(dir);
  }
};
const Fig5& fig5() {
  static const Fig5 f;
  return f;
}

struct Seg {
  double h1, v1, h2, v2;
};
// The time-lapse data: per block (0 rigid, 1 deformed), per frame, its parts' segments.
struct Frames {
  std::vector<std::vector<std::vector<Seg>>> structure{2}, plate{2};
};
Frames read_frames(const std::string& path) {
  Frames f;
  std::ifstream in(path);
  std::string line;
  int block = -1, frame = -1;
  bool plate = false;
  std::vector<double> pts;
  auto flush = [&] {
    if (pts.size() == 4 && block >= 0 && frame >= 0) {
      auto& v = plate ? f.plate[block] : f.structure[block];
      if (static_cast<int>(v.size()) <= frame) v.resize(frame + 1);
      v[frame].push_back({pts[0], pts[1], pts[2], pts[3]});
    }
    pts.clear();
  };
  while (std::getline(in, line)) {
    if (line.rfind("# rigid", 0) == 0) block = 0;
    if (line.rfind("# deformed", 0) == 0) block = 1;
    if (line.rfind("# frame ", 0) == 0) {
      flush();
      frame = std::stoi(line.substr(8));
      plate = line.find("shuttle plate") != std::string::npos;
      continue;
    }
    if (line.empty() || line[0] == '#') {
      flush();
      continue;
    }
    std::istringstream ls(line);
    double a, b;
    ls >> a >> b;
    pts.push_back(a);
    pts.push_back(b);
  }
  flush();
  return f;
}

TEST(Figures, EveryFigureIsAPngInADirectoryNamedWithASpaceAndAQuote) {
  const Fig5& f = fig5();
  for (const char* name : {"energy", "effort", "antenna_rotation", "maneuver", "shuttle_torque",
                           "actuators", "timelapse"}) {
    const std::string png = f.dir + "/" + name + ".png";
    const std::string bytes = slurp(png);
    ASSERT_GT(bytes.size(), 8u) << png;
    EXPECT_EQ(bytes.substr(1, 3), "PNG") << png;
  }
}

TEST(Figures, EveryTimelapseFrameHasTheStructureAndTheShuttlePlate) {
  const Frames fr = read_frames(fig5().dir + "/timelapse.dat");
  for (int b = 0; b < 2; ++b) {
    ASSERT_GE(fr.plate[b].size(), 10u);
    ASSERT_EQ(fr.plate[b].size(), fr.structure[b].size());
    for (size_t k = 0; k < fr.plate[b].size(); ++k) {
      EXPECT_EQ(fr.plate[b][k].size(), 4u) << "block " << b << " frame " << k;  // its outline
      EXPECT_GT(fr.structure[b][k].size(), 10u) << "block " << b << " frame " << k;
    }
  }
}

TEST(Figures, TheTimelapseDrawsTheDataItWasGiven) {
  // gnuplot ran on complete data files: drawing the saved script again gives the same image.
  const std::string png = fig5().dir + "/timelapse.png";
  const std::string first = slurp(png);
  scole::plot::run_gnuplot(fig5().dir + "/timelapse.gp");
  EXPECT_EQ(slurp(png), first);
}

TEST(Figures, TheRollIsSeenFromBehindWithY0ToTheLeft) {
  // After +30 deg about x0, seen from behind (x0 into the page, z0 up), the antenna lies to
  // the right of the shuttle: R_x(30 deg) takes the mast top (0, 0, L) to (0, -L/2, L cos 30)
  // and y0 points left. The last frame is after the maneuver (2.8 s).
  const Frames fr = read_frames(fig5().dir + "/timelapse.dat");
  const auto& plate = fr.plate[0].back();
  const auto& st = fr.structure[0].back();
  double hs = 0, vs = 0;
  for (const Seg& s : plate) hs += s.h1 / 4, vs += s.v1 / 4;
  double htop = 0, vtop = -1e300;
  for (const Seg& s : st)
    for (auto [h, v] : {std::pair{s.h1, s.v1}, std::pair{s.h2, s.v2}})
      if (v > vtop) vtop = v, htop = h;
  // The mast is 10 ft; the highest point of the antenna is a little further out.
  EXPECT_GT(htop - hs, 0.5 * 10.0 * 0.9);
  EXPECT_GT(vtop - vs, 10.0 * std::cos(M_PI / 6) * 0.9);
}

TEST(Figures, TheManeuverFigureFollowsAPitchAboutY0) {
  char tmpl[] = "/tmp/scole_pitch_XXXXXX";
  const std::string dir = std::string(::mkdtemp(tmpl)) + "/run";
  std::string text = slurp(std::string(SCOLE_SOURCE_DIR) + "/scenarios/fig5_roll30_none.toml");
  text.replace(text.find("axis = [1.0, 0.0, 0.0]"), 22, "axis = [0.0, 1.0, 0.0]");
  text.replace(text.find("duration_s = 10.0"), 17, "duration_s = 6.0");
  scole::Scenario sc =
      scole::parse_scenario(text, std::string(SCOLE_SOURCE_DIR) + "/scenarios/pitch.toml");
  // summary.json names the scenario file that plot_run reads back.
  const std::string file = dir.substr(0, dir.size() - 4) + "/pitch.toml";
  std::ofstream(file) << text;
  sc.source_path = file;
  scole::RunOptions o;
  o.out_dir = dir;
  o.record_dofs = true;
  scole::run_inprocess(scole::make_setup(sc), o);
  scole::report::plot_run(dir);
  const std::string gp = slurp(dir + "/maneuver.gp");
  EXPECT_NE(gp.find("rotation about y0 (pitch)"), std::string::npos);
  EXPECT_NE(gp.find("angle about y0 (deg)"), std::string::npos);
  EXPECT_NE(slurp(dir + "/shuttle_torque.gp").find("torque about y0"), std::string::npos);
  EXPECT_NE(slurp(dir + "/timelapse.gp").find("y0 into the page"), std::string::npos);
  EXPECT_EQ(slurp(dir + "/energy.gp").find("Fig."), std::string::npos);
}

TEST(Figures, AMissingGnuplotIsNamedAsSuch) {
  char tmpl[] = "/tmp/scole_nopath_XXXXXX";
  const std::string empty = ::mkdtemp(tmpl);
  const std::string old = std::getenv("PATH") ? std::getenv("PATH") : "";
  ::setenv("PATH", empty.c_str(), 1);
  try {
    scole::plot::run_gnuplot(fig5().dir + "/energy.gp");
    ADD_FAILURE() << "gnuplot ran without a PATH to it";
  } catch (const scole::plot::PlotError& e) {
    EXPECT_NE(std::string(e.what()).find("gnuplot not found"), std::string::npos) << e.what();
  }
  ::setenv("PATH", old.c_str(), 1);
}

TEST(Figures, AFailingGnuplotIsReportedWithItsMessage) {
  const std::string gp = fig5().dir + "/broken.gp";
  std::ofstream(gp) << "plot 'no such file.dat'\n";
  try {
    scole::plot::run_gnuplot(gp);
    ADD_FAILURE() << "a script that plots a missing file succeeded";
  } catch (const scole::plot::PlotError& e) {
    const std::string w = e.what();
    EXPECT_NE(w.find("gnuplot failed on " + gp), std::string::npos) << w;
    EXPECT_NE(w.find("no such file.dat"), std::string::npos) << w;
  }
}

TEST(Figures, QuotesInTitlesAndPathsAreEscapedForGnuplot) {
  EXPECT_EQ(scole::plot::quoted("it's"), "'it''s'");
  EXPECT_EQ(scole::plot::quoted("a\nb"), "'a b'");
  EXPECT_EQ(scole::plot::quoted_file("<rm x"), "'./<rm x'");
}

TEST(Figures, DecimationKeepsEveryPeak) {
  std::vector<double> t, y, to, yo;
  for (int i = 0; i < 100000; ++i) {
    t.push_back(i * 1e-3);
    y.push_back(std::sin(2 * M_PI * 35 * i * 1e-3) * (i == 77777 ? 10 : 1));
  }
  scole::plot::decimate(t, y, to, yo, 4000);
  EXPECT_LE(to.size(), 4000u);
  EXPECT_EQ(*std::max_element(yo.begin(), yo.end()), y[77777]);
  EXPECT_EQ(*std::min_element(yo.begin(), yo.end()), *std::min_element(y.begin(), y.end()));
  EXPECT_TRUE(std::is_sorted(to.begin(), to.end()));
}

}  // namespace
