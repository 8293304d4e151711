#include "gss/gnss/line_reader.h"

#include <zlib.h>

#include <cstring>

#include "gss/gnss/error.h"
#include "gss/gnss/hatanaka.h"

namespace gss::gnss {

namespace {
constexpr std::size_t kBufferSize = 1 << 18;
}

FileLineReader::FileLineReader(const std::string& path) : path_(path), buf_(new char[kBufferSize]) {
  gzFile f = gzopen(path.c_str(), "rb");
  if (!f) throw InputError(path, 0, "cannot open file: " + std::string(std::strerror(errno)));
  gzbuffer(f, 1 << 17);
  gz_ = f;
}

FileLineReader::~FileLineReader() {
  if (gz_) gzclose(static_cast<gzFile>(gz_));
}

bool FileLineReader::refill() {
  if (eof_) return false;
  if (bufPos_ > 0) {  // keep the unread tail at the front
    std::memmove(buf_.get(), buf_.get() + bufPos_, bufLen_ - bufPos_);
    bufLen_ -= bufPos_;
    bufPos_ = 0;
  }
  const int n = gzread(static_cast<gzFile>(gz_), buf_.get() + bufLen_, unsigned(kBufferSize - bufLen_));
  if (n < 0) {
    int err = 0;
    const char* msg = gzerror(static_cast<gzFile>(gz_), &err);
    throw InputError(path_, line_ + 1, std::string("read error: ") + (msg ? msg : "unknown"));
  }
  if (n == 0) eof_ = true;
  bufLen_ += std::size_t(n);
  return n > 0;
}

bool FileLineReader::getLine(std::string& line) {
  for (;;) {
    const char* start = buf_.get() + bufPos_;
    const void* nl = std::memchr(start, '\n', bufLen_ - bufPos_);
    if (nl) {
      std::size_t len = std::size_t(static_cast<const char*>(nl) - start);
      bufPos_ += len + 1;
      if (len > 0 && start[len - 1] == '\r') --len;
      line.assign(start, len);
      ++line_;
      return true;
    }
    if (bufLen_ - bufPos_ >= kBufferSize - 1 && bufPos_ == 0)
      throw InputError(path_, line_ + 1, "line longer than " + std::to_string(kBufferSize) + " bytes (not a text file?)");
    if (!refill()) {
      if (bufPos_ >= bufLen_) return false;
      std::size_t len = bufLen_ - bufPos_;  // last line without a newline
      const char* s = buf_.get() + bufPos_;
      if (len > 0 && s[len - 1] == '\r') --len;
      line.assign(s, len);
      bufPos_ = bufLen_;
      ++line_;
      return true;
    }
  }
}

std::unique_ptr<LineReader> openRinexText(const std::string& path) {
  // Peek at the first line: compact RINEX starts with "CRINEX VERS   / TYPE" at column 61.
  bool compact = false;
  {
    FileLineReader probe(path);
    std::string first;
    if (probe.getLine(first)) compact = first.size() >= 80 && first.compare(60, 19, "CRINEX VERS   / TYP") == 0;
  }
  auto reader = std::make_unique<FileLineReader>(path);
  if (!compact) return reader;
  return std::make_unique<CrxDecoder>(std::move(reader));
}

}  // namespace gss::gnss
