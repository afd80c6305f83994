// Avatar render time per frame: both shipped rigs at 640x480 and 1280x720,
// against a baseline of clear + readback only (an empty rig) in the same
// run; median and p99 per frame as counters. Runs itself twice in child
// processes, pinned to 1 core (llvmpipe rasterising on the calling thread)
// and to 2 cores (2 llvmpipe threads), because llvmpipe reads its thread
// count once per process.
//
// Run: build/bench/bench_render [--benchmark_filter=...]
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "avatar/renderer.hpp"
#include "avatar/rig.hpp"
#include "common/pinned_runs.hpp"
#include "common/stats.hpp"

namespace {

using toonface::avatar::Renderer;
using toonface::avatar::RenderSettings;
using toonface::avatar::RigParams;

int g_cores = 1;

// Renderers live across benchmark repetitions (creating a context is slow).
Renderer& renderer_for(const std::string& rig_name, int width, int height) {
  static std::map<std::string, std::unique_ptr<Renderer>> cache;
  const std::string key = rig_name + std::to_string(width) + "x" + std::to_string(height);
  auto& slot = cache[key];
  if (!slot) {
    RenderSettings settings;
    settings.antialias = !rig_name.ends_with("_noaa");
    settings.width_px = width;
    settings.height_px = height;
    toonface::avatar::Rig rig;  // "empty": no parts, just clear + readback
    if (rig_name != "empty") {
      // "premium_kid": the built VDFES model beside the 2.5D rigs.
      const std::string path =
          rig_name == "premium_kid"
              ? (std::filesystem::path(toonface::avatar::builtin_rig_path("kid")).parent_path() /
                 "premium_kid.vdfes")
                    .string()
              : toonface::avatar::builtin_rig_path(rig_name.substr(0, rig_name.find('_')));
      auto loaded = toonface::avatar::load_rig(path);
      if (!loaded.ok()) {
        std::fprintf(stderr, "%s\n", loaded.error().message.c_str());
        std::exit(1);
      }
      rig = std::move(loaded).value();
    } else {
      rig.params.resize(toonface::avatar::kStandardParamCount);
    }
    auto created = Renderer::create(settings, std::move(rig));
    if (!created.ok()) {
      std::fprintf(stderr, "%s\n", created.error().message.c_str());
      std::exit(1);
    }
    slot = std::move(created).value();
  }
  return *slot;
}

void BM_Render(benchmark::State& state, const std::string& rig_name) {
  const int width = static_cast<int>(state.range(0));
  const int height = static_cast<int>(state.range(1));
  Renderer& renderer = renderer_for(rig_name, width, height);
  std::vector<double> ms;
  std::uint64_t frame = 0;
  for (auto _ : state) {
    // A moving, talking head, so every frame re-poses every part.
    RigParams p;
    const double t = static_cast<double>(frame++) / 30.0;
    p.yaw_deg = 25 * std::sin(t * 1.3);
    p.pitch_deg = 12 * std::sin(t * 0.9);
    p.roll_deg = 8 * std::sin(t * 0.7);
    p.mouth_open = 0.5 + 0.5 * std::sin(t * 5);
    p.smile = 0.5 + 0.5 * std::sin(t * 0.5);
    p.eye_open_left = p.eye_open_right = frame % 90 < 4 ? 0.1 : 1.0;
    p.gaze_x = std::sin(t);
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(renderer.render(p).data);
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  state.counters["median_ms"] = toonface::median(ms);
  state.counters["p99_ms"] = toonface::percentile(ms, 0.99);
  state.counters["triangles"] = static_cast<double>(renderer.last_triangle_count());
  state.SetLabel(std::to_string(g_cores) + (g_cores == 1 ? " core" : " cores"));
}

void sizes(benchmark::internal::Benchmark* b) {
  b->Args({640, 480})->Args({1280, 720})->Unit(benchmark::kMillisecond)->MinTime(1.0);
}

BENCHMARK_CAPTURE(BM_Render, clear_readback, std::string("empty"))->Apply(sizes);
BENCHMARK_CAPTURE(BM_Render, kid, std::string("kid"))->Apply(sizes);
BENCHMARK_CAPTURE(BM_Render, cat, std::string("cat"))->Apply(sizes);
// The premium rig (docs/vdfes.md): goal median <= 2x the kid's, p99 <= 12 ms at 640x480, 1 core.
BENCHMARK_CAPTURE(BM_Render, premium_kid, std::string("premium_kid"))->Apply(sizes);
// The same without antialiasing, to show what the coverage costs.
BENCHMARK_CAPTURE(BM_Render, kid_no_aa, std::string("kid_noaa"))->Apply(sizes);

}  // namespace

int main(int argc, char** argv) {
  return toonface::run_pinned([&](int cores) {
    setenv("LP_NUM_THREADS", cores == 1 ? "0" : "2", 1);
    g_cores = cores;
    std::printf("=== pinned to %d core(s), LP_NUM_THREADS=%s\n", cores,
                std::getenv("LP_NUM_THREADS"));
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
  });
}
