// Benchmark (not a test): Specula's full render against a bare-Embree baseline that traces the
// same rays (camera, shadow and mirror rays, same order and count) with trivial shading.
// Prints rays/s for both and the ratio; the target is Specula >= 80% of the baseline.
//   ./build/tests/bench/embree_baseline [SCENE.json ...]   (default: tests/bench/scenes/perf_*.json)
#include <embree3/rtcore.h>
#include <pmmintrin.h>
#include <xmmintrin.h>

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
  explicit Baseline(const SceneDesc& d) : desc(d) {
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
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
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    if (depth == 0) ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    RTCRayHit rh;
    rh.ray = {o.x, o.y, o.z, 0.0f, d.x, d.y, d.z, 0.0f, kInf, 0xffffffffu, 0, 0};
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, &ctx, &rh);
    ++rays;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return desc.background.x;
    rtcInitIntersectContext(&ctx);
    const Mesh& mesh = meshes[rh.hit.geomID];
    const Material& m = desc.materials[mesh.material];
    const auto& tri = mesh.mesh->indices[rh.hit.primID];
    const auto& pos = mesh.mesh->positions;
    const float b1 = rh.hit.u, b2 = rh.hit.v, b0 = 1.0f - b1 - b2;
    const Vec3 q0 = pos[tri[0]] * b0, q1 = pos[tri[1]] * b1, q2 = pos[tri[2]] * b2;
    const Vec3 p = q0 + q1 + q2;
    const Vec3 pErr = (abs(q0) + abs(q1) + abs(q2)) * gammaBound(7);
    const Vec3 ng = normalize(cross(pos[tri[1]] - pos[tri[0]], pos[tri[2]] - pos[tri[0]]));
    Vec3 ns = ng;
    if (!mesh.mesh->normals.empty()) {
      const auto& nr = mesh.mesh->normals;
      ns = normalize(nr[tri[0]] * b0 + nr[tri[1]] * b1 + nr[tri[2]] * b2);
      if (dot(ns, ng) < 0.0f) ns = -ns;
    }
    const bool outside = dot(d, ng) <= 0.0f;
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
        if (cosS <= 0.0f || dot(ngF, wi) <= 0.0f) continue;
        const Vec3 so = offsetRayOrigin(p, pErr, ng, toL), sd = lp - so;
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
  double seconds;
  uint64_t rays;
};

Measure runBaseline(const SceneDesc& d, int threads) {
  const Baseline b(d);
  const Camera cam(d.camera, d.image.width, d.image.height);
  std::atomic<int> nextRow{0};
  std::atomic<uint64_t> total{0};
  std::vector<float> out(size_t(d.image.width) * d.image.height);
  const auto t0 = std::chrono::steady_clock::now();
  auto work = [&] {
    _MM_SET_FLUSH_ZERO_MODE(_MM_FLUSH_ZERO_ON);
    _MM_SET_DENORMALS_ZERO_MODE(_MM_DENORMALS_ZERO_ON);
    uint64_t rays = 0;
    for (int y; (y = nextRow.fetch_add(1)) < d.image.height;) {
      for (int x = 0; x < d.image.width; ++x) {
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
  return {std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), total.load()};
}

Measure runSpecula(const SceneDesc& d, int threads) {
  const PreparedScene scene(d);
  RenderOptions opt;
  opt.threads = threads;
  Renderer r(scene, opt);
  const RenderStats st = r.run();
  return {st.seconds, st.rays};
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
  if (const char* r = std::getenv("SPECULA_BENCH_REPS")) reps = std::max(1, std::atoi(r));
  std::printf("%-22s %7s %11s %11s %10s %10s %7s %7s\n", "scene", "threads", "base rays", "specula rays",
              "base Mr/s", "spec Mr/s", "ratio", "spread");
  for (const auto& file : scenes) {
    const SceneDesc d = api::loadSceneFile(file, root);
    for (int threads : {1, 2}) {
      std::vector<double> ratios;
      std::vector<double> rb, rs;
      Measure b{}, s{};
      for (int rep = 0; rep < reps; ++rep) {  // interleaved, alternating order; medians: the machine is noisy
        if (rep & 1) {
          s = runSpecula(d, threads);
          b = runBaseline(d, threads);
        } else {
          b = runBaseline(d, threads);
          s = runSpecula(d, threads);
        }
        rb.push_back(double(b.rays) / b.seconds / 1e6);
        rs.push_back(double(s.rays) / s.seconds / 1e6);
        ratios.push_back(rs.back() / rb.back());
      }
      std::sort(ratios.begin(), ratios.end());
      // ratio: median of the per-pair ratios (each pair ran back to back); spread: its interquartile range.
      std::printf("%-22s %7d %11llu %11llu %10.2f %10.2f %6.0f%% %6.0f%%\n", file.stem().c_str(), threads,
                  static_cast<unsigned long long>(b.rays), static_cast<unsigned long long>(s.rays), median(rb),
                  median(rs), 100.0 * median(ratios),
                  100.0 * (ratios[3 * ratios.size() / 4] - ratios[ratios.size() / 4]));
      if (b.rays != s.rays) std::printf("  warning: the two traced different ray counts\n");
    }
  }
  return 0;
}
