// Figures and the results page: `scole plot DIR` draws a run's record like the paper's
// figures (gnuplot, PNG); `scole paper` runs every Sec. VII case in process and writes one
// Markdown page that puts each figure beside the paper's claim and the measured numbers.
#pragma once

#include <ostream>
#include <string>

namespace scole::report {

// Writes DIR/energy.png, effort.png, antenna_rotation.png, shuttle_torque.png (Fig. 9),
// maneuver.png (Fig. 3) and, when the record has the node displacements, timelapse.png
// (Fig. 5-6: the structure in the y0z0 plane, rigid outline dashed, deformed solid).
// Throws std::invalid_argument naming the file when the record is missing or malformed.
void plot_run(const std::string& dir);

// Runs the cases and writes OUT/paper.md with its figures. Returns the number of claims the
// measurements disagree with (0 when every finding is reproduced).
int paper(const std::string& out_dir, std::ostream& log);

}  // namespace scole::report
