// recorder: writes `sample`s to CSV flight logs with the Crazyflie column names (the paper's dataset
// format), one file per flight, into <out>/<split>/. A flight ends when the seq goes back (a new run) or
// the flight id changes; files are flushed and closed on stop, so a stopped recording is a complete file.
#include <cstddef>
#include <filesystem>
#include <string>

#include <fmt/format.h>

#include "snnpilot/framework/registry.hpp"
#include "snnpilot/msg/TrainingSample.h"
#include "snnpilot/msg/convert.hpp"
#include "snnpilot/recorder/dataset.hpp"
#include "snnpilot/recorder/recorder_component_params.hpp"

namespace snnpilot::recorder {
namespace {

using namespace framework;
namespace fs = std::filesystem;

class RecorderComponent : public ComponentWith<RecorderParams, recorder_binding> {
 protected:
  void on_configure() override {
    dir_ = fs::path(p_.out) / name_of(kSplitNames, p_.split);
    fs::create_directories(dir_);
    create_subscription<msg::TrainingSample>("sample", QosProfile::Record,
                                             [this](const msg::TrainingSample& m) { on_sample(m); });
  }
  void on_deactivate() override { close_flight(); }
  void on_shutdown() override { close_flight(); }

 private:
  void on_sample(const msg::TrainingSample& m) {
    const bool new_flight = !writer_.is_open() || m.seq() < last_seq_ || m.flight_id() != flight_id_;
    if (new_flight) {
      close_flight();
      open_flight();
      flight_id_ = m.flight_id();
    }
    last_seq_ = m.seq();
    writer_.write(from_msg(m));
    if (writer_.rows() % p_.flush_every == 0) writer_.flush();
    set_status_value("rows", static_cast<double>(writer_.rows()));
  }

  void open_flight() {
    const std::string& prefix = p_.prefix;
    for (int n = 0;; ++n) {
      const std::string name = fmt::format("{}_{:03d}.csv", prefix, n);
      const fs::path p = dir_ / name;
      if (!fs::exists(p)) {
        writer_.open(p.string());
        ++flights_;
        set_status_value("flights", flights_);
        info("recording " + p.string());
        return;
      }
    }
  }

  void close_flight() {
    if (!writer_.is_open()) return;
    info("closed " + writer_.path() + " (" + std::to_string(writer_.rows()) + " rows)");
    writer_.close();
  }

  fs::path dir_;
  FlightCsvWriter writer_;
  std::uint64_t last_seq_ = 0;
  std::uint32_t flight_id_ = 0;
  double flights_ = 0;
};

}  // namespace

SNNPILOT_REGISTER_COMPONENT(RecorderComponent, "recorder",
                            "writes samples to CSV flight logs (Crazyflie column names) in <out>/<split>/");

}  // namespace snnpilot::recorder
