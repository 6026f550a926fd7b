// Benchmark (not a test): PNG and EXR encoding of a 1024x768 render-like image.
// Run: ./build/tests/bench/image_encode_bench
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>

#include "core/image/image_io.h"

namespace {

specula::FloatImage renderLikeImage() {
  specula::FloatImage img(1024, 768);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> noise(0.0f, 0.05f);
  for (int y = 0; y < 768; ++y)
    for (int x = 0; x < 1024; ++x)
      img.set(x, y, {float(x) / 1024.0f + noise(rng), float(y) / 768.0f + noise(rng),
                     0.5f + 0.5f * std::sin(float(x + y) * 0.05f)});
  return img;
}

void encode(benchmark::State& state, specula::ImageFormat format) {
  const specula::FloatImage img = renderLikeImage();
  size_t bytes = 0;
  for (auto _ : state) bytes = specula::encodeImage(img, format, 1.0f, specula::Tonemap::Exposure).size();
  state.counters["bytes"] = double(bytes);
}

void BM_EncodePng1024x768(benchmark::State& state) { encode(state, specula::ImageFormat::Png); }
void BM_EncodeExr1024x768(benchmark::State& state) { encode(state, specula::ImageFormat::Exr); }
BENCHMARK(BM_EncodePng1024x768)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EncodeExr1024x768)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
