// A C++ class around taskilc's C ABI, of the shape a ros2_control controller (or a vendor
// SDK's callback) wraps: configure once outside the real-time loop, activate at a trial's
// start, update() every tick with the measured state, learn between trials.
//
//   controller EXPERIMENT LOG_OUT.csv [FEEDFORWARD_IN.csv [FEEDFORWARD_OUT.csv]] < readings > torques
//
// Reads ticks "t q1..qn qdot1..qdotn" from stdin as examples/c/replay.c does, prints the
// torques, and writes what it measured as a trial log (t, q.., qdot..) that `taskilc learn`
// turns into the next trial's feedforward; with FEEDFORWARD_OUT it learns that itself
// (taskilc::learn below), as a driver does between trials.
//
// Build (from the repository's root, after `cargo build --release -p taskilc-ffi`):
//   c++ -std=c++17 -O2 -Icrates/taskilc-ffi/include examples/cpp/controller.cpp \
//       target/release/libtaskilc_ffi.a -lm -lpthread -ldl -o controller
//
// On a ROS 2 robot the nodes in ros/ (taskilc-ros-controller) run this controller and its
// learning on ros2_control's topics with no glue code: see examples/cpp/README.md.

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "taskilc.h"

namespace taskilc {

// The controller of one trial: owns the C handle, refuses what taskilc refuses with an
// exception outside the loop, and never throws or allocates inside update().
class TrialController {
 public:
  // on_configure: the experiment (a file or a built-in name) and the feedforward to apply.
  explicit TrialController(const std::string& experiment, const std::string& feedforward = "")
      : handle_(taskilc_controller_from_file(experiment.c_str()), &taskilc_controller_free) {
    if (!handle_) {
      std::string file_error = taskilc_last_error();
      handle_.reset(taskilc_controller_from_preset(experiment.c_str()));
      if (!handle_) throw std::runtime_error(file_error);
    }
    if (!feedforward.empty() &&
        taskilc_controller_load_feedforward(handle_.get(), feedforward.c_str()) != TASKILC_OK) {
      throw std::runtime_error(taskilc_controller_message(handle_.get()));
    }
    dof_ = taskilc_controller_dof(handle_.get());
  }

  // Safety limits: per-joint torque clamp (N m), feedforward clamp (N), tracking-error stop (m);
  // 0 or an empty vector for none.
  void set_limits(const std::vector<double>& torque_nm, double feedforward_n, double error_m) {
    if (!torque_nm.empty() && torque_nm.size() != dof_)
      throw std::invalid_argument("one torque limit per joint");
    const double* torque = torque_nm.empty() ? nullptr : torque_nm.data();
    if (taskilc_controller_set_limits(handle_.get(), torque, feedforward_n, error_m) != TASKILC_OK)
      throw std::invalid_argument(taskilc_controller_message(handle_.get()));
  }

  // on_activate: a new trial (clears a latched stop).
  void on_activate() noexcept { taskilc_controller_reset(handle_.get()); }

  // update: the real-time part. Returns false (and zero torques) on a refused reading or a
  // tripped stop; message() says why.
  bool update(double t, const double* q, const double* qdot, double* u) noexcept {
    return taskilc_controller_torque(handle_.get(), t, q, qdot, dof_, u) == TASKILC_OK;
  }

  const char* message() const noexcept { return taskilc_controller_message(handle_.get()); }
  std::size_t dof() const noexcept { return dof_; }
  double period_s() const noexcept { return taskilc_controller_period_s(handle_.get()); }

 private:
  std::unique_ptr<TaskilcController, decltype(&taskilc_controller_free)> handle_;
  std::size_t dof_ = 0;
};

// Between trials: the experiment's learning update from a trial's log.
inline void learn(const std::string& experiment, const std::string& log,
                  const std::string& feedforward_in, const std::string& feedforward_out) {
  const char* in = feedforward_in.empty() ? nullptr : feedforward_in.c_str();
  if (taskilc_learn(experiment.c_str(), log.c_str(), in, feedforward_out.c_str()) != TASKILC_OK)
    throw std::runtime_error(taskilc_last_error());
}

}  // namespace taskilc

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: " << argv[0] << " EXPERIMENT LOG_OUT.csv [FEEDFORWARD.csv] < readings\n";
    return 2;
  }
  try {
    taskilc::TrialController controller(argv[1], argc > 3 ? argv[3] : "");
    const std::size_t n = controller.dof();
    std::vector<double> q(n), qdot(n), u(n);
    std::ofstream log(argv[2]);
    if (!log) throw std::runtime_error(std::string(argv[2]) + ": cannot write the log");
    log << "t";
    for (std::size_t i = 1; i <= n; ++i) log << ",q" << i;
    for (std::size_t i = 1; i <= n; ++i) log << ",qdot" << i;
    log << "\n" << std::setprecision(17);
    std::cout << std::setprecision(17);
    controller.on_activate();
    std::string line;
    while (std::getline(std::cin, line)) {
      // strtod, not operator>>: a sensor's "nan" must reach the controller, which refuses it
      const char* p = line.c_str();
      char* end = nullptr;
      const double t = std::strtod(p, &end);
      if (end == p) continue;  // a blank line
      bool whole = true;
      for (auto& x : q) {
        x = std::strtod(p = end, &end);
        whole = whole && end != p;
      }
      for (auto& x : qdot) {
        x = std::strtod(p = end, &end);
        whole = whole && end != p;
      }
      if (!whole) throw std::runtime_error("a reading without 1 + 2n numbers: " + line);
      if (!controller.update(t, q.data(), qdot.data(), u.data())) {
        std::cout << "error " << controller.message() << "\n";
        continue;  // a refused reading is not logged: the robot got zero torques then
      }
      log << t;
      for (double x : q) log << "," << x;
      for (double x : qdot) log << "," << x;
      log << "\n";
      for (std::size_t i = 0; i < n; ++i) std::cout << u[i] << (i + 1 < n ? " " : "\n");
    }
    log.close();
    // between trials: learn from the log just written (the next trial's feedforward)
    if (argc > 4) taskilc::learn(argv[1], argv[2], argc > 3 ? argv[3] : "", argv[4]);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
