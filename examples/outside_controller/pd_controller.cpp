// A controller of one's own: collocated PD on every actuator it drives, F_i = -(kp x_i + kd v_i)
// with x_i, v_i the displacement and velocity measured at the actuator's own DOF. The project
// ships no such law; this process brings it. The scenario names it as a controller of type
// "external" with the gains as keys:
//
//   [[controllers]]
//   name = "pd"
//   type = "external"
//   kp_lbf_per_ft = 0.5        kd_lbf_s_per_ft = 2.0        (translational actuators)
//   kp_ftlbf_per_rad = 50.0    kd_ftlbf_s_per_rad = 200.0   (moment actuators)
//
// and joins a run by its id (pd_controller --join RUN_ID --instance pd) or is started by the
// run through a [[launch]] command; `scole swap --run RUN_ID --to pd` then swaps it in live.
#include <stdexcept>
#include <string>
#include <vector>

#include "nodes/controller/controller_node.hpp"

namespace {

class CollocatedPd : public scole::Controller {
 public:
  CollocatedPd(const scole::DesignModel& d, const scole::ControllerSettings& law) {
    auto gain = [&](const char* key) {
      auto it = law.numbers.find(key);
      if (it == law.numbers.end() || !(it->second >= 0))
        throw std::invalid_argument(std::string("pd: key '") + key + "': expected a number >= 0");
      return it->second;
    };
    const double kp_t = gain("kp_lbf_per_ft"), kd_t = gain("kd_lbf_s_per_ft");
    const double kp_r = gain("kp_ftlbf_per_rad"), kd_r = gain("kd_ftlbf_s_per_rad");
    for (const auto& a : d.actuators) {
      Pair p;
      for (size_t i = 0; i < d.sensors.size(); ++i) {
        if (d.sensors[i].dof != a.dof) continue;
        if (d.sensors[i].kind == 0) p.x = static_cast<int>(i);
        if (d.sensors[i].kind == 1) p.v = static_cast<int>(i);
      }
      if (p.x < 0 || p.v < 0)
        throw std::invalid_argument("pd: actuator '" + a.name +
                                    "' has no collocated displacement and velocity sensor");
      const bool rotation = a.dof % 6 >= 3;
      p.kp = rotation ? kp_r : kp_t;
      p.kd = rotation ? kd_r : kd_t;
      pairs_.push_back(p);
    }
  }
  std::string name() const override { return "collocated PD (outside the tree)"; }
  Eigen::VectorXd command(long long, const Eigen::VectorXd& y) override {
    Eigen::VectorXd u(static_cast<Eigen::Index>(pairs_.size()));
    for (size_t i = 0; i < pairs_.size(); ++i)
      u(static_cast<Eigen::Index>(i)) =
          -(pairs_[i].kp * y(pairs_[i].x) + pairs_[i].kd * y(pairs_[i].v));
    return u;
  }

 private:
  struct Pair {
    int x = -1, v = -1;
    double kp = 0, kd = 0;
  };
  std::vector<Pair> pairs_;
};

}  // namespace

int main(int argc, char** argv) {
  return scole::controller_main(
      argc, argv, [](const scole::DesignModel& d, const scole::ControllerSettings& law) {
        return std::unique_ptr<scole::Controller>(std::make_unique<CollocatedPd>(d, law));
      });
}
