#include "server/progress_bar.h"

#include <unistd.h>

#include <string>

namespace specula::cli {

ProgressBar::ProgressBar(std::FILE* out, int64_t pixels, double timeLimitS)
    : out_(out), tty_(isatty(fileno(out)) != 0), eta_(pixels, timeLimitS) {}

void ProgressBar::update(const RenderProgress& p) {
  const RenderForecast f = eta_.update(p);
  const double interval = tty_ ? 0.1 : 5.0;
  const bool last = p.tilesDone == p.tilesTotal;
  last_ = p;
  if (!last && p.elapsedS - lastDraw_ < interval) return;
  lastDraw_ = p.elapsedS;
  draw(p, f);
}

void ProgressBar::draw(const RenderProgress& p, const RenderForecast& f) {
  constexpr int kWidth = 30;
  const int filled = int(f.fraction * kWidth + 0.5);
  const std::string bar = std::string(filled, '#') + std::string(kWidth - filled, '-');
  char eta[32] = "ETA --";
  if (f.etaS) std::snprintf(eta, sizeof eta, "ETA %.1fs", *f.etaS);
  char err[32] = "";
  if (p.estimatedRelError >= 0) std::snprintf(err, sizeof err, "  error %.2f%%", 100.0 * p.estimatedRelError);
  std::fprintf(out_, "%s[%s] %3d%%  tiles %lld/%lld  elapsed %.1fs  %s%s%s", tty_ ? "\r" : "", bar.c_str(),
               int(f.fraction * 100), static_cast<long long>(p.tilesDone), static_cast<long long>(p.tilesTotal),
               p.elapsedS, eta, err, tty_ ? "  " : "\n");
  std::fflush(out_);
  drawn_ = true;
}

void ProgressBar::finish(const RenderStats& stats) {
  if (drawn_ && tty_ && stats.estimatedRelError >= 0 && stats.estimatedRelError != last_.estimatedRelError) {
    last_.estimatedRelError = stats.estimatedRelError;
    draw(last_, eta_.last());
  }
  if (drawn_ && tty_) std::fputc('\n', out_);
  std::fflush(out_);
}

}  // namespace specula::cli
