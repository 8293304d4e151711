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

bool MemoryLineReader::getLine(std::string& line) {
  if (pos_ >= size_) return false;
  const char* start = data_ + pos_;
  const void* nl = std::memchr(start, '\n', size_ - pos_);
  std::size_t len = nl ? std::size_t(static_cast<const char*>(nl) - start) : size_ - pos_;
  pos_ += len + (nl ? 1 : 0);
  if (len > 0 && start[len - 1] == '\r') --len;
  line.assign(start, len);
  ++line_;
  return true;
}

namespace {
bool isCompactRinexFirstLine(const std::string& first) {
  return first.size() >= 79 && first.compare(60, 19, "CRINEX VERS   / TYP") == 0;
}

/** Gives back a line already read, then continues with the source. */
class PushbackLineReader final : public LineReader {
 public:
  PushbackLineReader(std::unique_ptr<LineReader> src, std::string first) : src_(std::move(src)), first_(std::move(first)) {}
  bool getLine(std::string& line) override {
    if (pending_) {
      pending_ = false;
      line.swap(first_);
      return true;
    }
    return src_->getLine(line);
  }
  std::size_t lineNumber() const override { return pending_ ? 0 : src_->lineNumber(); }
  const std::string& fileName() const override { return src_->fileName(); }

 private:
  std::unique_ptr<LineReader> src_;
  std::string first_;
  bool pending_ = true;
};
}  // namespace

std::unique_ptr<LineReader> decodeIfCompact(std::unique_ptr<LineReader> source) {
  std::string first;
  if (!source->getLine(first)) return source;  // empty input: the caller reports it
  const bool compact = isCompactRinexFirstLine(first);
  auto rewound = std::make_unique<PushbackLineReader>(std::move(source), std::move(first));
  if (!compact) return rewound;
  return std::make_unique<CrxDecoder>(std::move(rewound));
}

std::unique_ptr<LineReader> openRinexText(const std::string& path) {
  return decodeIfCompact(std::make_unique<FileLineReader>(path));
}

}  // namespace gss::gnss
