// Measures the engine's throughput on the paper's scene: settle a bed (or read a settled one),
// tilt it to theta and time a stretch of early flow. Prints particle-steps per second.
//
//   engine_throughput --state bed.bin --steps 9360 --threads 1
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>

#include "dem/drivers/flow.h"
#include "dem/drivers/settle.h"
#include "dem/presets.h"
#include "dem/serialization.h"

namespace {

/// Aggregate CPU jiffies from /proc/stat: the steal column and the total.
struct CpuTimes {
  double steal = 0.0;
  double total = 0.0;
};

CpuTimes read_cpu_times() {
  std::ifstream stat("/proc/stat");
  std::string label;
  stat >> label;
  CpuTimes times;
  for (int column = 0; column < 8; ++column) {
    double value = 0.0;
    stat >> value;
    times.total += value;
    if (column == 7) times.steal = value;
  }
  return times;
}

double process_cpu_seconds() {
  timespec now{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec);
}

long peak_rss_kb() {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind("VmHWM:", 0) == 0) return std::stol(line.substr(6));
  }
  return -1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"chuteflow DEM engine throughput on the paper's chute scene"};
  double box = 20.0;
  long particles = 8000;
  long steps = 9360;
  int threads = 1;
  double theta = 26.0;
  std::string state_path;
  double skin = 0.0;
  app.add_option("--box", box, "box_x = box_z, in d");
  app.add_option("--particles", particles, "flowing particles");
  app.add_option("--steps", steps, "timed flow steps");
  app.add_option("--threads", threads, "OpenMP threads");
  app.add_option("--theta", theta, "inclination, degrees");
  app.add_option("--state", state_path, "settled bed: read if present, else settle and write");
  app.add_option("--skin", skin, "Verlet skin for the timed flow (default: the scene's, 0.5)");
  CLI11_PARSE(app, argc, argv);

  try {
    const chuteflow::dem::SceneConfig scene = chuteflow::dem::paper_scene(box, particles);
    chuteflow::dem::State bed;
    std::ifstream in(state_path, std::ios::binary);
    if (!state_path.empty() && in) {
      const std::string bytes((std::istreambuf_iterator<char>(in)), {});
      bed = chuteflow::dem::deserialize(std::as_bytes(std::span(bytes.data(), bytes.size())));
    } else {
      chuteflow::dem::SettleOptions options;
      options.threads = threads;
      const auto start = std::chrono::steady_clock::now();
      auto settled = chuteflow::dem::settle(scene, options);
      const double seconds =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::printf(
          "settled: t = %.1f (%ld steps) in %.1f s, %.3g particle-steps/s, "
          "layer height %.2f, bulk phi %.4f\n",
          settled.settle_time, static_cast<long>(settled.steps), seconds,
          static_cast<double>(settled.steps) * particles / seconds, settled.layer_height,
          settled.bulk_solids_fraction);
      bed = std::move(settled.state);
      if (!state_path.empty()) {
        const auto bytes = chuteflow::dem::serialize(bed);
        std::ofstream out(state_path, std::ios::binary);
        out.write(reinterpret_cast<const char*>(bytes.data()),
                  static_cast<std::streamsize>(bytes.size()));
      }
    }
    if (skin > 0.0) bed.scene.neighbor.skin = skin;
    chuteflow::dem::FlowConfig flow;
    flow.theta_deg = theta;
    flow.duration = static_cast<double>(steps) * bed.dt;
    flow.threads = threads;
    const CpuTimes cpu_before = read_cpu_times();
    const double cpu_start = process_cpu_seconds();
    const auto start = std::chrono::steady_clock::now();
    const auto final_state = chuteflow::dem::flow(bed, flow);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double cpu_seconds = process_cpu_seconds() - cpu_start;
    const CpuTimes cpu_after = read_cpu_times();
    const double particle_steps = static_cast<double>(final_state.step) * particles;
    std::printf(
        "flow: %ld steps of %ld particles, dt = %.4g, threads %d: wall %.3f s, "
        "%.3f M particle-steps/s (wall); process CPU %.3f s, %.3f M particle-steps/s "
        "per CPU-second; host steal %.1f %%; %ld rebuilds, %zu contacts, peak RSS %ld "
        "kB\n",
        static_cast<long>(final_state.step), particles, bed.dt, threads, seconds,
        particle_steps / seconds / 1e6, cpu_seconds, particle_steps / cpu_seconds / 1e6,
        100.0 * (cpu_after.steal - cpu_before.steal) /
            std::max(1.0, cpu_after.total - cpu_before.total),
        static_cast<long>(final_state.neighbor_rebuilds), final_state.contacts.size(),
        peak_rss_kb());
  } catch (const std::exception& error) {
    std::cerr << "engine_throughput: " << error.what() << "\n";
    return 1;
  }
  return 0;
}
