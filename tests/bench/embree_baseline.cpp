// Benchmark (not a test): Specula's full render against a bare-Embree baseline that traces the
// same rays (camera, shadow and mirror rays, same order and count) with trivial shading.
// Prints rays/s for both and the ratio; the target is Specula >= 80% of the baseline.
//   ./build/tests/bench/embree_baseline [SCENE.json ...]   (default: tests/bench/scenes/perf_*.json)
#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <thread>
#include <vector>

#include "api/scene_loader.h"
#include "core/geometry/ray.h"
#include "core/render/sampler.h"
#include "core/shading/shading_normal.h"
#include "core/render/renderer.h"
#include "bare_packet.h"

namespace {

using namespace specula;
constexpr float kInf = std::numeric_limits<float>::infinity();

struct Baseline {
  RTCDevice device = rtcNewDevice(nullptr);
  RTCScene scene = rtcNewScene(device);
  struct Mesh {
    const TriangleMesh* mesh;
    int material;
  };
  std::vector<Mesh> meshes;  // by geomID
  const SceneDesc& desc;

  // The same BVH settings as core/embree/embree_scene.cpp (high quality, robust).
  // robust = false only for the table that shows what the robust mode costs.
  explicit Baseline(const SceneDesc& d, bool robust = true) : desc(d) {
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
    if (robust) rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
    for (const ObjectDesc& obj : d.objects) {
      const TriangleMesh& m = std::get<MeshDesc>(obj.shape).mesh;
      RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
      auto* v = static_cast<float*>(
          rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, m.positions.size()));
      for (size_t i = 0; i < m.positions.size(); ++i) {
        v[3 * i] = m.positions[i].x;
        v[3 * i + 1] = m.positions[i].y;
        v[3 * i + 2] = m.positions[i].z;
      }
      auto* idx = static_cast<unsigned*>(
          rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, m.indices.size()));
      for (size_t i = 0; i < m.indices.size(); ++i)
        for (int k = 0; k < 3; ++k) idx[3 * i + k] = m.indices[i][k];
      rtcCommitGeometry(g);
      const unsigned id = rtcAttachGeometry(scene, g);
      rtcReleaseGeometry(g);
      if (meshes.size() <= id) meshes.resize(id + 1);
      meshes[id] = {&m, obj.material};
    }
    rtcCommitScene(scene);
  }
  ~Baseline() {
    rtcReleaseScene(scene);
    rtcReleaseDevice(device);
  }

  // Same recursion, same rays as the Whitted integrator for a scene of opaque diffuse/mirror
  // triangles lit by point lights: the hit point rebuilt from barycentrics with the same error
  // bound and origin offset, the same interpolated shading normal for mirror rays and the same
  // light-facing tests, so both trace exactly the same rays (the counts are compared). Shading
  // is trivial: grey Lambert, no BRDF, no textures, no sample clamping.
  float trace(Vec3 o, Vec3 d, int depth, float weight, uint64_t& rays) const {
    RTCRayHit rh;
    specula::bench::intersectOne(scene, o, d, kInf, depth == 0, rh, rays);
    return shade(d, rh.hit.geomID, rh.hit.primID, rh.hit.u, rh.hit.v, depth, weight, rays);
  }

  // Camera rays of up to 8 pixels in one coherent rtcIntersect8 packet, then each shaded.
  void tracePacket(const Ray* r, int count, float* out, uint64_t& rays) const {
    RTCRayHit8 rh;
    specula::bench::intersectCameraPacket(scene, r, count, rh, rays);
    for (int i = 0; i < count; ++i)
      out[i] = shade(r[i].d, rh.hit.geomID[i], rh.hit.primID[i], rh.hit.u[i], rh.hit.v[i], 0, 1.0f, rays);
  }

  float shade(Vec3 d, unsigned geomID, unsigned primID, float b1, float b2, int depth, float weight,
              uint64_t& rays) const {
    if (geomID == RTC_INVALID_GEOMETRY_ID) return desc.background.x;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    const Mesh& mesh = meshes[geomID];
    const Material& m = desc.materials[mesh.material];
    const auto& tri = mesh.mesh->indices[primID];
    const auto& pos = mesh.mesh->positions;
    const float b0 = 1.0f - b1 - b2;
    const Vec3 q0 = pos[tri[0]] * b0, q1 = pos[tri[1]] * b1, q2 = pos[tri[2]] * b2;
    const Vec3 p = q0 + q1 + q2;
    const Vec3 pErr = (abs(q0) + abs(q1) + abs(q2)) * gammaBound(7);
    const Vec3 ng = normalize(cross(pos[tri[1]] - pos[tri[0]], pos[tri[2]] - pos[tri[0]]));
    Vec3 ns = ng;
    const bool outside = dot(d, ng) <= 0.0f;
    // Shadow rays of a smooth mesh start from p lifted onto the corners' tangent planes (Hanika
    // 2021) on the viewer's side, and decide alone for light below the triangle's plane, as in
    // Specula (the same rays; docs/numerics.md, "The shadow terminator").
    Vec3 sp = p, spErr = pErr;
    bool lifted = false;
    if (!mesh.mesh->normals.empty()) {
      const auto& nr = mesh.mesh->normals;
      ns = normalize(nr[tri[0]] * b0 + nr[tri[1]] * b1 + nr[tri[2]] * b2);
      if (dot(ns, ng) < 0.0f) ns = -ns;
      Vec3 lift;
      const float b[3] = {b0, b1, b2};
      for (int i = 0; i < 3; ++i) {
        Vec3 n = normalize(nr[tri[i]]);
        if (dot(n, ng) < 0.0f) n = -n;
        const float h = dot(p - pos[tri[i]], n);
        if (outside ? h < 0.0f : h > 0.0f) lift -= n * (std::max(b[i], 0.0f) * h);
      }
      if (lift != Vec3(0.0f)) {
        sp = p + lift;
        spErr = pErr + abs(lift) * gammaBound(4) + abs(sp) * gammaBound(1);
        lifted = true;
      }
    }
    const Vec3 ngF = outside ? ng : -ng, wo = -d;
    Vec3 nsF = outside ? ns : -ns;
    if (nsF != ngF) nsF = ensureValidReflection(ngF, wo, nsF);
    float L = 0;
    if (1.0f - m.reflect > 0) {
      for (const LightDesc& ld : desc.lights) {
        const Vec3 lp = std::get<PointLightDesc>(ld).position;
        const Vec3 toL = lp - p;
        const float d2 = lengthSquared(toL);
        const Vec3 wi = toL / std::sqrt(d2);
        const float cosS = dot(nsF, wi);
        if (cosS <= 0.0f || (dot(ngF, wi) <= 0.0f && !lifted)) continue;
        const Vec3 so = offsetRayOrigin(sp, spErr, ng, lp - sp), sd = lp - so;
        RTCRay sr = {so.x, so.y, so.z, 0.0f, sd.x, sd.y, sd.z, 0.0f, 1.0f - 1e-4f, 0xffffffffu, 0, 0};
        rtcOccluded1(scene, &ctx, &sr);
        ++rays;
        if (sr.tfar >= 0) L += m.color.constant.x * cosS / d2;
      }
    }
    if (m.reflect > 0 && depth < desc.render.maxDepth && weight * m.reflect >= desc.render.minWeight) {
      const Vec3 wr = reflect(wo, nsF);
      L += m.reflect * trace(offsetRayOrigin(p, pErr, ng, wr), wr, depth + 1, weight * m.reflect, rays);
    }
    return L;
  }
};

