// Benchmark (not a test): wall time against error for every sampler x light-sampling strategy x
// spp, and for adaptive sampling, on three scenes in tests/bench/scenes/:
//   area_plane    an unoccluded rectangular light over a diffuse plane; the reference is the closed
//                 form (Lambert's polygon irradiance, rho/pi E) per pixel, in double: at the pixel
//                 centre for spp = 1 (which samples the centre) and the pixel-box average (8x8
//                 Gauss-Legendre) for spp > 1 and adaptive;
//   soft_shadows  spheres on a floor under a rectangular light; the reference is a high-spp render
//                 (sobol + solid angle, two independent halves with their own seeds, so the
//                 reference's own error is measured too), cached as a float EXR;
//   glass_mirror  a Fresnel glass sphere, a mirror and a diffuse sphere under an area light, the
//                 same kind of reference.
// Error: relative RMSE of luminance, sqrt(mean (L - Lref)^2) / mean(Lref). Time: wall time of
// Renderer construction + run() (scene preparation reported separately), the median of `reps`
// runs interleaved over all configurations in one process. Efficiency: 1 / (relRMSE^2 x time).
// Also: each opaque scene normally and after PreparedScene::assumeAllFeatures() (time ratio and
// whether the image is bit-identical).
//
// Writes a CSV (default docs/bench/speed_vs_error.csv) and prints a summary table per scene: the
// time each configuration needs to reach 5%, 2% and 1% relative RMSE, interpolated in log-log.
// Plot it with tests/bench/plot_speed_vs_error.py.
//
// Run: ./build-bench/tests/bench/speed_vs_error [--scenes a,b] [--csv FILE] [--ref-dir DIR]
//        [--reps N] [--threads N] [--max-spp N] [--ref-spp N] [--adaptive-cap N] [--targets LIST]
//        [--no-adaptive] [--no-adaptive-area] [--rebuild-reference] [--samplers LIST] [--estimators LIST]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "api/scene_loader.h"
#include "core/image/image_io.h"
#include "core/render/renderer.h"
#include "core/scene/prepared_scene.h"

namespace fs = std::filesystem;
using specula::Color;
using specula::FloatImage;
using specula::DirectEstimator;
using specula::LightSampling;
using specula::SamplerType;
using specula::SceneDesc;

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
// CPU time of the whole process (all threads): less sensitive than wall time to other load.
double processCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// ---------------------------------------------------------------------------------------------
// Options

// The direct-light estimators by their scene-format names, and what the tables add to a label.
struct EstimatorName {
  const char* name;
  DirectEstimator estimator;
  const char* label;
};
constexpr EstimatorName kEstimators[] = {{"sampled", DirectEstimator::Sampled, ""},
                                         {"control_variate", DirectEstimator::ControlVariate, " cv"},
                                         {"ratio", DirectEstimator::Ratio, " ratio"}};

struct Options {
  std::vector<std::string> scenes{"area_plane", "soft_shadows", "glass_mirror"};
  fs::path csv = fs::path(SPECULA_SOURCE_DIR) / "docs/bench/speed_vs_error.csv";
  fs::path refDir = fs::path(SPECULA_SOURCE_DIR) / "docs/bench/reference";
  fs::path sceneDir = fs::path(SPECULA_SOURCE_DIR) / "tests/bench/scenes";
  int reps = 3;
  int threads = 2;
  int maxSpp = 256;
  int refSpp = 16384;
  int adaptiveCap = 1024;
  std::vector<float> targets{0.2f, 0.1f, 0.05f, 0.03f, 0.02f, 0.014f, 0.01f};
  bool adaptive = true;
  bool adaptiveArea = true;  // adaptive with area light sampling too (--no-adaptive-area: solid angle only)
  bool rebuildReference = false;
  // The direct-light estimators measured (--estimators sampled,control_variate,ratio).
  std::vector<DirectEstimator> estimators{DirectEstimator::Sampled, DirectEstimator::ControlVariate,
                                          DirectEstimator::Ratio};
  // The bias measurement (--bias-seeds S [--bias-spp N]): 0 seeds, none (measureBias).
  int biasSeeds = 0;
  int biasSpp = 256;
  // The samplers measured (--samplers random,stratified,sobol).
  std::vector<SamplerType> samplers{SamplerType::Random, SamplerType::Stratified, SamplerType::Sobol};
};

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

[[noreturn]] void usage(const char* msg) {
  std::fprintf(stderr,
               "speed_vs_error: %s\nusage: speed_vs_error [--scenes area_plane,soft_shadows,glass_mirror] "
               "[--csv FILE] [--ref-dir DIR] [--reps N] [--threads N] [--max-spp N] [--ref-spp N] "
               "[--adaptive-cap N] [--targets 0.2,0.1,...] [--no-adaptive] [--no-adaptive-area] [--rebuild-reference] "
               "[--samplers random,stratified,sobol] [--estimators sampled,control_variate,ratio] [--bias-seeds S] [--bias-spp N]\n",
               msg);
  std::exit(2);
}

