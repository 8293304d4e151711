#include "progress_meter.h"

#include <unistd.h>

#include <cmath>

namespace gss::app {

namespace {

double steadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string clockText(double s) {
  const long t = long(std::lround(std::max(0.0, s)));
  char b[32];
  if (t >= 3600) std::snprintf(b, sizeof b, "%ld:%02ld:%02ld", t / 3600, t / 60 % 60, t % 60);
  else std::snprintf(b, sizeof b, "%ld:%02ld", t / 60, t % 60);
  return b;
}

}  // namespace

ProgressMeter::ProgressMeter(std::string label, std::size_t total, const char* unit, bool quiet)
    : ProgressMeter(std::move(label), total, unit,
                    quiet ? Style::Quiet : (::isatty(STDERR_FILENO) ? Style::Terminal : Style::Plain), steadySeconds,
                    [](const std::string& s) {
                      std::fputs(s.c_str(), stderr);
                      std::fflush(stderr);
                    }) {}

ProgressMeter::ProgressMeter(std::string label, std::size_t total, const char* unit, Style style, Clock clock,
                             Sink sink, double plainInterval_s)
    : label_(std::move(label)), total_(total), unit_(unit), style_(style), clock_(std::move(clock)),
      sink_(std::move(sink)), plainInterval_s_(plainInterval_s) {
  start_s_ = clock_();
  lastDraw_s_ = start_s_;  // nothing before the first interval: short stages stay silent
}

ProgressMeter::~ProgressMeter() { finish(); }

std::string ProgressMeter::format(std::size_t done, double elapsed_s) const {
  char b[256];
  const double rate = elapsed_s > 0 ? double(done) / elapsed_s : 0.0;
  std::string s = label_;
  if (total_ > 0) {
    const double f = std::min(1.0, double(done) / double(total_));
    const int width = 20, filled = int(f * width);
    if (style_ == Style::Terminal) s += " [" + std::string(std::size_t(filled), '#') + std::string(std::size_t(width - filled), '.') + "]";
    std::snprintf(b, sizeof b, " %3.0f%%  %zu/%zu %s  %.0f %s/s", 100.0 * f, done, total_, unit_.c_str(), rate,
                  unit_.c_str());
    s += b;
    if (rate > 0 && done < total_) s += "  ETA " + clockText(double(total_ - done) / rate);
  } else {
    std::snprintf(b, sizeof b, " %zu %s  %.0f %s/s", done, unit_.c_str(), rate, unit_.c_str());
    s += b;
  }
  return s;
}

void ProgressMeter::draw(std::size_t done, double now) {
  const std::string text = format(done, now - start_s_);
  if (style_ == Style::Terminal) {
    std::string line = "\r" + text;
    if (text.size() < drawn_) line += std::string(drawn_ - text.size(), ' ');
    drawn_ = text.size();
    sink_(line);
  } else {
    sink_(text + "\n");
  }
  lastDraw_s_ = now;
}

void ProgressMeter::update(std::size_t done) {
  lastDone_ = done;
  if (style_ == Style::Quiet || finished_) return;
  const double now = clock_();
  const double interval = style_ == Style::Terminal ? 0.2 : plainInterval_s_;
  if (now - lastDraw_s_ >= interval) draw(done, now);
}

void ProgressMeter::finish() {
  if (finished_) return;
  finished_ = true;
  if (style_ == Style::Quiet) return;
  if (style_ == Style::Terminal && drawn_ > 0) sink_("\r" + std::string(drawn_, ' ') + "\r");
  // Plain: a stage that printed progress lines also gets its final count.
  else if (style_ == Style::Plain && lastDraw_s_ > start_s_) draw(lastDone_, clock_());
}

}  // namespace gss::app