struct Measure {
  double seconds;     // wall
  uint64_t rays;
  double cpuSeconds;  // CPU time of the whole process over the same span: blind to the time this
                      // process waits for a core, so steadier than wall time on a shared machine
};

double processCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

Measure runBaseline(const SceneDesc& d, int threads, bool packets, bool robust = true) {
  const Baseline b(d, robust);
  const Camera cam(d.camera, d.image.width, d.image.height);
  std::atomic<int> nextRow{0};
  std::atomic<uint64_t> total{0};
  std::vector<float> out(size_t(d.image.width) * d.image.height);
  const double c0 = processCpuSeconds();
  const auto t0 = std::chrono::steady_clock::now();
  auto work = [&] {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
    uint64_t rays = 0;
    for (int y; (y = nextRow.fetch_add(1)) < d.image.height;) {
      for (int x0 = 0; packets && x0 < d.image.width; x0 += 8) {
        const int count = std::min(8, d.image.width - x0);
        float sum[8] = {}, L[8];
        for (int s = 0; s < d.render.spp; ++s) {
          Ray r[8];
          for (int k = 0; k < count; ++k) {
            const PixelSampler ps(d.render.sampler, d.render.seed, uint32_t(y * d.image.width + x0 + k),
                                  uint32_t(s), uint32_t(d.render.spp));
            const Vec2 j = d.render.spp == 1 ? Vec2(0.5f, 0.5f) : ps.pixel2D();
            r[k] = cam.generate(float(x0 + k) + j.x, float(y) + j.y);
          }
          b.tracePacket(r, count, L, rays);
          for (int k = 0; k < count; ++k) sum[k] += L[k];
        }
        for (int k = 0; k < count; ++k) out[size_t(y) * d.image.width + x0 + k] = sum[k] / float(d.render.spp);
      }
      for (int x = 0; !packets && x < d.image.width; ++x) {
        float sum = 0;
        for (int s = 0; s < d.render.spp; ++s) {
          // The renderer's pixel positions (so the same camera rays): centre at 1 spp.
          const PixelSampler ps(d.render.sampler, d.render.seed, uint32_t(y * d.image.width + x), uint32_t(s),
                                uint32_t(d.render.spp));
          const Vec2 j = d.render.spp == 1 ? Vec2(0.5f, 0.5f) : ps.pixel2D();
          const Ray r = cam.generate(float(x) + j.x, float(y) + j.y);
          sum += b.trace(r.o, r.d, 0, 1.0f, rays);
        }
        out[size_t(y) * d.image.width + x] = sum / float(d.render.spp);
      }
    }
    total += rays;
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < threads; ++i) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return {wall, total.load(), processCpuSeconds() - c0};
}

