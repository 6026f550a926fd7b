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
#include <filesystem>
#include <thread>
#include <vector>

#include "api/scene_loader.h"
#include "core/math/rng.h"
#include "core/render/renderer.h"

namespace {

using namespace specula;

struct Baseline {
  RTCDevice device = rtcNewDevice(nullptr);
  RTCScene scene = rtcNewScene(device);
  std::vector<int> geomMaterial;
  const SceneDesc& desc;

  explicit Baseline(const SceneDesc& d) : desc(d) {
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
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
      if (geomMaterial.size() <= id) geomMaterial.resize(id + 1);
      geomMaterial[id] = obj.material;
    }
    rtcCommitScene(scene);
  }
  ~Baseline() {
    rtcReleaseScene(scene);
    rtcReleaseDevice(device);
  }

  // Same recursion as the Whitted integrator, for a scene of opaque diffuse/mirror triangles
  // lit by point lights: trivial shading, the same rays.
  float trace(Vec3 o, Vec3 d, int depth, float weight, uint64_t& rays) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh;
    rh.ray = {o.x, o.y, o.z, 0.0f, d.x, d.y, d.z, 0.0f, 1e30f, 0xffffffffu, 0, 0};
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, &ctx, &rh);
    ++rays;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return desc.background.x;
    const Material& m = desc.materials[geomMaterial[rh.hit.geomID]];
    const Vec3 p = o + d * rh.ray.tfar;
    Vec3 n = normalize(Vec3(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z));
    if (dot(n, d) > 0) n = -n;
    float L = 0;
    const Vec3 po = p + n * (1e-4f * (1.0f + maxComponent(abs(p))));
    if (1.0f - m.reflect > 0) {
      for (const LightDesc& ld : desc.lights) {
        const auto& pl = std::get<PointLightDesc>(ld);
        const Vec3 toL = pl.position - po;
        const float cosT = dot(n, toL);
        if (cosT <= 0) continue;
        RTCRay sr = {po.x, po.y, po.z, 0.0f, toL.x, toL.y, toL.z, 0.0f, 1.0f - 1e-4f, 0xffffffffu, 0, 0};
        rtcOccluded1(scene, &ctx, &sr);
        ++rays;
        if (sr.tfar >= 0) L += m.color.constant.x * cosT / (lengthSquared(toL) * length(toL));
      }
    }
    if (m.reflect > 0 && depth < desc.render.maxDepth && weight * m.reflect >= desc.render.minWeight)
      L += m.reflect * trace(po, d - n * (2 * dot(d, n)), depth + 1, weight * m.reflect, rays);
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
          const uint64_t h = hashKey(d.render.seed, uint64_t(y) * d.image.width + x, s, 0);
          const Ray r = cam.generate(x + toUnitFloat(h), y + toUnitFloat(mix64(h)));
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
  std::printf("%-22s %7s %12s %12s %12s %12s %7s\n", "scene", "threads", "rays", "base Mr/s", "specula Mr/s",
              "rays ratio", "speed");
  for (const auto& file : scenes) {
    const SceneDesc d = api::loadSceneFile(file, root);
    for (int threads : {1, 2}) {
      std::vector<double> tb, ts;
      Measure b{}, s{};
      for (int rep = 0; rep < 5; ++rep) {  // interleaved, medians: the machine is noisy
        b = runBaseline(d, threads);
        s = runSpecula(d, threads);
        tb.push_back(b.seconds);
        ts.push_back(s.seconds);
      }
      const double baseRate = double(b.rays) / median(tb) / 1e6, specRate = double(s.rays) / median(ts) / 1e6;
      std::printf("%-22s %7d %12llu %12.2f %12.2f %12.4f %6.0f%%\n", file.stem().c_str(), threads,
                  static_cast<unsigned long long>(s.rays), baseRate, specRate, double(s.rays) / double(b.rays),
                  100.0 * specRate / baseRate);
    }
  }
  return 0;
}
