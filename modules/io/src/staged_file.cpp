#include "gss/io/staged_file.h"

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "gss/gnss/error.h"

namespace gss::io {

StagedFile::StagedFile(std::string path) : path_(std::move(path)), tempPath_(path_ + ".tmp~") {
  file_ = std::fopen(tempPath_.c_str(), "wb");
  if (!file_) throw gnss::InputError(path_, 0, std::string("cannot create output file: ") + std::strerror(errno));
  std::setvbuf(file_, nullptr, _IOFBF, 1 << 16);
}

StagedFile::~StagedFile() {
  if (!published_) discard();
}

void StagedFile::write(const char* data, std::size_t size) {
  if (file_) std::fwrite(data, 1, size, file_);
}

void StagedFile::finish() {
  if (finished_) return;
  if (!file_) throw gnss::InputError(path_, 0, "output already closed");
  const bool ok = std::fflush(file_) == 0 && !std::ferror(file_);
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!ok || !closed) {
    discard();
    throw gnss::InputError(path_, 0, "write error (disk full?)");
  }
  finished_ = true;
}

void StagedFile::publish() {
  if (!finished_) throw gnss::InputError(path_, 0, "output not finished before publishing");
  std::error_code ec;
  std::filesystem::rename(tempPath_, path_, ec);
  if (ec) {
    discard();
    throw gnss::InputError(path_, 0, "cannot rename temporary output: " + ec.message());
  }
  published_ = true;
}

void StagedFile::discard() {
  if (file_) std::fclose(file_);
  file_ = nullptr;
  finished_ = false;
  std::error_code ec;
  std::filesystem::remove(tempPath_, ec);
}

}  // namespace gss::io
