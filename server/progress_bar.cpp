#include "server/progress_bar.h"

#include <unistd.h>

#include <string>

namespace specula::cli {

ProgressBar::ProgressBar(std::FILE* out) : out_(out), tty_(isatty(fileno(out)) != 0) {}

void ProgressBar::update(const RenderProgress& p) {
  const double interval = tty_ ? 0.1 : 5.0;
  const bool last = p.tilesDone == p.tilesTotal;
  if (!last && p.elapsedS - lastDraw_ < interval) return;
  lastDraw_ = p.elapsedS;
  const double fraction = p.samplesPlanned > 0 ? double(p.samplesDone) / double(p.samplesPlanned) : 1.0;
  const double eta = fraction > 0 ? p.elapsedS * (1.0 - fraction) / fraction : 0.0;
  constexpr int kWidth = 30;
  const int filled = int(fraction * kWidth + 0.5);
  const std::string bar = std::string(filled, '#') + std::string(kWidth - filled, '-');
  std::fprintf(out_, "%s[%s] %3d%%  tiles %lld/%lld  elapsed %.1fs  ETA %.1fs%s", tty_ ? "\r" : "", bar.c_str(),
               int(fraction * 100), static_cast<long long>(p.tilesDone), static_cast<long long>(p.tilesTotal),
               p.elapsedS, eta, tty_ ? "  " : "\n");
  std::fflush(out_);
  drawn_ = true;
}

void ProgressBar::finish() {
  if (drawn_ && tty_) std::fputc('\n', out_);
  std::fflush(out_);
}

}  // namespace specula::cli