Measure runSpecula(const SceneDesc& d, int threads, bool packets) {
  const PreparedScene scene(d);
  RenderOptions opt;
  opt.threads = threads;
  opt.cameraPackets = packets;
  Renderer r(scene, opt);
  const double c0 = processCpuSeconds();
  const RenderStats st = r.run();
  return {st.seconds, st.rays, processCpuSeconds() - c0};
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  const fs::path root = SPECULA_SOURCE_DIR;
  std::vector<fs::path> scenes;
  for (int i = 1; i < argc; ++i) scenes.emplace_back(argv[i]);
  if (scenes.empty())
    for (const auto& e : fs::directory_iterator(root / "tests/bench/scenes"))
      if (e.path().filename().string().rfind("perf_", 0) == 0) scenes.push_back(e.path());
  std::sort(scenes.begin(), scenes.end());
  int reps = 7;
  // SPECULA_BENCH_ONLY=0..3 runs one variant alone (for profiling it with perf).
  const int only = std::getenv("SPECULA_BENCH_ONLY") ? std::atoi(std::getenv("SPECULA_BENCH_ONLY")) : -1;
  if (const char* r = std::getenv("SPECULA_BENCH_REPS")) reps = std::max(1, std::atoi(r));
  // Four runs per repetition, in rotating order: the baseline and Specula, each with camera rays
  // one by one and as coherent packets of 8. Ratios are per repetition (runs back to back) of
  // Specula's faster path to the baseline's faster path, then the median over repetitions.
  std::printf("%-22s %3s %10s %10s %8s %8s %8s %8s %6s %6s %6s %5s %5s\n", "scene", "thr", "base rays", "spec rays",
              "base1", "base8", "spec1", "spec8", "ratio", "spread", "cpu", "ubase", "uspec");
  for (const auto& file : scenes) {
    const SceneDesc d = api::loadSceneFile(file, root);
    for (int threads : {1, 2}) {
      std::vector<double> rate[4], cpu[4], util[4], ratio, cpuRatio;
      Measure m[4]{};
      for (int rep = 0; rep < reps; ++rep) {
        for (int k = 0; k < 4; ++k) {
          const int v = (rep + k) % 4;  // 0 base single, 1 base packets, 2 spec single, 3 spec packets
          if (only >= 0 && v != only) continue;
          m[v] = v < 2 ? runBaseline(d, threads, v == 1) : runSpecula(d, threads, v == 3);
          rate[v].push_back(double(m[v].rays) / m[v].seconds / 1e6);
          cpu[v].push_back(double(m[v].rays) / m[v].cpuSeconds / 1e6);
          util[v].push_back(m[v].cpuSeconds / m[v].seconds);  // cores kept busy
        }
        if (only >= 0) continue;
        ratio.push_back(std::max(rate[2].back(), rate[3].back()) / std::max(rate[0].back(), rate[1].back()));
        cpuRatio.push_back(std::max(cpu[2].back(), cpu[3].back()) / std::max(cpu[0].back(), cpu[1].back()));
      }
      if (only >= 0) {
        std::printf("%-22s %3d variant %d: %.2f Mrays/s\n", file.stem().c_str(), threads, only, median(rate[only]));
        continue;
      }
      std::vector<double> r = ratio;
      std::sort(r.begin(), r.end());
      std::printf("%-22s %3d %10llu %10llu %8.2f %8.2f %8.2f %8.2f %5.0f%% %5.0f%% %5.0f%% %5.2f %5.2f\n",
                  file.stem().c_str(),
                  threads, static_cast<unsigned long long>(m[0].rays), static_cast<unsigned long long>(m[2].rays),
                  median(rate[0]), median(rate[1]), median(rate[2]), median(rate[3]), 100.0 * median(ratio),
                  100.0 * (r[3 * r.size() / 4] - r[r.size() / 4]), 100.0 * median(cpuRatio), median(util[1]),
                  median(util[3]));
      for (int v = 1; v < 4; ++v)
        if (m[v].rays != m[0].rays) std::printf("  warning: variant %d traced %llu rays\n", v,
                                                 static_cast<unsigned long long>(m[v].rays));
    }
  }
  // What Specula's choice of RTC_SCENE_FLAG_ROBUST (watertight, tests/robustness) costs the
  // baseline itself: the same rays (Embree may then find other hits, so counts can differ a little).
  if (only < 0) {
    std::printf("\n%-22s %12s %12s %8s\n", "scene (1 thread, packets)", "robust Mr/s", "fast Mr/s", "fast/rob");
    for (const auto& file : scenes) {
      const SceneDesc d = api::loadSceneFile(file, root);
      std::vector<double> rob, fast, ratio;
      for (int rep = 0; rep < reps; ++rep) {
        for (int k = 0; k < 2; ++k) {
          const bool robust = (rep + k) % 2 == 0;
          const Measure m = runBaseline(d, 1, true, robust);
          (robust ? rob : fast).push_back(double(m.rays) / m.cpuSeconds / 1e6);
        }
        ratio.push_back(fast.back() / rob.back());
      }
      std::printf("%-22s %12.2f %12.2f %8.2f\n", file.stem().c_str(), median(rob), median(fast), median(ratio));
    }
  }
  return 0;
}
