// Benchmark (not a test): cost of sampling a rectangular light, per shading point (set-up) and per
// sample, for area and solid-angle sampling. Run: ./build/tests/bench/light_sampler_bench
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "core/shading/rectangle_light_sampler.h"

namespace {

using specula::LightSampling;
using specula::Rectangle;
using specula::RectangleLightSampler;
using specula::Vec2;
using specula::Vec3;

const Rectangle& light() {
  static const Rectangle r(Vec3(-0.5f, 2.0f, -0.5f), Vec3(1.0f, 0.0f, 0.0f), Vec3(0.0f, 0.0f, 1.0f));
  return r;
}

// Shading points below the light, as on the floor of the soft-shadow scene.
std::vector<Vec3> points() {
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  std::vector<Vec3> p(1024);
  for (Vec3& v : p) v = Vec3(u(rng), 0.0f, u(rng));
  return p;
}

std::vector<Vec2> uniforms() {
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(0.0f, 0.999f);
  std::vector<Vec2> s(4096);
  for (Vec2& v : s) v = Vec2(u(rng), u(rng));
  return s;
}

// One shading point and `samples` light samples, as the integrator does.
void sampleLight(benchmark::State& state, LightSampling strategy) {
  const int samples = int(state.range(0));
  const std::vector<Vec3> p = points();
  const std::vector<Vec2> u = uniforms();
  size_t i = 0, k = 0;
  for (auto _ : state) {
    const RectangleLightSampler s(light(), false, p[i++ & 1023], strategy);
    float sum = 0.0f;
    for (int j = 0; j < samples; ++j) {
      Vec3 y, wi;
      float w = 0.0f;
      if (s.sample(u[k++ & 4095], y, wi, w)) sum += w + y.x;
    }
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * samples);
}

void BM_Area(benchmark::State& state) { sampleLight(state, LightSampling::Area); }
void BM_SolidAngle(benchmark::State& state) { sampleLight(state, LightSampling::SolidAngle); }

}  // namespace

BENCHMARK(BM_Area)->Arg(1)->Arg(4)->Arg(16);
BENCHMARK(BM_SolidAngle)->Arg(1)->Arg(4)->Arg(16);
BENCHMARK_MAIN();