Options parseArgs(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(("missing value after " + a).c_str());
      return argv[++i];
    };
    auto number = [&]() {
      const std::string v = value();
      char* end = nullptr;
      const long n = std::strtol(v.c_str(), &end, 10);
      if (*end || n < 1) usage(("bad number for " + a + ": " + v).c_str());
      return int(n);
    };
    if (a == "--scenes") o.scenes = splitList(value());
    else if (a == "--csv") o.csv = value();
    else if (a == "--ref-dir") o.refDir = value();
    else if (a == "--reps") o.reps = number();
    else if (a == "--threads") o.threads = number();
    else if (a == "--max-spp") o.maxSpp = number();
    else if (a == "--ref-spp") o.refSpp = std::max(2, number());
    else if (a == "--adaptive-cap") o.adaptiveCap = number();
    else if (a == "--targets") {
      o.targets.clear();
      for (const std::string& t : splitList(value())) o.targets.push_back(std::stof(t));
    } else if (a == "--no-adaptive") o.adaptive = false;
    else if (a == "--no-adaptive-area") o.adaptiveArea = false;
    else if (a == "--rebuild-reference") o.rebuildReference = true;
    else if (a == "--bias-seeds") o.biasSeeds = std::stoi(value());
    else if (a == "--bias-spp") o.biasSpp = std::stoi(value());
    else if (a == "--samplers") {
      o.samplers.clear();
      for (const std::string& e : splitList(value())) {
        if (e == "random") o.samplers.push_back(SamplerType::Random);
        else if (e == "stratified") o.samplers.push_back(SamplerType::Stratified);
        else if (e == "sobol") o.samplers.push_back(SamplerType::Sobol);
        else usage(("unknown sampler " + e).c_str());
      }
    } else if (a == "--estimators") {
      o.estimators.clear();
      for (const std::string& e : splitList(value())) {
        const auto known = std::find_if(std::begin(kEstimators), std::end(kEstimators),
                                        [&](const EstimatorName& n) { return e == n.name; });
        if (known == std::end(kEstimators)) usage(("unknown estimator " + e).c_str());
        o.estimators.push_back(known->estimator);
      }
    }
    else if (a == "--help" || a == "-h") usage("help");
    else usage(("unknown argument " + a).c_str());
  }
  return o;
}

// ---------------------------------------------------------------------------------------------
// Images

std::vector<double> luminanceOf(const FloatImage& img) {
  std::vector<double> lum(size_t(img.width) * img.height);
  for (size_t i = 0; i < lum.size(); ++i)
    lum[i] = 0.2126 * img.rgb[3 * i] + 0.7152 * img.rgb[3 * i + 1] + 0.0722 * img.rgb[3 * i + 2];
  return lum;
}

double relRmse(const std::vector<double>& lum, const std::vector<double>& ref) {
  double se = 0, sum = 0;
  for (size_t i = 0; i < ref.size(); ++i) {
    se += (lum[i] - ref[i]) * (lum[i] - ref[i]);
    sum += ref[i];
  }
  return std::sqrt(se / double(ref.size())) / (sum / double(ref.size()));
}

double meanOf(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / double(v.size());
}

// Reference images: full-float EXR (through the image I/O module), written whole or not at all.
void writeExrFloat(const fs::path& path, const FloatImage& img) {
  const std::vector<unsigned char> bytes = specula::encodeExr(img, specula::ExrPixels::Float);
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    if (!f) throw std::runtime_error("cannot write " + tmp.string());
  }
  fs::rename(tmp, path);
}

std::optional<FloatImage> readExrFloat(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) return std::nullopt;
  try {
    return specula::decodeImageFile(path.string());
  } catch (const std::runtime_error& e) {
    std::fprintf(stderr, "speed_vs_error: ignoring the reference %s: %s\n", path.string().c_str(), e.what());
    return std::nullopt;
  }
}

// ---------------------------------------------------------------------------------------------
// Rendering

struct RenderResult {
  FloatImage image;
  specula::RenderStats stats;
  double seconds = 0;       // wall: Renderer construction + run()
  double cpuSeconds = 0;    // process CPU time over the same span
  double buildSeconds = 0;  // PreparedScene construction (Embree build)
};

