#pragma once
/** @file staged_file.h
 *  An output file written under a temporary name and renamed only when complete, in two steps so
 *  that several outputs of one run appear together or not at all:
 *    finish()  - flushes and closes `path`.tmp~ (throws InputError on a write error, e.g. disk full);
 *    publish() - renames it to `path`.
 *  Destroyed before publish(), it removes the temporary file: a failed run leaves nothing behind. */
#include <cstddef>
#include <cstdio>
#include <string>

namespace gss::io {

class StagedFile {
 public:
  /** Creates `path` + ".tmp~"; throws gnss::InputError(path, 0, reason) when it cannot. */
  explicit StagedFile(std::string path);
  ~StagedFile();
  StagedFile(const StagedFile&) = delete;
  StagedFile& operator=(const StagedFile&) = delete;

  void write(const char* data, std::size_t size);
  void write(const std::string& text) { write(text.data(), text.size()); }
  void finish();
  void publish();
  /** Closes and deletes the temporary file (also after finish()); publish() is then an error. */
  void discard();

  bool isOpen() const { return file_ != nullptr; }
  const std::string& path() const { return path_; }
  const std::string& tempPath() const { return tempPath_; }

 private:
  std::string path_, tempPath_;
  std::FILE* file_ = nullptr;
  bool finished_ = false, published_ = false;
};

}  // namespace gss::io
