#pragma once
/** @file progress_meter.h
 *  Progress of a long stage on stderr. On a terminal: one line redrawn in place at most 5 times a
 *  second, `label [#########...........]  45%  1234/2700 epochs  8000 epochs/s  ETA 0:03`; when
 *  stderr is a file or pipe: a plain line every `plainInterval_s` seconds (logs stay readable);
 *  with quiet: nothing. The total may be unknown (0): then counts and rate only. The clock and
 *  the sink are injectable for the unit test. */
#include <chrono>
#include <cstdio>
#include <functional>
#include <string>

namespace gss::app {

class ProgressMeter {
 public:
  enum class Style { Terminal, Plain, Quiet };
  using Clock = std::function<double()>;                ///< seconds since any fixed instant
  using Sink = std::function<void(const std::string&)>;  ///< receives the text to print

  /** Style from isatty(stderr) unless quiet; prints to stderr. */
  ProgressMeter(std::string label, std::size_t total, const char* unit, bool quiet);
  ProgressMeter(std::string label, std::size_t total, const char* unit, Style style, Clock clock, Sink sink,
                double plainInterval_s = 10.0);
  ~ProgressMeter();
  ProgressMeter(const ProgressMeter&) = delete;
  ProgressMeter& operator=(const ProgressMeter&) = delete;

  /** `done` units finished so far (cheap when nothing is due: call it every epoch). */
  void update(std::size_t done);
  /** Ends the line (terminal) or prints the final count (plain); called by the destructor. */
  void finish();

  /** The text of one progress report (no line control characters). */
  std::string format(std::size_t done, double elapsed_s) const;

 private:
  void draw(std::size_t done, double now);

  std::string label_;
  std::size_t total_;
  std::string unit_;
  Style style_;
  Clock clock_;
  Sink sink_;
  double plainInterval_s_;
  double start_s_ = 0, lastDraw_s_ = -1e300;
  std::size_t lastDone_ = 0;
  std::size_t drawn_ = 0;  ///< width of the last terminal line (to blank it)
  bool finished_ = false;
};

}  // namespace gss::app