RenderResult render(const SceneDesc& desc, int threads, bool assumeAllFeatures = false) {
  RenderResult r;
  const auto t0 = Clock::now();
  specula::PreparedScene scene(desc);
  if (assumeAllFeatures) scene.assumeAllFeatures();
  r.buildSeconds = since(t0);
  const auto t1 = Clock::now();
  const double c1 = processCpuSeconds();
  specula::RenderOptions opt;
  opt.threads = threads;
  specula::Renderer renderer(scene, opt);
  r.stats = renderer.run();
  r.seconds = since(t1);
  r.cpuSeconds = processCpuSeconds() - c1;
  r.image = renderer.film().image();
  return r;
}

// ---------------------------------------------------------------------------------------------
// Closed form for area_plane: Lambert polygon irradiance on the plane y = 0 (normal +y).

struct D3 { double x, y, z; };
D3 operator-(D3 a, D3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
D3 operator+(D3 a, D3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
D3 operator*(D3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
double dot(D3 a, D3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
D3 cross(D3 a, D3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
D3 normalize(D3 a) { return a * (1.0 / std::sqrt(dot(a, a))); }
D3 toD3(specula::Vec3 v) { return {v.x, v.y, v.z}; }

// E at x with normal n from a uniform polygon of radiance L: (L/2) sum_i angle_i n . unit(r_i x r_i+1).
double polygonIrradiance(D3 x, D3 n, const std::vector<D3>& poly, double L) {
  double sum = 0;
  for (size_t i = 0; i < poly.size(); ++i) {
    const D3 a = normalize(poly[i] - x), b = normalize(poly[(i + 1) % poly.size()] - x);
    const D3 c = cross(a, b);
    const double s = std::sqrt(dot(c, c));
    if (s <= 0) continue;
    sum += std::atan2(s, dot(a, b)) * dot(n, c) / s;
  }
  return 0.5 * L * std::fabs(sum);
}

// The camera of core/render/camera.cpp, in double.
struct CameraD {
  D3 o, f, r, u;
  double halfW, halfH;
  int w, h;
  CameraD(const specula::CameraDesc& c, int width, int height) : w(width), h(height) {
    o = toD3(c.position);
    f = normalize(toD3(c.lookAt) - o);
    r = normalize(cross(f, toD3(c.up)));
    u = cross(r, f);
    const double t = std::tan(0.5 * double(c.fovDeg) * M_PI / 180.0), aspect = double(w) / double(h);
    if (c.fovAxis == specula::FovAxis::Vertical) { halfH = t; halfW = t * aspect; }
    else { halfW = t; halfH = t / aspect; }
  }
  D3 dir(double px, double py) const {
    const double sx = (2.0 * px / w - 1.0) * halfW, sy = (1.0 - 2.0 * py / h) * halfH;
    return normalize(f + r * sx + u * sy);
  }
};

// Per-pixel luminance of the closed form: at the pixel centre (box = false) or the pixel-box
// average by 8x8 Gauss-Legendre (box = true). Requires: one plane y = 0 with a constant grey-ish
// albedo, one area light fully above it and unoccluded, max_depth irrelevant.
std::vector<double> closedFormAreaPlane(const SceneDesc& desc, bool box) {
  const auto& plane = std::get<specula::PlaneDesc>(desc.objects.at(0).shape);
  const auto& light = std::get<specula::AreaLightDesc>(desc.lights.at(0));
  // Positions in a loaded SceneDesc are relative to the camera (docs/numerics.md): the plane is
  // y = h there, h its point's y.
  if (plane.normal.x != 0 || plane.normal.z != 0 || plane.normal.y <= 0)
    throw std::runtime_error("area_plane: the closed form expects a plane with normal +y");
  const double h = plane.point.y;
  const Color rho = desc.materials.at(size_t(desc.objects[0].material)).color.constant;
  const std::vector<D3> poly{toD3(light.corner), toD3(light.corner + light.edgeU),
                             toD3(light.corner + light.edgeU + light.edgeV), toD3(light.corner + light.edgeV)};
  const double Lrad = specula::luminance(light.radiance), rhoLum = specula::luminance(rho);
  const CameraD cam(desc.camera, desc.image.width, desc.image.height);
  // 8-point Gauss-Legendre on [0, 1].
  static const double gx[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290, -0.1834346424956498,
                               0.1834346424956498,  0.5255324099163290,  0.7966664774136267,  0.9602898564975363};
  static const double gw[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873, 0.3626837833783620,
                               0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
  auto radianceAt = [&](double px, double py) {
    const D3 d = cam.dir(px, py);
    if ((h - cam.o.y) * d.y <= 0) return double(specula::luminance(desc.background));
    const D3 x = cam.o + d * ((h - cam.o.y) / d.y);
    return rhoLum / M_PI * polygonIrradiance(x, {0, 1, 0}, poly, Lrad);
  };
  std::vector<double> lum(size_t(cam.w) * cam.h);
  for (int y = 0; y < cam.h; ++y)
    for (int x = 0; x < cam.w; ++x) {
      double v = 0;
      if (!box) {
        v = radianceAt(x + 0.5, y + 0.5);
      } else {
        for (int i = 0; i < 8; ++i)
          for (int j = 0; j < 8; ++j)
            v += 0.25 * gw[i] * gw[j] * radianceAt(x + 0.5 + 0.5 * gx[i], y + 0.5 + 0.5 * gx[j]);
      }
      lum[size_t(y) * cam.w + x] = v;
    }
  return lum;
}

// ---------------------------------------------------------------------------------------------
// Scenes and references

uint64_t fnv1a(const std::string& s, uint64_t h = 1469598103934665603ULL) {
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ULL;
  return h;
}

struct BenchScene {
  std::string name;
  SceneDesc desc;
  std::vector<double> refBox;     // pixel-box reference (spp > 1; adaptive)
  std::vector<double> refCentre;  // pixel-centre reference (spp = 1); empty: use refBox
  std::string refKind;
  double refRelError = 0;  // the reference's own relative RMSE (estimated), 0 for a closed form
  bool opaque = true;
};

const char* samplerName(SamplerType s) {
  return s == SamplerType::Random ? "random" : s == SamplerType::Stratified ? "stratified" : "sobol";
}
const char* lightName(LightSampling l) { return l == LightSampling::SolidAngle ? "solid_angle" : "area"; }
const EstimatorName& estimatorEntry(DirectEstimator e) {
  for (const EstimatorName& n : kEstimators)
    if (n.estimator == e) return n;
  return kEstimators[0];  // every estimator is listed
}
const char* estimatorName(DirectEstimator e) { return estimatorEntry(e).name; }

// The high-spp reference: two independent halves (seeds 1001 and 1002, never used by the
// measured renders), averaged; rel RMSE of the average ~ rms(A - B) / 2 / mean.
// The 512x384 scene's reference takes 4096 spp (its own error ~0.1%, far below the 1% the bench
// measures to; 16384 would take 20 minutes on two cores); the others o.refSpp.
int referenceSpp(const std::string& scene, const Options& o) {
  return scene == "soft_shadows_large" ? std::min(o.refSpp, 4096) : o.refSpp;
}

void renderReference(BenchScene& s, const fs::path& sceneFile, const Options& o) {
  const int refSpp = referenceSpp(s.name, o);
  std::ifstream in(sceneFile, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  const std::string key = "speed_vs_error reference v1; sobol solid_angle; spp " + std::to_string(refSpp) +
                          " as two halves seeds 1001 1002; scene fnv1a " + std::to_string(fnv1a(text.str()));
  fs::create_directories(o.refDir);
  const fs::path exr = o.refDir / (s.name + ".exr"), meta = o.refDir / (s.name + ".txt");
  if (!o.rebuildReference && fs::exists(exr) && fs::exists(meta)) {
    std::ifstream m(meta);
    std::string storedKey;
    double err = -1;
    std::getline(m, storedKey);
    m >> err;
    if (storedKey == key && err >= 0) {
      if (auto img = readExrFloat(exr); img && img->width == s.desc.image.width && img->height == s.desc.image.height) {
        s.refBox = luminanceOf(*img);
        s.refRelError = err;
        s.refKind = "render, " + std::to_string(refSpp) + " spp sobol + solid angle (cached " + exr.string() + ")";
        return;
      }
    }
  }
  std::fprintf(stderr, "[%s] rendering the reference: %d spp in two halves ...\n", s.name.c_str(), refSpp);
  SceneDesc d = s.desc;
  d.render.sampler = SamplerType::Sobol;
  d.render.lightSampling = LightSampling::SolidAngle;
  d.render.spp = refSpp / 2;
  d.render.targetError.reset();
  d.render.seed = 1001;
  const RenderResult a = render(d, o.threads);
  d.render.seed = 1002;
  const RenderResult b = render(d, o.threads);
  FloatImage avg(a.image.width, a.image.height);
  for (size_t i = 0; i < avg.rgb.size(); ++i) avg.rgb[i] = 0.5f * (a.image.rgb[i] + b.image.rgb[i]);
  const std::vector<double> la = luminanceOf(a.image), lb = luminanceOf(b.image);
  s.refBox = luminanceOf(avg);
  s.refRelError = 0.5 * relRmse(la, lb) * meanOf(lb) / meanOf(s.refBox);
  std::fprintf(stderr, "[%s] reference done in %.1f s, its own rel RMSE ~ %.5f\n", s.name.c_str(),
               a.seconds + b.seconds, s.refRelError);
  writeExrFloat(exr, avg);
  std::ofstream m(meta);
  m << key << "\n" << s.refRelError << "\n";
  s.refKind = "render, " + std::to_string(refSpp) + " spp sobol + solid angle (" + exr.string() + ")";
}

BenchScene loadScene(const std::string& name, const Options& o) {
  BenchScene s;
  s.name = name;
  const fs::path file = o.sceneDir / (name + ".json");
  s.desc = specula::api::loadSceneFile(file, std::nullopt);
  for (const auto& m : s.desc.materials)
    if (m.transmit > 0) s.opaque = false;
  if (name == "area_plane") {
    s.refBox = closedFormAreaPlane(s.desc, true);
    s.refCentre = closedFormAreaPlane(s.desc, false);
    s.refKind = "closed form (Lambert polygon irradiance, double): pixel centre for spp 1, 8x8 Gauss-Legendre pixel box otherwise";
  } else {
    renderReference(s, file, o);
  }
  return s;
}

// ---------------------------------------------------------------------------------------------
// Measurements

struct Config {
  std::string mode;  // fixed | adaptive | features_normal | features_all
  SamplerType sampler;
  LightSampling light;
  int spp;
  std::optional<float> target;
  DirectEstimator estimator = DirectEstimator::Sampled;
};

struct Measurement {
  explicit Measurement(Config c) : config(std::move(c)) {}
  Config config;
  std::vector<double> times, builds, cpus;
  double relRmse = 0, estRelError = -1, meanLum = 0;
  int64_t samples = 0;
  uint64_t rays = 0;
  std::vector<float> firstImage;  // to check the reps are identical
  bool repsIdentical = true;
  double median() const {
    std::vector<double> t = times;
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
  }
  static double medianOf(std::vector<double> t) {
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
  }
  double medianBuild() const { return medianOf(builds); }
  double medianCpu() const { return medianOf(cpus); }
  std::string label() const {
    const std::string base = std::string(samplerName(config.sampler)) + " " + lightName(config.light) +
                             estimatorEntry(config.estimator).label;
    return config.mode == "adaptive" ? "adaptive " + base : base;
  }
};

void measure(Measurement& m, const BenchScene& s, int threads) {
  SceneDesc d = s.desc;
  d.render.sampler = m.config.sampler;
  d.render.lightSampling = m.config.light;
  d.render.directEstimator = m.config.estimator;
  d.render.spp = m.config.spp;
  d.render.seed = 0;
  d.render.targetError = m.config.target;
  const RenderResult r = render(d, threads, m.config.mode == "features_all");
  m.times.push_back(r.seconds);
  m.builds.push_back(r.buildSeconds);
  m.cpus.push_back(r.cpuSeconds);
  if (m.firstImage.empty()) {
    m.firstImage = r.image.rgb;
    const std::vector<double> lum = luminanceOf(r.image);
    const bool centre = m.config.spp == 1 && !s.refCentre.empty();
    m.relRmse = relRmse(lum, centre ? s.refCentre : s.refBox);
    m.meanLum = meanOf(lum);
    m.samples = r.stats.samples;
    m.rays = r.stats.rays;
    m.estRelError = r.stats.estimatedRelError;
  } else if (r.image.rgb != m.firstImage) {
    m.repsIdentical = false;
  }
}

// An estimator's bias at `spp` (sobol): renders with seeds 1..S (the measured renders use seed 0, the
// reference 1001 and 1002), averaged. Per pixel the average differs from the reference by the bias,
// the average's own noise and the reference's; the average's noise is estimated from the spread of
// the seeds (variance / S), the reference's from its halves, so bias^2 ~ mse - noise^2 - ref^2 (all
// relative to the reference's mean luminance). shift: the image mean's signed relative difference.
// paired: the ratio estimator is also compared with the control variate (unbiased) rendered from the
// same seeds, which draws the same samples: their per-seed difference has little noise, so the bias
// of the ratio estimator is resolved far below the reference's noise (pairedBias, -1 if not paired).
struct Bias {
  double rmse = 0, noise = 0, bias = 0, shift = 0, pairedBias = -1, pairedNoise = -1;
};
// Per pixel the sum and the sum of squares of some images; rms of their mean and that mean's noise.
struct PixelStats {
  std::vector<double> sum, sumSq;
  int n = 0;
  void add(const std::vector<double>& v) {
    if (sum.empty()) sum.assign(v.size(), 0.0), sumSq.assign(v.size(), 0.0);
    for (size_t i = 0; i < v.size(); ++i) sum[i] += v[i], sumSq[i] += v[i] * v[i];
    ++n;
  }
  double mean(size_t i) const { return sum[i] / n; }
  double varianceOfMean(size_t i) const { return std::max(0.0, sumSq[i] - n * mean(i) * mean(i)) / (n - 1) / n; }
};
Bias measureBias(const BenchScene& s, DirectEstimator e, LightSampling ls, int spp, int seeds, int threads) {
  const std::vector<double>& ref = s.refBox;
  const bool paired = e == DirectEstimator::Ratio;
  PixelStats images, differences;
  for (int k = 1; k <= seeds; ++k) {
    SceneDesc d = s.desc;
    d.render.sampler = SamplerType::Sobol;
    d.render.lightSampling = ls;
    d.render.directEstimator = e;
    d.render.spp = spp;
    d.render.seed = uint64_t(k);
    d.render.targetError.reset();
    std::vector<double> lum = luminanceOf(render(d, threads).image);
    images.add(lum);
    if (!paired) continue;
    d.render.directEstimator = DirectEstimator::ControlVariate;
    const std::vector<double> other = luminanceOf(render(d, threads).image);
    for (size_t i = 0; i < lum.size(); ++i) lum[i] -= other[i];
    differences.add(lum);
  }
  const double refMean = meanOf(ref), m = double(ref.size());
  double mse = 0, var = 0, shift = 0, dSq = 0, dVar = 0;
  for (size_t i = 0; i < ref.size(); ++i) {
    mse += (images.mean(i) - ref[i]) * (images.mean(i) - ref[i]);
    var += images.varianceOfMean(i);
    shift += images.mean(i) - ref[i];
    if (!paired) continue;
    dSq += differences.mean(i) * differences.mean(i);
    dVar += differences.varianceOfMean(i);
  }
  Bias b;
  b.rmse = std::sqrt(mse / m) / refMean;
  b.noise = std::sqrt(var / m) / refMean;
  b.bias = std::sqrt(std::max(0.0, b.rmse * b.rmse - b.noise * b.noise - s.refRelError * s.refRelError));
  b.shift = shift / m / refMean;
  if (paired) {
    b.pairedBias = std::sqrt(std::max(0.0, dSq - dVar) / m) / refMean;
    b.pairedNoise = std::sqrt(dVar / m) / refMean;
  }
  return b;
}

void printBias(const std::vector<BenchScene>& scenes, const Options& o) {
  std::printf("\n== bias: sobol, %d spp, average of %d seeds against the reference (relative to its mean) ==\n",
              o.biasSpp, o.biasSeeds);
  std::printf("| %-20s | %-15s | %-11s | %9s | %9s | %9s | %9s | %9s | %11s | %11s |\n", "scene", "estimator",
              "light", "rmse(avg)", "noise", "ref noise", "bias", "shift", "bias vs cv", "its noise");
  std::printf("|%s|%s|%s|%s|%s|%s|%s|%s|%s|%s|\n", std::string(22, '-').c_str(), std::string(17, '-').c_str(),
              std::string(13, '-').c_str(), std::string(11, '-').c_str(), std::string(11, '-').c_str(),
              std::string(11, '-').c_str(), std::string(11, '-').c_str(), std::string(11, '-').c_str(),
              std::string(13, '-').c_str(), std::string(13, '-').c_str());
  for (const BenchScene& s : scenes)
    for (DirectEstimator e : o.estimators)
      for (LightSampling ls : {LightSampling::SolidAngle, LightSampling::Area}) {
        const Bias b = measureBias(s, e, ls, o.biasSpp, o.biasSeeds, o.threads);
        char paired[2][16] = {"", ""};
        if (b.pairedBias >= 0) {
          std::snprintf(paired[0], sizeof paired[0], "%.6f", b.pairedBias);
          std::snprintf(paired[1], sizeof paired[1], "%.6f", b.pairedNoise);
        }
        std::printf("| %-20s | %-15s | %-11s | %9.5f | %9.5f | %9.5f | %9.5f | %+9.5f | %11s | %11s |\n",
                    s.name.c_str(), estimatorName(e), lightName(ls), b.rmse, b.noise, s.refRelError, b.bias, b.shift,
                    paired[0], paired[1]);
        std::fflush(stdout);
      }
  std::printf("(bias = sqrt(rmse^2 - noise^2 - ref noise^2), 0 when the rest explains it all; shift: signed, of "
              "the image's mean;\n bias vs cv: the ratio estimator against the control variate on the same samples, "
              "and the noise of that difference's mean)\n");
}

// Time to reach `target` along a curve ordered by effort: first crossing, log-log interpolation.
// NaN: not reached; negative: already below at the first point (returns -time of that point).
// cpu: along process CPU time instead of wall time.
double timeToReach(const std::vector<const Measurement*>& curve, double target, bool cpu = false) {
  auto time = [cpu](const Measurement* m) { return cpu ? m->medianCpu() : m->median(); };
  for (size_t i = 0; i < curve.size(); ++i) {
    if (curve[i]->relRmse > target) continue;
    if (i == 0) return -time(curve[0]);
    const double e0 = std::log(curve[i - 1]->relRmse), e1 = std::log(curve[i]->relRmse);
    const double t0 = std::log(time(curve[i - 1])), t1 = std::log(time(curve[i]));
    const double f = e1 == e0 ? 1.0 : (std::log(target) - e0) / (e1 - e0);
    return std::exp(t0 + f * (t1 - t0));
  }
  return std::nan("");
}

std::string fmtTime(double t) {
  char buf[32];
  if (std::isnan(t)) return "not reached";
  if (t < 0) {
    std::snprintf(buf, sizeof buf, "<=%.1f ms", -t * 1e3);
    return buf;
  }
  std::snprintf(buf, sizeof buf, "%.1f ms", t * 1e3);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  const Options o = parseArgs(argc, argv);
  const auto tStart = Clock::now();
  std::vector<BenchScene> scenes;
  for (const std::string& name : o.scenes) {
    try {
      scenes.push_back(loadScene(name, o));
    } catch (const specula::api::SceneError& e) {
      std::fprintf(stderr, "speed_vs_error: scene %s: %s\n", name.c_str(), e.what());
      return 1;
    }
  }

  const std::vector<SamplerType>& samplers = o.samplers;
  const LightSampling lights[] = {LightSampling::SolidAngle, LightSampling::Area};
  // Per scene, the measurements in a fixed order; all reps interleave over every configuration.
  std::vector<std::vector<Measurement>> all(scenes.size());
  for (size_t si = 0; si < scenes.size(); ++si) {
    for (DirectEstimator est : o.estimators)
      for (SamplerType smp : samplers)
        for (LightSampling ls : lights)
          for (int spp = 1; spp <= o.maxSpp; spp *= 2)
            all[si].emplace_back(Config{"fixed", smp, ls, spp, std::nullopt, est});
    if (o.adaptive)
      for (DirectEstimator est : o.estimators)
        for (SamplerType smp : samplers)
          for (LightSampling ls : lights)
            if (ls == LightSampling::SolidAngle || o.adaptiveArea)
              for (float t : o.targets) all[si].emplace_back(Config{"adaptive", smp, ls, o.adaptiveCap, t, est});
    if (scenes[si].opaque)
      for (const char* mode : {"features_normal", "features_all"})
        all[si].emplace_back(Config{mode, SamplerType::Sobol, LightSampling::SolidAngle, 64, std::nullopt});
  }
  for (int rep = 0; rep < o.reps; ++rep) {
    for (size_t si = 0; si < scenes.size(); ++si) {
      const auto t0 = Clock::now();
      for (Measurement& m : all[si]) measure(m, scenes[si], o.threads);
      // The feature-skipping pair is a small difference: two more alternating rounds per rep.
      for (int extra = 0; extra < 2; ++extra)
        for (Measurement& m : all[si])
          if (m.config.mode.rfind("features_", 0) == 0) measure(m, scenes[si], o.threads);
      std::fprintf(stderr, "[%s] rep %d/%d: %zu renders in %.1f s (total %.0f s)\n", scenes[si].name.c_str(),
                   rep + 1, o.reps, all[si].size(), since(t0), since(tStart));
    }
  }

  // CSV
  fs::create_directories(o.csv.parent_path().empty() ? fs::path(".") : o.csv.parent_path());
  std::ofstream csv(o.csv);
  csv << "scene,mode,sampler,light_sampling,spp,target_error,time_s,time_min_s,time_max_s,cpu_s,build_s,samples,"
         "samples_per_pixel,rays,rel_rmse,efficiency,est_rel_error,mean_luminance,reference_rel_error,threads,reps,"
         "reps_identical,direct_estimator\n";
  for (size_t si = 0; si < scenes.size(); ++si) {
    const BenchScene& s = scenes[si];
    const double pixels = double(s.desc.image.width) * s.desc.image.height;
    for (const Measurement& m : all[si]) {
      char line[1024];
      const auto [mn, mx] = std::minmax_element(m.times.begin(), m.times.end());
      const double t = m.median();
      std::snprintf(line, sizeof line, "%s,%s,%s,%s,%d,%s,%.6f,%.6f,%.6f,%.6f,%.6f,%lld,%.3f,%llu,%.6g,%.6g,%.6g,%.6g,%.6g,%d,%d,%d,%s\n",
                    s.name.c_str(), m.config.mode.c_str(), samplerName(m.config.sampler), lightName(m.config.light),
                    m.config.spp, m.config.target ? std::to_string(*m.config.target).c_str() : "", t, *mn, *mx,
                    m.medianCpu(), m.medianBuild(), (long long)m.samples, double(m.samples) / pixels, (unsigned long long)m.rays,
                    m.relRmse, 1.0 / (m.relRmse * m.relRmse * t), m.estRelError, m.meanLum, s.refRelError, o.threads,
                    int(m.times.size()), m.repsIdentical ? 1 : 0, estimatorName(m.config.estimator));
      csv << line;
    }
  }
  csv.close();

  // Summary
  std::printf("speed_vs_error: %d threads, median of %d runs, %dx%d images, luminance relative RMSE\n", o.threads,
              o.reps, scenes.empty() ? 0 : scenes[0].desc.image.width, scenes.empty() ? 0 : scenes[0].desc.image.height);
  for (size_t si = 0; si < scenes.size(); ++si) {
    const BenchScene& s = scenes[si];
    std::printf("\n== %s ==  reference: %s", s.name.c_str(), s.refKind.c_str());
    if (s.refRelError > 0) std::printf("; its own rel RMSE ~ %.4f", s.refRelError);
    std::printf("\n");
    std::printf("| %-34s | %11s | %11s | %11s | %11s | %11s | %9s | %11s |\n", "configuration", "wall to 5%",
                "wall to 2%", "wall to 1%", "CPU to 5%", "CPU to 1%", "err @ max", "1/(err^2 t)");
    std::printf("|%s|%s|%s|%s|%s|%s|%s|%s|\n", std::string(36, '-').c_str(), std::string(13, '-').c_str(),
                std::string(13, '-').c_str(), std::string(13, '-').c_str(), std::string(13, '-').c_str(),
                std::string(13, '-').c_str(), std::string(11, '-').c_str(), std::string(13, '-').c_str());
    std::map<std::string, std::vector<const Measurement*>> curves;
    std::vector<std::string> order;
    for (const Measurement& m : all[si]) {
      if (m.config.mode != "fixed" && m.config.mode != "adaptive") continue;
      if (!curves.count(m.label())) order.push_back(m.label());
      curves[m.label()].push_back(&m);
    }
    for (const std::string& label : order) {
      auto curve = curves[label];
      // Adaptive: order by effort (looser targets first), as given.
      const Measurement* last = curve.back();
      double bestEff = 0;
      for (const Measurement* m : curve) bestEff = std::max(bestEff, 1.0 / (m->relRmse * m->relRmse * m->median()));
      std::printf("| %-34s | %11s | %11s | %11s | %11s | %11s | %9.4f | %11.4g |\n", label.c_str(),
                  fmtTime(timeToReach(curve, 0.05)).c_str(), fmtTime(timeToReach(curve, 0.02)).c_str(),
                  fmtTime(timeToReach(curve, 0.01)).c_str(), fmtTime(timeToReach(curve, 0.05, true)).c_str(),
                  fmtTime(timeToReach(curve, 0.01, true)).c_str(), last->relRmse, bestEff);
    }
    std::printf("(wall: median wall time; CPU: median process CPU time, both threads; <=: the first point is already "
                "below;\n err @ max: at %d spp, or the tightest target for adaptive; 1/(err^2 t): the best along the "
                "curve, wall, 1/s)\n",
                o.maxSpp);
    double wall = 0, cpu = 0;
    for (const Measurement& m : all[si])
      for (size_t k = 0; k < m.times.size(); ++k) wall += m.times[k], cpu += m.cpus[k];
    std::printf("CPU time / (wall time x %d threads) over these renders: %.0f%% (below 100%%: other load on the machine)\n",
                o.threads, 100.0 * cpu / (wall * o.threads));
    const Measurement* normal = nullptr;
    const Measurement* allFeatures = nullptr;
    for (const Measurement& m : all[si]) {
      if (m.config.mode == "features_normal") normal = &m;
      if (m.config.mode == "features_all") allFeatures = &m;
    }
    if (normal && allFeatures) {
      const bool same = normal->firstImage == allFeatures->firstImage;
      std::printf("pays only for what it uses (sobol + solid angle, 64 spp, median of %zu alternating runs): normal "
                  "%.1f ms wall / %.1f ms CPU, assumeAllFeatures %.1f ms wall / %.1f ms CPU; ratio %.2fx wall, %.2fx "
                  "CPU; images %s\n",
                  normal->times.size(), normal->median() * 1e3, normal->medianCpu() * 1e3, allFeatures->median() * 1e3,
                  allFeatures->medianCpu() * 1e3, allFeatures->median() / normal->median(),
                  allFeatures->medianCpu() / normal->medianCpu(), same ? "bit-identical" : "DIFFER");
    }
  }
  if (o.biasSeeds > 1) printBias(scenes, o);
  std::printf("\nwrote %s; total %.0f s\n", o.csv.string().c_str(), since(tStart));
  return 0;
}
