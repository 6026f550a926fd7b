// Benchmark (not a test): Specula's full render of soft-shadow scenes (spheres, rectangles, one
// rectangular area light) against a bare-Embree program that traces the same rays with trivial
// shading (bare_whitted.h). Prints both ray counts, rays/s and Specula / baseline; the goal is
// Specula >= 80% of the baseline. docs/performance.md, "Soft shadows" under "Against bare Embree".
//   ./build/tests/bench/embree_soft_shadow_baseline [--spp N] [--reps N] [--threads N] [SCENE.json ...]
// Default scenes: tests/bench/scenes/soft_shadows_large.json and soft_glass_large.json, at 64 spp.
// SPECULA_BENCH_ONLY=0..3 runs one variant alone (for perf): 0/1 the baseline with camera rays as
// packets of 8 / one by one, 2/3 Specula with light_sampling "area" / "solid_angle".
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "api/scene_loader.h"
#include "core/render/camera.h"
#include "core/render/renderer.h"
#include "core/render/sampler.h"
#include "bare_whitted.h"

namespace {

using namespace specula;

struct Measure {
  double seconds = 0;     // wall
  double cpuSeconds = 0;  // the whole process's CPU time over the same span (blind to waiting for a core)
  uint64_t rays = 0;
  double meanRed = 0;     // the image's mean (red channel): a check that both computed the same light
};

double processCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// The baseline: rows handed out through one atomic counter, each pixel's samples at Specula's pixel
// positions (PixelSampler, the pixel centre at 1 spp) through Specula's camera.
Measure runBaseline(const SceneDesc& d, int threads, bool packets) {
  const bare::WhittedTracer tracer(d);
  const Camera cam(d.camera, d.image.width, d.image.height);
  const int w = d.image.width, h = d.image.height, spp = d.render.spp;
  std::vector<float> image(size_t(w) * h);
  std::atomic<int> nextRow{0};
  std::atomic<uint64_t> total{0};
  auto sampler = [&](int x, int y, int s) {
    return PixelSampler(d.render.sampler, d.render.seed, uint32_t(y * w + x), uint32_t(s), uint32_t(spp));
  };
  auto cameraRay = [&](int x, int y, const PixelSampler& ps) {
    const Vec2 j = spp == 1 ? Vec2(0.5f, 0.5f) : ps.pixel2D();
    return cam.generate(float(x) + j.x, float(y) + j.y);
  };
  const double c0 = processCpuSeconds();
  const auto t0 = std::chrono::steady_clock::now();
  auto work = [&] {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
    uint64_t rays = 0;
    for (int y; (y = nextRow.fetch_add(1)) < h;) {
      for (int x0 = 0; packets && x0 < w; x0 += 8) {
        const int count = std::min(8, w - x0);
        float sum[8] = {}, L[8];
        Ray r[8];
        PixelSampler ps[8];
        for (int s = 0; s < spp; ++s) {
          for (int k = 0; k < count; ++k) {
            ps[k] = sampler(x0 + k, y, s);
            r[k] = cameraRay(x0 + k, y, ps[k]);
          }
          tracer.cameraPacket(r, ps, count, L, rays);
          for (int k = 0; k < count; ++k) sum[k] += L[k];
        }
        for (int k = 0; k < count; ++k) image[size_t(y) * w + x0 + k] = sum[k] / float(spp);
      }
      for (int x = 0; !packets && x < w; ++x) {
        float sum = 0.0f;
        for (int s = 0; s < spp; ++s) {
          const PixelSampler ps = sampler(x, y, s);
          sum += tracer.camera(cameraRay(x, y, ps), ps, rays);
        }
        image[size_t(y) * w + x] = sum / float(spp);
      }
    }
    total += rays;
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  Measure m;
  m.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  m.cpuSeconds = processCpuSeconds() - c0;
  m.rays = total.load();
  double sum = 0;
  for (float v : image) sum += v;
  m.meanRed = sum / double(image.size());
  return m;
}

// Specula's renderer as the server runs it (camera packets on, the default).
Measure runSpecula(const SceneDesc& d, int threads) {
  const PreparedScene scene(d);
  RenderOptions opt;
  opt.threads = threads;
  Renderer r(scene, opt);
  const double c0 = processCpuSeconds();
  const RenderStats st = r.run();
  Measure m;
  m.cpuSeconds = processCpuSeconds() - c0;
  m.seconds = st.seconds;
  m.rays = st.rays;
  const FloatImage img = r.film().image();
  double sum = 0;
  for (size_t i = 0; i < img.rgb.size(); i += 3) sum += img.rgb[i];
  m.meanRed = sum / double(img.rgb.size() / 3);
  return m;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}
double spread(std::vector<double> v) {  // interquartile range
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[3 * v.size() / 4] - v[v.size() / 4];
}
double percentDiff(uint64_t a, uint64_t b) { return 100.0 * (double(a) - double(b)) / double(b); }

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  const fs::path root = SPECULA_SOURCE_DIR;
  int spp = 64, reps = 5;
  std::vector<int> threadCounts = {1, 2};
  std::vector<fs::path> scenes;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--spp") && i + 1 < argc) spp = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--reps") && i + 1 < argc) reps = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) threadCounts = {std::max(1, std::atoi(argv[++i]))};
    else scenes.emplace_back(argv[i]);
  }
  if (scenes.empty())
    scenes = {root / "tests/bench/scenes/soft_shadows_large.json", root / "tests/bench/scenes/soft_glass_large.json"};
  const int only = std::getenv("SPECULA_BENCH_ONLY") ? std::atoi(std::getenv("SPECULA_BENCH_ONLY")) : -1;
  const char* names[4] = {"baseline, packets", "baseline, single rays", "Specula, area", "Specula, solid_angle"};

  // Four runs per repetition in rotating order: the baseline with camera packets and with single
  // camera rays, Specula with area and with solid-angle light sampling. Each ratio is taken within
  // one repetition (runs back to back) against the baseline's faster path, then the median.
  std::printf("%d spp, %d repetitions; Mrays/s from wall time; ratio = Specula / baseline rays/s (wall, CPU)\n", spp,
              reps);
  std::printf("%-18s %3s %10s %10s %10s %7s %7s %7s %7s %6s %6s %6s %6s %6s %5s %5s\n", "scene", "thr", "base rays",
              "area rays", "solid rays", "base8", "base1", "area", "solid", "area%", "cpu%", "solid%", "cpu%",
              "sprd", "ubase", "uspec");
  for (const fs::path& file : scenes) {
    SceneDesc d = api::loadSceneFile(file, root);
    d.render.spp = spp;
    SceneDesc dArea = d, dSolid = d;
    dArea.render.lightSampling = LightSampling::Area;
    dSolid.render.lightSampling = LightSampling::SolidAngle;
    for (int threads : threadCounts) {
      std::vector<double> rate[4], cpuRate[4], util[4], areaRatio, areaCpu, solidRatio, solidCpu;
      Measure last[4];
      for (int rep = 0; rep < reps; ++rep) {
        for (int k = 0; k < 4; ++k) {
          const int v = (rep + k) % 4;
          if (only >= 0 && v != only) continue;
          const Measure m = v < 2 ? runBaseline(d, threads, v == 0) : runSpecula(v == 2 ? dArea : dSolid, threads);
          rate[v].push_back(double(m.rays) / m.seconds / 1e6);
          cpuRate[v].push_back(double(m.rays) / m.cpuSeconds / 1e6);
          util[v].push_back(m.cpuSeconds / m.seconds);  // cores kept busy
          last[v] = m;
        }
        if (only >= 0) continue;
        const double base = std::max(rate[0].back(), rate[1].back());
        const double baseCpu = std::max(cpuRate[0].back(), cpuRate[1].back());
        areaRatio.push_back(rate[2].back() / base);
        areaCpu.push_back(cpuRate[2].back() / baseCpu);
        solidRatio.push_back(rate[3].back() / base);
        solidCpu.push_back(cpuRate[3].back() / baseCpu);
      }
      if (only >= 0) {
        std::printf("%-18s %3d %s: %.2f Mrays/s (wall), %.2f (CPU), %llu rays\n", file.stem().c_str(), threads,
                    names[only], median(rate[only]), median(cpuRate[only]),
                    static_cast<unsigned long long>(last[only].rays));
        continue;
      }
      std::printf("%-18s %3d %10llu %10llu %10llu %7.2f %7.2f %7.2f %7.2f %5.0f%% %5.0f%% %5.0f%% %5.0f%% %5.0f%% "
                  "%5.2f %5.2f\n",
                  file.stem().c_str(), threads, static_cast<unsigned long long>(last[0].rays),
                  static_cast<unsigned long long>(last[2].rays), static_cast<unsigned long long>(last[3].rays),
                  median(rate[0]), median(rate[1]), median(rate[2]), median(rate[3]), 100 * median(areaRatio),
                  100 * median(areaCpu), 100 * median(solidRatio), 100 * median(solidCpu), 100 * spread(areaRatio),
                  median(util[0]), median(util[2]));
      if (threads == threadCounts.front())
        std::printf("  rays: Specula area %+.4f%%, solid_angle %+.4f%% against the baseline; "
                    "image mean (red): baseline %.6f, Specula area %.6f, solid_angle %.6f\n",
                    percentDiff(last[2].rays, last[0].rays), percentDiff(last[3].rays, last[0].rays),
                    last[0].meanRed, last[2].meanRed, last[3].meanRed);
      if (last[1].rays != last[0].rays)
        std::printf("  warning: the baseline's single-ray path traced %llu rays\n",
                    static_cast<unsigned long long>(last[1].rays));
    }
  }
  return 0;
}
