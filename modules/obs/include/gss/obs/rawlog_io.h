#pragma once
/** @file rawlog_io.h
 *  Streaming rawlog files in MRPT's "observations only" format: a gzip stream of serialized
 *  CSerializable objects, one after the other (what CFileGZOutputStream + CArchive::WriteObject
 *  produce, and what rawlog-edit / RawLogViewer read). Only MRPT forward declarations here, so
 *  that including this header stays cheap. */
#include <cstddef>
#include <memory>
#include <string>

namespace mrpt::serialization {
class CSerializable;
}

namespace gss::obs {

/** Registers the gss::obs classes with MRPT's class registry. Loading libgss_obs.so already does
 *  it; calling it again is harmless. */
void registerGssObsClasses();

/** Writes objects to `path`.tmp and renames it to `path` in close(). */
class RawlogWriter {
 public:
  /** Throws std::runtime_error if `path`.tmp cannot be created. */
  explicit RawlogWriter(const std::string& path, int compressionLevel = 1);
  /** Without close() the temporary file is removed, never left under the final name. */
  ~RawlogWriter();
  RawlogWriter(const RawlogWriter&) = delete;
  RawlogWriter& operator=(const RawlogWriter&) = delete;

  void write(const mrpt::serialization::CSerializable& object);
  /** Flushes, closes and renames; throws std::runtime_error on failure. */
  void close();
  std::size_t objectsWritten() const { return objectsWritten_; }
  const std::string& path() const { return path_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_, tmpPath_;
  std::size_t objectsWritten_ = 0;
};

/** Reads objects one by one. Errors throw gss::gnss::InputError(file, 0, problem) whose problem
 *  names the failing object and how many objects were read before it: a truncated file, an
 *  object of a class that is not registered, a class version this build cannot read, or bytes
 *  that are not a serialized object. Never stops silently before the end of the file. */
class RawlogReader {
 public:
  /** Throws InputError if the file cannot be opened. */
  explicit RawlogReader(const std::string& path);
  ~RawlogReader();
  RawlogReader(const RawlogReader&) = delete;
  RawlogReader& operator=(const RawlogReader&) = delete;

  /** The next object, or nullptr at the (clean) end of the file. */
  std::shared_ptr<mrpt::serialization::CSerializable> next();
  std::size_t objectsRead() const { return objectsRead_; }
  const std::string& path() const { return path_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
  std::size_t objectsRead_ = 0;
};

}  // namespace gss::obs
