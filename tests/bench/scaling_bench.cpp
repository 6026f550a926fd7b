// Benchmark (docs/performance.md, "Scaling"): how render cost grows with the work. Prints tables of time against pixel
// count, samples per pixel, number of primitives (analytic spheres and generated triangles) and
// mirror depth, with scene build time and memory per primitive (Embree's, from its memory
// monitor, and our geometry arrays), and the 1 -> 2 thread speed-up.
//   scaling_bench            the full tables (a few minutes; 1e6 spheres, 1e7 triangles)
//   scaling_bench --quick    small sizes only (the smoke test, a few seconds)
//   scaling_bench --csv DIR  also write one CSV per table into DIR
// Every figure is the median of several runs (--reps N); the machine is shared, so the load
// average is printed with the tables.
#include <time.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <string>
#include <vector>

#include "core/embree/embree_device.h"
#include "core/math/rng.h"
#include "core/render/renderer.h"
#include "core/scene/prepared_scene.h"

namespace {

using namespace specula;
using Clock = std::chrono::steady_clock;

struct Options {
  bool quick = false;
  int reps = 3;
  int threads = 1;
  std::string csvDir;
};

double seconds(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

// Bytes Embree holds (BVH, build buffers it kept), from its memory monitor on the shared device.
std::atomic<int64_t> gEmbreeBytes{0};
bool onEmbreeMemory(void*, ssize_t bytes, bool) {
  gEmbreeBytes += bytes;
  return true;
}

// Bytes of our own copy of the primitives that Embree traces (shared vertex and index buffers,
// analytic shapes and their object ids).
template <class Shape>
double groupBytes(const ShapeGroup<Shape>& g) {
  return double(g.shapes.size() * sizeof(Shape) + g.ids.size() * sizeof(int));
}
double geometryBytes(const GeometrySet& g) {
  double b = groupBytes(g.areaLights);
  g.forEachGroup([&b](const auto& group) { b += groupBytes(group); });
  for (const TriangleMesh& m : g.meshes)
    b += double(m.positions.capacity() * sizeof(Vec3) + m.indices.size() * sizeof(m.indices[0]) +
                m.normals.size() * sizeof(Vec3) + m.uvs.size() * sizeof(Vec2));
  return b;
}

double processCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

std::string loadAverage() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

// A table printed to stdout and, with --csv, written to DIR/NAME.csv.
class Table {
 public:
  Table(const Options& o, std::string name, std::vector<std::string> columns)
      : o_(o), name_(std::move(name)), columns_(std::move(columns)) {
    std::printf("\n## %s\n\n|", name_.c_str());
    for (const auto& c : columns_) std::printf(" %s |", c.c_str());
    std::printf("\n|");
    for (size_t i = 0; i < columns_.size(); ++i) std::printf("---:|");
    std::printf("\n");
    if (!o_.csvDir.empty()) {
      csv_.open(o_.csvDir + "/scaling_" + name_ + ".csv");
      for (size_t i = 0; i < columns_.size(); ++i) csv_ << (i ? "," : "") << columns_[i];
      csv_ << "\n";
    }
  }
  void row(const std::vector<std::string>& cells) {
    std::printf("|");
    for (const auto& c : cells) std::printf(" %s |", c.c_str());
    std::printf("\n");
    std::fflush(stdout);
    if (csv_.is_open()) {
      for (size_t i = 0; i < cells.size(); ++i) csv_ << (i ? "," : "") << cells[i];
      csv_ << "\n";
    }
  }

 private:
  const Options& o_;
  std::string name_;
  std::vector<std::string> columns_;
  std::ofstream csv_;
};

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

SceneDesc baseScene(int w, int h, int spp) {
  SceneDesc s;
  s.image.width = w;
  s.image.height = h;
  s.render.spp = spp;
  s.render.sampler = SamplerType::Stratified;
  s.render.maxDepth = 4;
  s.render.seed = 1;
  s.camera.position = {0, 1.5f, 4.5f};
  s.camera.lookAt = {0, 0.5f, 0};
  s.camera.fovDeg = 45;
  s.background = Color(0.1f);
  Material floor;
  floor.color.constant = Color(0.6f);
  s.materials.push_back(floor);
  Material clay;
  clay.color.constant = Color(0.8f, 0.5f, 0.3f);
  s.materials.push_back(clay);
  PlaneDesc p;
  p.point = {0, 0, 0};
  p.normal = {0, 1, 0};
  s.objects.push_back({p, 0});
  s.lights.push_back(PointLightDesc{{3, 6, 4}, Color(80.0f)});
  return s;
}

// n spheres at hashed positions in a 3 x 1.2 x 3 box above the floor, radii shrinking as n^-1/3
// so the box stays about equally filled.
void addSpheres(SceneDesc& s, int n) {
  const float r = 0.5f * std::cbrt(1.0f / float(n)) * 1.2f;
  for (int i = 0; i < n; ++i) {
    const uint64_t h = hashKey(11, uint64_t(i), 0, 0);
    const Vec3 c(-1.5f + 3.0f * toUnitFloat(h), r + 1.2f * toUnitFloat(mix64(h)), -1.5f + 3.0f * toUnitFloat(mix64(h + 1)));
    s.objects.push_back({SphereDesc{c, r}, 1});
  }
}

// A generated mesh of about n triangles: a latitude-longitude sphere of radius 0.8 with a bumpy
// radius (so neighbouring triangles are not coplanar).
void addMeshSphere(SceneDesc& s, long n) {
  const int rings = std::max(2, int(std::sqrt(double(n) / 4.0)));
  const int segs = std::max(3, int(n / (2 * rings)));
  MeshDesc m;
  for (int i = 0; i <= rings; ++i) {
    const float th = kPi * float(i) / float(rings);
    for (int j = 0; j <= segs; ++j) {
      const float ph = 2.0f * kPi * float(j) / float(segs);
      const float r = 0.8f * (1.0f + 0.03f * std::sin(13.0f * th) * std::sin(17.0f * ph));
      m.mesh.positions.push_back(
          Vec3(r * std::sin(th) * std::cos(ph), 0.9f + r * std::cos(th), r * std::sin(th) * std::sin(ph)));
    }
  }
  const auto at = [&](int i, int j) { return uint32_t(i * (segs + 1) + j); };
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segs; ++j) {
      m.mesh.indices.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      m.mesh.indices.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  s.objects.push_back({std::move(m), 1});
}

struct Run {
  double buildS = 0, renderS = 0, embreeBytes = 0, geometryBytes = 0;
  uint64_t rays = 0;
};

// Builds the scene (timed, with the resident-memory growth) and renders it `reps` times.
Run measure(const SceneDesc& desc, const Options& o, int threads = 0) {
  std::vector<double> build, render;
  Run out;
  for (int rep = 0; rep < o.reps; ++rep) {
    const int64_t before = gEmbreeBytes.load();
    const auto t0 = Clock::now();
    const PreparedScene scene(desc);
    build.push_back(seconds(t0));
    if (rep == 0) {
      out.embreeBytes = double(gEmbreeBytes.load() - before);
      out.geometryBytes = geometryBytes(scene.embree().geometry());
    }
    RenderOptions ro;
    ro.threads = threads > 0 ? threads : o.threads;
    Renderer r(scene, ro);
    const RenderStats st = r.run();
    render.push_back(st.seconds);
    out.rays = st.rays;
    if (st.rays == 0 || !(st.seconds > 0)) {  // the smoke test fails on a render that did nothing
      std::fprintf(stderr, "scaling_bench: a render traced %llu rays in %g s\n",
                   static_cast<unsigned long long>(st.rays), st.seconds);
      std::exit(1);
    }
  }
  out.buildS = median(build);
  out.renderS = median(render);
  return out;
}

void pixelsTable(const Options& o) {
  Table t(o, "pixels", {"image", "pixels", "render s", "ns / pixel sample", "Mrays/s"});
  std::vector<std::pair<int, int>> sizes = {{128, 96}, {256, 192}, {512, 384}, {1024, 768}};
  if (o.quick) sizes.resize(2);
  else sizes.push_back({2048, 1536});
  for (auto [w, h] : sizes) {
    SceneDesc s = baseScene(w, h, o.quick ? 1 : 4);
    addSpheres(s, 64);
    const Run r = measure(s, o);
    const double px = double(w) * h * s.render.spp;
    t.row({std::to_string(w) + "x" + std::to_string(h), fmt("%.0f", px), fmt("%.4f", r.renderS),
           fmt("%.1f", 1e9 * r.renderS / px), fmt("%.2f", double(r.rays) / r.renderS / 1e6)});
  }
}

void sppTable(const Options& o) {
  Table t(o, "spp", {"spp", "render s", "ns / sample", "Mrays/s"});
  std::vector<int> spps = {1, 2, 4, 8, 16, 32, 64};
  if (o.quick) spps = {1, 4};
  for (int spp : spps) {
    const int w = o.quick ? 256 : 512, h = o.quick ? 192 : 384;
    SceneDesc s = baseScene(w, h, spp);
    addSpheres(s, 64);
    const Run r = measure(s, o);
    const double samples = double(w) * h * spp;
    t.row({std::to_string(spp), fmt("%.4f", r.renderS), fmt("%.1f", 1e9 * r.renderS / samples),
           fmt("%.2f", double(r.rays) / r.renderS / 1e6)});
  }
}

void primitivesTable(const Options& o, bool triangles) {
  Table t(o, triangles ? "triangles" : "spheres",
          {triangles ? "triangles" : "spheres", "build s", "Embree B / prim", "geometry B / prim", "render s",
           "ns / ray", "rays"});
  std::vector<long> counts;
  if (triangles) counts = o.quick ? std::vector<long>{1000, 10000} : std::vector<long>{1000, 10000, 100000, 1000000, 10000000};
  else counts = o.quick ? std::vector<long>{1, 100, 10000} : std::vector<long>{1, 10, 100, 1000, 10000, 100000, 1000000};
  for (long n : counts) {
    SceneDesc s = o.quick ? baseScene(320, 240, 1) : baseScene(640, 480, 4);
    long prims = n;
    if (triangles) {
      addMeshSphere(s, n);
      prims = long(std::get<MeshDesc>(s.objects.back().shape).mesh.indices.size());
    } else {
      addSpheres(s, int(n));
    }
    Options big = o;
    if (n >= 1000000) big.reps = 1;  // one build of the largest scenes is long enough to time
    const Run r = measure(s, big);
    t.row({std::to_string(prims), fmt("%.4f", r.buildS), fmt("%.0f", r.embreeBytes / double(prims)),
           fmt("%.0f", r.geometryBytes / double(prims)), fmt("%.4f", r.renderS),
           fmt("%.1f", 1e9 * r.renderS / double(r.rays)), std::to_string(r.rays)});
  }
}

// Two facing mirrors with a diffuse sphere between them: each extra bounce costs one more ray
// per pixel (and its shadow ray).
void depthTable(const Options& o) {
  Table t(o, "depth", {"max depth", "render s", "rays", "ns / ray"});
  std::vector<int> depths = {0, 1, 2, 4, 8, 16};
  if (o.quick) depths = {0, 2};
  for (int depth : depths) {
    SceneDesc s = o.quick ? baseScene(256, 192, 1) : baseScene(512, 384, 4);
    s.render.maxDepth = depth;
    s.render.minWeight = 0.0f;
    Material mirror;
    mirror.color.constant = Color(0.0f);
    mirror.reflect = 0.95f;
    s.materials.push_back(mirror);
    const int mi = int(s.materials.size()) - 1;
    s.objects.push_back({RectangleDesc{{-3, 0, -1.5f}, {6, 0, 0}, {0, 3, 0}}, mi});
    s.objects.push_back({RectangleDesc{{-3, 0, 6}, {0, 3, 0}, {6, 0, 0}}, mi});
    s.objects.push_back({SphereDesc{{0, 0.6f, 0.5f}, 0.6f}, 1});
    s.camera.position = {0.3f, 1.2f, 5.5f};
    s.camera.lookAt = {0, 0.8f, -1.5f};
    const Run r = measure(s, o);
    t.row({std::to_string(depth), fmt("%.4f", r.renderS), std::to_string(r.rays),
           fmt("%.1f", 1e9 * r.renderS / double(r.rays))});
  }
}

// 1 against 2 render threads, interleaved, on the same scene: the tile scheduler's speed-up.
void threadsTable(const Options& o) {
  // cores used = process CPU time / wall time during the 2-thread render: 2.0 when both cores were
  // ours throughout; less when other processes had them (the speed-up is then capped by it).
  Table t(o, "threads", {"scene", "1 thread s", "2 threads s", "speed-up", "cores used (2 threads)"});
  struct Case { const char* name; std::function<SceneDesc()> make; };
  const std::vector<Case> cases = {
      {"64 spheres 512x384 4spp", [] { SceneDesc s = baseScene(512, 384, 4); addSpheres(s, 64); return s; }},
      {"100k triangles 512x384 4spp", [] { SceneDesc s = baseScene(512, 384, 4); addMeshSphere(s, 100000); return s; }},
  };
  for (const Case& c : cases) {
    const SceneDesc s = c.make();
    const PreparedScene scene(s);
    std::vector<double> one, two, ratio, cores;
    for (int rep = 0; rep < std::max(3, o.reps); ++rep) {
      for (int k = 0; k < 2; ++k) {
        const int threads = (rep + k) % 2 + 1;
        RenderOptions ro;
        ro.threads = threads;
        Renderer r(scene, ro);
        const double c0 = processCpuSeconds();
        const double wall = r.run().seconds;
        (threads == 1 ? one : two).push_back(wall);
        if (threads == 2) cores.push_back((processCpuSeconds() - c0) / wall);
      }
      ratio.push_back(one.back() / two.back());
    }
    t.row({c.name, fmt("%.4f", median(one)), fmt("%.4f", median(two)), fmt("%.2f", median(ratio)),
           fmt("%.2f", median(cores))});
  }
}

// Camera rays one by one against coherent packets of 8, interleaved: which path is faster per case.
void packetsTable(const Options& o) {
  Table t(o, "camera_packets", {"scene", "single s", "packets s", "speed-up"});
  struct Case { const char* name; std::function<SceneDesc()> make; };
  const std::vector<Case> cases = {
      {"64 spheres 512x384 1spp", [] { SceneDesc s = baseScene(512, 384, 1); addSpheres(s, 64); return s; }},
      {"10k spheres 512x384 1spp", [] { SceneDesc s = baseScene(512, 384, 1); addSpheres(s, 10000); return s; }},
      {"100k triangles 512x384 1spp", [] { SceneDesc s = baseScene(512, 384, 1); addMeshSphere(s, 100000); return s; }},
      {"1M triangles 512x384 1spp", [] { SceneDesc s = baseScene(512, 384, 1); addMeshSphere(s, 1000000); return s; }},
  };
  for (size_t ci = 0; ci < (o.quick ? 1 : cases.size()); ++ci) {
    const PreparedScene scene(cases[ci].make());
    std::vector<double> single, packets, ratio;
    for (int rep = 0; rep < std::max(3, o.reps); ++rep) {
      for (int k = 0; k < 2; ++k) {
        const bool usePackets = (rep + k) % 2 == 1;
        RenderOptions ro;
        ro.threads = o.threads;
        ro.cameraPackets = usePackets;
        Renderer r(scene, ro);
        (usePackets ? packets : single).push_back(r.run().seconds);
      }
      ratio.push_back(single.back() / packets.back());
    }
    t.row({cases[ci].name, fmt("%.4f", median(single)), fmt("%.4f", median(packets)), fmt("%.2f", median(ratio))});
  }
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--quick")) {
      o.quick = true;
      o.reps = 1;
    } else if (!std::strcmp(argv[i], "--reps") && i + 1 < argc) {
      o.reps = std::max(1, std::atoi(argv[++i]));
    } else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc) {
      o.threads = std::max(1, std::atoi(argv[++i]));
    } else if (!std::strcmp(argv[i], "--csv") && i + 1 < argc) {
      o.csvDir = argv[++i];
    } else {
      std::fprintf(stderr, "usage: scaling_bench [--quick] [--reps N] [--threads N] [--csv DIR]\n");
      return 2;
    }
  }
  rtcSetDeviceMemoryMonitorFunction(EmbreeDevice::shared().get(), onEmbreeMemory, nullptr);
  const auto t0 = Clock::now();
  std::printf("# Specula scaling (%s, %d render thread(s) unless stated, median of %d)\nload average before: %s\n",
              o.quick ? "quick" : "full", o.threads, o.reps, loadAverage().c_str());
  pixelsTable(o);
  sppTable(o);
  primitivesTable(o, false);
  primitivesTable(o, true);
  depthTable(o);
  packetsTable(o);
  threadsTable(o);
  std::printf("\nload average after: %s; total %.1f s\n", loadAverage().c_str(), seconds(t0));
  return 0;
}
