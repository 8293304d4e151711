#include "gss/io/solution_writer.h"

#include <cmath>

namespace gss::io {

const char* toString(SolutionQuality q) {
  switch (q) {
    case SolutionQuality::Fix: return "fix";
    case SolutionQuality::Float: return "float";
    case SolutionQuality::Sbas: return "sbas";
    case SolutionQuality::Dgps: return "dgps";
    case SolutionQuality::Single: return "single";
    case SolutionQuality::Ppp: return "ppp";
    case SolutionQuality::None: break;
  }
  return "none";
}

bool isWritableRecord(const PosRecord& r) {
  // The Earth's centre has no latitude/longitude: such a position is a failed solution, not an epoch.
  return r.position_m.allFinite() && r.covariance_m2.allFinite() && std::isfinite(r.age_s) &&
         std::isfinite(r.ratio) && std::isfinite(r.time.fraction()) && r.position_m.norm() >= 1.0;
}

TextSolutionWriter::TextSolutionWriter(std::string path) : file_(std::move(path)) {}

void TextSolutionWriter::writeHeader(const SolutionMeta& meta) {
  text_.clear();
  appendHeader(meta, text_);
  file_.write(text_);
}

bool TextSolutionWriter::write(const PosRecord& r) {
  text_.clear();
  if (!file_.isOpen() || !isWritableRecord(r) || !appendRecord(r, text_)) {
    ++rejected_;
    return false;
  }
  file_.write(text_);
  ++records_;
  return true;
}

void TextSolutionWriter::finish() {
  if (!finished_) {
    text_.clear();
    appendFooter(text_);
    file_.write(text_);
    finished_ = true;
  }
  file_.finish();
}

}  // namespace gss::io
